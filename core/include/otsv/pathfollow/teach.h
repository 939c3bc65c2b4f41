#pragma once

// The teaching phase of Sec. 3.3: the operator drives, and the path is cut into segments by
// a constant travel time. In each segment's first image up to 60 features are selected
// (Sec. 3.4) and tracked frame to frame with the illumination-robust KLT (Sec. 3.2); those
// that survive to the segment's last image (its milestone) are stored with their positions
// in both, with the segment's odometry (otsv/io/teach_db.h). The last image of a segment is
// the first of the next, so segments tile the path.

#include <opencv2/core/mat.hpp>

#include <memory>
#include <string>
#include <vector>

#include "otsv/base/pose.h"
#include "otsv/image/pyramid.h"
#include "otsv/io/logged_run.h"
#include "otsv/io/teach_db.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"

namespace otsv::pathfollow {

struct TeachOptions {
  // Travel time per segment (Sec. 3.3: "a constant amount of travel time").
  double segment_s = 1.0;
  klt::SelectorOptions selector = [] {
    klt::SelectorOptions o;
    o.max_features = 60;  // Sec. 3.4
    o.min_eigenvalue = 10.0;
    return o;
  }();
  klt::TrackerOptions tracker;
  // The first image must offer at least this many features, else teaching fails: a path
  // cannot be followed from a view with nothing to track.
  int min_first_features = 10;
  // Where features may be selected (CV_8UC1 of the image size, 0: not there); empty: the
  // whole image. For the omnidirectional camera, the front half of the donut (Sec. 3.4.3).
  cv::Mat feature_mask;

  bool Check(std::string* error) const;
};

// `options` for teaching from `camera`: an omnidirectional camera's images get, when no
// mask is given, the front half of the donut (Sec. 3.4.3: "discard the bottom half of the
// omnidirectional donut image", the half that views the scene behind the robot; rows below
// cy, otsv/sim/omni_camera.h). The evals and the runner both teach through this.
TeachOptions TeachOptionsForCamera(TeachOptions options, const io::CameraInfo& camera);

class TeachBuilder {
 public:
  // Images are 8-bit grey of this size; the principal point is taken as the centre when
  // cx/cy are negative.
  TeachBuilder(const TeachOptions& options, int width_px, int height_px, double rate_hz,
               double cx_px = -1, double cy_px = -1);
  ~TeachBuilder();

  // The next teach frame. Throws InputError when the image has the wrong size or type,
  // the odometry is not finite, time does not increase, or the first image has fewer than
  // min_first_features features.
  void AddFrame(const cv::Mat& gray, double t_s, const Pose2& odometry);

  // Closes the last segment (if it holds at least two frames) and returns the database.
  io::TeachDatabase Finish(const std::string& camera, const std::string& source_run);

  int frames() const { return frames_; }

 private:
  struct Segment;
  void StartSegment(const cv::Mat& gray, std::int64_t frame, double t_s, const Pose2& odometry);
  void CloseSegment();

  TeachOptions options_;
  klt::Tracker tracker_;
  io::TeachDatabase db_;
  std::unique_ptr<Segment> open_;
  image::Pyramid prev_pyramid_, pyramid_;
  int frames_ = 0;
  double last_t_s_ = 0;
  Pose2 last_odometry_;
};

}  // namespace otsv::pathfollow
