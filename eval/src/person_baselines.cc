#include "person_baselines.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "otsv/base/error.h"

namespace otsv::eval {
namespace {

class CamShiftTracker : public BaselineTracker {
 public:
  void Init(const cv::Mat& bgr, const cv::Rect2d& box) override {
    Prepare(bgr);
    window_ = cv::Rect(box) & cv::Rect(0, 0, bgr.cols, bgr.rows);
    const int channels[] = {0};
    const int bins[] = {16};
    const float hue_range[] = {0, 180};
    const float* ranges[] = {hue_range};
    cv::Mat roi = hue_(window_), roi_mask = mask_(window_);
    cv::calcHist(&roi, 1, channels, roi_mask, hist_, 1, bins, ranges);
    cv::normalize(hist_, hist_, 0, 255, cv::NORM_MINMAX);
  }

  std::optional<cv::Rect2d> Update(const cv::Mat& bgr) override {
    if (window_.area() <= 0) return std::nullopt;
    Prepare(bgr);
    const int channels[] = {0};
    const float hue_range[] = {0, 180};
    const float* ranges[] = {hue_range};
    cv::calcBackProject(&hue_, 1, channels, hist_, back_, ranges);
    back_ &= mask_;
    cv::CamShift(back_, window_, cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 10, 1));
    if (window_.area() <= 0) return std::nullopt;
    return cv::Rect2d(window_);
  }

 private:
  void Prepare(const cv::Mat& bgr) {
    cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);
    // camshiftdemo's mask: enough saturation and value for the hue to mean something.
    cv::inRange(hsv_, cv::Scalar(0, 60, 32), cv::Scalar(180, 255, 255), mask_);
    hue_.create(hsv_.size(), CV_8UC1);
    const int from_to[] = {0, 0};
    cv::mixChannels(&hsv_, 1, &hue_, 1, from_to, 1);
  }

  cv::Mat hsv_, hue_, mask_, hist_, back_;
  cv::Rect window_;
};

class OpenCvTracker : public BaselineTracker {
 public:
  explicit OpenCvTracker(bool csrt) : csrt_(csrt) {}
  void Init(const cv::Mat& bgr, const cv::Rect2d& box) override {
    tracker_ = csrt_ ? cv::Ptr<cv::Tracker>(cv::TrackerCSRT::create()) : cv::Ptr<cv::Tracker>(cv::TrackerKCF::create());
    tracker_->init(bgr, cv::Rect(box) & cv::Rect(0, 0, bgr.cols, bgr.rows));
  }
  std::optional<cv::Rect2d> Update(const cv::Mat& bgr) override {
    cv::Rect r;
    if (!tracker_->update(bgr, r) || r.area() <= 0) return std::nullopt;
    return cv::Rect2d(r);
  }

 private:
  bool csrt_;
  cv::Ptr<cv::Tracker> tracker_;
};

}  // namespace

std::unique_ptr<BaselineTracker> MakeBaselineTracker(const std::string& name) {
  if (name == "camshift") return std::make_unique<CamShiftTracker>();
  if (name == "kcf") return std::make_unique<OpenCvTracker>(false);
  if (name == "csrt") return std::make_unique<OpenCvTracker>(true);
  throw InputError("unknown baseline tracker '" + name + "' (camshift, kcf, csrt)");
}

}  // namespace otsv::eval
