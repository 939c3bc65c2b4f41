#pragma once

// Sparse disparity between the left and right images of an uncalibrated stereo pair
// (Sec. 4.2): features selected in the left image are matched into the right image with
// Lucas-Kanade (our KLT tracker, Sec. 3.2), matched back into the left image, and kept when
// they return within epsilon_t = 2 px of where they started (the left-right consistency
// check). The disparity is the horizontal shift x_left - x_right; the vertical one is
// ignored, as the cameras are approximately aligned, so no rectification is required.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <span>
#include <string>
#include <vector>

#include "otsv/image/pyramid.h"
#include "otsv/klt/tracker.h"

namespace otsv::person {

struct StereoOptions {
  double epsilon_t_px = 2.0;  // Sec. 4.2: "We set epsilon_t = 2"
  // Matches whose vertical shift exceeds this are rejected (the rig is nearly aligned).
  double max_vertical_px = 3.0;
  // Disparities below this are rejected (a feature cannot lie behind infinity; the rig's
  // misalignment gives about a pixel of slack).
  double min_disparity_px = -2.0;
  klt::TrackerOptions tracker = [] {
    klt::TrackerOptions t;
    t.affine_check = false;  // the back-match is the check here (Sec. 4.2)
    return t;
  }();

  bool Check(std::string* error) const;
};

struct StereoMatch {
  bool ok = false;
  float disparity_px = 0.0f;  // x_left - x_right
  cv::Point2f right;          // the match in the right image
};

class StereoMatcher {
 public:
  explicit StereoMatcher(const StereoOptions& options);

  // Matches every left point into the right image and back; out[i] belongs to left_pts[i].
  // Both pyramids need options.tracker.pyramid_levels + 1 levels.
  void Match(const image::Pyramid& left, const image::Pyramid& right, std::span<const cv::Point2f> left_pts,
             std::vector<StereoMatch>* out);

  const StereoOptions& options() const { return options_; }

 private:
  StereoOptions options_;
  klt::Tracker tracker_;
  std::vector<klt::TrackResult> forward_, backward_;
  std::vector<cv::Point2f> right_pts_;
};

}  // namespace otsv::person
