#pragma once

// The OpenCV trackers BSFS is compared with (issue 6): CamShift on a 16-bin hue histogram
// (the dissertation's comparison, Sec. 4.5, as OpenCV's camshiftdemo sets it up), and the
// contrib module's KCF and CSRT. Each starts from a box in a BGR frame and gives a box per
// later frame, or none when it reports the target lost.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <memory>
#include <optional>
#include <string>

namespace otsv::eval {

class BaselineTracker {
 public:
  virtual ~BaselineTracker() = default;
  virtual void Init(const cv::Mat& bgr, const cv::Rect2d& box) = 0;
  virtual std::optional<cv::Rect2d> Update(const cv::Mat& bgr) = 0;
};

// "camshift", "kcf", "csrt"; throws InputError for another name.
std::unique_ptr<BaselineTracker> MakeBaselineTracker(const std::string& name);

}  // namespace otsv::eval
