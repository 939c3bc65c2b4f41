#include "otsv/runner/capability.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

#include "otsv/base/error.h"

namespace otsv::runner {
namespace {

// Camera 0 as 8-bit grey, converted as `otsv eval pathfollow` converts the simulator's frames.
const cv::Mat& Gray(const Frame& frame, cv::Mat* buffer) {
  if (frame.images.empty() || frame.images[0].empty()) throw InputError("frame has no image from camera 0");
  const cv::Mat& image = frame.images[0];
  if (image.type() == CV_8UC1) return image;
  if (image.type() != CV_8UC3) throw InputError(fmt::format("camera 0: expected 8-bit grey or BGR, got type {}", image.type()));
  cv::cvtColor(image, *buffer, cv::COLOR_BGR2GRAY);
  return *buffer;
}

std::string F(double v) { return fmt::format("{:.4g}", v); }

}  // namespace

PathFollowCapability::PathFollowCapability(const io::TeachDatabase* db, const pathfollow::ReplayOptions& options)
    : db_(db), options_(options) {
  replayer_.emplace(db, options);
}

void PathFollowCapability::Restart() { replayer_.emplace(db_, options_); }

std::vector<std::string> PathFollowCapability::DetailColumns() const {
  return {"segment", "features", "votes_left", "votes_right", "delta", "heading_right_rad",
          "vision_heading_right_rad", "odometry_heading_right_rad", "roll_rad"};
}

Decision PathFollowCapability::Process(const Frame& frame) {
  // Without odometry the replayer gets NaN and stops (replay.h: non-finite odometry stops).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Pose2 odometry = frame.odometry.value_or(Pose2{nan, nan, nan});
  const pathfollow::ReplayDecision d = replayer_->Step(Gray(frame, &gray_), frame.t_s, odometry);
  Decision out;
  out.v_mps = d.v_mps;
  out.omega_radps = d.omega_radps;
  out.stop = d.state == pathfollow::ReplayState::kStopped;
  out.finished = d.state == pathfollow::ReplayState::kFinished;
  out.state = std::string(pathfollow::ToString(d.state));
  out.saw = fmt::format("{} features, segment {}", d.features, d.segment);
  out.why = d.reason.empty() ? fmt::format("funnel lane: heading {:.3f} rad right", d.heading_right_rad) : d.reason;
  out.details = {std::to_string(d.segment), std::to_string(d.features), std::to_string(d.votes_left),
                 std::to_string(d.votes_right), F(d.delta), F(d.heading_right_rad), F(d.vision_heading_right_rad),
                 F(d.odometry_heading_right_rad), F(d.roll_rad)};
  return out;
}

TeachCapability::TeachCapability(const pathfollow::TeachOptions& options, const io::CameraInfo& camera, double rate_hz)
    : builder_(options, camera.width_px, camera.height_px, rate_hz, camera.cx_px, camera.cy_px), camera_(camera.name) {}

Decision TeachCapability::Process(const Frame& frame) {
  if (!frame.odometry) throw InputError("teaching needs odometry: the source and the robot link give none");
  builder_.AddFrame(Gray(frame, &gray_), frame.t_s, *frame.odometry);
  Decision out;
  out.state = "teaching";
  out.saw = fmt::format("teach frame {}", builder_.frames());
  if (frame.operator_command) {
    out.v_mps = frame.operator_command->v_mps;
    out.omega_radps = frame.operator_command->omega_radps;
    out.why = "operator";
  } else {
    out.has_command = false;
    out.why = "operator drives the robot directly";
  }
  out.details = {std::to_string(builder_.frames())};
  return out;
}

io::TeachDatabase TeachCapability::Finish(const std::string& source_run) { return builder_.Finish(camera_, source_run); }

}  // namespace otsv::runner
