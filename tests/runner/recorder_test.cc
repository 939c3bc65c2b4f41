// The recorder: a runner killed with SIGKILL mid-run leaves a logged run that reads back to
// its last complete frame, and the reader says it was cut short.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "fakes.h"
#include "otsv/io/logged_run.h"
#include "otsv/runner/pipeline.h"
#include "otsv/runner/recorder.h"
#include "sanitizer_slowdown.h"
#include "test_util.h"

namespace otsv::runner {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class RecorderTest : public otsv::testing::TempDirTest {};

int CountLines(const fs::path& path) {
  std::ifstream in(path);
  int n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

TEST(CsvLineTest, QuotesWhatNeedsIt) {
  EXPECT_EQ(CsvLine({"a", "b,c", "say \"hi\"", ""}), "a,\"b,c\",\"say \"\"hi\"\"\",\n");
}

TEST_F(RecorderTest, CleanRunIsComplete) {
  // Slower under the sanitizers, so that processing keeps up with most frames (TSan with
  // another test beside it processed 5 of 20 at 50 Hz); the period stays under the 200 ms
  // frame timeout.
  testing::FakeSource source(50.0 / std::min(otsv::testing::kSanitizerSlowdown, 4.0));
  source.end_after = 20;
  testing::FakeCapability capability;
  testing::RecordingLink link;
  Recorder recorder(dir_ / "run", source.Info(), capability.DetailColumns());
  Pipeline pipeline(&source, &capability, &link, &recorder, &DefaultClock(), PipelineOptions());
  const RunStats stats = pipeline.Run();
  EXPECT_EQ(stats.frames_recorded, 20);
  const io::LoggedRun run = io::ReadLoggedRun(dir_ / "run");
  EXPECT_FALSE(run.cut_short);
  ASSERT_EQ(run.frames.size(), 20u);
  EXPECT_DOUBLE_EQ(run.frames[19].odom.x_m, 0.19);
  // Every frame is recorded; on a loaded machine processing may skip a stale one, and each
  // processed frame has its line in decisions.csv.
  EXPECT_EQ(CountLines(dir_ / "run" / "decisions.csv"), stats.frames_processed + 1);
  EXPECT_GE(stats.frames_processed, 10);
  EXPECT_GT(CountLines(dir_ / "run" / "commands.csv"), 10);
}

// stats_intervals.csv (--stats-every): a line each interval and one for the part of an
// interval before the end, so that the lines add up to the run's totals.
TEST_F(RecorderTest, IntervalStatsAddUpToTheWholeRun) {
  testing::FakeSource source(50.0);
  source.end_after = 60;  // 1.2 s at 50 Hz
  testing::FakeCapability capability;
  testing::RecordingLink link;
  RecorderOptions options;
  options.interval_stats = true;
  Recorder recorder(dir_ / "run", source.Info(), capability.DetailColumns(), options);
  PipelineOptions pipeline_options;
  pipeline_options.stats_every_s = 0.5;
  Pipeline pipeline(&source, &capability, &link, &recorder, &DefaultClock(), pipeline_options);
  const RunStats stats = pipeline.Run();
  recorder.Close();
  const std::string text = otsv::testing::ReadAll(dir_ / "run" / "stats_intervals.csv");
  std::istringstream in(text);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.substr(0, line.find(',')), "t_s");
  std::vector<double> t_s;
  std::int64_t captured = 0;
  std::size_t latencies = 0;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string t, frames, processed, dropped, stops, watchdog, latency_count;
    std::getline(cells, t, ',');
    std::getline(cells, frames, ',');
    std::getline(cells, processed, ',');
    std::getline(cells, dropped, ',');
    std::getline(cells, stops, ',');
    std::getline(cells, watchdog, ',');
    std::getline(cells, latency_count, ',');
    t_s.push_back(std::stod(t));
    captured += std::stoll(frames);
    latencies += std::stoul(latency_count);
  }
  // Two whole intervals (0.5 s, 1.0 s) and the last 0.2 s; more whole ones only if the
  // machine ran the 60 frames slower than their rate.
  ASSERT_GE(t_s.size(), 3u) << text;
  EXPECT_TRUE(std::is_sorted(t_s.begin(), t_s.end())) << text;
  EXPECT_GE(t_s.back() - t_s[t_s.size() - 2], 0.0);
  EXPECT_LT(t_s.back() - t_s[t_s.size() - 2], 0.5 + 0.1) << text;
  EXPECT_EQ(captured, stats.frames_captured) << text;
  EXPECT_EQ(latencies, stats.latency_ms.size()) << text;
}

