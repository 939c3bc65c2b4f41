#pragma once

// The runner's time: one monotonic clock that the pipeline stamps frames and commands with
// and that tests read to measure latency and time-to-stop. Absolute deadlines
// (SleepUntilNs) pace sources without drift.

#include <cstdint>

namespace otsv::runner {

class Clock {
 public:
  virtual ~Clock() = default;
  // Nanoseconds since an arbitrary, fixed epoch; never decreases.
  virtual std::int64_t NowNs() const = 0;
  // Returns at or after `t_ns` (at once when it has passed).
  virtual void SleepUntilNs(std::int64_t t_ns) const = 0;
  void SleepForNs(std::int64_t dt_ns) const { SleepUntilNs(NowNs() + dt_ns); }
};

// std::chrono::steady_clock.
class SteadyClock : public Clock {
 public:
  std::int64_t NowNs() const override;
  void SleepUntilNs(std::int64_t t_ns) const override;
};

// The process's SteadyClock.
const Clock& DefaultClock();

inline constexpr std::int64_t kNsPerS = 1'000'000'000;
inline std::int64_t SecondsToNs(double s) { return static_cast<std::int64_t>(s * 1e9); }
inline double NsToSeconds(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace otsv::runner
