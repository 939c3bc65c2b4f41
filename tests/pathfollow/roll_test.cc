#include "otsv/pathfollow/roll.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace otsv::pathfollow {
namespace {

// Milestone features rotated by a known roll about the image centre, shifted and spread out
// (the robot not yet at the milestone) and with a few wrong correspondences: RANSAC finds the
// roll (Sec. 3.3).
TEST(RollTest, RecoversAKnownRollDespiteShiftSpreadAndOutliers) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(10, 310), y(10, 230), noise(-0.3f, 0.3f);
  const cv::Point2f center(159.5f, 119.5f);
  for (double roll_deg : {-5.0, -2.0, 0.0, 1.0, 4.0}) {
    const double roll = roll_deg * M_PI / 180.0;
    std::vector<cv::Point2f> milestone, current;
    for (int i = 0; i < 40; ++i) {
      const cv::Point2f m(x(rng), y(rng));
      cv::Point2f c = RotateAbout(m, center, roll);
      c = center + 0.9f * (c - center) + cv::Point2f(6.0f + noise(rng), -2.0f + noise(rng));
      if (i % 8 == 0) c = cv::Point2f(x(rng), y(rng));  // an outlier
      milestone.push_back(m);
      current.push_back(c);
    }
    std::mt19937 ransac(1);
    const RollEstimate e = EstimateRoll(milestone, current, RollOptions{}, &ransac);
    ASSERT_TRUE(e.valid) << roll_deg;
    EXPECT_NEAR(e.angle_rad * 180.0 / M_PI, roll_deg, 0.3) << roll_deg;
    EXPECT_GE(e.inliers, 25);
  }
}

TEST(RollTest, TooFewFeaturesGiveNoEstimate) {
  std::mt19937 rng(1);
  const std::vector<cv::Point2f> a = {{10, 10}, {100, 10}}, b = {{10, 12}, {100, 14}};
  EXPECT_FALSE(EstimateRoll(a, b, RollOptions{}, &rng).valid);
}

TEST(RollTest, RotateAboutTurnsClockwiseOnScreenForPositiveAngles) {
  const cv::Point2f p = RotateAbout({110, 100}, {100, 100}, M_PI / 2);
  EXPECT_NEAR(p.x, 100, 1e-4);
  EXPECT_NEAR(p.y, 110, 1e-4);  // y down: right of the centre goes below it
}

}  // namespace
}  // namespace otsv::pathfollow
