#include "otsv/image/image_io.h"

#include <unistd.h>

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "otsv/base/error.h"

namespace otsv::image {
namespace {

// A corrupt header can claim an absurd size; refuse it before allocating rather than
// dying of std::bad_alloc with no file name. 1 GiB of 8-bit samples is far beyond any
// camera frame this project reads.
constexpr std::uint64_t kMaxSamples = std::uint64_t{1} << 30;

// OIIO keeps a per-object error string; the JPEG reader records libjpeg's "Premature end
// of JPEG file" warning there while read_image() still returns true and has_error() stays
// false (OIIO 2.4), so the message itself is what tells a truncated file from a whole one.
// OIIO's errors may span lines (libpng's, then OIIO's own): one line, joined by "; ", so
// that an error stays one line on stderr.
std::string OneLine(std::string error) {
  while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
  for (std::size_t pos; (pos = error.find('\n')) != std::string::npos;) error.replace(pos, 1, "; ");
  return error;
}

std::string TakeError(const OIIO::ImageInput& in) { return OneLine(in.geterror()); }

std::string TakeGlobalError() {
  const std::string error = OneLine(OIIO::geterror());
  return error.empty() ? "unknown OpenImageIO error" : error;
}

// Rec. 601 luma from interleaved 8-bit samples. OpenCV's RGB2GRAY uses exactly these
// weights (0.299, 0.587, 0.114) in fixed point, so grey images read here match the ones
// that cv::imread(..., IMREAD_GRAYSCALE) users expect.
cv::Mat ToMat(const std::vector<std::uint8_t>& samples, int width, int height, int channels,
              ColorMode mode) {
  // The buffer is only borrowed; every branch below produces a Mat owning its data.
  auto* data = const_cast<std::uint8_t*>(samples.data());
  cv::Mat out;
  if (channels == 1 || channels == 2) {
    // Grey, or grey + alpha: take the grey channel; alpha is dropped, not composited.
    cv::Mat interleaved(height, width, CV_8UC(channels), data);
    cv::Mat grey;
    if (channels == 1) {
      grey = interleaved.clone();
    } else {
      grey.create(height, width, CV_8UC1);
      cv::extractChannel(interleaved, grey, 0);
    }
    if (mode == ColorMode::kGray) return grey;
    cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
    return out;
  }
  // Three or more channels: the first three are RGB; any further (alpha) are dropped.
  cv::Mat interleaved(height, width, CV_8UC(channels), data);
  cv::Mat rgb;
  if (channels == 3) {
    rgb = interleaved;
  } else {
    rgb.create(height, width, CV_8UC3);
    const int from_to[] = {0, 0, 1, 1, 2, 2};
    cv::mixChannels(&interleaved, 1, &rgb, 1, from_to, 3);
  }
  cv::cvtColor(rgb, out, mode == ColorMode::kGray ? cv::COLOR_RGB2GRAY : cv::COLOR_RGB2BGR);
  return out;
}

// Temporary name beside the target that keeps the extension, because OIIO picks the
// writer from it: "dir/.name.tmp.PID-N.png" for "dir/name.png". The counter keeps two
// threads of one process writing the same file from sharing a temporary.
std::filesystem::path TempPathFor(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string name = fmt::format(".{}.tmp.{}-{}{}", path.stem().string(), ::getpid(),
                                       counter.fetch_add(1), path.extension().string());
  return path.parent_path() / name;
}

// ReadImage after its file checks: every OIIO call, which may also throw.
cv::Mat ReadWithOiio(const std::filesystem::path& path, ColorMode mode) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path.string());
  if (!in) throw InputError(path, "cannot read image: " + TakeGlobalError());

  const OIIO::ImageSpec& spec = in->spec();
  const int width = spec.width;
  const int height = spec.height;
  const int channels = spec.nchannels;
  if (width <= 0 || height <= 0 || channels <= 0 || spec.depth > 1) {
    throw InputError(path, fmt::format("unsupported image geometry {}x{}x{} with {} channels",
                                       width, height, spec.depth, channels));
  }
  const std::uint64_t samples_count =
      std::uint64_t(width) * std::uint64_t(height) * std::uint64_t(channels);
  if (samples_count > kMaxSamples) {
    throw InputError(path, fmt::format("image too large ({}x{}x{})", width, height, channels));
  }

  std::vector<std::uint8_t> samples(samples_count);
  // Subimage 0, MIP level 0: the first page of a multi-page file. UINT8 makes OIIO rescale
  // 16-bit and float files into 0..255.
  const bool ok = in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, samples.data());
  const std::string error = TakeError(*in);
  if (!ok || !error.empty()) {
    throw InputError(path, "corrupt or truncated image data: " +
                               (error.empty() ? std::string("read failed") : error));
  }
  in->close();
  return ToMat(samples, width, height, channels, mode);
}

}  // namespace

cv::Mat ReadImage(const std::filesystem::path& path, ColorMode mode) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(
        path, std::filesystem::exists(path, ec) ? "not a regular file" : "image file not found");
  }
  try {
    return ReadWithOiio(path, mode);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // OIIO 2.4 lets some exceptions out of a corrupt file: a GIF header claiming a huge
    // size makes GIFInput::open throw std::length_error (found by fuzzing).
    throw InputError(path, std::string("cannot read image: ") + e.what());
  }
}

cv::Mat ReadImageOfSize(const std::filesystem::path& path, cv::Size expected, ColorMode mode) {
  cv::Mat image = ReadImage(path, mode);
  if (image.size() != expected) {
    throw InputError(path, fmt::format("image is {}x{} pixels, expected {}x{}", image.cols,
                                       image.rows, expected.width, expected.height));
  }
  return image;
}

void WriteImage(const std::filesystem::path& path, const cv::Mat& image) {
  if (image.empty()) throw InputError(path, "cannot write an empty image");
  if (image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    throw InputError(path, fmt::format("cannot write image of OpenCV type {}: only 8-bit "
                                       "grey, BGR or BGRA is supported",
                                       image.type()));
  }
  cv::Mat pixels;
  if (image.channels() == 3) {
    cv::cvtColor(image, pixels, cv::COLOR_BGR2RGB);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, pixels, cv::COLOR_BGRA2RGBA);
  } else {
    pixels = image;
  }

  const std::filesystem::path tmp_path = TempPathFor(path);
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(tmp_path.string());
  if (!out) throw WriteError(path, "cannot write image: " + TakeGlobalError());

  // Removes the temporary file on every failure path below.
  struct TempGuard {
    std::filesystem::path path;
    bool keep = false;
    ~TempGuard() {
      std::error_code ec;
      if (!keep) std::filesystem::remove(path, ec);
    }
  } guard{tmp_path};

  const OIIO::ImageSpec spec(pixels.cols, pixels.rows, pixels.channels(), OIIO::TypeDesc::UINT8);
  if (!out->open(tmp_path.string(), spec)) {
    throw WriteError(path, "cannot open for writing: " + out->geterror());
  }
  // Explicit strides: a cv::Mat ROI is not contiguous.
  const bool ok = out->write_image(OIIO::TypeDesc::UINT8, pixels.data,
                                   static_cast<OIIO::stride_t>(pixels.elemSize()),
                                   static_cast<OIIO::stride_t>(pixels.step[0]));
  const bool closed = out->close();
  if (!ok || !closed) {
    throw WriteError(path, "image write failed (disk full?): " + out->geterror());
  }
  std::error_code ec;
  std::filesystem::rename(tmp_path, path, ec);
  if (ec) throw WriteError(path, "cannot rename temporary file into place: " + ec.message());
  guard.keep = true;
}

}  // namespace otsv::image
