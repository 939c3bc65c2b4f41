#pragma once

// Roll compensation of Sec. 3.3: on rough ground the camera rolls from side to side, which
// rotates the replay image against the teach image and gives wrong funnel lanes. "We
// repeatedly pick two random features in the milestone image and corresponding features in
// the replay image and calculate the rotation angle, which is then applied to all the
// milestone features to record the number of inliers."
//
// Our inlier test: the replay view differs from the milestone by more than a rotation
// (the robot is not yet at the milestone, so features also shift and spread out), so a
// feature is an inlier when the direction from the sampled pair's midpoint to it turns by
// the hypothesis angle within a tolerance; directions are unchanged by a shift and by a
// uniform spread. The best angle is refined as the median of its inliers' angles.

#include <opencv2/core/types.hpp>

#include <cstdint>
#include <random>
#include <span>

namespace otsv::pathfollow {

struct RollOptions {
  int iterations = 60;
  double min_pair_distance_px = 25.0;  // sampled pairs closer than this give no angle
  double inlier_tolerance_rad = 0.035;  // 2 degrees
  double max_roll_rad = 0.26;           // 15 degrees: larger angles are not roll
  int min_inliers = 4;
};

struct RollEstimate {
  double angle_rad = 0.0;  // rotation of milestone image coordinates onto the current ones
  int inliers = 0;
  bool valid = false;      // false: too few features or no consensus; angle 0
};

// Estimates the image rotation between milestone[i] and current[i] (pixel coordinates, the
// same feature at each index).
RollEstimate EstimateRoll(std::span<const cv::Point2f> milestone, std::span<const cv::Point2f> current,
                          const RollOptions& options, std::mt19937* rng);

// Rotates p by angle_rad about `center` (image coordinates, y down, so a positive angle is
// clockwise on screen).
cv::Point2f RotateAbout(const cv::Point2f& p, const cv::Point2f& center, double angle_rad);

}  // namespace otsv::pathfollow
