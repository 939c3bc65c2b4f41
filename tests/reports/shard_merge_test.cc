// --shard K/N and `otsv eval merge`: the merged shards give the CSV files and metrics of one
// unsharded run, byte for byte, and --jobs 2 gives those of --jobs 1 (small runs).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "otsv/eval/csv_reader.h"
#include "otsv/eval/doors.h"
#include "otsv/eval/doors_corridor.h"
#include "otsv/eval/doors_open.h"
#include "otsv/eval/klt_bench.h"
#include "otsv/eval/output.h"
#include "otsv/eval/pathfollow.h"
#include "otsv/eval/person.h"
#include "otsv/eval/shard.h"
#include "otsv/sim/door_db.h"
#include "otsv/sim/person_sequence.h"
#include "test_util.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;

void ExpectSameFiles(const fs::path& a, const fs::path& b, std::initializer_list<const char*> files) {
  for (const char* f : files) {
    const std::string ta = ReadAll(a / f), tb = ReadAll(b / f);
    EXPECT_FALSE(ta.empty()) << a / f;
    EXPECT_EQ(ta, tb) << f << " differs between " << a << " and " << b;
  }
  EXPECT_EQ(ReadSummary(a / "summary.json").metrics, ReadSummary(b / "summary.json").metrics)
      << "metrics differ between " << a << " and " << b;
}

TEST(ShardTest, ParsesKOverNAndSplitsTheWork) {
  const Shard s = ParseShard("2/3");
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(s.ToString(), "2/3");
  EXPECT_EQ(s.BlockBegin(10), 3u);
  EXPECT_EQ(s.BlockEnd(10), 6u);
  EXPECT_TRUE(s.OwnsRoundRobin(4));
  EXPECT_FALSE(s.OwnsRoundRobin(5));
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "1/2x", ""}) {
    EXPECT_THROW(ParseShard(bad), InputError) << bad;
  }
  // Every item in exactly one shard, for both splits.
  for (std::size_t n : {1u, 5u, 7u}) {
    std::vector<int> owners(n, 0);
    for (int k = 0; k < 3; ++k) {
      const Shard sh{k, 3};
      for (std::size_t i = sh.BlockBegin(n); i < sh.BlockEnd(n); ++i) ++owners[i];
    }
    for (int c : owners) EXPECT_EQ(c, 1);
  }
}

class ShardMergeTest : public testing::TempDirTest {};

TEST_F(ShardMergeTest, KltBenchShardsMergeToOneRun) {
  KltBenchOptions o;
  o.use_data = false;  // the built-in synthetic images
  o.warps_per_image = 1;
  o.timing_frames = 2;
  const KltBenchResult one = RunKltBench(o);
  WriteKltBench(one, dir_ / "one");
  o.jobs = 2;
  WriteKltBench(RunKltBench(o), dir_ / "jobs2");
  ExpectSameFiles(dir_ / "one", dir_ / "jobs2", {"conditions.csv", "images.csv"});
  o.jobs = 1;
  std::vector<fs::path> shards;
  for (int k : {2, 0, 1}) {  // any order
    o.shard = {k, 3};
    WriteKltBench(RunKltBench(o), dir_ / ("shard" + std::to_string(k)));
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
  }
  EXPECT_NE(MergeShards(shards, dir_ / "merged").find("bench klt"), std::string::npos);
  ExpectSameFiles(dir_ / "one", dir_ / "merged", {"conditions.csv", "images.csv"});
  EXPECT_FALSE(fs::exists(dir_ / "merged" / "shard_tallies.json"));
  EXPECT_FALSE(ReadSummary(dir_ / "merged" / "summary.json").config.contains("shard"));
  EXPECT_EQ(ReadSummary(dir_ / "merged" / "summary.json").config.value("machine", ""), MachineDescription());

  // Shards run on other machines merge; the merged summary names each machine once, in shard
  // order (its timing is theirs). shards[1] is shard 1/3.
  Summary elsewhere = ReadSummary(shards[1] / "summary.json");
  elsewhere.config["machine"] = "a cluster node";
  WriteSummary(shards[1], elsewhere);
  MergeShards(shards, dir_ / "merged2");
  EXPECT_EQ(ReadSummary(dir_ / "merged2" / "summary.json").config.value("machine", ""),
            "a cluster node; " + MachineDescription());
  ExpectSameFiles(dir_ / "one", dir_ / "merged2", {"conditions.csv", "images.csv"});

  // A missing shard, or one given twice, is an error naming the folder.
  const std::string missing = testing::InputErrorOf([&] { MergeShards({shards[0], shards[1]}, dir_ / "bad"); });
  EXPECT_NE(missing.find("2 folders given"), std::string::npos) << missing;
  const std::string twice =
      testing::InputErrorOf([&] { MergeShards({shards[0], shards[1], shards[1]}, dir_ / "bad"); });
  EXPECT_NE(twice.find("given twice"), std::string::npos) << twice;
  // A shard of a different run (other options) does not merge.
  o.shard = {0, 3};
  o.seed = 7;
  WriteKltBench(RunKltBench(o), dir_ / "other");
  const std::string other =
      testing::InputErrorOf([&] { MergeShards({shards[0], shards[2], dir_ / "other"}, dir_ / "bad"); });
  EXPECT_NE(other.find("config differs"), std::string::npos) << other;
}

