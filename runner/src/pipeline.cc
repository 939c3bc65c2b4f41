#include "otsv/runner/pipeline.h"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <thread>

namespace otsv::runner {
namespace {

std::atomic<int> g_stop_signal{0};
extern "C" void OnStopSignal(int signal_number) { g_stop_signal.store(signal_number); }

// SCHED_FIFO for the calling thread; "" on success, else why not.
std::string RaisePriority(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  return rc == 0 ? "" : fmt::format("refused ({})", std::strerror(rc));
}

// The figures of one interval of a run (PipelineOptions::stats_every_s), from RunStats'
// running totals at its start and end.
struct IntervalStats {
  std::int64_t start_ns = 0;
  std::int64_t captured = 0, processed = 0, dropped = 0, watchdog = 0;
  std::size_t latency_begin = 0, stops = 0;
  double max_gap_ms = 0.0;

  void Begin(const RunStats& s, std::int64_t now_ns) {
    start_ns = now_ns;
    captured = s.frames_captured;
    processed = s.frames_processed;
    dropped = s.frames_dropped;
    watchdog = s.watchdog_trips;
    latency_begin = s.latency_ms.size();
    stops = s.stops.size();
    max_gap_ms = 0.0;
  }
  // A line of stats_intervals.csv (kIntervalStatsHeader).
  std::string Line(const RunStats& s, double t_run_s) const {
    const std::vector<double> latency(s.latency_ms.begin() + static_cast<std::ptrdiff_t>(latency_begin),
                                      s.latency_ms.end());
    auto f = [](double x) { return std::isfinite(x) ? fmt::format("{:.4f}", x) : std::string("nan"); };
    const double max_ms = latency.empty() ? std::nan("") : *std::max_element(latency.begin(), latency.end());
    return CsvLine({fmt::format("{:.3f}", t_run_s), std::to_string(s.frames_captured - captured),
                    std::to_string(s.frames_processed - processed), std::to_string(s.frames_dropped - dropped),
                    std::to_string(s.stops.size() - stops), std::to_string(s.watchdog_trips - watchdog),
                    std::to_string(latency.size()), f(Quantile(latency, 0.5)), f(Quantile(latency, 0.95)),
                    f(Quantile(latency, 0.99)), f(max_ms), f(max_gap_ms)});
  }
};

}  // namespace

const std::vector<std::string>& IntervalStatsColumns() {
  static const std::vector<std::string> columns = {
      "t_s",     "frames_captured", "frames_processed", "frames_dropped", "stops",  "watchdog_trips",
      "latency_count", "latency_p50_ms", "latency_p95_ms", "latency_p99_ms", "latency_max_ms", "control_max_gap_ms"};
  return columns;
}

const std::atomic<int>* InstallStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return &g_stop_signal;
}

bool PipelineOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (!positive(frame_timeout_s) || frame_timeout_s > 60) return fail("--frame-timeout must be in (0, 60] s");
  if (!positive(odometry_timeout_s) || !positive(watchdog_timeout_s) || !positive(control_period_s) ||
      !positive(resend_period_s) || !positive(source_retry_s)) {
    return fail("timeouts and periods must be > 0");
  }
  if (!positive(max_speed_mps) || !positive(max_turn_radps)) return fail("--max-speed and --max-turn must be > 0");
  if (!(out_of_range_factor >= 1)) return fail("out-of-range factor must be >= 1");
  if (!(max_duration_s >= 0) || !std::isfinite(max_duration_s)) return fail("--max-duration must be >= 0");
  if (realtime_priority < 0 || realtime_priority > 99) return fail("--rt-priority must be 0..99");
  if (!(stats_every_s >= 0) || !std::isfinite(stats_every_s)) return fail("--stats-every must be >= 0");
  return true;
}

double Quantile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

