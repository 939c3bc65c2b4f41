#pragma once

// Capabilities: frame in, Decision out; pure core code underneath, no I/O. The runner holds
// one per run; `run follow` and `run doors` add theirs behind the same interface.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "otsv/io/teach_db.h"
#include "otsv/pathfollow/replay.h"
#include "otsv/pathfollow/teach.h"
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

}  // namespace otsv::runner