// Both identities in three runs (each run renders the teach run, the slow part): one run of
// two trials on two threads, and two shards of one trial each on one thread. The merged
// shards equal the two-thread run, so one thread and two give the same results, and the
// shards one run's.
TEST_F(ShardMergeTest, PathfollowShardsAndJobsGiveOneRunsResults) {
  PathfollowSimOptions o;
  o.scenario = "lab";
  o.trials = 2;
  o.variants = {pathfollow::Variant::kCombination};
  o.width_px = 160;  // small frames keep this test fast
  o.height_px = 120;
  o.jobs = 2;
  RunPathfollowSim(o, dir_ / "jobs2");
  o.jobs = 1;
  for (int k : {0, 1}) {
    o.shard = {k, 2};
    RunPathfollowSim(o, dir_ / ("shard" + std::to_string(k)));
  }
  // Each shard replayed only its own trial.
  EXPECT_TRUE(fs::exists(dir_ / "shard0/replays/combination/trial_00/run.json"));
  EXPECT_FALSE(fs::exists(dir_ / "shard0/replays/combination/trial_01"));
  EXPECT_TRUE(fs::exists(dir_ / "shard1/replays/combination/trial_01/run.json"));
  EXPECT_NE(MergeShards({dir_ / "shard1", dir_ / "shard0"}, dir_ / "merged").find("pathfollow"), std::string::npos);
  ExpectSameFiles(dir_ / "jobs2", dir_ / "merged",
                  {"table_3_1.csv", "trials.csv", "error_vs_distance.csv", "paths.csv"});
  EXPECT_EQ(ReadSummary(dir_ / "merged" / "summary.json").config.value("merged_shards", 0), 2);
}

