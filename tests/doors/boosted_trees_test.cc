#include "otsv/doors/boosted_trees.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace otsv::doors {
namespace {

// Samples with uniform cues in [0, 1]; a door where cues 0 and 1 lie on the same side of
// 0.5 (an interaction: no sum of one-cue terms, so no stump vote, separates it).
void Sample(int n, std::uint32_t seed, std::vector<CueVector>* x, std::vector<bool>* y) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    CueVector c{};
    for (double& v : c) v = u(rng);
    x->push_back(c);
    y->push_back((c[0] >= 0.5) == (c[1] >= 0.5));
  }
}

double Accuracy(const BoostedTrees& m, const std::vector<CueVector>& x, const std::vector<bool>& y) {
  int right = 0;
  for (std::size_t i = 0; i < x.size(); ++i) right += (m.Probability(x[i]) >= 0.5) == y[i];
  return static_cast<double>(right) / static_cast<double>(x.size());
}

// Depth-2 trees learn the interaction from 400 samples and classify 400 others; trees of
// depth 1 (an additive model) cannot do better than chance by much.
TEST(BoostedTrees, DepthTwoTreesLearnAnInteractionOfTwoCues) {
  std::vector<CueVector> train, test;
  std::vector<bool> train_y, test_y;
  Sample(400, 1, &train, &train_y);
  Sample(400, 2, &test, &test_y);
  BoostedTreesOptions o;
  const BoostedTrees two = TrainBoostedTrees(train, train_y, o);
  ASSERT_EQ(two.trees.size(), 100u);
  for (const auto& t : two.trees) EXPECT_LE(t.nodes.size(), 7u);  // depth 2: at most 3 splits, 4 leaves
  const double acc2 = Accuracy(two, test, test_y);
  o.depth = 1;
  const double acc1 = Accuracy(TrainBoostedTrees(train, train_y, o), test, test_y);
  std::cout << "held-out accuracy: depth 2 " << acc2 << ", depth 1 " << acc1 << "\n";
  EXPECT_GE(acc2, 0.95);
  EXPECT_LE(acc1, 0.70);
}

// Without trees the model is the training set's log-odds; training twice gives the same
// model; a NaN cue goes right at a split.
TEST(BoostedTrees, BiasDeterminismAndNaN) {
  std::vector<CueVector> x(10, CueVector{});
  std::vector<bool> y(10, false);
  for (int i = 0; i < 10; ++i) x[static_cast<std::size_t>(i)][3] = 0.1 * i;
  y[7] = y[8] = y[9] = true;
  BoostedTreesOptions o;
  o.rounds = 0;
  EXPECT_NEAR(TrainBoostedTrees(x, y, o).Probability(x[0]), 0.3, 1e-12);
  o.rounds = 20;
  const BoostedTrees a = TrainBoostedTrees(x, y, o), b = TrainBoostedTrees(x, y, o);
  for (const auto& c : x) EXPECT_EQ(a.LogOdds(c), b.LogOdds(c));
  // The first tree's root splits cue 3 between the non-doors (<= 0.6) and the doors.
  ASSERT_GE(a.trees[0].nodes.size(), 3u);
  EXPECT_EQ(a.trees[0].nodes[0].cue, 3);
  EXPECT_NEAR(a.trees[0].nodes[0].threshold, 0.65, 1e-9);
  EXPECT_GT(a.Probability(x[9]), 0.9);
  EXPECT_LT(a.Probability(x[0]), 0.1);
  CueVector nan = x[0];
  nan[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_GT(a.Probability(nan), 0.9);
}

TEST(BoostedTrees, RefusesBadInput) {
  std::vector<CueVector> x(4, CueVector{});
  BoostedTreesOptions o;
  EXPECT_THROW(TrainBoostedTrees(x, std::vector<bool>(4, false), o), std::invalid_argument);  // no doors
  EXPECT_THROW(TrainBoostedTrees(x, std::vector<bool>(3, true), o), std::invalid_argument);   // sizes
  const std::vector<bool> y = {true, false, true, false};
  o.depth = 0;
  EXPECT_THROW(TrainBoostedTrees(x, y, o), std::invalid_argument);
  o.depth = 2;
  o.learning_rate = 0;
  EXPECT_THROW(TrainBoostedTrees(x, y, o), std::invalid_argument);
  o.learning_rate = 0.1;
  EXPECT_NO_THROW(TrainBoostedTrees(x, y, o));
}

}  // namespace
}  // namespace otsv::doors
