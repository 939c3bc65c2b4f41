// The GRIEF turn-direction eval: decisions on synthetic pairs of known shift, the files it
// writes, its errors, and a reduced run on the real GRIEF pairs.
#include "otsv/eval/pathfollow_grief.h"
#include "otsv/eval/shard.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <string>

#include "otsv/image/image_io.h"
#include "otsv/image/synthetic.h"
#include "test_util.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 1024, kHeight = 384, kMargin = 30;

// A textured scene wider than the image; view(shift) is the image in which every scene point
// appears `shift` px further right than in view(0): dx = x(view(shift)) - x(view(0)).
class SyntheticScene {
 public:
  SyntheticScene() : wide_(image::MakeSyntheticTexture({kWidth + 2 * kMargin, kHeight}, 7)) {}
  cv::Mat View(int shift_px) const {
    return wide_(cv::Rect(kMargin - shift_px, 0, kWidth, kHeight)).clone();
  }

 private:
  cv::Mat wide_;
};

GriefTurnOptions FastOptions() {
  GriefTurnOptions o;
  o.sift_features = 300;  // keeps the synthetic tests fast; the eval's default is 1000
  return o;
}

TEST(GriefDecisionTest, TurnsTowardTheOffsetAndHoldsStillAtZero) {
  const SyntheticScene scene;
  const cv::Mat milestone = scene.View(0);
  // The current view under a different exposure: the gain model of Sec. 3.2 absorbs it.
  cv::Mat shifted_right, shifted_left, same;
  scene.View(+30).convertTo(shifted_right, CV_8U, 0.7, 20);
  scene.View(-30).convertTo(shifted_left, CV_8U, 0.7, 20);
  milestone.convertTo(same, CV_8U, 0.7, 20);
  const GriefTurnOptions o = FastOptions();
  for (GriefMethod m : {GriefMethod::kShiftKlt, GriefMethod::kKlt, GriefMethod::kSiftFunnel,
                        GriefMethod::kHistogram}) {
    SCOPED_TRACE(std::string(ToString(m)));
    const GriefPairOutcome r = DecideGriefPair(milestone, shifted_right, m, o);
    EXPECT_EQ(r.decision, TurnDecision::kRight);  // dx = +30: the scene moved right
    EXPECT_GT(r.heading_right_rad, 0.0);
    EXPECT_GE(r.features_used, 3);
    EXPECT_NEAR(r.shift_estimate_px, 30.0, 3.0);
    const GriefPairOutcome l = DecideGriefPair(milestone, shifted_left, m, o);
    EXPECT_EQ(l.decision, TurnDecision::kLeft);
    EXPECT_LT(l.heading_right_rad, 0.0);
    EXPECT_NEAR(l.shift_estimate_px, -30.0, 3.0);
    const GriefPairOutcome z = DecideGriefPair(milestone, same, m, o);
    EXPECT_EQ(z.decision, TurnDecision::kNone);
    EXPECT_NEAR(z.shift_estimate_px, 0.0, 3.0);
  }
  // With 60 features at most (Sec. 3.4).
  EXPECT_LE(DecideGriefPair(milestone, shifted_right, GriefMethod::kKlt, o).features_used, 60);
}

TEST(GriefDecisionTest, GlobalShiftFindsLargeOffsets) {
  // Beyond the reach of plain KLT: 120 px (60 working px at width 512).
  const cv::Mat wide = image::MakeSyntheticTexture({kWidth + 240, kHeight}, 11);
  const cv::Mat milestone = wide(cv::Rect(120, 0, kWidth, kHeight)).clone();
  const cv::Mat current = wide(cv::Rect(0, 0, kWidth, kHeight)).clone();  // dx = +120
  const GriefTurnOptions o = FastOptions();
  const GlobalShift s = EstimateGlobalShift(milestone, current, o);
  EXPECT_NEAR(s.dx_px, 120.0, 1.0);
  EXPECT_NEAR(s.dy_px, 0.0, 1.0);
  const GriefPairOutcome r = DecideGriefPair(milestone, current, GriefMethod::kShiftKlt, o);
  EXPECT_EQ(r.decision, TurnDecision::kRight);
  EXPECT_NEAR(r.shift_estimate_px, 120.0, 3.0);
}

