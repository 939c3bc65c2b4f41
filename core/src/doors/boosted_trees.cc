#include "otsv/doors/boosted_trees.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace otsv::doors {
namespace {

double Sigmoid(double f) {
  // Written so that neither branch overflows.
  if (f >= 0) return 1.0 / (1.0 + std::exp(-f));
  const double e = std::exp(f);
  return e / (1.0 + e);
}

struct Split {
  int cue = -1;
  double threshold = 0;
  double gain = 0;
};

// The least-squares split of `index` (the samples at a node) on the residuals r: the cue and
// threshold that most reduce the squared error, sum_L^2 / n_L + sum_R^2 / n_R - sum^2 / n.
Split BestSplit(const std::vector<CueVector>& x, const std::vector<double>& r, std::vector<int> index,
                int min_leaf) {
  Split best;
  const int n = static_cast<int>(index.size());
  if (n < 2 * min_leaf) return best;
  double total = 0;
  for (int i : index) total += r[static_cast<std::size_t>(i)];
  const double base = total * total / n;
  for (int c = 0; c < static_cast<int>(kNumCues); ++c) {
    // NaN sorts last, as the split sends it right.
    auto value = [&](int i) {
      const double v = x[static_cast<std::size_t>(i)][static_cast<std::size_t>(c)];
      return std::isnan(v) ? HUGE_VAL : v;
    };
    std::stable_sort(index.begin(), index.end(), [&](int a, int b) { return value(a) < value(b); });
    double left = 0;
    for (int k = 1; k < n; ++k) {
      left += r[static_cast<std::size_t>(index[static_cast<std::size_t>(k - 1)])];
      if (k < min_leaf || n - k < min_leaf) continue;
      const double lo = value(index[static_cast<std::size_t>(k - 1)]);
      const double hi = value(index[static_cast<std::size_t>(k)]);
      if (!(lo < hi)) continue;  // no threshold between equal values
      const double right = total - left;
      const double gain = left * left / k + right * right / (n - k) - base;
      if (gain > best.gain + 1e-12) {
        best.cue = c;
        // Midway; where lo and hi are adjacent doubles the midpoint rounds to one of them.
        const double mid = std::isinf(hi) ? lo + 1.0 : 0.5 * (lo + hi);
        best.threshold = lo < mid ? mid : hi;
        best.gain = gain;
      }
    }
  }
  return best;
}

class TreeBuilder {
 public:
  TreeBuilder(const std::vector<CueVector>& x, const std::vector<double>& residual, const std::vector<double>& p,
              const BoostedTreesOptions& o)
      : x_(x), r_(residual), p_(p), o_(o) {}

  // Grows the node for `index` at `depth` into tree->nodes[at]; records each sample's leaf
  // value in `step`.
  void Grow(RegressionTree* tree, int at, const std::vector<int>& index, int depth, std::vector<double>* step) {
    const Split s = depth < o_.depth ? BestSplit(x_, r_, index, o_.min_samples_leaf) : Split{};
    if (s.cue < 0) {
      // The leaf's Newton step for the binomial deviance (Friedman 2001, Algorithm 5).
      double num = 0, den = 0;
      for (int i : index) {
        num += r_[static_cast<std::size_t>(i)];
        den += p_[static_cast<std::size_t>(i)] * (1.0 - p_[static_cast<std::size_t>(i)]);
      }
      const double value = den > 1e-12 ? o_.learning_rate * num / den : 0.0;
      tree->nodes[static_cast<std::size_t>(at)].value = value;
      for (int i : index) (*step)[static_cast<std::size_t>(i)] = value;
      return;
    }
    std::vector<int> left, right;
    for (int i : index) {
      (x_[static_cast<std::size_t>(i)][static_cast<std::size_t>(s.cue)] < s.threshold ? left : right).push_back(i);
    }
    const int l = static_cast<int>(tree->nodes.size());
    tree->nodes.resize(tree->nodes.size() + 2);
    TreeNode& node = tree->nodes[static_cast<std::size_t>(at)];
    node.cue = s.cue;
    node.threshold = s.threshold;
    node.left = l;
    node.right = l + 1;
    Grow(tree, l, left, depth + 1, step);
    Grow(tree, l + 1, right, depth + 1, step);
  }

 private:
  const std::vector<CueVector>& x_;
  const std::vector<double>& r_;
  const std::vector<double>& p_;
  const BoostedTreesOptions& o_;
};

}  // namespace

double RegressionTree::Evaluate(const CueVector& cues) const {
  if (nodes.empty()) return 0.0;
  std::size_t i = 0;
  while (nodes[i].cue >= 0) {
    i = static_cast<std::size_t>(cues[static_cast<std::size_t>(nodes[i].cue)] < nodes[i].threshold ? nodes[i].left
                                                                                                  : nodes[i].right);
  }
  return nodes[i].value;
}

double BoostedTrees::LogOdds(const CueVector& cues) const {
  double f = bias;
  for (const RegressionTree& t : trees) f += t.Evaluate(cues);
  return f;
}

double BoostedTrees::Probability(const CueVector& cues) const { return Sigmoid(LogOdds(cues)); }

BoostedTrees TrainBoostedTrees(const std::vector<CueVector>& cues, const std::vector<bool>& door,
                               const BoostedTreesOptions& o) {
  if (o.rounds < 0 || o.depth < 1 || !(o.learning_rate > 0 && o.learning_rate <= 1) || o.min_samples_leaf < 1) {
    throw std::invalid_argument("boosted trees: rounds >= 0, depth >= 1, learning rate in (0, 1], min_samples_leaf >= 1");
  }
  if (cues.size() != door.size()) throw std::invalid_argument("boosted trees: as many labels as samples needed");
  const std::size_t n = cues.size();
  const auto doors = static_cast<std::size_t>(std::count(door.begin(), door.end(), true));
  if (doors == 0 || doors == n) throw std::invalid_argument("boosted trees: training needs doors and non-doors");
  BoostedTrees model;
  model.bias = std::log(static_cast<double>(doors) / static_cast<double>(n - doors));
  std::vector<double> f(n, model.bias), p(n), residual(n), step(n);
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  for (int m = 0; m < o.rounds; ++m) {
    for (std::size_t i = 0; i < n; ++i) {
      p[i] = Sigmoid(f[i]);
      residual[i] = (door[i] ? 1.0 : 0.0) - p[i];
    }
    RegressionTree tree;
    tree.nodes.resize(1);
    TreeBuilder(cues, residual, p, o).Grow(&tree, 0, all, 0, &step);
    for (std::size_t i = 0; i < n; ++i) f[i] += step[i];
    model.trees.push_back(std::move(tree));
  }
  return model;
}

}  // namespace otsv::doors
