#include "otsv/eval/doors.h"
#include "otsv/eval/door_dataset.h"
#include "otsv/eval/doors_corridor.h"
#include "otsv/eval/doors_open.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "otsv/doors/default_weights.h"
#include "otsv/image/image_io.h"
#include "otsv/sim/door_db.h"
#include "test_util.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using otsv::testing::InputErrorOf;

class EvalDoorsTest : public otsv::testing::TempDirTest {};

TEST_F(EvalDoorsTest, RunsEndToEndOnATinyGeneratedDatabase) {
  DoorEvalOptions o;
  o.sim_n = 10;
  o.split = "all";
  o.methods = {"adaboost", "ddmcmc_90"};
  o.ablation = true;
  o.convergence = true;
  o.convergence_images = 2;
  o.convergence_iterations = 100;
  o.detector.mcmc.max_iterations = 400;
  const DoorEvalResult r = RunDoorEval(o, dir_ / "out");
  for (const char* f : {"detections_adaboost.csv", "detections_ddmcmc_90.csv", "roc_adaboost.csv", "roc_ddmcmc_90.csv",
                        "candidates_roc.csv", "table_5_1.csv", "ablation.csv", "convergence.csv", "summary.json",
                        "db/db.json"}) {
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  }
  const Summary s = ReadSummary(dir_ / "out" / "summary.json");
  for (const char* m : {"adaboost", "ddmcmc_90"}) {
    ASSERT_TRUE(s.metrics.contains(m)) << m;
    for (const char* k : {"images", "gt_doors", "tp", "fp", "detection_rate", "fp_per_image", "eer"}) {
      EXPECT_TRUE(s.metrics[m].contains(k)) << m << "." << k;
    }
    EXPECT_EQ(s.metrics[m]["images"], 10);
    EXPECT_GE(s.metrics[m]["detection_rate"].get<double>(), 0.0);
    EXPECT_LE(s.metrics[m]["detection_rate"].get<double>(), 1.0);
  }
  EXPECT_TRUE(s.timing.contains("fps_ddmcmc_90_320x240"));
  for (const char* k : {"eer_K1", "eer_K8", "iters_to_90pct_mcmc", "iters_to_90pct_ddmcmc"}) {
    EXPECT_TRUE(s.metrics.contains(k)) << k;
  }
  // The tiny database has closed doors, and the detector finds some of them.
  EXPECT_GT(r.methods[1].gt_doors, 3);
  EXPECT_GT(r.methods[1].tp, 0);
  // Each detection line names its image and a match.
  std::ifstream in(dir_ / "out" / "detections_ddmcmc_90.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("image,x_l,x_r", 0), 0u);
}

// --confidence vote: the chains' detections scored by the stumps' vote, whose operating
// threshold is 0.5; the same chains, so the same number of detections before thresholds.
TEST_F(EvalDoorsTest, TheVoteConfidenceScoresTheSameDetectionsAtThreshold05) {
  DoorEvalOptions o;
  o.sim_n = 10;
  o.split = "all";
  o.methods = {"ddmcmc_90"};
  o.detector.mcmc.max_iterations = 400;
  const DoorEvalResult by_score = RunDoorEval(o, dir_ / "score");
  o.db = dir_ / "score" / "db";
  o.detector.confidence = doors::DoorConfidence::kVote;
  const DoorEvalResult by_vote = RunDoorEval(o, dir_ / "vote");
  const Summary s = ReadSummary(dir_ / "vote" / "summary.json");
  EXPECT_EQ(s.config["confidence"], "vote");
  EXPECT_DOUBLE_EQ(s.metrics["ddmcmc_90"]["operating_threshold"].get<double>(), 0.5);
  EXPECT_EQ(ReadSummary(dir_ / "score" / "summary.json").config["confidence"], "score");
  auto lines = [](const fs::path& csv) {
    std::ifstream in(csv);
    int n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  EXPECT_EQ(lines(dir_ / "vote" / "detections_ddmcmc_90.csv"), lines(dir_ / "score" / "detections_ddmcmc_90.csv"));
  EXPECT_GT(lines(dir_ / "vote" / "detections_ddmcmc_90.csv"), 1);
  EXPECT_EQ(by_vote.methods[0].gt_doors, by_score.methods[0].gt_doors);
}

TEST_F(EvalDoorsTest, TrainsWeightsOnATinyDatabaseAndRefusesBadInput) {
  sim::DoorDbOptions so;
  so.n = 10;
  so.seed = 4;
  sim::WriteDoorDb(so, dir_ / "db");
  DoorTrainOptions t;
  t.db = dir_ / "db";
  t.split = "all";
  t.mining_stride = 3;
  const DoorTrainResult r = TrainDoorWeights(t, dir_ / "w.json");
  EXPECT_GT(r.positives, 3);
  EXPECT_GT(r.negatives, r.positives);
  EXPECT_NO_THROW(doors::ReadDoorWeights(dir_ / "w.json"));

  // Weights trained with the calibration used on an uncalibrated run.
  DoorEvalOptions o;
  o.db = dir_ / "db";
  o.weights = dir_ / "w.json";
  o.calibration = "uncalibrated";
  o.methods = {"adaboost"};
  EXPECT_NE(InputErrorOf([&] { RunDoorEval(o, dir_ / "out"); }).find("calibration"), std::string::npos);

  // A label for a missing image; with skip_bad, a warning and a count.
  otsv::testing::WriteText(dir_ / "db" / "doors" / "000099.txt", "# x\n");
  EXPECT_NE(InputErrorOf([&] { ReadDoorDataset(dir_ / "db"); }).find("missing image"), std::string::npos);
  DoorDatasetOptions skip;
  skip.skip_bad = true;
  const DoorDataset ds = ReadDoorDataset(dir_ / "db", skip);
  EXPECT_EQ(ds.skipped, 1u);
  EXPECT_EQ(ds.images.size(), 10u);
  fs::remove(dir_ / "db" / "doors" / "000099.txt");
  // Coordinates outside the image.
  otsv::testing::WriteText(dir_ / "db" / "doors" / "000002.txt",
                           "# x\n10 50 -5 100 -5 100 10.5 0 400.5 100.5 0 closed 0 0.9 2 1 0 1 0\n");
  const std::string msg = InputErrorOf([&] { ReadDoorDataset(dir_ / "db"); });
  EXPECT_NE(msg.find("000002.txt:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("outside"), std::string::npos) << msg;
  // An image too small for the line detector: fatal, or skipped with --skip-bad.
  fs::remove(dir_ / "db" / "doors" / "000002.txt");
  sim::WriteDoorDb(so, dir_ / "db2");
  image::WriteImage(dir_ / "db2" / "images" / "000003.png", cv::Mat(16, 20, CV_8UC3, cv::Scalar(90, 90, 90)));
  DoorEvalOptions small;
  small.db = dir_ / "db2";
  small.split = "all";
  small.methods = {"adaboost"};
  const std::string small_msg = InputErrorOf([&] { RunDoorEval(small, dir_ / "out_small"); });
  EXPECT_NE(small_msg.find("000003.png"), std::string::npos) << small_msg;
  EXPECT_NE(small_msg.find("too small"), std::string::npos) << small_msg;
  small.dataset.skip_bad = true;
  const DoorEvalResult sr = RunDoorEval(small, dir_ / "out_small");
  EXPECT_EQ(sr.summary.config["skipped_images"], 1);
  EXPECT_EQ(sr.methods[0].images, 9);
  // An empty database.
  fs::create_directories(dir_ / "empty" / "images");
  otsv::testing::WriteText(dir_ / "empty" / "db.json", R"({"format": "otsv-door-db", "width_px": 320, "height_px": 240})");
  EXPECT_NE(InputErrorOf([&] { ReadDoorDataset(dir_ / "empty"); }).find("empty"), std::string::npos);
}

// Training only a verifier keeps the base file's cue weights, stumps and record; without
// rounds there is none; --confidence verify then names the weights file.
TEST_F(EvalDoorsTest, TrainsAVerifierForGivenWeights) {
  sim::DoorDbOptions so;
  so.n = 12;
  so.seed = 4;
  sim::WriteDoorDb(so, dir_ / "db");
  const doors::DoorWeights base = doors::DefaultDoorWeights(true);
  doors::WriteDoorWeights(dir_ / "base.json", base);
  DoorTrainOptions t;
  t.db = dir_ / "db";
  t.split = "all";
  t.base_weights = dir_ / "base.json";
  const DoorTrainResult r = TrainDoorWeights(t, dir_ / "v.json");
  const doors::DoorWeights v = doors::ReadDoorWeights(dir_ / "v.json");
  EXPECT_EQ(v.weights, base.weights);
  EXPECT_DOUBLE_EQ(v.threshold, base.threshold);
  ASSERT_EQ(v.stumps.size(), base.stumps.size());
  EXPECT_DOUBLE_EQ(v.stumps.back().alpha, base.stumps.back().alpha);
  EXPECT_EQ(v.verifier.trees.size(), 100u);
  EXPECT_GT(r.verifier_doors, 0);
  EXPECT_GT(r.verifier_non_doors, 0);
  const nlohmann::json training = nlohmann::json::parse(v.training_json);
  EXPECT_EQ(training.at("mined_negatives"), nlohmann::json::parse(base.training_json).at("mined_negatives"));
  EXPECT_EQ(training.at("verifier").at("doors"), r.verifier_doors);

  t.verifier.rounds = 0;
  TrainDoorWeights(t, dir_ / "none.json");
  const doors::DoorWeights none = doors::ReadDoorWeights(dir_ / "none.json");
  EXPECT_TRUE(none.verifier.empty());
  EXPECT_FALSE(nlohmann::json::parse(none.training_json).contains("verifier"));
  DoorEvalOptions o;
  o.db = dir_ / "db";
  o.weights = dir_ / "none.json";
  o.methods = {"ddmcmc_90"};
  o.detector.confidence = doors::DoorConfidence::kVerify;
  const std::string msg = InputErrorOf([&] { RunDoorEval(o, dir_ / "out"); });
  EXPECT_NE(msg.find("none.json: verifier: none"), std::string::npos) << msg;
  // Base weights trained for the other calibration.
  t.base_weights = dir_ / "base_uncal.json";
  doors::WriteDoorWeights(t.base_weights, doors::DefaultDoorWeights(false));
  EXPECT_NE(InputErrorOf([&] { TrainDoorWeights(t, dir_ / "x.json"); }).find("calibration"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
}

// The shipped verifier (trained on seed 7's database) on a database it never saw (seed 3):
// the same chains' detections, ranked by the verifier, put the doors above the non-doors
// more often than ranked by E. Measured here: 0.976 against E's 0.860. On seed 1's test
// split, cut into 8 slices of its images with detections (90 % stop), the area under the
// ROC of detections on doors against the others was 0.78-0.93 by E, 0.88-0.97 by the
// stumps of the earlier verifier and 0.91-0.97 by the trees.
TEST_F(EvalDoorsTest, TheVerifierRanksUnseenDetectionsBetterThanTheScore) {
  DoorEvalOptions o;
  o.sim_n = 60;
  o.sim_seed = 3;
  o.split = "all";
  o.methods = {"ddmcmc_90"};
  const DoorEvalResult by_score = RunDoorEval(o, dir_ / "score");
  o.db = dir_ / "score" / "db";
  o.detector.confidence = doors::DoorConfidence::kVerify;
  const DoorEvalResult by_verifier = RunDoorEval(o, dir_ / "verify");
  EXPECT_EQ(ReadSummary(dir_ / "verify" / "summary.json").config["confidence"], "verify");
  // (score, on a door) of each detection that counts, from detections_ddmcmc_90.csv.
  auto read = [](const fs::path& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    std::vector<std::pair<double, bool>> out;
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      if (f.at(12) == "ignored") continue;
      out.emplace_back(std::stod(f.at(11)), f.at(12) == "tp");
    }
    return out;
  };
  // Share of (door, non-door) pairs the score orders right, ties half.
  auto auc = [](const std::vector<std::pair<double, bool>>& d) {
    double right = 0, pairs = 0;
    for (const auto& [sp, p] : d) {
      for (const auto& [sn, n] : d) {
        if (!p || n) continue;
        right += sp > sn ? 1.0 : sp == sn ? 0.5 : 0.0;
        pairs += 1;
      }
    }
    return right / pairs;
  };
  const auto e = read(dir_ / "score" / "detections_ddmcmc_90.csv");
  const auto v = read(dir_ / "verify" / "detections_ddmcmc_90.csv");
  ASSERT_EQ(e.size(), v.size());
  ASSERT_GE(e.size(), 40u);
  for (std::size_t k = 0; k < e.size(); ++k) EXPECT_EQ(e[k].second, v[k].second) << "detection " << k;
  const double auc_e = auc(e), auc_v = auc(v);
  std::cout << "ROC area of the detections' ranking: E " << auc_e << ", verifier " << auc_v << "\n";
  EXPECT_GT(auc_v, auc_e + 0.05);
  EXPECT_EQ(by_verifier.methods[0].gt_doors, by_score.methods[0].gt_doors);
}

// The corridor drive (Fig. 5.25), 0.6 m of it past the first door on each side: both are
// fully in view of their camera (the scenario's geometry), and the counts add up.
TEST_F(EvalDoorsTest, CorridorDriveCountsTheDoorsPassedAndFound) {
  DoorCorridorOptions o;
  o.trials = 1;
  o.start_along_m = 2.1;
  o.max_distance_m = 0.6;
  const DoorCorridorResult r = RunDoorCorridorEval(o, dir_ / "corridor");
  for (const char* f : {"trials.csv", "tracks.csv", "summary.json"}) EXPECT_TRUE(fs::exists(dir_ / "corridor" / f)) << f;
  const Summary s = ReadSummary(dir_ / "corridor" / "summary.json");
  EXPECT_EQ(s.metrics.at("doors_passed").get<int>(), 2);
  // Measured: the right wall's door found, the left one not; no false track (README).
  EXPECT_GE(s.metrics.at("doors_found").get<int>(), 1);
  EXPECT_LE(s.metrics.at("false_tracks").get<int>(), 1);
  EXPECT_NEAR(s.metrics.at("distance_m").get<double>(), 0.6, 0.02);
  EXPECT_DOUBLE_EQ(s.metrics.at("detection_rate_corridor").get<double>(),
                   s.metrics.at("doors_found").get<double>() / 2.0);
  EXPECT_GT(s.timing.at("fps_detect_track_320x240").get<double>(), 0.0);

  DoorCorridorOptions bad;
  bad.scenario = "lab";
  EXPECT_EQ(InputErrorOf([&] { RunDoorCorridorEval(bad, dir_ / "bad"); }),
            "eval doors --sim: --sim: only corridor_doors has the doors' truth");
}

// The open-door test (Sec. 5.7) on 40 two-view images: the counts add up, and open doors
// score above closed ones (measured with seed 1: AUC 0.89 open against closed, 0.75 with
// the ajar ones; a test that did not look between the posts would give 0.5).
TEST_F(EvalDoorsTest, OpenDoorsScoreAboveClosedOnes) {
  OpenDoorEvalOptions o;
  o.images = 40;
  const Summary s = RunOpenDoorEval(o, dir_ / "open");
  for (const char* f : {"open_doors.csv", "open_roc.csv", "summary.json"}) EXPECT_TRUE(fs::exists(dir_ / "open" / f)) << f;
  const auto& m = s.metrics;
  EXPECT_EQ(m.at("doors_closed").get<int>() + m.at("doors_open_or_ajar").get<int>() +
                m.at("doors_without_enough_points").get<int>(),
            m.at("doors_tested").get<int>());
  EXPECT_GE(m.at("doors_closed").get<int>(), 3);
  EXPECT_GE(m.at("doors_open").get<int>(), 3);
  EXPECT_GT(m.at("open_door_auc_open_only").get<double>(), 0.7);
  EXPECT_GT(m.at("open_door_auc").get<double>(), 0.6);
  OpenDoorEvalOptions bad;
  bad.step_m = 0;
  EXPECT_THROW(RunOpenDoorEval(bad, dir_ / "bad"), InputError);
}

// The simulator database's header: sizes that are not integers in range are one clear
// error naming db.json (a string width escaped as nlohmann's type_error; 1e30 would have
// been cast to int).
TEST_F(EvalDoorsTest, SimulatorDatabaseHeaderWithBadSizesIsAnInputError) {
  const fs::path db = dir_ / "db";
  fs::create_directories(db / "images");
  for (const std::string width : {"\"320\"", "1e30", "4294967312", "-5"}) {
    std::ofstream(db / "db.json") << R"({"format": "otsv-door-db", "width_px": )" << width << R"(, "height_px": 240})";
    EXPECT_EQ(InputErrorOf([&] { ReadDoorDataset(db); }),
              (db / "db.json").string() + ": width_px: missing, not an integer, or not in 1..100000")
        << width;
  }
  std::ofstream(db / "db.json") << R"({"format": "otsv-door-db", "width_px": 320, "height_px": 240, "camera_height_m": "x"})";
  EXPECT_EQ(InputErrorOf([&] { ReadDoorDataset(db); }), (db / "db.json").string() + ": camera_height_m: not a positive number");
}

}  // namespace
}  // namespace otsv::eval
