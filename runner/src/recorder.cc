#include "otsv/runner/recorder.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <variant>

#include "otsv/base/error.h"
#include "otsv/runner/pipeline.h"

namespace otsv::runner {
namespace fs = std::filesystem;

LineAppender::LineAppender(const fs::path& path, const std::string& header_line) : path_(path) {
  fd_ = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw WriteError(path, fmt::format("cannot create: {}", std::strerror(errno)));
  Append(header_line);
}

LineAppender::~LineAppender() {
  if (fd_ >= 0) close(fd_);
}

void LineAppender::Append(const std::string& line) {
  // One write(2) per line: what a SIGKILL leaves is whole lines and at most one cut-off last.
  ssize_t n;
  do {
    n = write(fd_, line.data(), line.size());
  } while (n < 0 && errno == EINTR);
  if (n != static_cast<ssize_t>(line.size())) {
    const std::string reason = n < 0 ? std::strerror(errno) : "short write";
    // A full disk or the file-size limit takes part of a line: take it back, so the file
    // stays whole lines and the next line does not glue onto a piece of this one.
    const bool restored = n <= 0 || ftruncate(fd_, static_cast<off_t>(size_)) == 0;
    throw WriteError(path_, fmt::format("write failed: {}{}", reason, restored ? "" : "; the file may end in a partial line"));
  }
  size_ += line.size();
}

std::string CsvLine(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) out += ',';
    const std::string& c = cells[i];
    if (c.find_first_of(",\"\n\r") == std::string::npos) {
      out += c;
      continue;
    }
    out += '"';
    for (const char ch : c) {
      if (ch == '"') out += '"';
      out += ch;
    }
    out += '"';
  }
  out += '\n';
  return out;
}

namespace {
std::string F(double v, int digits = 6) { return std::isfinite(v) ? fmt::format("{:.{}g}", v, digits) : "nan"; }
}  // namespace

struct Recorder::Item {
  struct FrameItem {
    io::FrameRecord record;
    std::vector<cv::Mat> images;
    std::int64_t seq;
  };
  std::variant<FrameItem, std::string /* decisions.csv line */, std::pair<int, std::string> /* file, line */> what;
};

Recorder::Recorder(const fs::path& dir, const io::RunInfo& info, std::vector<std::string> detail_columns,
                   const RecorderOptions& options)
    : dir_(dir), detail_columns_(std::move(detail_columns)), options_(options) {
  io::LoggedRunWriterOptions wo;
  wo.overwrite = options.overwrite;
  wo.image_extension = options.image_extension;
  writer_.emplace(io::LoggedRunWriter::Create(dir, info, wo));
  std::vector<std::string> header = {"t_s", "frame", "state", "v_mps", "omega_radps", "saw", "why"};
  header.insert(header.end(), detail_columns_.begin(), detail_columns_.end());
  decisions_.emplace(dir / "decisions.csv", CsvLine(header));
  commands_.emplace(dir / "commands.csv", CsvLine({"t_s", "frame", "v_mps", "omega_radps", "stop_reason"}));
  events_.emplace(dir / "events.csv", CsvLine({"t_s", "event", "reason"}));
  if (options.interval_stats) intervals_.emplace(dir / "stats_intervals.csv", CsvLine(IntervalStatsColumns()));
  thread_ = std::thread([this] { Loop(); });
}

Recorder::~Recorder() {
  try {
    Close();
  } catch (...) {
    // Close() in a destructor during unwinding: the run stays readable as a cut-off one.
  }
}

void Recorder::Push(Item item, bool is_frame) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (is_frame && options_.wait_when_full) {
      room_cv_.wait(lock, [&] { return closing_ || queued_frames_ < options_.max_queued_frames; });
    }
    if (closing_) return;
    if (is_frame) {
      if (queued_frames_ >= options_.max_queued_frames) {
        ++left_out_;
        return;
      }
      ++queued_frames_;
    }
    queue_.push_back(std::move(item));
  }
  cv_.notify_one();
}

