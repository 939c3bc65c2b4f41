#include "otsv/runner/capability.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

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

// For capabilities that do not drive: the operator's command passes through where the frame
// carries one (the simulator's teleop script); otherwise nothing is commanded.
void PassOperatorCommand(const Frame& frame, const char* why_not, Decision* out) {
  if (frame.operator_command) {
    out->v_mps = frame.operator_command->v_mps;
    out->omega_radps = frame.operator_command->omega_radps;
    out->why = "operator";
  } else {
    out->has_command = false;
    out->why = why_not;
  }
}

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
    : builder_(pathfollow::TeachOptionsForCamera(options, camera), camera.width_px, camera.height_px, rate_hz,
               camera.cx_px, camera.cy_px),
      camera_(camera.name) {}

Decision TeachCapability::Process(const Frame& frame) {
  if (!frame.odometry) throw InputError("teaching needs odometry: the source and the robot link give none");
  builder_.AddFrame(Gray(frame, &gray_), frame.t_s, *frame.odometry);
  Decision out;
  out.state = "teaching";
  out.saw = fmt::format("teach frame {}", builder_.frames());
  PassOperatorCommand(frame, "operator drives the robot directly", &out);
  out.details = {std::to_string(builder_.frames())};
  return out;
}

io::TeachDatabase TeachCapability::Finish(const std::string& source_run) { return builder_.Finish(camera_, source_run); }

FollowCapability::FollowCapability(const person::BsfsOptions& options, std::optional<cv::Rect2d> initial_box)
    : bsfs_(options), initial_box_(initial_box) {}

std::vector<std::string> FollowCapability::DetailColumns() const {
  return {"mode", "features", "disparity_px", "box_x", "box_y", "box_w", "box_h", "face"};
}

Decision FollowCapability::Process(const Frame& frame) {
  if (frame.images.size() < 2 || frame.images[0].empty() || frame.images[1].empty()) {
    throw InputError(fmt::format("person following needs a stereo pair, the frame has {} image(s)", frame.images.size()));
  }
  const person::BsfsFrame r = initial_box_ ? bsfs_.Initialize(frame.images[0], frame.images[1], *initial_box_)
                                           : bsfs_.Process(frame.images[0], frame.images[1]);
  initial_box_.reset();
  const person::PersonTrack& t = r.track;
  Decision out;
  out.v_mps = r.command.v_mps;
  out.omega_radps = r.command.omega_radps;
  out.stop = !t.found;
  out.state = std::string(person::ToString(t.mode));
  out.saw = t.found ? fmt::format("person at x {:.0f} px, disparity {:.1f} px, {} features", t.box.x + t.box.width / 2,
                                  t.disparity_px, t.features_kept)
                    : fmt::format("no person ({} features)", t.features_kept);
  out.why = t.found ? "Eq. (4.5): speed K1 / d, turn K2 p d" : "person not tracked (" + out.state + ")";
  out.details = {out.state,       std::to_string(t.features_kept), F(t.disparity_px), F(t.box.x), F(t.box.y),
                 F(t.box.width), F(t.box.height),                 t.face_seen ? "1" : "0"};
  return out;
}

DoorsCapability::DoorsCapability(DoorsCapabilityOptions options, std::size_t cameras) : options_(std::move(options)) {
  if (cameras == 0) throw InputError("door detection needs at least one camera");
  options_.calibrations.resize(cameras);
  trackers_.assign(cameras, doors::DoorTracker(options_.tracker));
}

std::vector<std::string> DoorsCapability::DetailColumns() const {
  return {"doors_detected", "doors_tracked", "doors"};
}

Decision DoorsCapability::Process(const Frame& frame) {
  if (frame.images.size() != trackers_.size()) {
    throw InputError(fmt::format("door detection: the frame has {} image(s), the source {} camera(s)",
                                 frame.images.size(), trackers_.size()));
  }
  int detected = 0, tracked = 0;
  std::string listed;
  for (std::size_t c = 0; c < trackers_.size(); ++c) {
    const std::optional<doors::FloorCalibration>& calibration = options_.calibrations[c];
    const doors::DoorScene scene = doors::BuildDoorScene(frame.images[c], calibration, options_.scene);
    doors::DetectorOptions d = options_.detector;
    d.seed = options_.detector.seed * 1000003u + static_cast<std::uint32_t>(frame.seq * 2 + static_cast<std::int64_t>(c));
    const std::vector<doors::DoorHypothesis> found =
        doors::DetectDoors(scene, calibration ? options_.weights_calibrated : options_.weights_uncalibrated, d);
    detected += static_cast<int>(found.size());
    for (const doors::TrackedDoor& t : trackers_[c].Update(scene, found)) {
      if (!t.tracked) continue;
      ++tracked;
      // Each door's row, found by (camera, track id): a long drive tracks hundreds of doors.
      const auto [slot, added] = seen_index_.try_emplace({static_cast<int>(c), t.id}, seen_.size());
      if (added) {
        SeenDoor door;
        door.camera = static_cast<int>(c);
        door.id = t.id;
        door.first_seq = door.last_seq = frame.seq;
        door.first_t_s = door.last_t_s = frame.t_s;
        seen_.push_back(std::move(door));
      }
      SeenDoor* it = &seen_[slot->second];
      it->last_seq = frame.seq;
      it->last_t_s = frame.t_s;
      it->detections = t.detections;
      listed += fmt::format("{}{}:{}:{:.1f}:{:.1f}:{:.3f}:{}", listed.empty() ? "" : ";", c, t.id, t.door.x_l, t.door.x_r,
                            t.door.score, doors::ToString(t.last_update));
      // Where it was last measured (by a detection), not merely predicted.
      if (t.last_update != doors::DoorUpdate::kDetection) continue;
      it->best_score = std::max(it->best_score, t.door.score);
      it->last = t.door;
      it->odometry = frame.odometry;
      it->gt = frame.gt;
      if (calibration) {
        const Eigen::Vector3d p =
            scene.floor_from_image * Eigen::Vector3d(0.5 * (t.door.x_l + t.door.x_r), 0.5 * (t.door.y_lb + t.door.y_rb), 1.0);
        if (std::abs(p.z()) > 1e-12) it->floor_m = Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
      }
    }
  }
  Decision out;
  PassOperatorCommand(frame, "door detection does not drive", &out);
  out.state = "detecting";
  out.saw = fmt::format("{} doors detected, {} tracked", detected, tracked);
  out.details = {std::to_string(detected), std::to_string(tracked), listed};
  return out;
}

}  // namespace otsv::runner
