// `otsv run` as a user runs it: usage errors exit 2, bad input exits 1 with one message,
// and a short teach and replay in the simulator write their runs and stats.json.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "test_util.h"

namespace otsv::runner {
namespace {

namespace fs = std::filesystem;

class CliRunTest : public otsv::testing::TempDirTest {
 protected:
  struct Result {
    int exit_code;
    std::string out, err;
  };
  Result Run(const std::string& args) {
    // A ROS master nobody runs (port 9, discard), so no test finds a real one.
    const std::string cmd = "ROS_MASTER_URI=http://127.0.0.1:9 " + std::string(OTSV_BINARY) + " " + args + " > " + (dir_ / "out.txt").string() + " 2> " +
                            (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), otsv::testing::ReadAll(dir_ / "out.txt"), otsv::testing::ReadAll(dir_ / "err.txt")};
  }
};

TEST_F(CliRunTest, UsageAndInputErrors) {
  Result r = Run("run replay --out " + (dir_ / "x").string() + " --teach " + (dir_ / "t").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("give exactly one source"), std::string::npos) << r.err;
  r = Run("run teach --sim lab --robot udp --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = Run("run teach --sim lab --frame-timeout 0 --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--frame-timeout"), std::string::npos) << r.err;
  r = Run("run replay --sim lab --teach " + (dir_ / "missing").string() + " --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("otsv: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  r = Run("run replay --images " + (dir_ / "none").string() + " --teach x --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  // A bad UDP address is a bad option: a usage error, before any source is opened.
  r = Run("run teach --logged " + dir_.string() + " --udp-listen nowhere --robot udp --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--udp-listen: 'nowhere' is not IPV4:PORT"), std::string::npos) << r.err;
}

// The ROS source and robot: a build without the node says how to get it (a usage error);
// a build with it and no master names the master's URI (an input error) and writes nothing.
TEST_F(CliRunTest, RosNeedsTheRosBuildAndAMaster) {
  const fs::path out = dir_ / "ros_run";
  const Result r = Run("run doors --ros-image /camera/image_raw --robot ros --out " + out.string() +
                       " --ros-node otsv_cli_test");
#ifdef OTSV_WITH_ROS_BUILD
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no ROS master answers at http://127.0.0.1:9"), std::string::npos) << r.err;
#else
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("-DOTSV_WITH_ROS=ON"), std::string::npos) << r.err;
#endif
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliRunTest, ShortTeachAndReplayInTheSimulator) {
  const fs::path teach = dir_ / "teach", replay = dir_ / "replay";
  Result r = Run("run teach --sim lab --lockstep --frames 60 --out " + teach.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("teach.db: 2 segments"), std::string::npos) << r.out;
  r = Run("run replay --sim lab --lockstep --frames 40 --teach " + teach.string() + " --out " + replay.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(replay / "stats.json");
  const nlohmann::json stats = nlohmann::json::parse(in);
  EXPECT_EQ(stats["frames"]["captured"].get<int>(), 40);
  EXPECT_EQ(stats["frames"]["dropped"].get<int>(), 0);
  EXPECT_EQ(stats["end_reason"].get<std::string>(), "source ended");
  EXPECT_TRUE(stats["latency_capture_to_command_ms"]["p99"].is_number());
  EXPECT_TRUE(fs::exists(replay / "decisions.csv"));
  EXPECT_TRUE(fs::exists(replay / "events.csv"));
  // A second run into the same folder is refused without --overwrite.
  r = Run("run replay --sim lab --lockstep --frames 5 --teach " + teach.string() + " --out " + replay.string());
  EXPECT_EQ(r.exit_code, 1) << r.err;
}

}  // namespace
}  // namespace otsv::runner
