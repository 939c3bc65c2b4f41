// Segment transitions in open loop (eval/pathfollow_corridor.h): on a drive replayed over
// its own frames, where the milestone frames are known exactly, and on the VPR-Bench
// corridor driven twice, against its frame-aligned ground truth.

#include "otsv/eval/pathfollow_corridor.h"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <iostream>

#include "otsv/eval/shard.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"
#include "test_util.h"

namespace otsv::eval {
namespace {

// 6 s of the lab teach drive at 30 Hz: 180 grey frames.
std::vector<cv::Mat> LabFrames() {
  const sim::Scenario scenario = sim::MakeScenario("lab", 3);
  sim::SessionOptions o;
  o.seed = 3;
  sim::SimSession session(scenario, o);
  sim::TeleopDriver driver(scenario.teleop);
  std::vector<cv::Mat> frames;
  sim::SimFrame frame = session.Step(0.0, 0.0);
  for (int i = 0; i < 180; ++i) {
    const Eigen::Vector2d cmd = driver.Command(frame.truth, o.robot);
    frame = session.Step(cmd.x(), cmd.y());
    cv::Mat grey;
    cv::cvtColor(frame.images[0], grey, cv::COLOR_BGR2GRAY);
    frames.push_back(grey);
  }
  return frames;
}

TEST(PathfollowCorridorTest, ReplayOverTheTeachFramesTransitionsAtTheMilestones) {
  const std::vector<cv::Mat> frames = LabFrames();
  pathfollow::TeachOptions teach;
  const io::TeachDatabase db = TeachFromFrames(frames, teach, 30.0, 0.5, "lab");
  ASSERT_GE(db.segments.size(), 5u);
  for (pathfollow::Variant variant : {pathfollow::Variant::kCombination, pathfollow::Variant::kVisionOnly}) {
    pathfollow::ReplayOptions r;
    r.variant = variant;
    const std::vector<int> entered = ReplayTransitions(db, frames, r, 30.0, 0.5);
    std::cout << ToString(variant) << " transition offsets (frames):";
    for (std::size_t k = 1; k < db.segments.size(); ++k) {
      std::cout << " " << entered[k] - static_cast<int>(db.segments[k - 1].last_frame);
    }
    std::cout << "\n";
    for (std::size_t k = 1; k < db.segments.size(); ++k) {
      const int milestone = static_cast<int>(db.segments[k - 1].last_frame);
      ASSERT_GE(entered[k], 0) << ToString(variant) << " never entered segment " << k;
      // delta peaks at the milestone and the 5-frame test needs three of its last five
      // changes to be falls: at most 3 frames late, never early (measured: 3 3 3 3 3 for
      // the combination, 1 3 3 3 1 vision only).
      EXPECT_GE(entered[k] - milestone, 0) << ToString(variant) << " segment " << k;
      EXPECT_LE(entered[k] - milestone, 3) << ToString(variant) << " segment " << k;
    }
  }
}

TEST(PathfollowCorridorTest, CorridorDrivenTwice) {
  OTSV_REQUIRE_DATA("pathfollow/vprbench_corridor");
  const std::filesystem::path out = testing::MakeTempDir("corridor_eval");
  CorridorTransitionOptions o;
  o.corridor_path = data_root;
  const CorridorTransitionResult r = RunCorridorTransitionEval(o, out);
  EXPECT_TRUE(std::filesystem::exists(out / "transitions.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  const auto& m = r.summary.metrics.at("combination_gate0.9");  // the default min_progress
  EXPECT_EQ(m["transitions_expected"].get<int>(), 10);
  EXPECT_EQ(m["transitions_found"].get<int>(), 10);
  // Measured 6 of 10 within the truth's +-2 frames (README; the others 3 to 5 frames early).
  EXPECT_GE(m["within_truth"].get<int>(), 5);
  EXPECT_LE(m["max_abs_offset_frames"].get<double>(), 6.0);

  // The four items (two variants, two gates) on two threads, and in three shards merged in
  // the wrong order: the same files and metrics.
  o.jobs = 2;
  RunCorridorTransitionEval(o, out / "jobs2");
  o.jobs = 1;
  std::vector<std::filesystem::path> shards;
  for (int k : {2, 0, 1}) {
    o.shard = {k, 3};
    shards.push_back(out / ("shard" + std::to_string(k)));
    RunCorridorTransitionEval(o, shards.back());
  }
  EXPECT_THAT(MergeShards(shards, out / "merged"), ::testing::HasSubstr("--corridor"));
  for (const char* f : {"transitions.csv", "decisions.csv"}) {
    EXPECT_EQ(testing::ReadAll(out / "jobs2" / f), testing::ReadAll(out / f)) << f;
    EXPECT_EQ(testing::ReadAll(out / "merged" / f), testing::ReadAll(out / f)) << f;
  }
  EXPECT_EQ(ReadSummary(out / "jobs2" / "summary.json").metrics, r.summary.metrics);
  EXPECT_EQ(ReadSummary(out / "merged" / "summary.json").metrics, r.summary.metrics);
  std::filesystem::remove_all(out);
}

TEST(PathfollowCorridorTest, MissingCorridorIsOneError) {
  CorridorTransitionOptions o;
  o.corridor_path = "/nonexistent";
  EXPECT_THAT(testing::InputErrorOf([&] { RunCorridorTransitionEval(o, testing::MakeTempDir("corridor_bad")); }),
              ::testing::HasSubstr("/nonexistent: no VPR-Bench corridor here"));
}

}  // namespace
}  // namespace otsv::eval
