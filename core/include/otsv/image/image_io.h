#pragma once

// Image files through OpenImageIO, into and out of cv::Mat. Every failure (missing file,
// unknown format, truncated or corrupt data, wrong size) throws otsv::InputError naming
// the file.

#include <opencv2/core/mat.hpp>

#include <filesystem>

namespace otsv::image {

enum class ColorMode {
  kGray,  // CV_8UC1, luma from RGB by Rec. 601 weights (as cv::COLOR_BGR2GRAY)
  kBgr,   // CV_8UC3 in OpenCV's BGR order; grey images are replicated to three channels
};

// Reads an image as 8 bits per channel. Throws InputError on any failure, including a
// file whose pixel data ends early (a truncated JPEG or PNG).
cv::Mat ReadImage(const std::filesystem::path& path, ColorMode mode = ColorMode::kGray);

// Like ReadImage, and also checks the size; throws InputError naming the file and both
// sizes when it differs.
cv::Mat ReadImageOfSize(const std::filesystem::path& path, cv::Size expected,
                        ColorMode mode = ColorMode::kGray);

// Writes an 8-bit grey or BGR image; the format follows the extension (.png, .jpg, ...).
// Written to a temporary name and renamed. Throws InputError for an image it cannot
// write and WriteError (an InputError) when writing the file fails.
void WriteImage(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace otsv::image
