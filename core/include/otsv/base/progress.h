#pragma once

// Progress of long work on stderr: "[i/N] label  12.3/s  eta 00:41". At most a few lines a
// second, and the last one when done.

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>

namespace otsv {

class Progress {
 public:
  Progress(std::string label, std::size_t total, std::ostream* out);
  // Marks `n` more items done and prints when enough time has passed (or when finished).
  void Tick(std::size_t n = 1);
  std::size_t done() const { return done_; }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::ostream* out_;  // Not owned; null silences the progress.
  Clock::time_point start_;
  Clock::time_point last_print_;
};

}  // namespace otsv