nlohmann::json RunStats::ToJson() const {
  auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json stops_json = nlohmann::json::array();
  for (const StopEvent& s : stops) {
    stops_json.push_back({{"start_s", s.start_s}, {"end_s", s.end_s >= 0 ? nlohmann::json(s.end_s) : nullptr},
                          {"reason", s.reason}});
  }
  const double max_ms = latency_ms.empty() ? std::nan("") : *std::max_element(latency_ms.begin(), latency_ms.end());
  return {{"duration_s", duration_s},
          {"shutdown_s", shutdown_s},
          {"frames",
           {{"captured", frames_captured},
            {"processed", frames_processed},
            {"dropped", frames_dropped},
            {"recorded", frames_recorded},
            {"unrecorded", frames_unrecorded},
            {"capture_rate_hz", duration_s > 0 ? frames_captured / duration_s : 0.0},
            {"processed_rate_hz", duration_s > 0 ? frames_processed / duration_s : 0.0}}},
          {"latency_capture_to_command_ms",
           {{"count", latency_ms.size()},
            {"p50", number(Quantile(latency_ms, 0.50))},
            {"p95", number(Quantile(latency_ms, 0.95))},
            {"p99", number(Quantile(latency_ms, 0.99))},
            {"max", number(max_ms)}}},
          {"stops", stops_json},
          {"stop_count", stops.size()},
          {"end_reason", end_reason},
          {"errors",
           {{"source", source_errors},
            {"processing", processing_errors},
            {"watchdog_trips", watchdog_trips},
            {"recorder", recorder_errors}}},
          {"commands", {{"sent", commands_sent}, {"clamped", commands_clamped}}},
          {"control_max_gap_ms", control_max_gap_ms},
          {"realtime_priority", realtime_priority},
          {"robot_link", link_counters}};
}

struct Pipeline::State {
  std::mutex mutex;
  std::condition_variable frame_cv;     // a frame for processing, or done
  std::condition_variable decision_cv;  // a decision for control, or something to react to
  std::condition_variable done_cv;
  bool done = false;
  std::string stop_request;
  std::int64_t start_ns = 0;
  // Capture.
  std::optional<Frame> pending;
  std::optional<std::int64_t> last_capture_ns;
  std::string source_fault;
  bool source_ended = false;
  // Set with source_fault or source_ended, taken by the control thread when it wakes. The
  // control thread waits for this event, not for the states themselves: a predicate true
  // for as long as the camera is gone (or the last frame in processing) made it spin with
  // the mutex held, and the capture thread never got the mutex to say the camera was back.
  bool source_event = false;
  // Processing.
  bool processing_busy = false;
  struct Latest {
    Decision decision;
    std::int64_t seq = -1, capture_ns = 0;
    bool fault = false;
  };
  std::optional<Latest> latest;
  bool new_decision = false;
  // Control / watchdog.
  std::atomic<std::int64_t> heartbeat_ns{0};
  std::atomic<bool> control_running{false};
  std::optional<std::int64_t> watchdog_stop_ns;  // set by the watchdog, taken by control
  RunStats stats;
  // Stop bookkeeping (control thread and watchdog, under mutex).
  std::string stop_reason = "start";  // not an event: the robot has not moved yet
  std::int64_t stop_since_ns = 0;
};

Pipeline::Pipeline(Source* source, Capability* capability, RobotLink* link, Recorder* recorder, const Clock* clock,
                   const PipelineOptions& options)
    : source_(source),
      capability_(capability),
      link_(link),
      recorder_(recorder),
      clock_(clock),
      options_(options),
      state_(std::make_unique<State>()) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument(error);
}

Pipeline::~Pipeline() = default;

void Pipeline::RequestStop(const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (state_->stop_request.empty()) state_->stop_request = reason;
  }
  state_->decision_cv.notify_all();
}

void Pipeline::CaptureLoop() {
  State& s = *state_;
  std::int64_t seq = 0;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      if (s.done) return;
    }
    Frame frame;
    std::string error;
    ReadStatus status;
    try {
      status = source_->Read(&frame, &error);
    } catch (const std::exception& e) {
      status = ReadStatus::kError;
      error = e.what();
    }
    if (status == ReadStatus::kEnd) {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.source_ended = true;
      s.source_event = true;
      s.decision_cv.notify_all();
      return;
    }
    if (status == ReadStatus::kError) {
      {
        std::lock_guard<std::mutex> lock(s.mutex);
        s.source_fault = error.empty() ? "source error" : error;
        s.source_event = true;
        ++s.stats.source_errors;
      }
      s.decision_cv.notify_all();
      clock_->SleepForNs(SecondsToNs(options_.source_retry_s));
      continue;
    }
    frame.seq = seq++;
    frame.capture_ns = clock_->NowNs();
    if (!frame.odometry && link_->ProvidesOdometry()) {
      if (const auto odom = link_->LatestOdometry()) frame.odometry = odom->pose;
    }
    const Frame shallow = frame;  // the images are shared, not copied
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.source_fault.clear();
      s.last_capture_ns = frame.capture_ns;
      ++s.stats.frames_captured;
      // A new frame replaces one processing has not taken yet: the newest counts.
      if (s.pending) ++s.stats.frames_dropped;
      s.pending = std::move(frame);
    }
    s.frame_cv.notify_one();
    if (recorder_ != nullptr) recorder_->AddFrame(shallow);
  }
}

