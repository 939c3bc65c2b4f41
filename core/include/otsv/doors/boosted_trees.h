#pragma once

// Gradient-boosted regression trees for a two-class problem (ours; the door verifier of
// weights.h): Friedman's TreeBoost with the binomial deviance (J. H. Friedman, "Greedy
// function approximation: a gradient boosting machine", Ann. Statist. 29(5), 2001, Sec.
// 4.5, L2_TreeBoost, here with labels 0/1 and F the log-odds rather than half of it, which
// turns its leaf step into the one below). The model is a log-odds
//     F(x) = F_0 + sum_m nu sum_j gamma_jm 1(x in R_jm),   p(door | x) = 1 / (1 + e^-F(x)),
// with F_0 the training set's log-odds, each tree m fitted by least squares to the
// residuals y - p(x) (depth `depth`, axis-aligned splits cue < threshold), each leaf's
// gamma one Newton step sum r / sum p (1 - p), and the shrinkage nu (`learning_rate`).
//
// Why not a library's: OpenCV ml's Boost (the dependency list's only boosting) is Adaboost
// (discrete, real, gentle, logit) over its decision trees. On the door verifier's data
// (DDMCMC's detections on seed 7's simulator database, tested on seed 1's test split,
// offline through OpenCV's Python binding) its depth-1 to 3 trees reached 0.20-0.32 of the
// doors at <= 0.05 false positives per image, our Adaboost stumps (Eq. 5.21-5.23) 0.52 and
// scikit-learn's gradient boosting of depth-2 trees 0.58-0.59; this code, trained by
// `otsv train doors`, 0.558 (README, "Door detection").

#include <vector>

#include "otsv/doors/door_model.h"

namespace otsv::doors {

// A node of a regression tree: a leaf (cue < 0) with its value, or a split sending a
// sample to `left` when cues[cue] < threshold and to `right` otherwise (a NaN cue goes
// right). Children come after their parent in a tree's node list.
struct TreeNode {
  int cue = -1;
  double threshold = 0;
  int left = -1, right = -1;
  double value = 0;  // leaves: the shrunk Newton step nu gamma
};

struct RegressionTree {
  std::vector<TreeNode> nodes;  // nodes[0] is the root
  double Evaluate(const CueVector& cues) const;
};

struct BoostedTrees {
  double bias = 0;  // F_0
  std::vector<RegressionTree> trees;

  bool empty() const { return trees.empty(); }
  double LogOdds(const CueVector& cues) const;      // F(x)
  double Probability(const CueVector& cues) const;  // 1 / (1 + e^-F(x)), in [0, 1]
};

struct BoostedTreesOptions {
  int rounds = 100;            // trees
  int depth = 2;               // splits from the root to a leaf, >= 1
  double learning_rate = 0.1;  // nu, in (0, 1]
  int min_samples_leaf = 1;
};

// Deterministic (no subsampling; ties go to the lower cue and the lower threshold).
// Throws std::invalid_argument for bad options, `cues` and `door` of different sizes, or
// without at least one sample of each class.
BoostedTrees TrainBoostedTrees(const std::vector<CueVector>& cues, const std::vector<bool>& door,
                               const BoostedTreesOptions& options);

}  // namespace otsv::doors
