#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

#include "otsv/eval/csv_reader.h"
#include "otsv/eval/output.h"
#include "otsv/eval/pathfollow.h"
#include "otsv/eval/shard.h"
#include "otsv/io/logged_run.h"
#include "test_util.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using PathfollowRunsTest = testing::TempDirTest;

// A run driving along y = 0 from x = 0 to the end point, with ground truth or only GNSS.
void WriteRun(const fs::path& dir, double end_x, double end_y, bool gnss_only) {
  io::RunInfo info;
  io::CameraInfo cam;
  cam.name = "front";
  cam.width_px = 16;
  cam.height_px = 16;
  cam.fx_px = cam.fy_px = 16;
  cam.cx_px = cam.cy_px = 7.5;
  info.cameras = {cam};
  info.geodetic_origin = io::GeodeticOrigin{34.68, -82.84, 200.0};
  io::LoggedRunWriter w = io::LoggedRunWriter::Create(dir, info);
  GeographicLib::LocalCartesian local(34.68, -82.84, 200.0);
  const cv::Mat image(16, 16, CV_8UC1, cv::Scalar(100));
  for (int k = 0; k <= 20; ++k) {
    io::FrameRecord r;
    r.t_ns = k * 100000000LL;
    const double x = end_x * k / 20.0, y = end_y * k / 20.0;
    r.odom = {x, y, 0.0};
    if (!gnss_only) r.gt = PoseRpy{x, y, 0, 0, 0, 0};
    io::GnssFix fix;
    local.Reverse(x, y, 0.0, fix.lat_deg, fix.lon_deg, fix.alt_m);
    r.gnss = fix;
    w.AppendFrame(r, {image});
  }
  w.Close();
}

// A teach run ending at (10, 0), three combination replays ending 0.2 m past it (one 0.1 m
// to each side) and one vision_only replay ending 1 m short.
void WriteRunsFolder(const fs::path& runs, bool gnss_only) {
  WriteRun(runs / "teach", 10.0, 0.0, gnss_only);
  WriteRun(runs / "replays" / "combination" / "trial_00", 10.2, 0.0, gnss_only);
  WriteRun(runs / "replays" / "combination" / "trial_01", 10.2, 0.1, gnss_only);
  WriteRun(runs / "replays" / "combination" / "trial_02", 10.2, -0.1, gnss_only);
  WriteRun(runs / "replays" / "vision_only" / "trial_00", 9.0, 0.0, gnss_only);
}

// Table 3.1's measures on known final positions: accuracy is the RMS distance to the taught
// end, repeatability the spread about the mean (Sec. 3.4.4).
TEST_F(PathfollowRunsTest, AccuracyAndRepeatabilityOfKnownFinalPositions) {
  for (bool gnss_only : {false, true}) {
    SCOPED_TRACE(gnss_only ? "GNSS" : "ground truth");
    const fs::path runs = dir_ / (gnss_only ? "gnss" : "gt");
    WriteRunsFolder(runs, gnss_only);
    // A decisions.csv whose last state is not "finished" marks a run as not completed.
    std::ofstream(runs / "replays" / "vision_only" / "trial_00" / "decisions.csv")
        << "t_s,segment,state\n0,0,following\n1,0,stopped\n";
    const PathfollowResult r = EvaluatePathfollowRuns(runs, dir_ / "out", "lab");
    const auto& c = r.summary.metrics["combination"];
    const double tol = gnss_only ? 0.01 : 1e-6;
    EXPECT_NEAR(c["accuracy_m"].get<double>(), std::sqrt((0.04 + 0.05 + 0.05) / 3), tol);
    EXPECT_NEAR(c["repeatability_m"].get<double>(), std::sqrt((0.0 + 0.01 + 0.01) / 3), tol);
    EXPECT_NEAR(c["max_error_m"].get<double>(), std::sqrt(0.05), tol);
    EXPECT_EQ(c["trials"].get<int>(), 3);
    EXPECT_EQ(c["trials_completed"].get<int>(), 3);
    EXPECT_NEAR(c["dissertation"]["accuracy_m"].get<double>(), 0.14, 1e-12);
    const auto& v = r.summary.metrics["vision_only"];
    EXPECT_NEAR(v["accuracy_m"].get<double>(), 1.0, tol);
    EXPECT_EQ(v["trials_completed"].get<int>(), 0);
    EXPECT_EQ(r.summary.config["positions_from"], gnss_only ? "gnss" : "ground truth");
    for (const char* f : {"table_3_1.csv", "trials.csv", "error_vs_distance.csv", "paths.csv", "summary.json"}) {
      EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
    }
  }
}

