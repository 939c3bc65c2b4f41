#include "otsv/eval/person.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "otsv/eval/csv_reader.h"
#include "otsv/eval/shard.h"
#include "otsv/image/image_io.h"
#include "otsv/sim/person_sequence.h"
#include "test_util.h"

namespace otsv::eval {
namespace {

using ::testing::HasSubstr;

class PersonEvalTest : public testing::TempDirTest {
 protected:
  std::filesystem::path Sequence(int frames) {
    sim::PersonSequenceOptions o;
    o.frames = frames;
    o.width_px = 160;
    o.height_px = 120;
    const std::filesystem::path dir = dir_ / "seq";
    sim::WritePersonSequence(o, dir);
    return dir;
  }
  static PersonSeqOptions Fast() {
    PersonSeqOptions o;
    o.baselines = {"camshift", "kcf"};
    o.bsfs_auto = false;
    return o;
  }
};

TEST_F(PersonEvalTest, SequenceEvalWritesScoresForEveryTracker) {
  const auto seq = Sequence(12);
  const PersonEvalResult r = RunPersonSeqEval(seq, Fast(), dir_ / "out");
  for (const char* t : {"bsfs", "camshift", "kcf"}) {
    ASSERT_TRUE(r.summary.metrics.contains(std::string("precision_20px_") + t)) << t;
    EXPECT_GE(r.summary.metrics[std::string("success_auc_") + t].get<double>(), 0.0);
  }
  // BSFS from the first box follows the person over these few frames.
  EXPECT_GE(r.summary.metrics["precision_50px_bsfs"].get<double>(), 0.9);
  EXPECT_TRUE(r.summary.timing.contains("fps_bsfs_160x120"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "out" / "trackers.csv"));
}

TEST_F(PersonEvalTest, GroundTruthShorterThanFramesNamesFileAndFrame) {
  const auto seq = Sequence(4);
  // Drop person.csv's last line.
  std::string text = testing::ReadAll(seq / "person.csv");
  text.erase(text.rfind('\n', text.size() - 2) + 1);
  testing::WriteText(seq / "person.csv", text);
  const std::string e = testing::InputErrorOf([&] { RunPersonSeqEval(seq, Fast(), dir_ / "out"); });
  EXPECT_THAT(e, HasSubstr("person.csv"));
  EXPECT_THAT(e, HasSubstr("frame 3"));
}

TEST_F(PersonEvalTest, MissingRightFrameNamesTheFile) {
  const auto seq = Sequence(4);
  std::filesystem::remove(seq / "frames" / "right" / "000002.png");
  EXPECT_THAT(testing::InputErrorOf([&] { RunPersonSeqEval(seq, Fast(), dir_ / "out"); }),
              HasSubstr("right/000002.png"));
}

TEST_F(PersonEvalTest, RightFrameOfAnotherSizeNamesTheFile) {
  const auto seq = Sequence(3);
  const cv::Mat small(100, 140, CV_8UC3, cv::Scalar(50, 60, 70));
  image::WriteImage(seq / "frames" / "right" / "000001.png", small);
  EXPECT_THAT(testing::InputErrorOf([&] { RunPersonSeqEval(seq, Fast(), dir_ / "out"); }),
              HasSubstr("right/000001.png"));
}

// The README of the data root: STRUCK on Couple, precision at 20 px 0.736, AUC 0.532;
// MEEM 1.000 / 0.595; MUSTer 0.843 / 0.619. The metric code must reproduce them.
TEST_F(PersonEvalTest, StoredOtbResultsReproduceTheReadmeFigures) {
  const auto root = testing::FindDataRoot();
  if (!root || !std::filesystem::exists(*root / "person" / "otb" / "Couple")) {
    GTEST_SKIP() << "no data root with person/otb (set OTSV_DATA or ../shared/data)";
  }
  PersonOtbOptions o;
  o.baselines = {};
  const PersonEvalResult r = RunPersonOtbEval(*root / "person" / "otb", o, dir_ / "otb");
  const nlohmann::json& c = r.summary.metrics["Couple"];
  EXPECT_NEAR(c["precision_20px_struck"].get<double>(), 0.736, 0.0005);
  EXPECT_NEAR(c["success_auc_struck"].get<double>(), 0.532, 0.0005);
  EXPECT_NEAR(c["precision_20px_meem"].get<double>(), 1.000, 0.0005);
  EXPECT_NEAR(c["success_auc_meem"].get<double>(), 0.595, 0.0005);
  EXPECT_NEAR(c["precision_20px_muster"].get<double>(), 0.843, 0.0005);
  EXPECT_NEAR(c["success_auc_muster"].get<double>(), 0.619, 0.0005);
  EXPECT_TRUE(c.contains("precision_20px_bsfs_mono"));

  // Both sequences at once: the same boxes and scores (the measured frame rates are timing).
  o.jobs = 2;
  const PersonEvalResult r2 = RunPersonOtbEval(*root / "person" / "otb", o, dir_ / "otb2");
  EXPECT_EQ(r2.summary.metrics, r.summary.metrics);
  EXPECT_EQ(testing::ReadAll(dir_ / "otb2" / "frames.csv"), testing::ReadAll(dir_ / "otb" / "frames.csv"));

  // In three shards (the trackers on the sequences, round-robin), merged in the wrong order.
  o.jobs = 1;
  std::vector<std::filesystem::path> shards;
  for (int k : {1, 2, 0}) {
    o.shard = {k, 3};
    shards.push_back(dir_ / ("shard" + std::to_string(k)));
    RunPersonOtbEval(*root / "person" / "otb", o, shards.back());
  }
  MergeShards(shards, dir_ / "merged");
  EXPECT_EQ(ReadSummary(dir_ / "merged" / "summary.json").metrics, r.summary.metrics);
  EXPECT_EQ(testing::ReadAll(dir_ / "merged" / "frames.csv"), testing::ReadAll(dir_ / "otb" / "frames.csv"));
  EXPECT_GT(ReadSummary(dir_ / "merged" / "summary.json").timing.value("fps_bsfs_mono", 0.0), 0.0);
}

// Sec. 4.5's one failure, in the closed loop of `eval person --sim` (trial 1: a white,
// untextured shirt, 0.8 m/s): the person stands facing the robot, turns round and walks
// away from the stopped robot. The untextured back has features only at its sides and on
// the head; with re-acquisition's gap scaled by the disparity BSFS finds them again and
// follows (the first 12 s); with the segmentation's fixed 18 px gap it does not, and the
// person is too far after 6.5 s (the README's table before this change). Run without the
// rig's disparity offset (BsfsOptions::estimate_disparity_offset, since 2026-12-24): with
// it the robot's speed differs from the start and neither variant loses the person in
// these 12 s.
TEST_F(PersonEvalTest, ThePersonWalkingAwayFromTheStoppedRobotIsFoundAgain) {
  PersonSimOptions o;
  o.trials = 2;
  o.shard = {1, 2};  // trial 1 only (0-based index 1 of 2)
  o.duration_s = 12.0;
  o.bsfs.estimate_disparity_offset = false;
  const PersonEvalResult scaled = RunPersonSimEval(o, dir_ / "scaled");
  o.bsfs.reacquire_gap_per_disparity = 0.0;
  const PersonEvalResult fixed = RunPersonSimEval(o, dir_ / "fixed");
  const auto& a = scaled.summary.metrics.at("per_trial").at(0);
  const auto& b = fixed.summary.metrics.at("per_trial").at(0);
  ASSERT_EQ(a.at("trial").get<int>(), 1);
  EXPECT_EQ(scaled.summary.metrics.at("trials_succeeded").get<int>(), 1) << a.dump();
  EXPECT_EQ(fixed.summary.metrics.at("trials_succeeded").get<int>(), 0) << b.dump();
  EXPECT_LT(b.at("time_followed_s").get<double>(), 8.0) << b.dump();
}

// Another walker passing (trial 2: a yellow, untextured shirt at 0.5 m/s; at 66 s a
// walker in a checked shirt passes beside and then in front of the person at about the
// person's depth). With disparity and motion alone the walker's features take the track
// over and the robot follows the walker (68 s followed); with the shirt's colour
// (BsfsOptions::colour_check, the default) the track is ended, the person is looked for
// where the colour last agreed and found again beside the walker.
TEST_F(PersonEvalTest, AWalkerPassingInFrontDoesNotTakeTheTrackOver) {
  PersonSimOptions o;
  o.trials = 3;
  o.shard = {2, 3};  // trial 2 only
  o.duration_s = 80.0;
  ASSERT_TRUE(o.bsfs.colour_check);
  const PersonEvalResult colour = RunPersonSimEval(o, dir_ / "colour");
  o.bsfs.colour_check = false;
  const PersonEvalResult plain = RunPersonSimEval(o, dir_ / "plain");
  const auto& a = colour.summary.metrics.at("per_trial").at(0);
  const auto& b = plain.summary.metrics.at("per_trial").at(0);
  ASSERT_EQ(a.at("trial").get<int>(), 2);
  EXPECT_EQ(colour.summary.metrics.at("trials_succeeded").get<int>(), 1) << a.dump();
  EXPECT_EQ(plain.summary.metrics.at("trials_succeeded").get<int>(), 0) << b.dump();
  EXPECT_LT(b.at("time_followed_s").get<double>(), 70.0) << b.dump();
}

// A nearer walker occluding the person (trial 0: a white shirt at 0.5 m/s; at 165 s a walker,
// also in white, passes between robot and person, disparity 15-17 against the person's 10).
// The re-acquisition's disparity gate opens with the time since the loss
// (BsfsOptions::reacquire_gate_start_fraction, the default): the person is found again
// once the walker has passed. Opened fully at once (the old rule), the walker's features
// re-acquire the track a few frames after the loss and the robot turns after the walker.
TEST_F(PersonEvalTest, AWalkerWhoOccludesThePersonIsNotReacquiredInstead) {
  PersonSimOptions o;
  o.trials = 1;
  o.duration_s = 170.0;
  // The walkers of this trial pass as scripted (through the robot if it is in the way):
  // where they step round it, the crossing comes otherwise. And without the rig's
  // disparity offset (since 2026-12-24), with which the robot is elsewhere when the walker
  // crosses and the open gate keeps the person too.
  o.walkers_yield = false;
  o.bsfs.estimate_disparity_offset = false;
  const PersonEvalResult opening = RunPersonSimEval(o, dir_ / "opening");
  o.bsfs.reacquire_gate_start_fraction = o.bsfs.reacquire_gate_fraction;
  const PersonEvalResult open = RunPersonSimEval(o, dir_ / "open");
  const auto& a = opening.summary.metrics.at("per_trial").at(0);
  const auto& b = open.summary.metrics.at("per_trial").at(0);
  EXPECT_EQ(opening.summary.metrics.at("trials_succeeded").get<int>(), 1) << a.dump();
  EXPECT_EQ(open.summary.metrics.at("trials_succeeded").get<int>(), 0) << b.dump();
  EXPECT_GT(b.at("time_followed_s").get<double>(), 160.0) << b.dump();  // the same loss, not another
}

// The perfect follower (PersonSimOptions::Follower::kPerfect, --follower perfect): the
// robot driven from the ground truth, no vision in the loop. Trial 1's person walks the
// first lane at 0.8 m/s, faster than the P3-AT's 0.75 m/s: starting 1.75 m behind and
// keeping 2 m, the robot falls behind along the 24 m lane (3.58 m at its end) and still
// succeeds, so the robot's limits allow the 0.8 m/s trials (over 300 s, seed 1: 10 of 10,
// the README). The summary says who drove and has no BSFS frame rate.
TEST_F(PersonEvalTest, ThePerfectFollowerKeepsUpWithTheFastWalker) {
  PersonSimOptions o;
  o.trials = 2;
  o.shard = {1, 2};  // trial 1 only (0-based index 1 of 2)
  o.duration_s = 36.0;
  o.follower = PersonSimOptions::Follower::kPerfect;
  o.width_px = 160;  // no vision: the images only cost time
  o.height_px = 120;
  const PersonEvalResult r = RunPersonSimEval(o, dir_ / "perfect");
  const auto& t = r.summary.metrics.at("per_trial").at(0);
  ASSERT_EQ(t.at("trial").get<int>(), 1);
  EXPECT_DOUBLE_EQ(t.at("speed_mps").get<double>(), 0.8);
  EXPECT_EQ(r.summary.metrics.at("trials_succeeded").get<int>(), 1) << t.dump();
  EXPECT_EQ(r.summary.config.at("follower"), "perfect");
  EXPECT_FALSE(r.summary.timing.contains("fps_bsfs_160x120"));
  const CsvData log = ReadCsvFile(dir_ / "perfect" / "trial_01.csv");
  const auto column = std::find(log.header.begin(), log.header.end(), "distance_m") - log.header.begin();
  double farthest = 0;
  for (const auto& row : log.rows) farthest = std::max(farthest, std::stod(row[static_cast<std::size_t>(column)]));
  EXPECT_GT(farthest, 3.0);  // the walker is faster than the robot
  EXPECT_LT(farthest, 4.0);
  o.perfect_distance_m = 4.5;
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("--perfect-distance"));
  o.follower = PersonSimOptions::Follower::kBsfs;  // unused then
  EXPECT_TRUE(o.Check(&error)) << error;
}

}  // namespace
}  // namespace otsv::eval
