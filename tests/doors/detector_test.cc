#include "otsv/doors/detector.h"

#include <gtest/gtest.h>

#include "otsv/doors/default_weights.h"
#include "otsv/sim/door_db.h"
#include "synthetic_door.h"

namespace otsv::doors {
namespace {

using testing::Calibration;
using testing::MakeSyntheticDoor;

// MCMC with uniform proposals is blind search (Sec. 5.5); its convergence is compared
// with DDMCMC's below rather than asserted on its own.
TEST(DetectDoors, LinePairsAndDdmcmcFindTheSyntheticDoor) {
  const auto s = MakeSyntheticDoor();
  const DoorScene scene = BuildDoorScene(s.image, Calibration());
  const DoorWeights w = DefaultDoorWeights(true);
  for (DetectorMethod m : {DetectorMethod::kAdaboost, DetectorMethod::kDdmcmc}) {
    DetectorOptions o;
    o.method = m;
    o.max_doors = 1;
    o.min_score = 0;
    const auto found = DetectDoors(scene, w, o);
    ASSERT_EQ(found.size(), 1u) << ToString(m);
    EXPECT_GT(HypothesisIou(found[0], s.door, 320, 240), 0.7) << ToString(m);
  }
}

TEST(RunChain, DataDrivenProposalsConvergeFaster) {
  const auto s = MakeSyntheticDoor();
  const DoorScene scene = BuildDoorScene(s.image, Calibration());
  const DoorWeights w = DefaultDoorWeights(true);
  McmcOptions o;
  o.max_iterations = 600;
  o.max_consecutive_rejections = 10000;
  double mcmc_at_50 = 0, dd_at_50 = 0;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    std::mt19937 a(seed), b(seed);
    ChainTrace tm, td;
    RunChain(scene, w, DetectorMethod::kMcmc, o, {}, &a, &tm);
    const DoorHypothesis best = RunChain(scene, w, DetectorMethod::kDdmcmc, o, {}, &b, &td);
    ASSERT_EQ(td.best_score.size(), 600u);
    for (std::size_t k = 1; k < td.best_score.size(); ++k) ASSERT_GE(td.best_score[k], td.best_score[k - 1]);
    EXPECT_DOUBLE_EQ(td.best_score.back(), best.score);
    mcmc_at_50 += tm.best_score[49];
    dd_at_50 += td.best_score[49];
  }
  EXPECT_GT(dd_at_50, mcmc_at_50);
}

TEST(DetectDoors, SequentialSearchExcludesTheFoundZone) {
  const auto s = MakeSyntheticDoor();
  const DoorScene scene = BuildDoorScene(s.image, Calibration());
  DetectorOptions o;
  o.max_doors = 3;
  o.min_score = 0;
  const auto found = DetectDoors(scene, DefaultDoorWeights(true), o);
  ASSERT_GE(found.size(), 2u);
  for (std::size_t i = 1; i < found.size(); ++i) {
    const double overlap = std::min(found[i].x_r, found[0].x_r) - std::max(found[i].x_l, found[0].x_l);
    EXPECT_LE(overlap, 0.2 * std::min(found[i].Width(), found[0].Width()) + 1e-9);
    EXPECT_LE(found[i].score, found[0].score + 1e-9);
  }
}

// The vote confidence: the same doors as the score finds, each scored by the strong
// classifier of Eq. (5.21) on its cues; min_vote drops those voting below it; weights
// without stumps keep E.
TEST(DetectDoors, TheVoteConfidenceScoresTheSameDoorsByTheStumps) {
  const auto s = MakeSyntheticDoor();
  const DoorScene scene = BuildDoorScene(s.image, Calibration());
  const DoorWeights w = DefaultDoorWeights(true);
  ASSERT_FALSE(w.stumps.empty());
  DetectorOptions o;
  o.max_doors = 3;
  o.min_score = 0;
  const auto scored = DetectDoors(scene, w, o);
  o.confidence = DoorConfidence::kVote;
  const auto voted = DetectDoors(scene, w, o);
  ASSERT_GE(scored.size(), 2u);
  ASSERT_EQ(voted.size(), scored.size());
  int below = 0;
  for (std::size_t i = 0; i < voted.size(); ++i) {
    EXPECT_DOUBLE_EQ(voted[i].x_l, scored[i].x_l);
    EXPECT_DOUBLE_EQ(voted[i].y_rb, scored[i].y_rb);
    EXPECT_NEAR(scored[i].score, w.Score(scored[i].cues), 1e-12);
    EXPECT_NEAR(voted[i].score, 0.5 * (1.0 + w.StumpMargin(voted[i].cues)), 1e-12);
    EXPECT_GE(voted[i].score, 0.0);
    EXPECT_LE(voted[i].score, 1.0);
    below += voted[i].score < 0.5;
  }
  // The synthetic door is found first, and the stumps say door.
  EXPECT_GT(HypothesisIou(voted[0], s.door, 320, 240), 0.7);
  EXPECT_GE(voted[0].score, 0.5);
  // The later finds beside it are not doors, and at least one of them votes so.
  EXPECT_GE(below, 1);
  o.min_vote = 0.5;
  const auto kept = DetectDoors(scene, w, o);
  EXPECT_EQ(kept.size(), voted.size() - static_cast<std::size_t>(below));
  for (const auto& d : kept) EXPECT_GE(d.score, 0.5);
  // Uniform weights have no stumps: the score stays E.
  const DoorWeights uniform = DoorWeights::Uniform(true);
  ASSERT_TRUE(uniform.stumps.empty());
  o.min_vote = 0;
  for (const auto& d : DetectDoors(scene, uniform, o)) EXPECT_NEAR(d.score, uniform.Score(d.cues), 1e-12);
  EXPECT_EQ(ParseDoorConfidence("vote"), DoorConfidence::kVote);
  EXPECT_EQ(ParseDoorConfidence("score"), DoorConfidence::kScore);
  EXPECT_EQ(ToString(DoorConfidence::kVote), "vote");
  EXPECT_THROW(ParseDoorConfidence("votes"), std::invalid_argument);
}

// The verify confidence: the same doors again, each scored by the weights' verifier (the
// classifier trained on DDMCMC's own detections); the shipped weights have one, and it says
// door for the synthetic door. Weights without a verifier are refused, not scored by E.
TEST(DetectDoors, TheVerifyConfidenceScoresTheSameDoorsByTheVerifier) {
  const auto s = MakeSyntheticDoor();
  const DoorScene scene = BuildDoorScene(s.image, Calibration());
  const DoorWeights w = DefaultDoorWeights(true);
  ASSERT_FALSE(w.verifier.empty());
  DetectorOptions o;
  o.max_doors = 3;
  o.min_score = 0;
  const auto scored = DetectDoors(scene, w, o);
  o.confidence = DoorConfidence::kVerify;
  const auto verified = DetectDoors(scene, w, o);
  ASSERT_GE(scored.size(), 2u);
  ASSERT_EQ(verified.size(), scored.size());
  for (std::size_t i = 0; i < verified.size(); ++i) {
    EXPECT_DOUBLE_EQ(verified[i].x_r, scored[i].x_r);
    EXPECT_DOUBLE_EQ(verified[i].y_lt, scored[i].y_lt);
    EXPECT_NEAR(verified[i].score, w.VerifierProbability(verified[i].cues), 1e-12);
  }
  EXPECT_GT(HypothesisIou(verified[0], s.door, 320, 240), 0.7);
  EXPECT_GE(verified[0].score, 0.5);
  EXPECT_DOUBLE_EQ(OperatingThreshold(o, w), 0.5);
  // min_vote applies to the verifier's probability as to the stumps' vote.
  o.min_vote = 0.999;
  for (const auto& d : DetectDoors(scene, w, o)) EXPECT_GE(d.score, 0.999);
  o.min_vote = 0;
  DoorWeights without = w;
  without.verifier = {};
  EXPECT_THROW(DetectDoors(scene, without, o), std::invalid_argument);
  // The line-pair method reports its stumps' vote whatever the confidence.
  o.method = DetectorMethod::kAdaboost;
  for (const auto& d : DetectDoors(scene, without, o)) {
    EXPECT_NEAR(d.score, 0.5 * (1.0 + w.StumpMargin(d.cues)), 1e-12);
  }
  EXPECT_EQ(ParseDoorConfidence("verify"), DoorConfidence::kVerify);
  EXPECT_EQ(ToString(DoorConfidence::kVerify), "verify");
}

TEST(DetectDoors, FindsRenderedSimulatorDoorsNearTheirLabels) {
  sim::DoorDbOptions so;
  so.seed = 3;
  so.n = 12;
  sim::DoorDbGenerator gen(so);
  const DoorWeights w = DefaultDoorWeights(true);
  int doors = 0, found_doors = 0;
  std::vector<double> dx_l, dx_r, dy_lb, dy_rb;
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  for (int i = 0; i < so.n && doors < 8; ++i) {
    const sim::DoorDbSample sample = gen.Generate(i);
    std::vector<DoorHypothesis> truth;
    for (const auto& d : sample.doors) {
      if (d.state != sim::DoorState::kClosed) continue;
      DoorHypothesis h;
      h.x_l = d.x_l;
      h.x_r = d.x_r;
      h.y_lt = d.y_lt;
      h.y_lb = d.y_lb;
      h.y_rt = d.y_rt;
      h.y_rb = d.y_rb;
      truth.push_back(h);
    }
    if (truth.empty()) continue;
    const DoorScene scene = BuildDoorScene(sample.image, FloorCalibration{sample.image_from_floor, 0.30});
    DetectorOptions o;
    o.seed = 100 + i;
    const auto found = DetectDoors(scene, w, o);
    for (const auto& t : truth) {
      ++doors;
      for (const auto& f : found) {
        if (f.score >= w.threshold && HypothesisIou(f, t, 320, 240) >= 0.5) {
          ++found_doors;
          dx_l.push_back(std::abs(f.x_l - t.x_l));
          dx_r.push_back(std::abs(f.x_r - t.x_r));
          dy_lb.push_back(std::abs(f.y_lb - t.y_lb));
          dy_rb.push_back(std::abs(f.y_rb - t.y_rb));
          break;
        }
      }
    }
  }
  ASSERT_GE(doors, 6);
  // The shipped weights find about three quarters of the closed doors over the whole test
  // split (README); on these first images of seed 3, 4 of 9 at the operating threshold.
  // Below 40% something broke.
  EXPECT_GE(10 * found_doors, 4 * doors) << found_doors << " of " << doors;
  ASSERT_FALSE(dx_l.empty());
  // Within tolerance of the label: the median edge within 5 px, the median bottom within 6.
  EXPECT_LT(median(dx_l), 5.0);
  EXPECT_LT(median(dx_r), 5.0);
  EXPECT_LT(median(dy_lb), 6.0);
  EXPECT_LT(median(dy_rb), 6.0);
}

}  // namespace
}  // namespace otsv::doors