// Fig. 3.17b's measure: where the robot is along the taught path minus where the replay
// believed it was (decisions.csv's teach_frame).
TEST_F(PathfollowRunsTest, AlongPathErrorAgainstTheReplaysBelief) {
  const fs::path runs = dir_ / "along";
  WriteRun(runs / "teach", 10.0, 0.0, false);  // 0.5 m per frame
  const fs::path replay = runs / "replays" / "combination" / "trial_00";
  WriteRun(replay, 10.0, 0.0, false);
  {
    // The replay believes itself two teach frames (1 m) behind where it is.
    std::ofstream d(replay / "decisions.csv");
    d << "t_s,segment,state,teach_frame,reason\n";
    for (int k = 0; k <= 20; ++k) d << k * 0.1 << ",0," << (k < 20 ? "following" : "finished") << "," << k - 2 << ",\n";
  }
  EvaluatePathfollowRuns(runs, dir_ / "out", "lab");
  const CsvData csv = ReadCsvFile(dir_ / "out" / "error_vs_distance.csv");
  ASSERT_EQ(csv.header.back(), "along_error_m");
  ASSERT_EQ(csv.rows.size(), 21u);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    // A belief before the first teach frame counts as the first (frames 0 and 1).
    const double expected = k < 2 ? 0.5 * static_cast<double>(k) : 1.0;
    EXPECT_NEAR(std::stod(csv.rows[k].back()), expected, 1e-3) << "frame " << k;
  }
}

// Replay runs measured on two threads, and in three shards (contiguous blocks of the five
// runs, one with runs of both groups) merged in the wrong order: one run's files and metrics.
TEST_F(PathfollowRunsTest, ShardsAndJobsGiveOneRunsResults) {
  for (bool gnss_only : {false, true}) {
    SCOPED_TRACE(gnss_only ? "GNSS" : "ground truth");
    const fs::path runs = dir_ / (gnss_only ? "gnss" : "gt");
    WriteRunsFolder(runs, gnss_only);
    WriteRun(runs / "replays" / "vision_only" / "trial_01", 9.5, 0.3, gnss_only);
    PathfollowRunsOptions o;
    o.scenario = "lab";
    const fs::path out = dir_ / (gnss_only ? "out_gnss" : "out_gt");
    const PathfollowResult one = EvaluatePathfollowRuns(runs, out / "one", o);
    o.jobs = 2;
    EvaluatePathfollowRuns(runs, out / "jobs2", o);
    o.jobs = 1;
    std::vector<fs::path> shards;
    for (int k : {1, 2, 0}) {
      o.shard = {k, 3};
      shards.push_back(out / ("shard" + std::to_string(k)));
      EvaluatePathfollowRuns(runs, shards.back(), o);
    }
    EXPECT_NE(MergeShards(shards, out / "merged").find("--runs"), std::string::npos);
    for (const char* d : {"jobs2", "merged"}) {
      for (const char* f : {"table_3_1.csv", "trials.csv", "error_vs_distance.csv", "paths.csv"}) {
        EXPECT_EQ(testing::ReadAll(out / d / f), testing::ReadAll(out / "one" / f)) << d << "/" << f;
      }
      const Summary s = ReadSummary(out / d / "summary.json");
      EXPECT_EQ(s.metrics, ReadSummary(out / "one" / "summary.json").metrics) << d;
      EXPECT_EQ(s.config["positions_from"], gnss_only ? "gnss" : "ground truth") << d;
    }
    EXPECT_EQ(one.summary.metrics["vision_only"]["trials"].get<int>(), 2);
  }
}

TEST_F(PathfollowRunsTest, MissingTeachOrReplaysAreClearErrors) {
  EXPECT_NE(testing::InputErrorOf([&] { EvaluatePathfollowRuns(dir_, dir_ / "out"); }).find("no teach run"),
            std::string::npos);
  WriteRun(dir_ / "teach", 10.0, 0.0, false);
  EXPECT_NE(testing::InputErrorOf([&] { EvaluatePathfollowRuns(dir_, dir_ / "out"); }).find("no replay runs"),
            std::string::npos);
}

}  // namespace
}  // namespace otsv::eval