void Pipeline::ProcessLoop() {
  State& s = *state_;
  for (;;) {
    Frame frame;
    {
      std::unique_lock<std::mutex> lock(s.mutex);
      s.frame_cv.wait(lock, [&] { return s.done || s.pending.has_value(); });
      if (s.done) return;
      frame = std::move(*s.pending);
      s.pending.reset();
      s.processing_busy = true;
    }
    Decision d;
    bool fault = false;
    const bool bad_odometry = frame.odometry && !(std::isfinite(frame.odometry->x_m) &&
                                                  std::isfinite(frame.odometry->y_m) &&
                                                  std::isfinite(frame.odometry->theta_rad));
    if (bad_odometry) {
      fault = true;
      d.why = "non-finite odometry";
    } else {
      try {
        d = capability_->Process(frame);
      } catch (const std::exception& e) {
        fault = true;
        d = Decision();
        d.why = std::string("processing exception: ") + e.what();
      }
    }
    if (fault) {
      d.stop = true;
      d.state = "fault";
      d.v_mps = d.omega_radps = 0.0;
    }
    if (recorder_ != nullptr) recorder_->AddDecision(frame, d);
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.processing_busy = false;
      ++s.stats.frames_processed;
      s.stats.processing_errors += fault;
      s.latest = State::Latest{std::move(d), frame.seq, frame.capture_ns, fault};
      s.new_decision = true;
    }
    s.decision_cv.notify_all();
  }
}

void Pipeline::WatchdogLoop() {
  State& s = *state_;
  const std::int64_t timeout_ns = SecondsToNs(options_.watchdog_timeout_s);
  const auto period = std::chrono::nanoseconds(std::max<std::int64_t>(timeout_ns / 4, 1'000'000));
  bool tripped = false;
  std::unique_lock<std::mutex> lock(s.mutex);
  while (!s.done) {
    s.done_cv.wait_for(lock, period, [&] { return s.done; });
    if (s.done) break;
    const std::int64_t now = clock_->NowNs();
    const bool stale = options_.wall_clock_safety && s.control_running && now - s.heartbeat_ns.load() > timeout_ns;
    if (stale && !tripped) {
      tripped = true;
      ++s.stats.watchdog_trips;
      s.watchdog_stop_ns = now;
      Command zero;
      zero.stop_reason = "watchdog: control thread stalled";
      lock.unlock();
      link_->Send(zero);
      if (recorder_ != nullptr) {
        recorder_->AddCommand(NsToSeconds(now - s.start_ns), zero);
        recorder_->AddEvent(NsToSeconds(now - s.start_ns), "watchdog", zero.stop_reason);
      }
      lock.lock();
    } else if (!stale) {
      tripped = false;
    }
  }
}

