#pragma once

// Finding image files in data-set folders without decoding them.

#include <opencv2/core/types.hpp>

#include <filesystem>
#include <vector>

namespace otsv::datasets {

// True when the extension (any case) is one the readers take as an image: .jpg, .jpeg,
// .png, .bmp, .ppm, .pgm, .tif, .tiff, .webp.
bool IsImageFileName(const std::filesystem::path& path);

// The image files directly in `dir`, sorted by file name (deterministic; the data sets
// number their frames with zero padding, so this is also frame order). Hidden files and
// files of other extensions are left out. Throws InputError naming `dir` when it is not a
// folder; an empty result is returned as is (callers say why that is wrong for them).
std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& dir);

// Width and height from the file header only (no pixel decoding; about 1 ms a JPEG).
// Throws InputError naming the file when it cannot be opened as an image.
cv::Size ReadImageHeaderSize(const std::filesystem::path& path);

}  // namespace otsv::datasets
