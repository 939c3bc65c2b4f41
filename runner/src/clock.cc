#include "otsv/runner/clock.h"

#include <chrono>
#include <thread>

namespace otsv::runner {

std::int64_t SteadyClock::NowNs() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void SteadyClock::SleepUntilNs(std::int64_t t_ns) const {
  std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(t_ns)));
}

const Clock& DefaultClock() {
  static const SteadyClock clock;
  return clock;
}

}  // namespace otsv::runner
