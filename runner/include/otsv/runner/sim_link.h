#pragma once

// The simulator in closed loop as a source and a robot link (otsv/sim/session.h): the
// source steps the SimSession with the newest command the link was sent and returns the
// rendered frames with odometry, ground truth and GNSS. Real time (default): a step every
// 1 / rate seconds of the runner's clock, with whatever command is newest then, as a real
// robot would. Lockstep: each step waits for the command that reflects the previous frame
// (at most lockstep_wait_s), so a run is deterministic and equals `otsv eval pathfollow`'s
// loop, which steps with the decision of the frame just seen.

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "otsv/runner/robot_link.h"
#include "otsv/runner/source.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"

namespace otsv::runner {

struct SimSourceOptions {
  bool lockstep = false;
  // A lockstep step waits this long at most for its command, then steps with the newest
  // one (counted as a lockstep timeout: the run is then no longer deterministic). Long, so
  // that a machine that stalls for a second does not change the run.
  double lockstep_wait_s = 30.0;
  // The scenario's teleoperation script drives (teach): each frame carries its command as
  // the operator's, and the source ends when the script is done.
  bool teleop = false;
  // Stop after this many frames (0: no limit).
  int max_frames = 0;
  // Called on the capture thread with the session after each frame is rendered, before the
  // frame is handed over (e.g. to judge the run against the ground truth).
  std::function<void(const sim::SimSession&)> on_frame;
};

class SimSource : public Source {
 public:
  SimSource(sim::Scenario scenario, const sim::SessionOptions& session, const SimSourceOptions& options,
            const Clock* clock);
  ~SimSource() override;
  ReadStatus Read(Frame* frame, std::string* error) override;
  io::RunInfo Info() const override;

  // Called by SimRobotLink.
  void SetCommand(const Command& command);
  // Laps (`run replay --laps`): the next Read starts the route again, a fresh session at the
  // start (its seed one more than the last lap's), its times going on from the last frame's.
  // Thread-safe. lap() counts the restarts done; lap_start_t_s() is the first frame time of
  // the current lap.
  void RestartLap();
  int lap() const { return lap_.load(); }
  double lap_start_t_s() const { return lap_start_t_s_.load(); }
  const sim::SimSession& session() const { return *session_; }
  std::int64_t lockstep_timeouts() const { return lockstep_timeouts_.load(); }

 private:
  std::unique_ptr<sim::SimSession> session_;
  sim::Scenario scenario_;  // kept for the laps' fresh sessions
  sim::SessionOptions session_options_;
  SimSourceOptions options_;
  sim::RobotOptions robot_;
  const Clock* clock_;
  std::unique_ptr<sim::TeleopDriver> teleop_;
  std::mutex mutex_;
  std::condition_variable changed_;
  Command command_;
  int frames_ = 0;
  std::int64_t start_ns_ = 0;
  bool teleop_done_ = false;
  std::atomic<std::int64_t> lockstep_timeouts_{0};
  std::atomic<bool> restart_requested_{false};
  std::atomic<int> lap_{0};
  std::atomic<double> lap_start_t_s_{0.0};
  double t_offset_s_ = 0.0, last_t_s_ = 0.0;
};

// Sends commands to a SimSource's robot.
class SimRobotLink : public RobotLink {
 public:
  explicit SimRobotLink(SimSource* source) : source_(source) {}
  std::string Name() const override { return "sim"; }
  void Send(const Command& command) override;
  std::map<std::string, std::int64_t> Counters() const override;

 private:
  SimSource* source_;
  std::atomic<std::int64_t> sent_{0};
};

}  // namespace otsv::runner