TEST_F(ShardMergeTest, PersonSimShardsAndJobsGiveOneRunsResults) {
  PersonSimOptions o;
  o.trials = 3;
  o.duration_s = 2.0;
  o.width_px = 160;
  o.height_px = 120;
  o.log_every = 1;
  o.jobs = 2;
  RunPersonSimEval(o, dir_ / "jobs2");
  o.jobs = 1;
  std::vector<fs::path> shards;
  for (int k : {1, 0}) {
    o.shard = {k, 2};
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    RunPersonSimEval(o, shards.back());
  }
  EXPECT_TRUE(fs::exists(dir_ / "shard0/trial_02.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "shard0/trial_01.csv"));
  EXPECT_NE(MergeShards(shards, dir_ / "merged").find("person"), std::string::npos);
  ExpectSameFiles(dir_ / "jobs2", dir_ / "merged", {"trials.csv", "trial_00.csv", "trial_01.csv", "trial_02.csv"});
  EXPECT_EQ(ReadSummary(dir_ / "merged" / "summary.json").metrics.value("trials", 0), 3);
}

// trackers.csv but its measured frame rate.
CsvData WithoutFps(const fs::path& file) {
  CsvData csv = ReadCsvFile(file);
  const auto fps = std::find(csv.header.begin(), csv.header.end(), "fps") - csv.header.begin();
  for (auto* row : {&csv.header}) row->erase(row->begin() + fps);
  for (auto& row : csv.rows) row.erase(row.begin() + fps);
  return csv;
}

// The trackers of eval person --seq as items: two threads, and three shards (one tracker
// each) merged in the wrong order, give the same boxes, scores and metrics.
TEST_F(ShardMergeTest, PersonSeqShardsAndJobsGiveOneRunsResults) {
  sim::PersonSequenceOptions so;
  so.frames = 12;
  so.width_px = 160;
  so.height_px = 120;
  sim::WritePersonSequence(so, dir_ / "seq");
  PersonSeqOptions o;
  o.baselines = {"camshift", "kcf"};
  o.bsfs_auto = false;
  o.jobs = 2;
  RunPersonSeqEval(dir_ / "seq", o, dir_ / "jobs2");
  o.jobs = 1;
  std::vector<fs::path> shards;
  for (int k : {2, 0, 1}) {
    o.shard = {k, 3};
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    RunPersonSeqEval(dir_ / "seq", o, shards.back());
    EXPECT_EQ(ReadCsvFile(shards.back() / "trackers.csv").rows.size(), 1u) << shards.back();
  }
  EXPECT_NE(MergeShards(shards, dir_ / "merged").find("person --seq"), std::string::npos);
  ExpectSameFiles(dir_ / "jobs2", dir_ / "merged", {"frames.csv"});
  const CsvData a = WithoutFps(dir_ / "jobs2" / "trackers.csv"), b = WithoutFps(dir_ / "merged" / "trackers.csv");
  EXPECT_EQ(a.header, b.header);
  EXPECT_EQ(a.rows, b.rows);
  ASSERT_EQ(b.rows.size(), 3u);
  EXPECT_EQ(b.rows[0][1], "bsfs");
  EXPECT_EQ(b.rows[2][1], "kcf");
  const Summary merged = ReadSummary(dir_ / "merged" / "summary.json");
  for (const char* t : {"fps_bsfs", "fps_bsfs_160x120", "fps_camshift", "fps_kcf"}) {
    EXPECT_TRUE(merged.timing.contains(t)) << t;
  }
  // The same tracker from two shards is an error naming the file.
  fs::copy(shards[1], dir_ / "again", fs::copy_options::recursive);
  Summary again = ReadSummary(dir_ / "again" / "summary.json");
  again.config["shard"] = "2/3";
  WriteSummary(dir_ / "again", again);
  const std::string twice = testing::InputErrorOf([&] { MergeShards({shards[0], shards[1], dir_ / "again"}, dir_ / "bad"); });
  EXPECT_NE(twice.find("trackers.csv"), std::string::npos) << twice;
}

// eval doors --open on 6 images: one run, two threads, and three shards merged in the wrong
// order give the same doors, ROC and metrics.
TEST_F(ShardMergeTest, OpenDoorShardsAndJobsGiveOneRunsResults) {
  OpenDoorEvalOptions o;
  o.images = 6;
  RunOpenDoorEval(o, dir_ / "one");
  o.jobs = 2;
  RunOpenDoorEval(o, dir_ / "jobs2");
  o.jobs = 1;
  std::vector<fs::path> shards;
  for (int k : {2, 0, 1}) {
    o.shard = {k, 3};
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    RunOpenDoorEval(o, shards.back());
  }
  EXPECT_NE(MergeShards(shards, dir_ / "merged").find("doors --open"), std::string::npos);
  ExpectSameFiles(dir_ / "one", dir_ / "jobs2", {"open_doors.csv", "open_roc.csv"});
  ExpectSameFiles(dir_ / "one", dir_ / "merged", {"open_doors.csv", "open_roc.csv"});
  EXPECT_GE(ReadSummary(dir_ / "merged" / "summary.json").metrics.value("doors_tested", 0), 6);
}

TEST_F(ShardMergeTest, DoorCorridorShardsAndJobsGiveOneRunsResults) {
  DoorCorridorOptions o;
  o.trials = 3;
  o.start_along_m = 2.1;
  o.max_distance_m = 0.3;
  o.jobs = 2;
  const DoorCorridorResult one = RunDoorCorridorEval(o, dir_ / "jobs2");
  o.jobs = 1;
  std::vector<fs::path> shards;
  for (int k : {0, 1}) {
    o.shard = {k, 2};
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    RunDoorCorridorEval(o, shards.back());
  }
  EXPECT_NE(MergeShards(shards, dir_ / "merged").find("doors --sim"), std::string::npos);
  ExpectSameFiles(dir_ / "jobs2", dir_ / "merged", {"trials.csv"});
  EXPECT_EQ(ReadAll(dir_ / "jobs2" / "tracks.csv"), ReadAll(dir_ / "merged" / "tracks.csv"));
  EXPECT_EQ(one.summary.metrics.at("trials").get<int>(), 3);
}

// eval doors --db: images in parallel and in three blocks give one run's files, including
// Fig. 5.14's mean over images that fall in different shards and the example images.
TEST_F(ShardMergeTest, DoorShardsAndJobsGiveOneRunsResults) {
  sim::DoorDbOptions db;
  db.n = 9;
  db.seed = 3;
  sim::WriteDoorDb(db, dir_ / "db");
  DoorEvalOptions o;
  o.db = dir_ / "db";
  o.split = "all";
  o.methods = {"adaboost", "ddmcmc_90"};
  o.calibration = "both";
  o.ablation = true;
  o.convergence = true;
  o.convergence_images = 5;
  o.convergence_iterations = 40;
  o.detector.mcmc.max_iterations = 300;
  const DoorEvalResult one = RunDoorEval(o, dir_ / "jobs1");
  o.jobs = 2;
  RunDoorEval(o, dir_ / "jobs2");
  o.jobs = 1;
  std::vector<fs::path> shards;
  for (int k : {2, 0, 1}) {
    o.shard = {k, 3};
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    const DoorEvalResult part = RunDoorEval(o, shards.back());
    EXPECT_EQ(part.methods[0].images, 3);  // its block only
  }
  EXPECT_NE(MergeShards(shards, dir_ / "merged").find("eval doors"), std::string::npos);
  const auto files = {"detections_adaboost.csv", "detections_ddmcmc_90.csv", "detections_ddmcmc_uncalibrated.csv",
                      "roc_adaboost.csv", "roc_ddmcmc_90.csv", "roc_ddmcmc_uncalibrated.csv", "candidates_roc.csv",
                      "table_5_1.csv", "ablation.csv", "ablation_roc.csv", "convergence.csv", "examples.csv"};
  ExpectSameFiles(dir_ / "jobs1", dir_ / "jobs2", files);
  ExpectSameFiles(dir_ / "jobs1", dir_ / "merged", files);
  // The same example images, drawn.
  const CsvData examples = ReadCsvFile(dir_ / "jobs1" / "examples.csv");
  ASSERT_FALSE(examples.rows.empty());
  for (const auto& row : examples.rows) {
    EXPECT_EQ(ReadAll(dir_ / "jobs1" / row[0]), ReadAll(dir_ / "merged" / row[0])) << row[0];
  }
  // Nine images with doors and five convergence images: the mean is over all five.
  EXPECT_EQ(ReadSummary(dir_ / "merged" / "summary.json").metrics.value("convergence_images", 0), 5);
  EXPECT_EQ(one.methods[0].images, 9);

  // A shard missing from the merge, and a folder that is not a shard.
  EXPECT_THROW(MergeShards({shards[0], shards[1]}, dir_ / "bad"), InputError);
  EXPECT_THROW(MergeShards({dir_ / "jobs1"}, dir_ / "bad"), InputError);
}

}  // namespace
}  // namespace otsv::eval
