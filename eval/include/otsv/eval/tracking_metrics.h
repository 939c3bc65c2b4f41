#pragma once

// OTB-style single-target tracking metrics (Wu, Lim and Yang, CVPR 2013), shared by the
// person evals: the centre error (distance between box centres, pixels), the overlap
// (intersection over union), precision at a centre-error threshold (share of frames with
// error <= threshold) and the success AUC (mean over the IoU thresholds 0, 0.05, ..., 1 of
// the share of frames with IoU > threshold). A frame where the tracker gives no box counts
// as a miss (infinite error, IoU 0). Frames whose ground-truth box is empty (the target is
// out of view) are not scored, as in the OTB toolkit.

#include <opencv2/core/types.hpp>

#include <optional>
#include <span>
#include <vector>

namespace otsv::eval {

double CentreError(const cv::Rect2d& a, const cv::Rect2d& b);
double Iou(const cv::Rect2d& a, const cv::Rect2d& b);

struct TrackingScores {
  int frames_scored = 0;       // frames with a ground-truth box
  double precision_20px = 0;   // share of scored frames with centre error <= 20 px
  double precision_50px = 0;   // ... <= 50 px
  double success_auc = 0;      // mean success over IoU thresholds 0:0.05:1
  // Frames (from the first scored one) before the target is first lost: no box or IoU 0.
  // Equals frames_scored when it never is.
  int frames_until_lost = 0;
  double mean_centre_error_px = 0;  // over frames with a box
};

// predicted[i] belongs to truth[i]; nullopt: the tracker reports the target lost.
TrackingScores ScoreTracking(std::span<const cv::Rect2d> truth, std::span<const std::optional<cv::Rect2d>> predicted);

// Precision at an arbitrary threshold (OTB's precision plot), same conventions.
double PrecisionAt(std::span<const cv::Rect2d> truth, std::span<const std::optional<cv::Rect2d>> predicted,
                   double threshold_px);

}  // namespace otsv::eval
