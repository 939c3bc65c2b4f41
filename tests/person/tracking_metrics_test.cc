#include "otsv/eval/tracking_metrics.h"

#include <gtest/gtest.h>

#include <limits>

namespace otsv::eval {
namespace {

TEST(TrackingMetricsTest, CentreErrorAndIouOfHandComputedBoxes) {
  const cv::Rect2d a(0, 0, 10, 10), b(5, 0, 10, 10);
  EXPECT_DOUBLE_EQ(CentreError(a, b), 5.0);
  EXPECT_DOUBLE_EQ(Iou(a, b), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(Iou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(Iou(a, cv::Rect2d(10, 0, 5, 5)), 0.0);  // touching edges
  EXPECT_DOUBLE_EQ(CentreError(a, cv::Rect2d(3, 4, 10, 10)), 5.0);
}

TEST(TrackingMetricsTest, PrecisionSuccessAucAndFramesUntilLost) {
  const cv::Rect2d gt(100, 100, 20, 20);
  const std::vector<cv::Rect2d> truth = {gt, gt, gt, gt, cv::Rect2d()};
  // Errors 0, 10 (IoU 10*20 / 600 = 1/3), 30 (IoU 0), lost, and an unscored frame.
  const std::vector<std::optional<cv::Rect2d>> pred = {gt, cv::Rect2d(110, 100, 20, 20), cv::Rect2d(130, 100, 20, 20),
                                                       std::nullopt, gt};
  const TrackingScores s = ScoreTracking(truth, pred);
  EXPECT_EQ(s.frames_scored, 4);
  EXPECT_DOUBLE_EQ(s.precision_20px, 0.5);
  EXPECT_DOUBLE_EQ(s.precision_50px, 0.75);
  EXPECT_DOUBLE_EQ(PrecisionAt(truth, pred, 10.0), 0.5);
  EXPECT_DOUBLE_EQ(PrecisionAt(truth, pred, 9.99), 0.25);
  // Success at thresholds 0, 0.05, ..., 1 (IoU > t): frame 0 (IoU 1) counts for t < 1,
  // 20 thresholds; frame 1 (1/3) for t = 0..0.30, 7 thresholds; frames 2 and 3 never.
  EXPECT_NEAR(s.success_auc, (20.0 + 7.0) / (4.0 * 21.0), 1e-12);
  EXPECT_EQ(s.frames_until_lost, 2);
  EXPECT_NEAR(s.mean_centre_error_px, 40.0 / 3.0, 1e-12);
}

TEST(TrackingMetricsTest, NeverLostAndEmpty) {
  const std::vector<cv::Rect2d> truth = {cv::Rect2d(0, 0, 4, 4)};
  const std::vector<std::optional<cv::Rect2d>> pred = {cv::Rect2d(0, 0, 4, 4)};
  EXPECT_EQ(ScoreTracking(truth, pred).frames_until_lost, 1);
  EXPECT_EQ(ScoreTracking({}, {}).frames_scored, 0);
}

}  // namespace
}  // namespace otsv::eval