TEST(GriefDecisionTest, BadInputIsAnError) {
  const SyntheticScene scene;
  const cv::Mat a = scene.View(0);
  const cv::Mat small = a(cv::Rect(0, 0, 500, 300)).clone();
  const GriefTurnOptions o = FastOptions();
  EXPECT_NE(testing::InputErrorOf([&] { DecideGriefPair(a, small, GriefMethod::kKlt, o); })
                .find("differs"),
            std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { DecideGriefPair(a, cv::Mat(), GriefMethod::kKlt, o); })
                .find("empty"),
            std::string::npos);
  EXPECT_NE(testing::InputErrorOf([] { ParseGriefMethods("klt,foo"); }).find("foo"),
            std::string::npos);
  EXPECT_NE(testing::InputErrorOf([] { ParseGriefMethods("klt,klt"); }).find("twice"),
            std::string::npos);
  EXPECT_EQ(ParseGriefMethods("histogram,shift_klt"),
            (std::vector<GriefMethod>{GriefMethod::kHistogram, GriefMethod::kShiftKlt}));
  GriefTurnOptions bad = o;
  bad.jobs = 0;
  std::string error;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("--jobs"), std::string::npos);
  EXPECT_THROW(DecideGriefPair(a, a, GriefMethod::kKlt, bad), std::invalid_argument);
}

class GriefEvalTest : public testing::TempDirTest {
 protected:
  // A pairs.csv set of three synthetic places: dx +30, -30 and 0.
  fs::path WriteSyntheticSet() {
    const SyntheticScene scene;
    const fs::path set = dir_ / "grief_synthetic";
    fs::create_directories(set / "a");
    fs::create_directories(set / "b");
    std::string csv = "place,summer_image,winter_image,dx_px,dy_px\n";
    const int shifts[] = {30, -30, 0};
    for (int i = 0; i < 3; ++i) {
      image::WriteImage(set / "a" / (std::to_string(i) + ".png"), scene.View(0));
      image::WriteImage(set / "b" / (std::to_string(i) + ".png"), scene.View(shifts[i]));
      csv += std::to_string(i) + ",a/" + std::to_string(i) + ".png,b/" + std::to_string(i) +
             ".png," + std::to_string(shifts[i]) + ",0\n";
    }
    Write("grief_synthetic/pairs.csv", csv);
    return set;
  }

  // grief_pairs.csv without its timing column, for comparing runs.
  static std::string WithoutTiming(const std::string& csv) {
    std::istringstream in(csv);
    std::string line, out;
    while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
  }
};