// Whole CSV lines of a file written by LineAppender: every line but a last one without its
// '\n' has `columns` cells (no cell the recorder writes here is quoted). Returns the count.
int CheckWholeLines(const fs::path& path, std::size_t columns) {
  const std::string text = otsv::testing::ReadAll(path);
  int whole = 0;
  std::size_t start = 0;
  for (std::size_t end; (end = text.find('\n', start)) != std::string::npos; start = end + 1) {
    const std::string line = text.substr(start, end - start);
    EXPECT_EQ(static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1, columns)
        << path << " line " << whole + 1 << ": " << line;
    ++whole;
  }
  return whole;
}

// A child process records a run as fast as the disk lets it (every frame, none left out)
// until the parent kills it with SIGKILL after a delay drawn from a seeded generator, 40
// times: each run reads back to its last complete frame (every frame read back is whole:
// its image loads with its pixels, its odometry is the source's, frames are consecutive),
// the reader says it was cut short, and the CSV logs beside it are whole lines.
// Image files the recorder has written into a run folder so far (0 before it exists).
std::size_t FrameImagesSoFar(const fs::path& run_dir) {
  std::error_code ec;
  std::size_t n = 0;
  for (fs::directory_iterator it(run_dir / io::kFramesDirName / "front", ec), end; !ec && it != end; it.increment(ec)) {
    ++n;
  }
  return n;
}

TEST_F(RecorderTest, RunKilledWithSigkillReadsBackToItsLastCompleteFrame) {
  if (!otsv::testing::kThreadsInForkedChildren) GTEST_SKIP() << "forked children cannot start threads under TSan";
  constexpr int kKills = 40;
  std::mt19937 rng(20261213);
  // Where each kill lands, by the child's progress rather than by the clock (a loaded
  // machine starts the child late): > 0, once that many images are on disk; <= 0, that
  // many milliseconds after the fork, while the run is being created or just after.
  std::uniform_int_distribution<int> kill_point(-8, 60);
  int with_frames = 0, without_run = 0;
  std::size_t most_frames = 0;
  for (int kill_no = 0; kill_no < kKills; ++kill_no) {
    const fs::path run_dir = dir_ / fmt::format("killed{:02d}", kill_no);
    const int point = kill_point(rng);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      // The child: a runner recording at 1 kHz (the disk is the limit) until it is killed.
      testing::FakeSource source(1000.0);
      testing::FakeCapability capability;
      NullRobotLink link;
      RecorderOptions options;
      options.wait_when_full = true;  // every frame recorded: frame k is the source's k-th
      Recorder recorder(run_dir, source.Info(), capability.DetailColumns(), options);
      Pipeline pipeline(&source, &capability, &link, &recorder, &DefaultClock(), PipelineOptions());
      pipeline.Run();
      _exit(3);  // not reached: nothing ends this run
    }
    if (point <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(-point));
    } else {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (FrameImagesSoFar(run_dir) < static_cast<std::size_t>(point) && std::chrono::steady_clock::now() < give_up) {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    }
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "kill " << kill_no;

    SCOPED_TRACE(point > 0 ? fmt::format("kill {} after {} images", kill_no, point)
                           : fmt::format("kill {} after {} ms", kill_no, -point));
    if (!fs::exists(run_dir / io::kRunJsonName)) {
      // Killed before the run was created (run.json is written last): not a run, and the
      // reader says so instead of reading half of one.
      ++without_run;
      EXPECT_THAT(otsv::testing::InputErrorOf([&] { io::ReadLoggedRun(run_dir); }), HasSubstr("run.json"));
      continue;
    }
    const io::LoggedRun run = io::ReadLoggedRun(run_dir);
    EXPECT_TRUE(run.cut_short);
    EXPECT_FALSE(run.info.frame_count.has_value());
    for (std::size_t k = 0; k < run.frames.size(); ++k) {
      ASSERT_NEAR(run.frames[k].odom.x_m, 0.01 * static_cast<double>(k), 1e-9) << "frame " << k;
      ASSERT_EQ(run.frames[k].t_ns, static_cast<std::int64_t>(k) * 1'000'000) << "frame " << k;
      const cv::Mat image = io::LoadFrameImage(run, k, 0);
      ASSERT_EQ(image.size(), cv::Size(64, 48)) << "frame " << k;
      double lo = 0, hi = 0;
      cv::minMaxLoc(image, &lo, &hi);
      ASSERT_TRUE(lo == static_cast<double>(k % 256) && hi == lo) << "frame " << k << ": pixels " << lo << ".." << hi;
    }
    // Nothing was written after the last complete frame but at most its successor's image.
    std::size_t images = 0;
    for (const auto& e : fs::directory_iterator(run_dir / io::kFramesDirName / "front")) {
      images += e.path().filename().string().front() != '.';  // not a temporary file
    }
    EXPECT_LE(images, run.frames.size() + 1);
    EXPECT_GE(images, run.frames.size());
    // The logs are created, with their headers, before the first frame is taken.
    const int least = run.frames.empty() ? 0 : 1;
    EXPECT_GE(CheckWholeLines(run_dir / "decisions.csv", 7), least);
    EXPECT_GE(CheckWholeLines(run_dir / "commands.csv", 5), least);
    EXPECT_GE(CheckWholeLines(run_dir / "events.csv", 3), least);
    with_frames += !run.frames.empty();
    most_frames = std::max(most_frames, run.frames.size());
  }
  // The kill points cover the whole life of a run: some kills land before it exists, most
  // after it has frames.
  EXPECT_GE(with_frames, kKills / 2);
  std::cout << fmt::format("{} kills: {} runs with frames (up to {}), {} before run.json existed\n", kKills,
                           with_frames, most_frames, without_run);
}

