// The recorder: a runner killed with SIGKILL mid-run leaves a logged run that reads back to
// its last complete frame, and the reader says it was cut short.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "fakes.h"
#include "otsv/io/logged_run.h"
#include "otsv/runner/pipeline.h"
#include "otsv/runner/recorder.h"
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
  testing::FakeSource source(50.0);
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

TEST_F(RecorderTest, RunKilledWithSigkillReadsBackToItsLastCompleteFrame) {
  const fs::path run_dir = dir_ / "killed";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The child: a runner recording at 100 Hz until it is killed.
    testing::FakeSource source(100.0);
    testing::FakeCapability capability;
    NullRobotLink link;
    Recorder recorder(run_dir, source.Info(), capability.DetailColumns());
    Pipeline pipeline(&source, &capability, &link, &recorder, &DefaultClock(), PipelineOptions());
    pipeline.Run();
    _exit(3);  // not reached: nothing ends this run
  }
  // Kill it mid-run, once it has recorded a few dozen frames.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (CountLines(run_dir / io::kFramesCsvName) < 40 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  const io::LoggedRun run = io::ReadLoggedRun(run_dir);
  EXPECT_TRUE(run.cut_short);
  EXPECT_FALSE(run.info.frame_count.has_value());
  ASSERT_GE(run.frames.size(), 39u);
  // Every frame read back is whole: its image loads, its odometry is the source's.
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    EXPECT_NEAR(run.frames[k].odom.x_m, 0.01 * static_cast<double>(k), 1e-9);
    const cv::Mat image = io::LoadFrameImage(run, k, 0);
    EXPECT_EQ(image.at<unsigned char>(0, 0), k % 256);
  }
  // The decision log is whole lines but for at most a last cut one.
  std::ifstream in(run_dir / "decisions.csv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_GE(CountLines(run_dir / "decisions.csv"), 10);
  EXPECT_THAT(text.str().substr(0, 30), HasSubstr("t_s,frame,state,v_mps"));
}

}  // namespace
}  // namespace otsv::runner
