#include "otsv/base/progress.h"

#include <fmt/format.h>

#include <ostream>

namespace otsv {

Progress::Progress(std::string label, std::size_t total, std::ostream* out)
    : label_(std::move(label)), total_(total), out_(out), start_(Clock::now()),
      last_print_(start_) {}

void Progress::Tick(std::size_t n) {
  done_ += n;
  if (out_ == nullptr) return;
  const auto now = Clock::now();
  const bool finished = done_ >= total_;
  if (!finished && now - last_print_ < std::chrono::milliseconds(500)) return;
  last_print_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed_s > 0 ? static_cast<double>(done_) / elapsed_s : 0.0;
  const double left_s =
      rate > 0 && total_ > done_ ? static_cast<double>(total_ - done_) / rate : 0.0;
  const int left = static_cast<int>(left_s + 0.5);
  (*out_) << fmt::format("[{}/{}] {}  {:.1f}/s  eta {:02d}:{:02d}\n", done_, total_, label_,
                         rate, left / 60, left % 60)
          << std::flush;
}

}  // namespace otsv