// The disk fills during a run (the file-size limit of a child process: writes fail with
// EFBIG once a file of the run reaches 8 KiB): the recorder reports it, the robot gets a
// zero command with the reason and stays stopped while writes fail, nothing crashes, the
// files hold whole lines, and the run reads back with the frames that were written.
TEST_F(RecorderTest, DiskFullDuringARunStopsTheRobot) {
  if (!otsv::testing::kThreadsInForkedChildren) GTEST_SKIP() << "forked children cannot start threads under TSan";
  const fs::path run_dir = dir_ / "full";
  const otsv::testing::LimitedRun r = otsv::testing::RunWithFileSizeLimit(8 * 1024, [&] {
    testing::FakeSource source(200.0);
    source.end_after = 300;
    testing::FakeCapability capability;
    testing::RecordingLink link;
    // Every frame written (the source waits for the disk): the files pass 8 KiB within the
    // 300 frames however slow the writer is (an ASan build on a loaded machine wrote too few
    // frames before the source ended when a full queue left frames out).
    RecorderOptions options;
    options.wait_when_full = true;
    Recorder recorder(run_dir, source.Info(), capability.DetailColumns(), options);
    Pipeline pipeline(&source, &capability, &link, &recorder, &DefaultClock(), PipelineOptions());
    const RunStats stats = pipeline.Run();
    // The first zero command for the disk, and whether the robot moved before and after it.
    std::optional<std::int64_t> stop_ns;
    for (const testing::SentCommand& c : link.sent()) {
      if (!stop_ns && c.command.stop_reason.rfind("recording failed: ", 0) == 0) stop_ns = c.t_ns;
    }
    nlohmann::json j = stats.ToJson();
    j["moved_before"] = stop_ns && link.MovedBetween(0, *stop_ns);
    j["moved_after"] = !stop_ns || link.MovedBetween(*stop_ns, std::numeric_limits<std::int64_t>::max());
    return j.dump();
  });
  ASSERT_EQ(r.outcome, otsv::testing::LimitedRun::Outcome::kReturned) << r.message;
  const nlohmann::json j = nlohmann::json::parse(r.message);
  EXPECT_TRUE(j["moved_before"].get<bool>());
  EXPECT_FALSE(j["moved_after"].get<bool>());
  std::vector<std::string> disk_stops;
  for (const auto& stop : j["stops"]) {
    const std::string reason = stop["reason"];
    if (reason.rfind("recording failed: ", 0) == 0) disk_stops.push_back(reason);
  }
  ASSERT_EQ(disk_stops.size(), 1u) << j["stops"].dump();
  EXPECT_THAT(disk_stops[0], HasSubstr(run_dir.string()));
  EXPECT_THAT(disk_stops[0], HasSubstr("File too large"));
  EXPECT_FALSE(j["errors"]["recorder"].empty());
  // Whole lines only: a line the limit cut is taken back.
  for (const char* name : {"frames.csv", "decisions.csv", "commands.csv", "events.csv"}) {
    const std::string text = otsv::testing::ReadAll(run_dir / name);
    ASSERT_FALSE(text.empty()) << name;
    EXPECT_EQ(text.back(), '\n') << name;
  }
  const io::LoggedRun run = io::ReadLoggedRun(run_dir);
  EXPECT_FALSE(run.cut_short);
  EXPECT_EQ(static_cast<std::int64_t>(run.frames.size()), j["frames"]["recorded"].get<std::int64_t>());
  EXPECT_GT(run.frames.size(), 10u);
  EXPECT_LT(run.frames.size(), 300u);
}

}  // namespace
}  // namespace otsv::runner
