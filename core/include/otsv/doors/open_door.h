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
// KLT into the current one, not by joint feature tracking [13]; the RANSAC samples points
// only (the extended DLT would take the posts as line correspondences too; here the posts'
// own points stand for them).

#include <opencv2/core/mat.hpp>

#include <Eigen/Core>

#include <cstdint>
#include <string>

#include "otsv/doors/door_model.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"

namespace otsv::doors {

struct OpenDoorOptions {
  double post_band_px = 14.0;     // the post plane: each post and this much wall beside it
  double inner_margin_px = 8.0;   // between the posts: this far inside them
  int ransac_iterations = 300;
  double inlier_px = 1.0;         // a point fits H within this (pixels, in the current frame)
  double min_spacing_px = 10.0;   // between the four points of a RANSAC sample
  int min_post_points = 8;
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
  int inner_points = 0, inner_off_plane = 0;
  double off_plane_fraction = 0.0;  // inner_off_plane / inner_points
  Eigen::Matrix3d post_homography = Eigen::Matrix3d::Identity();
};

// `prev` and `next`: consecutive 8-bit grey frames of one size; `door` in `prev`.
// Throws InputError for options failing Check() or frames of different sizes or types.
OpenDoorEvidence PostPlaneTest(const cv::Mat& prev, const cv::Mat& next, const DoorHypothesis& door,
                               const OpenDoorOptions& options = {});

}  // namespace otsv::doors
