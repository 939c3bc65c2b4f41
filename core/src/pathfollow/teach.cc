#include "otsv/pathfollow/teach.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "otsv/base/error.h"

namespace otsv::pathfollow {
namespace {

double WrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace

TeachOptions TeachOptionsForCamera(TeachOptions options, const io::CameraInfo& camera) {
  if (camera.model == io::CameraModel::kOmni && options.feature_mask.empty()) {
    options.feature_mask = cv::Mat(camera.height_px, camera.width_px, CV_8UC1, cv::Scalar(0));
    options.feature_mask.rowRange(0, std::clamp(static_cast<int>(camera.cy_px), 0, camera.height_px)).setTo(255);
  }
  return options;
}

bool TeachOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(segment_s > 0 && segment_s < 600)) return fail("segment time must be in (0, 600) s");
  if (min_first_features < 1) return fail("min_first_features must be >= 1");
  return selector.Check(error) && tracker.Check(error);
}

struct TeachBuilder::Segment {
  io::TeachSegment segment;
  double start_t_s = 0;
  Pose2 start_odometry;
  Pose2 prev_odometry;
  std::vector<cv::Point2f> first_pts, current_pts;
  std::vector<bool> alive;
  std::vector<klt::TrackResult> results;
};

TeachBuilder::TeachBuilder(const TeachOptions& options, int width_px, int height_px,
                           double rate_hz, double cx_px, double cy_px)
    : options_(options), tracker_(options.tracker) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument("teach options: " + error);
  db_.width_px = width_px;
  db_.height_px = height_px;
  db_.rate_hz = rate_hz;
  db_.cx_px = cx_px >= 0 ? cx_px : 0.5 * (width_px - 1);
  db_.cy_px = cy_px >= 0 ? cy_px : 0.5 * (height_px - 1);
  if (!options.feature_mask.empty() &&
      (options.feature_mask.type() != CV_8UC1 || options.feature_mask.cols != width_px ||
       options.feature_mask.rows != height_px)) {
    throw std::invalid_argument("teach options: the feature mask must be 8-bit grey of the image size");
  }
}

TeachBuilder::~TeachBuilder() = default;

void TeachBuilder::StartSegment(const cv::Mat& gray, std::int64_t frame, double t_s,
                                const Pose2& odometry) {
  open_ = std::make_unique<Segment>();
  Segment& s = *open_;
  s.segment.first_frame = frame;
  s.segment.first_image = gray.clone();
  s.start_t_s = t_s;
  s.start_odometry = s.prev_odometry = odometry;
  s.segment.profile.push_back({0.0, 0.0, 0.0});
  for (const klt::SelectedFeature& f : klt::SelectFeatures(gray, options_.selector, {}, options_.feature_mask)) {
    s.first_pts.push_back(f.pt);
  }
  s.current_pts = s.first_pts;
  s.alive.assign(s.first_pts.size(), true);
  s.results.resize(s.first_pts.size());
}

void TeachBuilder::CloseSegment() {
  Segment& s = *open_;
  io::TeachSegment& g = s.segment;
  g.last_frame = frames_ - 1;
  g.duration_s = last_t_s_ - s.start_t_s;
  g.length_m = g.profile.back().distance_m;
  g.heading_change_rad = g.profile.back().heading_rad;
  for (std::size_t i = 0; i < s.first_pts.size(); ++i) {
    if (s.alive[i]) g.features.push_back({s.first_pts[i], s.current_pts[i]});
  }
  db_.segments.push_back(std::move(g));
  open_.reset();
}

void TeachBuilder::AddFrame(const cv::Mat& gray, double t_s, const Pose2& odometry) {
  if (gray.type() != CV_8UC1 || gray.cols != db_.width_px || gray.rows != db_.height_px) {
    throw InputError(fmt::format("teach frame {}: expected an 8-bit grey {}x{} image, got {}x{} type {}",
                                 frames_, db_.width_px, db_.height_px, gray.cols, gray.rows, gray.type()));
  }
  if (!std::isfinite(odometry.x_m) || !std::isfinite(odometry.y_m) || !std::isfinite(odometry.theta_rad)) {
    throw InputError(fmt::format("teach frame {}: odometry is not finite", frames_));
  }
  if (!std::isfinite(t_s) || (frames_ > 0 && !(t_s > last_t_s_))) {
    throw InputError(fmt::format("teach frame {}: time {} s does not increase", frames_, t_s));
  }
  pyramid_.Build(gray, options_.tracker.pyramid_levels);
  if (frames_ == 0) {
    StartSegment(gray, 0, t_s, odometry);
    if (static_cast<int>(open_->first_pts.size()) < options_.min_first_features) {
      throw InputError(fmt::format("teach: the first image has {} features, at least {} needed "
                                   "(is the camera covered or the view blank?)",
                                   open_->first_pts.size(), options_.min_first_features));
    }
  } else {
    Segment& s = *open_;
    tracker_.Track(prev_pyramid_, pyramid_, s.current_pts, s.results);
    for (std::size_t i = 0; i < s.results.size(); ++i) {
      if (!s.alive[i]) continue;
      if (s.results[i].status != klt::TrackStatus::kTracked) {
        s.alive[i] = false;
      } else {
        s.current_pts[i] = s.results[i].pt;
      }
    }
    const double step = std::hypot(odometry.x_m - s.prev_odometry.x_m, odometry.y_m - s.prev_odometry.y_m);
    const double dt = t_s - last_t_s_;
    io::TeachSample sample;
    sample.distance_m = s.segment.profile.back().distance_m + step;
    sample.heading_rad = WrapAngle(odometry.theta_rad - s.start_odometry.theta_rad);
    sample.speed_mps = step / dt;
    s.segment.profile.push_back(sample);
    s.segment.max_heading_variation_rad =
        std::max(s.segment.max_heading_variation_rad, std::abs(sample.heading_rad));
    s.prev_odometry = odometry;
    // The first sample's speed is the first step's.
    if (s.segment.profile.size() == 2) s.segment.profile[0].speed_mps = sample.speed_mps;
  }
  ++frames_;
  last_t_s_ = t_s;
  last_odometry_ = odometry;
  std::swap(prev_pyramid_, pyramid_);
  if (open_ && t_s - open_->start_t_s >= options_.segment_s - 1e-9) {
    CloseSegment();
    StartSegment(gray, frames_ - 1, t_s, odometry);
  }
}

io::TeachDatabase TeachBuilder::Finish(const std::string& camera, const std::string& source_run) {
  if (open_ && open_->segment.profile.size() >= 2) CloseSegment();
  open_.reset();
  if (db_.segments.empty()) throw InputError("teach: the run is too short for one segment");
  db_.camera = camera;
  db_.source_run = source_run;
  return db_;
}

}  // namespace otsv::pathfollow