void Pipeline::ControlLoop() {
  State& s = *state_;
  const std::int64_t frame_timeout_ns = SecondsToNs(options_.frame_timeout_s);
  const std::int64_t odometry_timeout_ns = SecondsToNs(options_.odometry_timeout_s);
  const std::int64_t resend_ns = SecondsToNs(options_.resend_period_s);
  const auto period = std::chrono::nanoseconds(SecondsToNs(options_.control_period_s));
  std::optional<std::int64_t> last_send_ns;
  Command last_sent;
  std::int64_t tick = 0, last_progress_ns = s.start_ns;
  const std::int64_t stats_every_ns = SecondsToNs(options_.stats_every_s);
  IntervalStats interval;
  std::unique_lock<std::mutex> lock(s.mutex);
  // The first interval counts from the run's start with zero totals (not Begin(s.stats)): a
  // frame the capture thread took before this thread's first tick belongs to it.
  interval.start_ns = s.start_ns;
  for (;; ++tick) {
    s.decision_cv.wait_for(lock, period, [&] { return s.new_decision || s.source_event || !s.stop_request.empty(); });
    s.source_event = false;
    const std::int64_t now = clock_->NowNs();
    if (tick > 0) {
      const double gap_ms = NsToSeconds(now - s.heartbeat_ns) * 1e3;
      s.stats.control_max_gap_ms = std::max(s.stats.control_max_gap_ms, gap_ms);
      interval.max_gap_ms = std::max(interval.max_gap_ms, gap_ms);
    }
    s.heartbeat_ns = now;
    if (options_.control_tick_hook) {
      lock.unlock();
      options_.control_tick_hook(tick);
      lock.lock();
    }
    const bool fresh = s.new_decision;
    s.new_decision = false;
    const double t_run_s = NsToSeconds(now - s.start_ns);

    // Why the run ends, if it does.
    std::string end;
    if (options_.stop_signal != nullptr && options_.stop_signal->load() != 0) {
      end = fmt::format("signal {}", options_.stop_signal->load() == SIGINT ? "SIGINT" : "SIGTERM");
    } else if (!s.stop_request.empty()) {
      end = s.stop_request;
    } else if (s.latest && s.latest->decision.finished) {
      end = "finished: " + s.latest->decision.why;
    } else if (s.source_ended && !s.pending && !s.processing_busy) {
      end = "source ended";
    } else if (options_.max_duration_s > 0 && t_run_s >= options_.max_duration_s) {
      end = fmt::format("--max-duration {} s reached", options_.max_duration_s);
    }

    // Why the robot must not move now, if it must not.
    std::string reason;
    const State::Latest* latest = s.latest ? &*s.latest : nullptr;
    if (!end.empty()) {
      reason = end;
    } else if (s.watchdog_stop_ns) {
      reason = "watchdog: control thread stalled";
    } else if (!s.source_fault.empty()) {
      reason = "source: " + s.source_fault;
    } else if (!s.last_capture_ns || (options_.wall_clock_safety && now - *s.last_capture_ns > frame_timeout_ns)) {
      reason = s.last_capture_ns ? fmt::format("no frame for {:.0f} ms (frame timeout)", options_.frame_timeout_s * 1e3)
                                 : "no frame yet";
    } else if (!latest || (options_.wall_clock_safety && now - latest->capture_ns > frame_timeout_ns)) {
      reason = latest ? fmt::format("no processed frame for {:.0f} ms (processing slow or stalled)",
                                    options_.frame_timeout_s * 1e3)
                      : "no processed frame yet";
    } else if (link_->ProvidesOdometry() &&
               (!link_->LatestOdometry() || now - link_->LatestOdometry()->received_ns > odometry_timeout_ns)) {
      reason = fmt::format("no valid odometry from the robot for {:.0f} ms", options_.odometry_timeout_s * 1e3);
    } else if (latest->fault) {
      reason = latest->decision.why;
    } else if (const std::string disk = recorder_ != nullptr ? recorder_->write_fault() : ""; !disk.empty()) {
      reason = "recording failed: " + disk;
    } else if (latest->decision.stop) {
      reason = capability_->Name() + ": " + latest->decision.why;
    } else if (!std::isfinite(latest->decision.v_mps) || !std::isfinite(latest->decision.omega_radps)) {
      reason = "non-finite command";
    } else if (std::abs(latest->decision.v_mps) > options_.out_of_range_factor * options_.max_speed_mps ||
               std::abs(latest->decision.omega_radps) > options_.out_of_range_factor * options_.max_turn_radps) {
      reason = fmt::format("command out of range (v {:.3g} m/s, omega {:.3g} rad/s)", latest->decision.v_mps,
                           latest->decision.omega_radps);
    }
    // Resume only on a good decision made from a frame captured after the stop began. Waiting
    // for the first frame is no fault: its decision drives at once (else the first frame's
    // command would be lost whenever it was captured before the first control tick).
    const bool starting = s.stop_reason == "no frame yet" || s.stop_reason == "no processed frame yet";
    if (reason.empty() && !s.stop_reason.empty() && !starting && latest->capture_ns <= s.stop_since_ns) {
      reason = s.stop_reason;
    }

    if (reason != s.stop_reason) {
      if (!s.stats.stops.empty() && s.stats.stops.back().end_s < 0) s.stats.stops.back().end_s = t_run_s;
      if (reason.empty()) {
        if (recorder_ != nullptr) recorder_->AddEvent(t_run_s, "resume", "");
      } else if (reason != "no frame yet" && reason != "no processed frame yet") {
        // A new stop, or a stop whose reason changed: each is its own event.
        s.stats.stops.push_back({t_run_s, -1.0, reason});
        if (recorder_ != nullptr) recorder_->AddEvent(t_run_s, "stop", reason);
      }
      if (!reason.empty()) s.stop_since_ns = now;
      s.stop_reason = reason;
    }
    s.watchdog_stop_ns.reset();

    Command cmd;
    cmd.frame_seq = latest ? latest->seq : -1;
    cmd.stop_reason = reason;
    const bool drives = latest && latest->decision.has_command;
    if (reason.empty() && drives) {
      cmd.v_mps = std::clamp(latest->decision.v_mps, -options_.max_speed_mps, options_.max_speed_mps);
      cmd.omega_radps = std::clamp(latest->decision.omega_radps, -options_.max_turn_radps, options_.max_turn_radps);
      s.stats.commands_clamped += cmd.v_mps != latest->decision.v_mps || cmd.omega_radps != latest->decision.omega_radps;
    }
    const bool changed = cmd.v_mps != last_sent.v_mps || cmd.omega_radps != last_sent.omega_radps ||
                         cmd.stop_reason != last_sent.stop_reason;
    // A human drives a teach run: nothing goes out unless the robot must stop.
    const bool send = (drives || !reason.empty()) && (fresh || changed || !last_send_ns || now - *last_send_ns >= resend_ns);
    if (send) {
      const std::int64_t capture_ns = latest ? latest->capture_ns : 0;
      lock.unlock();
      link_->Send(cmd);
      const std::int64_t sent_ns = clock_->NowNs();
      if (recorder_ != nullptr) recorder_->AddCommand(NsToSeconds(sent_ns - s.start_ns), cmd);
      lock.lock();
      ++s.stats.commands_sent;
      if (fresh && capture_ns > 0) s.stats.latency_ms.push_back(NsToSeconds(sent_ns - capture_ns) * 1e3);
      last_send_ns = sent_ns;
      last_sent = cmd;
    }
    // Every stats_every_s, and once more as the run ends, for the part of an interval it
    // ran (so the lines add up to the whole run: a 30-minute soak has its 30th minute).
    if (stats_every_ns > 0 && (now - interval.start_ns >= stats_every_ns || (!end.empty() && now > interval.start_ns))) {
      const std::string line = interval.Line(s.stats, t_run_s);
      interval.Begin(s.stats, now);
      if (recorder_ != nullptr) {
        lock.unlock();
        recorder_->AddIntervalStats(line);
        lock.lock();
      }
    }
    if (options_.progress != nullptr && now - last_progress_ns > 5 * kNsPerS) {
      last_progress_ns = now;
      *options_.progress << fmt::format("[{:.0f} s] {} frames, {} processed, {} dropped, {}\n", t_run_s,
                                        s.stats.frames_captured, s.stats.frames_processed, s.stats.frames_dropped,
                                        reason.empty() ? "moving" : "stopped: " + reason);
    }
    if (!end.empty()) {
      s.stats.end_reason = end;
      s.stats.last_frame_seq = latest ? latest->seq : -1;
      return;
    }
  }
}

