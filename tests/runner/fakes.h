#pragma once

// Test doubles for the runner: a source of synthetic frames at a fixed rate whose faults a
// test switches on, a capability that drives at a constant command (and can throw or be
// slow), and a robot link that keeps every command with the time it was sent.

#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "otsv/runner/capability.h"
#include "otsv/runner/clock.h"
#include "otsv/runner/robot_link.h"
#include "otsv/runner/source.h"

namespace otsv::runner::testing {

class FakeSource : public Source {
 public:
  explicit FakeSource(double rate_hz = 30.0, bool with_odometry = true);
  ReadStatus Read(Frame* frame, std::string* error) override;
  io::RunInfo Info() const override;

  std::atomic<bool> frames_stop{false};    // Read waits (no frame arrives)
  std::atomic<bool> disconnected{false};   // Read fails, as an unplugged camera
  std::atomic<bool> nan_odometry{false};
  std::atomic<int> end_after{0};           // > 0: kEnd after this many frames
  std::atomic<int> frames{0};

 private:
  double rate_hz_;
  bool with_odometry_;
  std::int64_t start_ns_ = -1;
};

class FakeCapability : public Capability {
 public:
  std::string Name() const override { return "fake"; }
  Decision Process(const Frame& frame) override;

  std::atomic<bool> throw_now{false};
  std::atomic<int> delay_ms{0};
  std::atomic<double> v_mps{0.3};
  std::atomic<double> omega_radps{0.1};
  std::atomic<std::int64_t> last_seq{-1};
};

struct SentCommand {
  std::int64_t t_ns;
  Command command;
};

class RecordingLink : public RobotLink {
 public:
  std::string Name() const override { return "recording"; }
  void Send(const Command& command) override;
  std::map<std::string, std::int64_t> Counters() const override;
  std::vector<SentCommand> sent() const;
  // The time of the first zero command sent at or after t_ns; nullopt when none.
  std::optional<std::int64_t> FirstStopAfter(std::int64_t t_ns) const;
  // Whether a moving command was sent in [from_ns, to_ns).
  bool MovedBetween(std::int64_t from_ns, std::int64_t to_ns) const;

 private:
  mutable std::mutex mutex_;
  std::vector<SentCommand> sent_;
};

}  // namespace otsv::runner::testing
