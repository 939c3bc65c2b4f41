#pragma once

// The image pyramid of Appendix A.4: level L is level L-1 low-pass filtered and subsampled
// by two, so that pixel (x, y) of level L sits at (2x, 2y) of level L-1 and coordinates
// scale exactly by 2 between levels (Eq. A.23). Levels are float so that the tracker
// interpolates without rounding.
//
// Two low-pass kernels: the 3x3 kernel of Eq. (A.22) as the dissertation gives it, and the
// 5x5 Gaussian of OpenCV's cv::pyrDown. Both are our own separable loops that evaluate the
// kernel only at the kept pixels: cv::pyrDown allocates its row buffers on every call and
// the tracker's per-frame path must not allocate. The 5x5 kernel suppresses aliasing at the
// coarse levels better and is the default: `otsv bench klt` measures both (trackers `ours`
// and `ours_a22_pyramid`; README, "KLT benchmark").

#include <opencv2/core/mat.hpp>

#include <vector>

namespace otsv::image {

enum class PyramidKernel {
  kGaussian5x5,  // cv::pyrDown: [1 4 6 4 1] / 16 in both directions
  kA22,          // Eq. (A.22): [1 2 1] / 4 in both directions
};

class Pyramid {
 public:
  explicit Pyramid(PyramidKernel kernel = PyramidKernel::kGaussian5x5) : kernel_(kernel) {}

  // Builds levels 0..num_extra_levels from an 8-bit or float single-channel image. Level 0
  // is the input converted to CV_32F. Reuses the level buffers when the size is unchanged,
  // so repeated builds at one size do not allocate.
  void Build(const cv::Mat& gray, int num_extra_levels);

  // Number of levels including the base (num_extra_levels + 1).
  int num_levels() const { return num_levels_; }
  const cv::Mat& level(int i) const { return levels_[static_cast<std::size_t>(i)]; }

 private:
  PyramidKernel kernel_;
  std::vector<cv::Mat> levels_;  // CV_32FC1, levels_[0] full resolution
  int num_levels_ = 0;
};

// One step of Eq. (A.22): dst(x, y) = sum over the 3x3 neighbourhood of src(2x, 2y) with
// weights 1/4 (centre), 1/8 (4-neighbours), 1/16 (diagonals); borders replicated.
// dst gets size ((src.cols + 1) / 2, (src.rows + 1) / 2). src and dst are CV_32FC1.
void DownsampleA22(const cv::Mat& src, cv::Mat* dst);

// The same with the 5x5 kernel [1 4 6 4 1] / 16 in both directions (as cv::pyrDown, but
// with replicated instead of reflected borders).
void DownsampleGaussian5x5(const cv::Mat& src, cv::Mat* dst);

}  // namespace otsv::image