RunStats Pipeline::Run() {
  State& s = *state_;
  s.start_ns = clock_->NowNs();
  s.heartbeat_ns = s.start_ns;
  s.control_running = true;
  const int priority = options_.realtime_priority;
  std::mutex priority_mutex;
  std::string refused;
  auto with_priority = [&](auto loop) {
    return [this, loop, priority, &priority_mutex, &refused] {
      if (priority > 0) {
        const std::string why = RaisePriority(priority);
        std::lock_guard<std::mutex> lock(priority_mutex);
        if (!why.empty()) refused = why;
      }
      (this->*loop)();
    };
  };
  std::thread capture(with_priority(&Pipeline::CaptureLoop));
  std::thread process(with_priority(&Pipeline::ProcessLoop));
  std::thread watchdog(with_priority(&Pipeline::WatchdogLoop));
  with_priority(&Pipeline::ControlLoop)();
  const std::int64_t control_end_ns = clock_->NowNs();
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.done = true;
    s.control_running = false;
  }
  s.frame_cv.notify_all();
  s.done_cv.notify_all();
  // A source blocked in Read (a lockstep simulator waits for a command) gets the final one.
  Command zero;
  zero.stop_reason = s.stats.end_reason;
  zero.frame_seq = std::numeric_limits<std::int64_t>::max();
  link_->Send(zero);
  capture.join();
  process.join();
  watchdog.join();
  if (recorder_ != nullptr) {
    recorder_->Close();
    s.stats.frames_recorded = recorder_->frames_written();
    s.stats.frames_unrecorded = recorder_->frames_left_out();
    s.stats.recorder_errors = recorder_->errors();
  }
  s.stats.duration_s = NsToSeconds(control_end_ns - s.start_ns);
  s.stats.shutdown_s = NsToSeconds(clock_->NowNs() - control_end_ns);
  if (!s.stats.stops.empty() && s.stats.stops.back().end_s < 0 &&
      s.stats.stops.back().reason != s.stats.end_reason) {
    s.stats.stops.back().end_s = s.stats.duration_s;
  }
  s.stats.link_counters = link_->Counters();
  s.stats.realtime_priority = priority == 0 ? "off" : refused.empty() ? fmt::format("SCHED_FIFO {}", priority) : refused;
  return s.stats;
}

}  // namespace otsv::runner
