#pragma once

// Deterministic synthetic images with known content, for tests and for the built-in
// defaults of benches when no data root is present.

#include <opencv2/core/mat.hpp>

#include <cstdint>

namespace otsv::image {

// An 8-bit grey textured image: overlapping rectangles and ellipses of random grey levels
// on a mid-grey background, lightly blurred, plus fine texture. Rich in corners, so KLT
// features are plentiful everywhere. The same (size, seed) always gives the same image.
cv::Mat MakeSyntheticTexture(cv::Size size, std::uint32_t seed);

}  // namespace otsv::image
