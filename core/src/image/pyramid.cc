#include "otsv/image/pyramid.h"

#include <opencv2/core.hpp>

#include <algorithm>

namespace otsv::image {

namespace {

// Separable low-pass and subsample by two with the symmetric kernel k[0..R] (k[0] at the
// centre), borders replicated. The vertical pass goes into a row buffer padded by R
// replicated columns on each side; it is thread-local so repeated builds do not allocate.
template <int R>
void DownsampleSeparable(const cv::Mat& src, const float (&k)[R + 1], cv::Mat* dst) {
  CV_Assert(src.type() == CV_32FC1);
  const int w = src.cols;
  const int h = src.rows;
  const int dw = (w + 1) / 2;
  const int dh = (h + 1) / 2;
  dst->create(dh, dw, CV_32FC1);
  thread_local std::vector<float> buffer;
  buffer.resize(static_cast<std::size_t>(w + 2 * R));
  float* col = buffer.data() + R;
  const float* rows[2 * R + 1];
  for (int y = 0; y < dh; ++y) {
    for (int t = -R; t <= R; ++t) rows[t + R] = src.ptr<float>(std::clamp(2 * y + t, 0, h - 1));
    for (int x = 0; x < w; ++x) {
      float v = k[0] * rows[R][x];
      for (int t = 1; t <= R; ++t) v += k[t] * (rows[R - t][x] + rows[R + t][x]);
      col[x] = v;
    }
    for (int t = 1; t <= R; ++t) {
      col[-t] = col[0];
      col[w - 1 + t] = col[w - 1];
    }
    float* out = dst->ptr<float>(y);
    for (int x = 0; x < dw; ++x) {
      const float* c = col + 2 * x;
      float v = k[0] * c[0];
      for (int t = 1; t <= R; ++t) v += k[t] * (c[-t] + c[t]);
      out[x] = v;
    }
  }
}

}  // namespace

void DownsampleA22(const cv::Mat& src, cv::Mat* dst) {
  // Eq. (A.22) is separable: [1 2 1] / 4 down the columns, then across the rows.
  static constexpr float kA22[2] = {0.5f, 0.25f};
  DownsampleSeparable<1>(src, kA22, dst);
}

void DownsampleGaussian5x5(const cv::Mat& src, cv::Mat* dst) {
  static constexpr float kGauss5[3] = {6.0f / 16, 4.0f / 16, 1.0f / 16};
  DownsampleSeparable<2>(src, kGauss5, dst);
}

void Pyramid::Build(const cv::Mat& gray, int num_extra_levels) {
  assert(gray.channels() == 1 && num_extra_levels >= 0);
  num_levels_ = num_extra_levels + 1;
  if (levels_.size() < static_cast<std::size_t>(num_levels_)) {
    levels_.resize(static_cast<std::size_t>(num_levels_));
  }
  if (gray.depth() == CV_32F) {
    gray.copyTo(levels_[0]);
  } else {
    gray.convertTo(levels_[0], CV_32F);
  }
  for (std::size_t l = 1; l < static_cast<std::size_t>(num_levels_); ++l) {
    if (kernel_ == PyramidKernel::kA22) {
      DownsampleA22(levels_[l - 1], &levels_[l]);
    } else {
      DownsampleGaussian5x5(levels_[l - 1], &levels_[l]);
    }
  }
}

}  // namespace otsv::image