TEST_F(GriefEvalTest, WritesTablesAndSummaryAndJobsDoNotChangeResults) {
  GriefTurnOptions o = FastOptions();
  o.grief_path = dir_;  // a data root: the set is found in a sub-folder
  WriteSyntheticSet();
  const GriefTurnResult r1 = RunGriefTurnEval(o, dir_ / "out1");
  for (const char* f : {"grief_pairs.csv", "grief_sets.csv", "summary.json"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out1" / f)) << f;
  }
  EXPECT_EQ(r1.pairs.num_rows(), 3u * 4u);        // 3 pairs x 4 methods
  EXPECT_EQ(r1.sets.num_rows(), (1u + 1u) * 4u);  // the set and "all", per method
  const auto& m = r1.summary.metrics;
  EXPECT_EQ(m["default_method"], "shift_klt");
  EXPECT_EQ(m["pairs"], 3);
  EXPECT_EQ(m["turn_pairs"], 2);
  EXPECT_EQ(m["still_pairs"], 1);
  for (const char* method : {"shift_klt", "klt", "sift_funnel", "histogram"}) {
    EXPECT_EQ(m[std::string("turn_direction_accuracy_") + method], 1.0) << method;
    EXPECT_EQ(m[std::string("dont_turn_share_") + method], 1.0) << method;
  }
  EXPECT_EQ(m["turn_direction_accuracy"], 1.0);
  const Summary read = ReadSummary(dir_ / "out1" / "summary.json");
  EXPECT_EQ(read.metrics["turn_direction_accuracy_histogram"], 1.0);

  o.jobs = 3;
  RunGriefTurnEval(o, dir_ / "out3");
  EXPECT_EQ(WithoutTiming(testing::ReadAll(dir_ / "out1" / "grief_pairs.csv")),
            WithoutTiming(testing::ReadAll(dir_ / "out3" / "grief_pairs.csv")));
}

TEST_F(GriefEvalTest, PathWithoutASetIsAnInputError) {
  GriefTurnOptions o = FastOptions();
  o.grief_path = dir_;
  EXPECT_NE(testing::InputErrorOf([&] { RunGriefTurnEval(o, dir_ / "out"); }).find("no GRIEF set"),
            std::string::npos);
  o.grief_path = dir_ / "missing";
  EXPECT_NE(testing::InputErrorOf([&] { RunGriefTurnEval(o, dir_ / "out"); }).find("not a folder"),
            std::string::npos);
}

// The first 6 pairs of each real GRIEF set (both layouts). Reference: on all 156 pairs
// shift_klt turns the right way on 0.928 of the pairs with |dx| >= 20 px, the histogram
// baseline on 0.640 (measured with the defaults; see the commit that added the eval).
TEST_F(GriefEvalTest, RealPairsGuidedKltBeatsHistogramVote) {
  OTSV_REQUIRE_DATA("pathfollow/grief_monthly_stromovka");
  if (!fs::exists(data_root / "pathfollow/grief_stromovka_summer_winter")) {
    GTEST_SKIP() << "data set 'pathfollow/grief_stromovka_summer_winter' not found; skipping";
  }
  GriefTurnOptions o;
  o.grief_path = data_root;
  o.methods = {GriefMethod::kShiftKlt, GriefMethod::kHistogram};
  o.max_pairs_per_set = 6;
  o.jobs = 2;
  const GriefTurnResult r = RunGriefTurnEval(o, dir_ / "out");
  const auto& m = r.summary.metrics;
  ASSERT_EQ(r.summary.config["sets"].size(), 2u);
  EXPECT_EQ(m["pairs"], 12);
  EXPECT_GE(m["turn_pairs"].get<int>(), 8);
  const double ours = m["turn_direction_accuracy_shift_klt"].get<double>();
  const double hist = m["turn_direction_accuracy_histogram"].get<double>();
  EXPECT_GE(ours, 0.8);
  EXPECT_GT(ours, hist);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));

  // The same pairs in three shards (blocks of 4), merged: one run's tables and metrics.
  o.jobs = 1;
  std::vector<fs::path> shards;
  for (int k : {0, 1, 2}) {
    o.shard = {k, 3};
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    EXPECT_EQ(RunGriefTurnEval(o, shards.back()).summary.metrics["pairs"], 4);
  }
  EXPECT_NE(MergeShards({shards[2], shards[0], shards[1]}, dir_ / "merged").find("grief"), std::string::npos);
  for (const char* f : {"grief_pairs.csv", "grief_sets.csv"}) {  // the last column: time, measured
    EXPECT_EQ(WithoutTiming(testing::ReadAll(dir_ / "merged" / f)), WithoutTiming(testing::ReadAll(dir_ / "out" / f)))
        << f;
  }
  EXPECT_EQ(ReadSummary(dir_ / "merged" / "summary.json").metrics, r.summary.metrics);
  EXPECT_THROW(MergeShards({shards[0], shards[2]}, dir_ / "bad"), InputError);
}

}  // namespace
}  // namespace otsv::eval
