#pragma once

// The threaded pipeline (DESIGN.md, "One way through"):
//
//   capture thread:    Source::Read -> newest-frame slot (a new frame replaces one not yet
//                      taken: counted as dropped), and the recorder
//   processing thread: the newest frame -> Capability::Process -> newest-decision slot
//   control thread:    the newest decision -> safety -> Command -> RobotLink (at once on a
//                      new decision, else every resend_period_s); ends the run
//   watchdog thread:   zeroes the command when the control thread stalls
//
// Safety (issue 7): zero velocity at once on no frame for frame_timeout_s, no processed
// frame for frame_timeout_s (processing slow or stuck), a source error (a camera gone), the
// capability asking to stop (the follower lost the path), an exception in processing,
// non-finite odometry or commands, commands beyond out_of_range_factor times the limits,
// stale odometry from a link that delivers it, the recording failing (disk full: the
// recorder's write_fault), SIGINT/SIGTERM; commands are clamped to the
// speed and turn limits. After a stop the robot moves again only on a good decision made
// from a frame captured after the stop began. Every stop and resume is logged with its
// reason (events.csv, stats.json).

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "otsv/runner/capability.h"
#include "otsv/runner/clock.h"
#include "otsv/runner/recorder.h"
#include "otsv/runner/robot_link.h"
#include "otsv/runner/source.h"

namespace otsv::runner {

struct PipelineOptions {
  double frame_timeout_s = 0.2;     // --frame-timeout (issue 7: 200 ms)
  double odometry_timeout_s = 0.2;  // links that deliver odometry
  double watchdog_timeout_s = 0.1;  // the control thread's heartbeat
  double control_period_s = 0.01;   // the control thread's longest wait for a decision
  double resend_period_s = 0.05;    // a command is repeated at least this often
  // Limits (the P3-AT's, Ch. 3): commands are clamped to them ...
  double max_speed_mps = 0.75;
  double max_turn_radps = 0.5236;
  // ... and a command beyond this many times a limit is taken as a fault: stop.
  double out_of_range_factor = 2.0;
  double max_duration_s = 0.0;  // 0: until the source ends, the job is done or a signal
  double source_retry_s = 0.05;  // wait after a source error before reading again
  // The frame and processing timeouts and the watchdog, all on the wall clock. Off for a
  // lockstep simulator: its world waits for the runner, so a slow step harms nothing, and a
  // stop for it would make the run depend on the machine's load.
  bool wall_clock_safety = true;
  // > 0: the capture, processing, control and watchdog threads run under SCHED_FIFO at this
  // priority (1..99), so that other work on the machine cannot delay a stop; where the OS
  // refuses (no CAP_SYS_NICE), they stay as they are and stats.json says so. 0: off.
  int realtime_priority = 0;
  // Set by a signal handler (InstallStopSignals); null: none.
  const std::atomic<int>* stop_signal = nullptr;
  // Fault injection for tests: called on the control thread at each tick, after its
  // heartbeat (a test stalls the control thread here).
  std::function<void(std::int64_t tick)> control_tick_hook;
  std::ostream* progress = nullptr;  // a status line every few seconds
  // > 0: every this many seconds a line of figures for the interval just ended goes to the
  // recorder's stats_intervals.csv (RecorderOptions::interval_stats; soak runs): frames,
  // drops, stops, latency quantiles and the longest control gap of the interval.
  double stats_every_s = 0.0;

  bool Check(std::string* error) const;
};

struct StopEvent {
  double start_s = 0.0;  // since the run started (runner clock)
  double end_s = -1.0;   // -1: still stopped when the run ended
  std::string reason;
};

struct RunStats {
  double duration_s = 0.0;  // from the start to the end of the control loop
  double shutdown_s = 0.0;  // then until every thread has joined and the recording is closed
  std::int64_t frames_captured = 0;
  std::int64_t frames_processed = 0;
  std::int64_t frames_dropped = 0;  // replaced by a newer frame before processing took them
  std::int64_t frames_recorded = 0;
  std::int64_t frames_unrecorded = 0;
  std::int64_t source_errors = 0;
  std::int64_t processing_errors = 0;
  std::int64_t watchdog_trips = 0;
  std::int64_t commands_sent = 0;
  std::int64_t commands_clamped = 0;
  double control_max_gap_ms = 0.0;  // the longest time between two control ticks
  // Capture to command, one per processed frame whose command was sent, milliseconds.
  std::vector<double> latency_ms;
  std::vector<StopEvent> stops;
  std::string end_reason;
  std::map<std::string, std::int64_t> link_counters;
  std::vector<std::string> recorder_errors;
  std::int64_t last_frame_seq = -1;
  std::string realtime_priority;  // "off", "SCHED_FIFO N", or why it was refused

  // stats.json: frame rate, latency p50/p95/p99/max, dropped frames, stop events, ...
  nlohmann::json ToJson() const;
};

// The p-quantile (0..1) by linear interpolation; NaN for an empty sample.
double Quantile(std::vector<double> values, double p);

class Pipeline {
 public:
  // None of the pointers is owned; recorder may be null. Throws std::invalid_argument for
  // options that fail Check().
  Pipeline(Source* source, Capability* capability, RobotLink* link, Recorder* recorder, const Clock* clock,
           const PipelineOptions& options);
  ~Pipeline();

  // Runs until the capability is finished, the source ends, max_duration_s passes, a signal
  // or RequestStop; the robot is left with a zero command.
  RunStats Run();
  // Thread-safe; ends a running Run() with this reason.
  void RequestStop(const std::string& reason);

 private:
  struct State;
  void CaptureLoop();
  void ProcessLoop();
  void ControlLoop();
  void WatchdogLoop();

  Source* source_;
  Capability* capability_;
  RobotLink* link_;
  Recorder* recorder_;
  const Clock* clock_;
  PipelineOptions options_;
  std::unique_ptr<State> state_;
};

// The columns of stats_intervals.csv (PipelineOptions::stats_every_s): t_s (the interval's
// end, since the run started), then for the interval only: frames captured, processed and
// dropped, stops begun, watchdog trips, latencies counted, latency p50/p95/p99/max (ms),
// the longest control-thread gap (ms).
const std::vector<std::string>& IntervalStatsColumns();

// SIGINT and SIGTERM set the returned flag to the signal's number (once installed, for the
// rest of the process).
const std::atomic<int>* InstallStopSignals();

}  // namespace otsv::runner
