#include "otsv/datasets/image_files.h"

#include <OpenImageIO/imageio.h>

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>

#include "otsv/base/error.h"
#include "text_util.h"

namespace otsv::datasets {

bool IsImageFileName(const std::filesystem::path& path) {
  static constexpr std::array<std::string_view, 9> kExtensions = {
      ".jpg", ".jpeg", ".png", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp"};
  const std::string ext = internal::LowerExtension(path);
  for (const std::string_view known : kExtensions) {
    if (ext == known) return true;
  }
  return false;
}

std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw InputError(dir, std::filesystem::exists(dir, ec) ? "not a folder" : "folder not found");
  }
  std::vector<std::filesystem::path> images;
  for (auto& file : internal::ListFilesSorted(dir)) {
    if (IsImageFileName(file)) images.push_back(std::move(file));
  }
  return images;
}

cv::Size ReadImageHeaderSize(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "image file not found");
  // open() parses the header only; pixels are decoded by read_image(), which we never call.
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path.string());
  if (!in) {
    std::string error = OIIO::geterror();
    while (!error.empty() && error.back() == '\n') error.pop_back();
    throw InputError(path, "cannot read image header: " + error);
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0) {
    throw InputError(path, "image header gives no size");
  }
  return {spec.width, spec.height};
}

}  // namespace otsv::datasets
