#include "otsv/pathfollow/funnel_lane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace otsv::pathfollow {
namespace {

// Fig. 3.4's decision space: a feature on the right (u_d > 0) votes right when it has moved
// outwards past its milestone position (Constraint 1) and left when it crossed the centre
// (Constraint 2); mirrored on the left.
TEST(FunnelLaneTest, VotesFollowTheTwoConstraints) {
  EXPECT_EQ(FeatureVote(60, 40), Vote::kRight);   // |u_c| > |u_d|, right side
  EXPECT_EQ(FeatureVote(30, 40), Vote::kNone);    // inside the funnel
  EXPECT_EQ(FeatureVote(-10, 40), Vote::kLeft);   // crossed to the left: sign changed
  EXPECT_EQ(FeatureVote(-60, -40), Vote::kLeft);  // left side, outwards
  EXPECT_EQ(FeatureVote(-30, -40), Vote::kNone);
  EXPECT_EQ(FeatureVote(10, -40), Vote::kRight);  // crossed to the right
}

TEST(FunnelLaneTest, HeadingIsGammaTimesTheSmallerOfUAndPhi) {
  const double gamma = 0.01;
  // u_c = 60, u_d = 40: phi = 20 / sqrt(2) = 14.14 < 60.
  EXPECT_NEAR(FeatureHeadingRight(60, 40, gamma), gamma * 20 / std::sqrt(2.0), 1e-12);
  // u_c = 5, u_d = -100 (crossed): phi = 105 / sqrt(2) > 5, so u_c bounds it.
  EXPECT_NEAR(FeatureHeadingRight(5, -100, gamma), gamma * 5, 1e-12);
  EXPECT_NEAR(FeatureHeadingRight(-60, -40, gamma), -gamma * 20 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(FeatureHeadingRight(30, 40, gamma), 0.0);
  EXPECT_NEAR(SignedDistanceToDiagonal(0, 10), -10 / std::sqrt(2.0), 1e-12);
}

// A scene shifted right by dx (the robot points left of the taught heading) makes the
// combined decision turn right; shifted left, turn left; and Eq. (3.1) blends in odometry.
TEST(FunnelLaneTest, CombinedHeadingTurnsTowardsReducingTheOffset) {
  std::vector<FeaturePair> shifted_right, shifted_left;
  for (double u = -150; u <= 150; u += 25) {
    if (u == 0) continue;
    shifted_right.push_back({u + 12, u});
    shifted_left.push_back({u - 12, u});
  }
  EXPECT_GT(CombinedHeadingRight(shifted_right, 0.002, 1.0, 0.0), 0.0);
  EXPECT_LT(CombinedHeadingRight(shifted_left, 0.002, 1.0, 0.0), 0.0);
  const double vision = CombinedHeadingRight(shifted_right, 0.002, 1.0, 0.0);
  EXPECT_NEAR(CombinedHeadingRight(shifted_right, 0.002, 0.25, 0.1), 0.25 * vision + 0.75 * 0.1, 1e-12);
  EXPECT_NEAR(CombinedHeadingRight({}, 0.002, 0.5, 0.2), 0.1, 1e-12);
  EXPECT_THROW(CombinedHeadingRight(shifted_right, 0.002, 1.5, 0.0), std::invalid_argument);
}

TEST(FunnelLaneTest, NormalizedCoordinateOfEq33) {
  EXPECT_DOUBLE_EQ(NormalizedCoordinate(20, 40), 0.5);   // OK region
  EXPECT_DOUBLE_EQ(NormalizedCoordinate(60, 40), 1.5);   // turn right
  EXPECT_DOUBLE_EQ(NormalizedCoordinate(-10, 40), -0.25);  // turn left
  EXPECT_DOUBLE_EQ(NormalizedCoordinate(-20, -40), 0.5);
  EXPECT_DOUBLE_EQ(NormalizedCoordinate(-60, -40), -0.5);
  EXPECT_DOUBLE_EQ(NormalizedCoordinate(10, -40), 1.25);
}

}  // namespace
}  // namespace otsv::pathfollow
