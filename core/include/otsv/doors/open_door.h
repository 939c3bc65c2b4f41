#pragma once

// The non-coplanarity cue of open doors (Sec. 5.7): both posts of a door, and the wall
// near them, lie in one plane (the post plane); through an open door the camera sees
// things farther away. Between two frames, points of the post plane move by one
// homography H; points between the posts move by H only when the door is closed (its leaf
// is in the post plane). H is found by RANSAC over groups of four well-spaced points near
// the posts, each group solved by the normalised extended DLT (Algorithm Homography,
// otsv/geometry/homography.h), and the one with the most inliers among the post points
// kept. The evidence is the share of points between the posts that H does not explain.
//
// Features are selected (otsv/klt, Shi-Tomasi) in the previous frame and tracked by our
// KLT into the current one, not by joint feature tracking [13]. The two posts are line
// correspondences as well: points sampled along each post are found in the current frame
// by a 1-D search across it (an edge point cannot be tracked along the edge, and need not
// be), and a least-squares line is fitted through each set. RANSAC samples four elements
// (points and lines, at least three points) for the extended DLT; a line counts as two
// points.

#include <opencv2/core/mat.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <string>

#include "otsv/doors/door_model.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"

namespace otsv::doors {

// When the posts are line correspondences too. Measured (README, eval doors --open on 100
// generated images): always, more doors are decided but the EER on the doors that points
// alone decide rises (0.313 to 0.363); only where the points are too few, those doors keep
// their score and 14 more of 118 are decided.
enum class PostLines { kNever, kWhenPointsAreFew, kAlways };

struct OpenDoorOptions {
  double post_band_px = 14.0;     // the post plane: each post and this much wall beside it
  double inner_margin_px = 8.0;   // between the posts: this far inside them
  int ransac_iterations = 300;
  double inlier_px = 1.0;         // a point fits H within this (pixels, in the current frame)
  double min_spacing_px = 10.0;   // between the four points of a RANSAC sample
  int min_post_points = 8;        // constraints near the posts: points, and 2 per post line
  PostLines post_lines = PostLines::kWhenPointsAreFew;
  double line_sample_px = 6.0;    // rows between the points sampled along a post
  double line_search_px = 30.0;   // across the post, either way, around the post points' median motion
  double line_min_correlation = 0.8;  // of a matched strip (normalised cross-correlation)
  int min_inner_points = 5;
  klt::SelectorOptions selector = [] {
    klt::SelectorOptions s;
    s.max_features = 300;
    s.min_distance_px = 5.0;
    s.min_eigenvalue = 10.0;
    return s;
  }();
  klt::TrackerOptions tracker;
  std::uint32_t seed = 1;

  bool Check(std::string* error) const;
};

struct OpenDoorEvidence {
  bool valid = false;  // enough points tracked near the posts and between them, and an H
  int post_points = 0, post_inliers = 0;
  int post_lines = 0, post_line_inliers = 0;  // posts found in both frames; those fitting H
  int inner_points = 0, inner_off_plane = 0;
  double off_plane_fraction = 0.0;  // inner_off_plane / inner_points
  Eigen::Matrix3d post_homography = Eigen::Matrix3d::Identity();
};

// `prev` and `next`: consecutive 8-bit grey frames of one size; `door` in `prev`.
// Throws InputError for options failing Check() or frames of different sizes or types.
OpenDoorEvidence PostPlaneTest(const cv::Mat& prev, const cv::Mat& next, const DoorHypothesis& door,
                               const OpenDoorOptions& options = {});

}  // namespace otsv::doors
