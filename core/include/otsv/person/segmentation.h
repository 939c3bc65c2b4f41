#pragma once

// Foreground segmentation of Sec. 4.3: from features with their (x, y, d) in two frames,
// the three steps that keep those belonging to the person:
//   1. the disparity gate |d_t - d~_t| <= epsilon_d around the person's disparity d~;
//   2. the background motion H_b (Eq. 4.1-4.4, RANSAC over the features the gate calls
//      background); gated features that fit H_b are discarded;
//   3. the dominant motion among the rest, and a second one among what the dominant does
//      not explain, both by RANSAC; the group maximising n(s_i) - m(s_i) is the person
//      (n: its share of the two groups' features, m: its share of the two groups' squared
//      horizontal distances to the person's previous position); its features are projected
//      onto the horizontal axis and the largest connected component is kept.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "otsv/person/affine_motion.h"

namespace otsv::person {

struct SegmentationOptions {
  // Step 1. The dissertation gives no value for epsilon_d; ours is the larger of a fixed
  // part and a share of the person's disparity (disparity noise grows as the person nears).
  double epsilon_d_px = 2.0;
  double epsilon_d_fraction = 0.15;
  RansacOptions ransac;  // steps 2 and 3 (epsilon_h = 1.5, groups of five)
  // Step 3's samples lie within this radius (RansacOptions::max_sample_radius_px; ours).
  double motion_sample_radius_px = 60.0;
  // Step 3: features closer than this along the horizontal axis are connected.
  double component_gap_px = 18.0;
  // A motion group needs this many features to count.
  int min_group_features = 5;

  bool Check(std::string* error) const;
  // epsilon_d for a person at disparity d.
  double EpsilonD(double person_disparity_px) const;
};

struct SegmentationInput {
  std::span<const FeatureMotion> motions;  // prev: frame t, cur: frame t + 1
  // d~: the person's disparity; none: no estimate yet (step 1 lets every feature through
  // as foreground, and all of them estimate the background).
  std::optional<double> person_disparity_px;
  // The person's previous horizontal position (image x); for m(s_i).
  double previous_x_px = 0.0;
};

struct SegmentationResult {
  std::vector<int> after_disparity;  // step 1 (foreground)
  std::vector<int> after_background;  // step 2
  std::vector<int> person;            // step 3: the person's features
  bool background_found = false;
};

SegmentationResult SegmentPerson(const SegmentationInput& input, const SegmentationOptions& options);

// The largest group of the given x positions whose neighbours (sorted) are at most gap_px
// apart; returns indices into xs.
std::vector<int> LargestHorizontalComponent(std::span<const double> xs, double gap_px);
// Every component, largest first (the leftmost first among equals).
std::vector<std::vector<int>> HorizontalComponents(std::span<const double> xs, double gap_px);

}  // namespace otsv::person
