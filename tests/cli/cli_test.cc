// Runs the built otsv binary and checks exit codes, messages and output files.

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace otsv {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::WriteText;

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int CountLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

class CliTest : public testing::TempDirTest {
 protected:

  // `args` is pasted into a shell command line; quote paths with Quote().
  RunResult Run(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = Quote(OTSV_BINARY) + " " + args + " >" + Quote(out.string()) +
                                " 2>" + Quote(err.string()) + " </dev/null";
    const int status = std::system(command.c_str());
    RunResult result;
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    result.out = ReadAll(out);
    result.err = ReadAll(err);
    fs::remove(out);
    fs::remove(err);
    return result;
  }

  // A result folder as an eval writes it.
  fs::path MakeResultFolder(const std::string& name, double survival) const {
    const fs::path folder = dir_ / name;
    fs::create_directories(folder);
    nlohmann::json summary = {
        {"metrics", {{"survival_ours_gain_0_6", survival}, {"median_epe_ours_px", 0.25}}},
        {"timing", {{"us_per_frame_ours", 812.5}}},
        {"config", {{"window_size", 7}, {"tracker", "ours"}}}};
    WriteText(folder / "summary.json", summary.dump(2));
    WriteText(folder / "conditions.csv",
              "condition,tracker,survival\n"
              "gain_0_6,ours,0.9\n"
              "\"gain,odd\",<b>opencv</b>,0.5\n");
    return folder;
  }

};

// Every subcommand, with --help: exit 0, usage on stdout, nothing on stderr. (Each run of
// the binary costs about half a second of library loading, so each checks several things.)
TEST_F(CliTest, HelpExitsZeroForEverySubcommand) {
  const std::vector<std::string> commands = {"",         "eval",      "run",    "sim",
                                             "sim list", "sim render", "sim sheet", "bench", "bench klt",
                                             "report",   "version", "eval merge", "regression",
                                             "run teach", "run replay"};
  for (const std::string& command : commands) {
    SCOPED_TRACE("otsv " + command + " --help");
    const RunResult r = Run(command + " --help");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Usage: otsv " + command), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
    if (command.empty()) {
      for (const char* name : {"eval", "run", "sim", "bench", "report", "version"}) {
        EXPECT_NE(r.out.find(std::string("\n  ") + name + " "), std::string::npos) << name;
      }
    } else if (command == "bench klt") {
      for (const char* flag : {"--out", "--data-root", "--synthetic", "--features", "--width",
                               "--height", "--window", "--levels", "--warps-per-image",
                               "--timing-frames", "--seed", "--quiet"}) {
        EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
      }
    } else if (command == "report") {  // --help wins over the missing required --in, --out
      EXPECT_NE(r.out.find("--in"), std::string::npos);
    }
  }
}

TEST_F(CliTest, UnknownFlagIsAUsageError) {
  const std::vector<std::string> commands = {
      "--bogus", "version --bogus", "bench klt --out " + Quote((dir_ / "o").string()) + " --bogus",
      "report --in x --out y --bogus"};
  for (const std::string& args : commands) {
    SCOPED_TRACE(args);
    const RunResult r = Run(args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("otsv: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  }
}

TEST_F(CliTest, UnknownSubcommandIsAUsageError) {
  EXPECT_EQ(Run("frobnicate").exit_code, 2);
  EXPECT_EQ(Run("bench frobnicate").exit_code, 2);
  EXPECT_EQ(Run("eval frobnicate").exit_code, 2);
}

TEST_F(CliTest, MissingRequiredOutIsAUsageError) {
  const RunResult r = Run("bench klt --synthetic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("otsv bench klt --help"), std::string::npos) << r.err;
  EXPECT_EQ(Run("report --in " + Quote(dir_.string())).exit_code, 2);
}

TEST_F(CliTest, BadValueIsAUsageError) {
  const fs::path out = dir_ / "o";
  const RunResult r = Run("bench klt --synthetic --out " + Quote(out.string()) + " --features abc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("abc"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));  // nothing ran
  EXPECT_EQ(Run("bench klt --out x --seed -1").exit_code, 2);
  // Parsed fine, rejected by KltBenchOptions::Check: still a usage error, and nothing ran.
  const RunResult check = Run("bench klt --synthetic --features 0 --out " + Quote(out.string()));
  EXPECT_EQ(check.exit_code, 2);
  EXPECT_NE(check.err.find("--features"), std::string::npos) << check.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(Run("report --in a --out b --max-csv-rows many").exit_code, 2);
}

TEST_F(CliTest, MissingSubcommandPrintsHelpAndExitsTwo) {
  const RunResult top = Run("");
  EXPECT_EQ(top.exit_code, 2);
  EXPECT_NE(top.err.find("Usage"), std::string::npos) << top.err;

  const RunResult bench = Run("bench");
  EXPECT_EQ(bench.exit_code, 2);
  EXPECT_NE(bench.err.find("klt"), std::string::npos) << bench.err;

  const RunResult sim = Run("sim");
  EXPECT_EQ(sim.exit_code, 2);
  EXPECT_NE(sim.err.find("needs a subcommand: list, render, sheet"), std::string::npos) << sim.err;

  const RunResult eval = Run("eval");
  EXPECT_EQ(eval.exit_code, 2);
  EXPECT_NE(eval.err.find("needs a subcommand: pathfollow"), std::string::npos) << eval.err;

  const RunResult run = Run("run");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("needs a subcommand: teach, replay"), std::string::npos) << run.err;
  EXPECT_EQ(run.out, "");
}

TEST_F(CliTest, SimListAndRender) {
  const RunResult list = Run("sim list");
  EXPECT_EQ(list.exit_code, 0) << list.err;
  EXPECT_EQ(list.out.rfind("lab ", 0), 0u) << list.out;
  EXPECT_NE(list.out.find("\ndoor_db  random single images of doors"), std::string::npos) << list.out;

  const fs::path out = dir_ / "run";
  const RunResult r = Run("sim render --scenario lab --frames 3 --quiet --out " + Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "run.json"));
  EXPECT_TRUE(fs::exists(out / "frames" / "front" / "000002.png"));
  const nlohmann::json summary = nlohmann::json::parse(ReadAll(out / "summary.json"));
  EXPECT_EQ(summary["metrics"]["frames"], 3);
  EXPECT_GT(summary["timing"]["fps_render_320x240"].get<double>(), 0.0);

  const RunResult again = Run("sim render --scenario lab --frames 3 --quiet --out " + Quote(out.string()));
  EXPECT_EQ(again.exit_code, 1);  // a run is there already: one message, nothing lost
  EXPECT_NE(again.err.find("otsv: error: "), std::string::npos) << again.err;
  EXPECT_TRUE(fs::exists(out / "frames" / "front" / "000002.png"));

  const RunResult unknown = Run("sim render --scenario moon --quiet --out " + Quote((dir_ / "m").string()));
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("unknown scenario 'moon'"), std::string::npos) << unknown.err;
  const RunResult bad = Run("sim render --camera fisheye --quiet --out " + Quote((dir_ / "b").string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

TEST_F(CliTest, VersionPrintsVersions) {
  const RunResult r = Run("version");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("otsv ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("OpenCV"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("CLI11"), std::string::npos) << r.out;

  const RunResult flag = Run("--version");
  EXPECT_EQ(flag.exit_code, 0);
  EXPECT_EQ(flag.out.rfind("otsv ", 0), 0u) << flag.out;
}

TEST_F(CliTest, ReportOnMissingFolderIsARuntimeError) {
  const fs::path out = dir_ / "report";
  const RunResult r = Run("report --in /nonexistent --out " + Quote(out.string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("otsv: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("/nonexistent"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliTest, ReportOnMalformedSummaryNamesTheFile) {
  const fs::path folder = dir_ / "bad";
  fs::create_directories(folder);
  WriteText(folder / "summary.json", R"({"metrics": {}, "config": {}})");
  const RunResult r =
      Run("report --in " + Quote(folder.string()) + " --out " + Quote((dir_ / "o").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find((folder / "summary.json").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("timing"), std::string::npos) << r.err;

  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  const RunResult missing =
      Run("report --in " + Quote(empty.string()) + " --out " + Quote((dir_ / "o").string()));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find((empty / "summary.json").string()), std::string::npos)
      << missing.err;
}

TEST_F(CliTest, ReportWritesIndexHtml) {
  const fs::path folder = MakeResultFolder("klt_run", 0.8125);
  const fs::path out = dir_ / "report";
  const RunResult r = Run("report --in " + Quote(folder.string()) + " --out " + Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "index.html"));
  const std::string html = ReadAll(out / "index.html");
  EXPECT_NE(html.find("klt_run"), std::string::npos);
  EXPECT_NE(html.find("survival_ours_gain_0_6"), std::string::npos);
  EXPECT_NE(html.find("0.8125"), std::string::npos);
  EXPECT_NE(html.find("us_per_frame_ours"), std::string::npos);
  EXPECT_NE(html.find("window_size"), std::string::npos);
  EXPECT_NE(html.find("conditions.csv"), std::string::npos);
  EXPECT_NE(html.find("gain,odd"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;opencv&lt;/b&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<b>opencv"), std::string::npos);
  // Offline: nothing fetched from anywhere.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_NE(r.out.find("index.html"), std::string::npos) << r.out;
}

TEST_F(CliTest, ReportOverSeveralFolders) {
  const fs::path a = MakeResultFolder("run_a", 0.5);
  const fs::path b = MakeResultFolder("run_b", 0.75);
  const fs::path out = dir_ / "report";
  const RunResult r = Run("report --in " + Quote(a.string()) + " " + Quote(b.string()) +
                          " --out " + Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = ReadAll(out / "index.html");
  EXPECT_NE(html.find("run_a"), std::string::npos);
  EXPECT_NE(html.find("run_b"), std::string::npos);
  EXPECT_NE(html.find("0.75"), std::string::npos);
  EXPECT_LT(html.find("run_a"), html.find("run_b"));  // in the order given
}

// End to end with tiny settings; the lead's regression test runs the full bench.
TEST_F(CliTest, BenchKltSyntheticWritesSummary) {
  const fs::path out = dir_ / "klt";
  const RunResult r = Run("bench klt --synthetic --timing-frames 5 --warps-per-image 1 --quiet "
                          "--out " + Quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(r.out.empty());  // the brief report
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(ReadAll(out / "summary.json"));
  for (const char* key : {"survival_ours_gain_0_6", "survival_opencv_gain_0_6",
                          "survival_ours_gain_1_0", "survival_opencv_gain_1_0",
                          "median_epe_ours_px", "median_epe_opencv_px"}) {
    EXPECT_TRUE(summary["metrics"].contains(key)) << key;
  }
  for (const char* key : {"us_per_frame_ours", "us_per_frame_opencv", "ratio_ours_over_opencv"}) {
    EXPECT_TRUE(summary["timing"].contains(key)) << key;
  }
  // The outcome on the built-in images, against the truth of the known warps: the gain/bias
  // model keeps the features at gain 0.6 where OpenCV's tracker loses them, and at gain 1.0
  // ours is not worse than OpenCV's.
  const auto& m = summary["metrics"];
  EXPECT_GE(m["survival_ours_gain_0_6"].get<double>(), 0.9);
  EXPECT_LT(m["survival_opencv_gain_0_6"].get<double>(), 0.5);
  EXPECT_GE(m["survival_ours_gain_1_0"].get<double>(),
            m["survival_opencv_gain_1_0"].get<double>() - 0.02);
  EXPECT_LT(m["median_epe_ours_px"].get<double>(), 0.5);
  // 19 brightness conditions x 5 trackers, plus the header.
  const std::string csv = ReadAll(out / "conditions.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 19 * 5);
  EXPECT_TRUE(fs::exists(out / "images.csv"));

  // And the report reads what the bench wrote.
  const RunResult report =
      Run("report --in " + Quote(out.string()) + " --out " + Quote((dir_ / "r").string()));
  EXPECT_EQ(report.exit_code, 0) << report.err;
  EXPECT_NE(ReadAll(dir_ / "r" / "index.html").find("survival_ours_gain_0_6"),
            std::string::npos);
}

TEST_F(CliTest, EvalPathfollowBadUsageAndMissingTeachRun) {
  const RunResult none = Run("eval pathfollow --out " + Quote((dir_ / "o").string()));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("exactly one of --sim SCENARIO, --runs DIR, --grief DIR and --corridor DIR"), std::string::npos) << none.err;
  const RunResult moon = Run("eval pathfollow --sim moon --out " + Quote((dir_ / "o").string()));
  EXPECT_EQ(moon.exit_code, 2);
  EXPECT_NE(moon.err.find("unknown scenario 'moon'"), std::string::npos) << moon.err;
  fs::create_directories(dir_ / "runs");
  const RunResult runs = Run("eval pathfollow --runs " + Quote((dir_ / "runs").string()) + " --out " +
                             Quote((dir_ / "o").string()));
  EXPECT_EQ(runs.exit_code, 1);
  EXPECT_NE(runs.err.find("no teach run"), std::string::npos) << runs.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "summary.json"));
}

}  // namespace
}  // namespace otsv
