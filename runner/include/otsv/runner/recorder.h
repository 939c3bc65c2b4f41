#pragma once

// The recorder: every run is written as a logged run (otsv/io/logged_run.h) as it happens,
// frame by frame (images, then the frame's line, one write(2) each), with beside it
//   decisions.csv  one line per processed frame: t_s, frame, state, v_mps, omega_radps, saw,
//                  why, then the capability's detail columns (for `replay`, the columns of
//                  `otsv eval pathfollow`'s decisions.csv)
//   commands.csv   every command sent: t_s, frame, v_mps, omega_radps, stop_reason
//   events.csv     every stop and resume: t_s, event, reason
// all appended line by line and handed to the OS at once, so a run killed with SIGKILL
// leaves everything up to its last complete line. Writing runs on its own thread behind a
// bounded queue: a slow disk drops frames from the recording (counted), never stalls the
// pipeline.

#include <array>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "otsv/io/logged_run.h"
#include "otsv/runner/types.h"

namespace otsv::runner {

// Appends whole lines to a file, each with one write(2) (O_APPEND). The header is written
// when the file is created.
class LineAppender {
 public:
  LineAppender(const std::filesystem::path& path, const std::string& header_line);
  ~LineAppender();
  LineAppender(const LineAppender&) = delete;
  LineAppender& operator=(const LineAppender&) = delete;
  // Throws WriteError naming the file when the write fails; a part of the line that was
  // written is taken back (the file stays whole lines).
  void Append(const std::string& line);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::size_t size_ = 0;
};

// A CSV line from cells (quoted where they hold a comma, quote or newline), with '\n'.
std::string CsvLine(const std::vector<std::string>& cells);

struct RecorderOptions {
  bool overwrite = false;
  std::string image_extension = ".png";
  // Frames waiting to be written; beyond this a frame is left out of the recording ...
  std::size_t max_queued_frames = 64;
  // ... or, with this, AddFrame waits for room: every frame is recorded, and a slow disk
  // slows the source (for lockstep simulation, where the source has no real rate).
  bool wait_when_full = false;
  // Also write stats_intervals.csv (otsv/runner/pipeline.h, IntervalStatsColumns()).
  bool interval_stats = false;
};

class Recorder {
 public:
  // Creates the logged run in `dir` (LoggedRunWriter::Create) and the three CSV files, and
  // starts the writing thread. Throws InputError as the writer does.
  Recorder(const std::filesystem::path& dir, const io::RunInfo& info, std::vector<std::string> detail_columns,
           const RecorderOptions& options = {});
  ~Recorder();

  // Thread-safe and never block on the disk.
  void AddFrame(const Frame& frame);
  void AddDecision(const Frame& frame, const Decision& decision);
  void AddCommand(double t_s, const Command& command);
  void AddEvent(double t_s, const std::string& event, const std::string& reason);
  // A line of stats_intervals.csv (a CsvLine); ignored unless options.interval_stats.
  void AddIntervalStats(const std::string& line);

  // Writes what is queued, closes the logged run (run.json gets frame_count) and stops the
  // thread. Idempotent.
  void Close();

  std::int64_t frames_written() const;
  std::int64_t frames_left_out() const;  // queue full, or a frame the writer refused
  // The first few write errors ("frame 12: ..."), for stats.json.
  std::vector<std::string> errors() const;
  // Non-empty while the disk fails: the first error (WriteError: disk full, file too large,
  // I/O error) of a file of the run whose writes fail, until a later write to that file
  // succeeds. The pipeline stops the robot on it. A frame the writer refused for
  // its content (non-finite odometry) is no disk fault.
  std::string write_fault() const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  struct Item;
  void Loop();
  void Push(Item item, bool is_frame);

  std::filesystem::path dir_;
  std::vector<std::string> detail_columns_;
  RecorderOptions options_;
  std::optional<io::LoggedRunWriter> writer_;
  std::optional<LineAppender> decisions_, commands_, events_, intervals_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::condition_variable room_cv_;
  std::deque<Item> queue_;
  std::size_t queued_frames_ = 0;
  bool closing_ = false;
  bool closed_ = false;
  std::int64_t written_ = 0, left_out_ = 0;
  std::vector<std::string> errors_;
  struct WriteFault {
    std::uint64_t order = 0;  // when it began
    std::string message;      // empty: none
  };
  std::array<WriteFault, 5> write_faults_;  // frames, decisions, commands, events, intervals
  std::uint64_t fault_count_ = 0;
  std::thread thread_;
};

}  // namespace otsv::runner
