#include "otsv/doors/weights.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "otsv/doors/adaboost.h"
#include "otsv/doors/default_weights.h"
#include "test_util.h"

namespace otsv::doors {
namespace {

using otsv::testing::InputErrorOf;

class WeightsFileTest : public otsv::testing::TempDirTest {};

const char* kCues =
    R"("cues": ["width", "ratio", "edge_gradient", "top_edge", "bottom_edge", "color", "texture", "kick_plate", "vanishing_point", "concavity", "bottom_gap"])";

std::string File(const std::string& cues, const std::string& weights, const std::string& extra = "") {
  return std::string(R"({"format": "otsv-door-weights", "version": 1, )") + cues + R"(, "weights": )" + weights +
         R"(, "calibration": "calibrated", "threshold": 0.4)" + extra + "}";
}

TEST_F(WeightsFileTest, RoundTrips) {
  DoorWeights w;
  for (std::size_t i = 0; i < kNumCues; ++i) w.weights[i] = 0.1 * (i + 1);
  w.calibrated = false;
  w.threshold = 0.42;
  w.typical_door_score = 0.77;
  w.stumps = {{3, 0.25, 0.8}, {10, 0.5, 0.3}};
  w.training_json = R"({"command": "otsv train doors"})";
  WriteDoorWeights(dir_ / "w.json", w);
  const DoorWeights r = ReadDoorWeights(dir_ / "w.json");
  EXPECT_EQ(r.weights, w.weights);
  EXPECT_FALSE(r.calibrated);
  EXPECT_DOUBLE_EQ(r.threshold, 0.42);
  ASSERT_EQ(r.stumps.size(), 2u);
  EXPECT_EQ(r.stumps[1].cue, 10);
  EXPECT_TRUE(r.verifier.empty());
  EXPECT_NE(r.training_json.find("otsv train doors"), std::string::npos);
  // A file without a verifier has no "verifier" key; with one, it reads back.
  EXPECT_EQ(testing::ReadAll(dir_ / "w.json").find("verifier"), std::string::npos);
  // A verifier of two trees: colour < 0.6 -> -0.5, else (edge gradient < 0.8 -> 0.3, else
  // 0.9); and a single leaf 0.1; bias -0.2.
  w.verifier.bias = -0.2;
  w.verifier.trees.resize(2);
  w.verifier.trees[0].nodes = {{5, 0.6, 1, 2, 0}, {-1, 0, -1, -1, -0.5}, {2, 0.8, 3, 4, 0}, {-1, 0, -1, -1, 0.3},
                               {-1, 0, -1, -1, 0.9}};
  w.verifier.trees[1].nodes = {{-1, 0, -1, -1, 0.1}};
  WriteDoorWeights(dir_ / "v.json", w);
  const DoorWeights v = ReadDoorWeights(dir_ / "v.json");
  ASSERT_EQ(v.verifier.trees.size(), 2u);
  ASSERT_EQ(v.verifier.trees[0].nodes.size(), 5u);
  EXPECT_EQ(v.verifier.trees[0].nodes[2].cue, 2);
  EXPECT_DOUBLE_EQ(v.verifier.trees[0].nodes[2].threshold, 0.8);
  EXPECT_EQ(v.verifier.trees[0].nodes[2].right, 4);
  EXPECT_DOUBLE_EQ(v.verifier.bias, -0.2);
  EXPECT_EQ(v.stumps.size(), 2u);
  // Its probability: 1 / (1 + e^-F), F = bias + the leaves reached.
  auto p = [](double f) { return 1.0 / (1.0 + std::exp(-f)); };
  CueVector cues{};
  cues[5] = 0.7;
  cues[2] = 0.5;
  EXPECT_NEAR(v.VerifierProbability(cues), p(-0.2 + 0.3 + 0.1), 1e-12);
  cues[2] = 0.8;  // at the threshold: right
  EXPECT_NEAR(v.VerifierProbability(cues), p(-0.2 + 0.9 + 0.1), 1e-12);
  cues[5] = 0.1;
  EXPECT_NEAR(v.VerifierProbability(cues), p(-0.2 - 0.5 + 0.1), 1e-12);
  EXPECT_DOUBLE_EQ(DoorWeights{}.VerifierProbability(cues), 0.5);
  // Written and read again, the same bytes.
  WriteDoorWeights(dir_ / "v2.json", v);
  EXPECT_EQ(testing::ReadAll(dir_ / "v.json"), testing::ReadAll(dir_ / "v2.json"));
}

TEST_F(WeightsFileTest, RefusesBadFilesWithOneClearMessage) {
  EXPECT_NE(InputErrorOf([&] { ReadDoorWeights(dir_ / "missing.json"); }).find("missing.json"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] { ReadDoorWeights(Write("bad.json", "{")); }).find("not valid JSON"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] { ReadDoorWeights(Write("fmt.json", R"({"format": "x"})")); }).find("format"),
            std::string::npos);
  // Weights from another cue set: a cue renamed, one missing.
  std::string other = kCues;
  other.replace(other.find("kick_plate"), 10, "door_knob!");
  const std::string msg = InputErrorOf([&] { ReadDoorWeights(Write("other.json", File(other, "[1,1,1,1,1,1,1,1,1,1,1]"))); });
  EXPECT_NE(msg.find("another cue set"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cues[7]"), std::string::npos) << msg;
  EXPECT_NE(InputErrorOf([&] { ReadDoorWeights(Write("n.json", File(kCues, "[1,1,1]"))); }).find("weights"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { ReadDoorWeights(Write("neg.json", File(kCues, "[1,1,1,1,1,1,1,1,1,1,-1]"))); })
                .find("negative"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { ReadDoorWeights(Write("zero.json", File(kCues, "[0,0,0,0,0,0,0,0,0,0,0]"))); })
                .find("all zero"),
            std::string::npos);
  // Bad verifiers: the message names the entry.
  auto verifier_error = [&](const std::string& name, const std::string& verifier) {
    return InputErrorOf([&] {
      ReadDoorWeights(Write(name, File(kCues, "[1,1,1,1,1,1,1,1,1,1,1]", R"(, "verifier": )" + verifier)));
    });
  };
  const std::string head = R"({"model": "gradient-boosted trees", "bias": 0, "trees": )";
  const std::string unknown = verifier_error(
      "cue.json", head + R"([[{"cue": "knob", "threshold": 0.5, "left": 1, "right": 2}, {"value": 1}, {"value": 0}]]})");
  EXPECT_NE(unknown.find("verifier.trees[0][0].cue: unknown cue 'knob'"), std::string::npos) << unknown;
  // A child that is not a later node (a loop).
  const std::string loop = verifier_error(
      "loop.json", head + R"([[{"value": 1}], [{"cue": "width", "threshold": 0.5, "left": 0, "right": 1}, {"value": 0}]]})");
  EXPECT_NE(loop.find("verifier.trees[1][0].left: must be the index of a later node"), std::string::npos) << loop;
  const std::string leaf = verifier_error("leaf.json", head + R"([[{"values": 1}]]})");
  EXPECT_NE(leaf.find("verifier.trees[0][0]: needs a value"), std::string::npos) << leaf;
  const std::string model = verifier_error("model.json", R"({"model": "forest", "bias": 0, "trees": []})");
  EXPECT_NE(model.find("verifier.model"), std::string::npos) << model;
  // The stumps of an earlier build's verifier: refused, saying how to train a new one.
  const std::string stumps = verifier_error("stumps.json", R"([{"cue": "width", "threshold": 0.5, "alpha": 1}])");
  EXPECT_NE(stumps.find("verifier: Adaboost stumps"), std::string::npos) << stumps;
  EXPECT_NE(stumps.find("delete the file's \"verifier\" entry"), std::string::npos) << stumps;
  EXPECT_NE(stumps.find("otsv train doors --weights"), std::string::npos) << stumps;
  // A valid file reads.
  EXPECT_NO_THROW(ReadDoorWeights(Write("ok.json", File(kCues, "[1,1,1,1,1,1,1,1,1,1,1]"))));
}

TEST(DefaultDoorWeights, AreTrainedAndReadable) {
  for (bool calibrated : {true, false}) {
    const DoorWeights w = DefaultDoorWeights(calibrated);
    EXPECT_EQ(w.calibrated, calibrated);
    EXPECT_FALSE(w.stumps.empty());
    EXPECT_NE(w.training_json.find("command"), std::string::npos);
  }
}

TEST(TrainAdaboost, WeightsTheInformativeCueMost) {
  // Cue 4 separates doors from non-doors; cue 2 does so 70% of the time; the rest is noise.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TrainingSample> samples;
  for (int i = 0; i < 400; ++i) {
    TrainingSample s;
    s.door = i % 4 == 0;
    for (double& c : s.cues) c = u(rng);
    s.cues[4] = s.door ? 0.6 + 0.4 * u(rng) : 0.55 * u(rng);
    s.cues[2] = (u(rng) < 0.7) == s.door ? 0.5 + 0.5 * u(rng) : 0.5 * u(rng);
    samples.push_back(s);
  }
  const DoorWeights w = TrainAdaboost(samples, {}, true);
  for (std::size_t i = 0; i < kNumCues; ++i) {
    if (i != 4) {
      EXPECT_GT(w.weights[4], w.weights[i]) << i;
    }
  }
  EXPECT_EQ(w.stumps.front().cue, 4);
  EXPECT_NEAR(w.stumps.front().threshold, 0.575, 0.03);
  int correct = 0;
  for (const auto& s : samples) correct += (w.Score(s.cues) >= w.threshold) == s.door;
  EXPECT_GT(correct, 380);
  EXPECT_THROW(TrainAdaboost({samples[1], samples[2]}, {}, true), std::invalid_argument);  // no doors
}

}  // namespace
}  // namespace otsv::doors
