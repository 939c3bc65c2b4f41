#pragma once

// Capabilities: frame in, Decision out; pure core code underneath, no I/O. The runner holds
// one per run; `run follow` and `run doors` add theirs behind the same interface.

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/detector.h"
#include "otsv/doors/tracker.h"
#include "otsv/doors/weights.h"
#include "otsv/io/teach_db.h"
#include "otsv/pathfollow/replay.h"
#include "otsv/pathfollow/teach.h"
#include "otsv/person/bsfs.h"
#include "otsv/runner/types.h"

namespace otsv::runner {

class Capability {
 public:
  virtual ~Capability() = default;
  virtual std::string Name() const = 0;
  // The columns of Decision::details, for decisions.csv.
  virtual std::vector<std::string> DetailColumns() const { return {}; }
  // One frame. May throw; the pipeline then stops the robot and goes on with the next frame.
  virtual Decision Process(const Frame& frame) = 0;
};

// Funnel-lane replay of Ch. 3 (otsv/pathfollow/replay.h) on camera 0, exactly as
// `otsv eval pathfollow` drives it: BGR -> grey (cv::COLOR_BGR2GRAY), Replayer::Step with the
// frame's source time and odometry. Its details are the eval's decisions.csv columns.
class PathFollowCapability : public Capability {
 public:
  // `db` must outlive the capability.
  PathFollowCapability(const io::TeachDatabase* db, const pathfollow::ReplayOptions& options);
  std::string Name() const override { return "replay"; }
  std::vector<std::string> DetailColumns() const override;
  Decision Process(const Frame& frame) override;
  // Starts the path again from its first segment (a fresh Replayer), for laps.
  void Restart();

 private:
  const io::TeachDatabase* db_;
  pathfollow::ReplayOptions options_;
  std::optional<pathfollow::Replayer> replayer_;
  cv::Mat gray_;
};

// Teaching (Sec. 3.3): every frame of camera 0 goes to a TeachBuilder; the operator drives.
// Its decision passes the operator's command on where the frame carries one, and otherwise
// commands nothing.
class TeachCapability : public Capability {
 public:
  TeachCapability(const pathfollow::TeachOptions& options, const io::CameraInfo& camera, double rate_hz);
  std::string Name() const override { return "teach"; }
  std::vector<std::string> DetailColumns() const override { return {"teach_frames"}; }
  Decision Process(const Frame& frame) override;
  // The teach database of the frames so far.
  io::TeachDatabase Finish(const std::string& source_run);

 private:
  pathfollow::TeachBuilder builder_;
  std::string camera_;
  cv::Mat gray_;
};

// BSFS person following of Ch. 4 (otsv/person/bsfs.h) on a stereo pair: camera 0 the left
// image, camera 1 the right one, exactly as `otsv eval person --sim` drives it. The command
// is Eq. (4.5)'s; the robot is stopped while no person is tracked (detection, waiting, or
// a lost track), as Sec. 4.4 asks. With an initial box (the simulator's truth, standing in
// for the dissertation's person facing the robot at the start, Sec. 4.5), the first frame
// starts tracking from it (BsfsTracker::Initialize).
class FollowCapability : public Capability {
 public:
  FollowCapability(const person::BsfsOptions& options, std::optional<cv::Rect2d> initial_box = std::nullopt);
  std::string Name() const override { return "follow"; }
  std::vector<std::string> DetailColumns() const override;
  Decision Process(const Frame& frame) override;

 private:
  person::BsfsTracker bsfs_;
  std::optional<cv::Rect2d> initial_box_;
};

// Door detection and tracking of Ch. 5 on every camera of the frame: per camera the scene
// (App. B lines and the cue maps, with the camera's floor calibration when it has one), the
// detector (DDMCMC by default, Sec. 5.5) and a door tracker (Sec. 5.8). It does not drive:
// an operator's command (in the simulator, the scenario's teleop script) passes through,
// and otherwise nothing is commanded. Each door that becomes tracked is remembered with
// where and when it was seen (doors()).
struct DoorsCapabilityOptions {
  doors::CueOptions scene;
  doors::DetectorOptions detector;
  doors::DoorTrackerOptions tracker;
  // One per camera of the source; nullopt: uncalibrated (the relative-width cues).
  std::vector<std::optional<doors::FloorCalibration>> calibrations;
  // The weights for calibrated and for uncalibrated cameras.
  doors::DoorWeights weights_calibrated, weights_uncalibrated;
};

struct SeenDoor {
  int camera = 0;
  int id = 0;  // the tracker's, per camera
  std::int64_t first_seq = 0, last_seq = 0;  // frames it was tracked in (first, last)
  double first_t_s = 0, last_t_s = 0;
  int detections = 0;
  double best_score = 0;
  doors::DoorHypothesis last;  // its last detection (image)
  // With a floor calibration: the middle of the door's bottom edge on the floor, in the
  // calibration's floor frame (for the simulator's: the robot's, x forward, y left), m.
  std::optional<Eigen::Vector2d> floor_m;
  std::optional<Pose2> odometry;  // the robot's pose at its last detection, if known
  std::optional<io::GroundTruthPose> gt;  // and its true pose (simulator)
};

class DoorsCapability : public Capability {
 public:
  DoorsCapability(DoorsCapabilityOptions options, std::size_t cameras);
  std::string Name() const override { return "doors"; }
  std::vector<std::string> DetailColumns() const override;
  Decision Process(const Frame& frame) override;
  // Every door tracked so far, in order of its first tracked frame. Not thread safe: read
  // after the run.
  const std::vector<SeenDoor>& doors() const { return seen_; }

 private:
  DoorsCapabilityOptions options_;
  std::vector<doors::DoorTracker> trackers_;
  std::vector<SeenDoor> seen_;
  std::map<std::pair<int, int>, std::size_t> seen_index_;  // (camera, id) -> seen_
};

}  // namespace otsv::runner
