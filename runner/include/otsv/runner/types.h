#pragma once

// The types a frame travels through on its one way (DESIGN.md, "One way through"):
//   Source -> Frame -> Capability -> Decision -> safety -> Command -> RobotLink, recorder.

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "otsv/base/pose.h"
#include "otsv/io/logged_run.h"

namespace otsv::runner {

// A velocity command from a human operator (in the simulator, the scenario's teleoperation
// script stands in for one).
struct OperatorCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
};

struct Frame {
  std::int64_t seq = 0;         // capture order, from 0 (set by the pipeline)
  std::int64_t capture_ns = 0;  // the runner's clock when the source handed it over
  double t_s = 0.0;             // the source's own time: simulated, recorded, or capture time
  std::vector<cv::Mat> images;  // one per camera, 8-bit BGR or grey
  std::optional<Pose2> odometry;  // from the source, else the robot link's latest
  std::optional<io::GroundTruthPose> gt;
  std::optional<io::GnssFix> gnss;
  std::optional<OperatorCommand> operator_command;
};

// What a capability decided for one frame: the command, what it saw, why.
struct Decision {
  bool has_command = true;  // false: this capability does not drive (teach by a human)
  double v_mps = 0.0;
  double omega_radps = 0.0;
  // The capability wants the robot stopped (lost the path, the person, ...); `why` says why.
  bool stop = false;
  // Its job is done (the end of the taught path): the run ends.
  bool finished = false;
  std::string state;  // "following", "stopped", "finished", "teaching", ...
  std::string saw;    // what it saw, short ("42 features, segment 3")
  std::string why;    // why this command
  // Values for the capability's DetailColumns(), same count.
  std::vector<std::string> details;
};

// What goes to the robot. A non-empty stop_reason means zero velocity, for that reason.
struct Command {
  double v_mps = 0.0;
  double omega_radps = 0.0;
  std::int64_t frame_seq = -1;  // the newest processed frame it reflects; -1: none
  std::string stop_reason;
};

}  // namespace otsv::runner
