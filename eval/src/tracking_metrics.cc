#include "otsv/eval/tracking_metrics.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace otsv::eval {

double CentreError(const cv::Rect2d& a, const cv::Rect2d& b) {
  // Both centres are shifted equally by OTB's (w - 1) / 2 convention, so it cancels.
  return std::hypot(a.x + 0.5 * a.width - (b.x + 0.5 * b.width), a.y + 0.5 * a.height - (b.y + 0.5 * b.height));
}

double Iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double iw = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const double ih = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  if (iw <= 0 || ih <= 0) return 0.0;
  const double inter = iw * ih;
  const double uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0 ? inter / uni : 0.0;
}

namespace {

struct FrameScore {
  double error;  // infinity when lost
  double iou;
};

std::vector<FrameScore> Frames(std::span<const cv::Rect2d> truth, std::span<const std::optional<cv::Rect2d>> predicted) {
  assert(truth.size() == predicted.size());
  std::vector<FrameScore> out;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!(truth[i].width > 0 && truth[i].height > 0)) continue;
    if (!predicted[i] || !(predicted[i]->width > 0 && predicted[i]->height > 0)) {
      out.push_back({std::numeric_limits<double>::infinity(), 0.0});
    } else {
      out.push_back({CentreError(truth[i], *predicted[i]), Iou(truth[i], *predicted[i])});
    }
  }
  return out;
}

double Share(const std::vector<FrameScore>& f, auto&& pred) {
  if (f.empty()) return 0.0;
  return static_cast<double>(std::count_if(f.begin(), f.end(), pred)) / static_cast<double>(f.size());
}

}  // namespace

double PrecisionAt(std::span<const cv::Rect2d> truth, std::span<const std::optional<cv::Rect2d>> predicted,
                   double threshold_px) {
  return Share(Frames(truth, predicted), [&](const FrameScore& s) { return s.error <= threshold_px; });
}

TrackingScores ScoreTracking(std::span<const cv::Rect2d> truth, std::span<const std::optional<cv::Rect2d>> predicted) {
  const std::vector<FrameScore> f = Frames(truth, predicted);
  TrackingScores s;
  s.frames_scored = static_cast<int>(f.size());
  s.precision_20px = Share(f, [](const FrameScore& x) { return x.error <= 20.0; });
  s.precision_50px = Share(f, [](const FrameScore& x) { return x.error <= 50.0; });
  double auc = 0;
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.05 * k;
    auc += Share(f, [&](const FrameScore& x) { return x.iou > t; });
  }
  s.success_auc = auc / 21.0;
  s.frames_until_lost = s.frames_scored;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!std::isfinite(f[i].error) || f[i].iou <= 0) {
      s.frames_until_lost = static_cast<int>(i);
      break;
    }
  }
  double sum = 0;
  int n = 0;
  for (const FrameScore& x : f) {
    if (std::isfinite(x.error)) sum += x.error, ++n;
  }
  s.mean_centre_error_px = n > 0 ? sum / n : 0.0;
  return s;
}

}  // namespace otsv::eval