void Recorder::AddFrame(const Frame& frame) {
  Item::FrameItem f;
  f.record.t_ns = static_cast<std::int64_t>(std::llround(frame.t_s * 1e9));
  if (frame.odometry) f.record.odom = *frame.odometry;
  f.record.gt = frame.gt;
  f.record.gnss = frame.gnss;
  f.images = frame.images;
  f.seq = frame.seq;
  Push(Item{std::move(f)}, true);
}

void Recorder::AddDecision(const Frame& frame, const Decision& d) {
  std::vector<std::string> cells = {F(frame.t_s, 9), std::to_string(frame.seq), d.state, F(d.v_mps),
                                    F(d.omega_radps), d.saw, d.why};
  for (std::size_t i = 0; i < detail_columns_.size(); ++i) cells.push_back(i < d.details.size() ? d.details[i] : "");
  Push(Item{CsvLine(cells)}, false);
}

void Recorder::AddCommand(double t_s, const Command& c) {
  Push(Item{std::pair<int, std::string>(0, CsvLine({F(t_s, 9), std::to_string(c.frame_seq), F(c.v_mps),
                                                    F(c.omega_radps), c.stop_reason}))},
       false);
}

void Recorder::AddEvent(double t_s, const std::string& event, const std::string& reason) {
  Push(Item{std::pair<int, std::string>(1, CsvLine({F(t_s, 9), event, reason}))}, false);
}

void Recorder::AddIntervalStats(const std::string& line) {
  if (intervals_) Push(Item{std::pair<int, std::string>(2, line)}, false);
}

void Recorder::Loop() {
  // Encoding and writing images is the heaviest work of a run and the least urgent: below
  // the pipeline's threads (nice +10 for this thread only; Linux's setpriority on a tid).
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
  for (;;) {
    Item item;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    bool frame_ok = true;
    std::string error, write_error;
    // Which file: 0 frames (the logged run), 1 decisions, 2 commands, 3 events, 4 intervals.
    int stream = 0;
    try {
      if (auto* f = std::get_if<Item::FrameItem>(&item.what)) {
        // The logged-run format needs finite odometry and growing times: a frame that has
        // neither is left out (the decisions say what happened then).
        writer_->AppendFrame(f->record, f->images);
      } else if (auto* line = std::get_if<std::string>(&item.what)) {
        stream = 1;
        decisions_->Append(*line);
      } else {
        const auto& [file, text] = std::get<std::pair<int, std::string>>(item.what);
        stream = 2 + file;
        (file == 0 ? *commands_ : file == 1 ? *events_ : *intervals_).Append(text);
      }
    } catch (const WriteError& e) {
      // The disk failed (full, too large, I/O): a fault, until a later write to this file
      // succeeds.
      frame_ok = false;
      error = write_error = e.what();
    } catch (const std::exception& e) {
      frame_ok = false;
      error = e.what();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    // The first error of a fault stays its message (a stable stop reason) until it clears.
    WriteFault& fault = write_faults_[static_cast<std::size_t>(stream)];
    if (write_error.empty()) {
      fault.message.clear();
    } else if (fault.message.empty()) {
      fault = {++fault_count_, write_error};
    }
    if (std::holds_alternative<Item::FrameItem>(item.what)) {
      --queued_frames_;
      ++(frame_ok ? written_ : left_out_);
      room_cv_.notify_all();
    }
    if (!frame_ok && errors_.size() < 10) errors_.push_back(error);
  }
}

void Recorder::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return;
    closed_ = true;
    closing_ = true;
  }
  cv_.notify_all();
  room_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  writer_->Close();
}

std::int64_t Recorder::frames_written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

std::int64_t Recorder::frames_left_out() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return left_out_;
}

std::string Recorder::write_fault() const {
  std::lock_guard<std::mutex> lock(mutex_);
  // The oldest fault that has not cleared: the stop reason stays the same while the disk
  // stays full, though the other files fail too.
  const WriteFault* oldest = nullptr;
  for (const WriteFault& f : write_faults_) {
    if (!f.message.empty() && (oldest == nullptr || f.order < oldest->order)) oldest = &f;
  }
  return oldest != nullptr ? oldest->message : "";
}

std::vector<std::string> Recorder::errors() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return errors_;
}

}  // namespace otsv::runner
