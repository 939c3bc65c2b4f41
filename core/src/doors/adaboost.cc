#include "otsv/doors/adaboost.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "otsv/doors/detector.h"

namespace otsv::doors {
namespace {

struct StumpFit {
  double threshold = 0;
  double error = 1;
};

// The best threshold for cue `c`: error = weight of doors below it plus weight of
// non-doors at or above it.
StumpFit BestStump(const std::vector<TrainingSample>& samples, const std::vector<double>& d, std::size_t c) {
  std::vector<std::size_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return samples[a].cues[c] < samples[b].cues[c]; });
  double neg_total = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].door) neg_total += d[i];
  }
  // Threshold below everything: all predicted doors.
  StumpFit best{samples[order.front()].cues[c], neg_total};
  double pos_below = 0, neg_below = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    (samples[i].door ? pos_below : neg_below) += d[i];
    if (k + 1 < order.size() && samples[order[k + 1]].cues[c] == samples[i].cues[c]) continue;
    const double error = pos_below + (neg_total - neg_below);
    if (error < best.error) {
      const double next = k + 1 < order.size() ? samples[order[k + 1]].cues[c] : samples[i].cues[c] + 1e-6;
      best = {0.5 * (samples[i].cues[c] + next), error};
    }
  }
  return best;
}

}  // namespace

DoorWeights TrainAdaboost(const std::vector<TrainingSample>& samples, const AdaboostOptions& options,
                          bool calibrated) {
  const auto n_pos = std::count_if(samples.begin(), samples.end(), [](const TrainingSample& s) { return s.door; });
  const auto n_neg = static_cast<std::ptrdiff_t>(samples.size()) - n_pos;
  if (n_pos == 0 || n_neg == 0) throw std::invalid_argument("adaboost: needs doors and non-doors to train on");
  std::vector<double> d(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    d[i] = options.balance_classes ? 0.5 / static_cast<double>(samples[i].door ? n_pos : n_neg)
                                   : 1.0 / static_cast<double>(samples.size());
  }
  DoorWeights w;
  w.calibrated = calibrated;
  w.weights.fill(0.0);
  for (int round = 0; round < options.rounds; ++round) {
    std::size_t best_c = 0;
    StumpFit best;
    for (std::size_t c = 0; c < kNumCues; ++c) {
      const StumpFit f = BestStump(samples, d, c);
      if (f.error < best.error) {
        best = f;
        best_c = c;
      }
    }
    if (best.error >= 0.5) break;  // no weak classifier better than chance is left
    const double eps = std::max(best.error, 1e-6);
    const double alpha = 0.5 * std::log((1 - eps) / eps);  // Eq. (5.22)
    w.stumps.push_back({static_cast<int>(best_c), best.threshold, alpha});
    w.weights[best_c] += alpha;
    double total = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const double h = samples[i].cues[best_c] >= best.threshold ? 1.0 : -1.0;
      const double y = samples[i].door ? 1.0 : -1.0;
      d[i] *= std::exp(-alpha * y * h);
      total += d[i];
    }
    for (double& v : d) v /= total;
  }
  if (w.stumps.empty()) throw std::invalid_argument("adaboost: no cue separates doors from non-doors better than chance");

  // Operating threshold: the largest TPR - FPR on the training samples.
  std::vector<std::pair<double, bool>> scored;
  std::vector<double> door_scores;
  for (const auto& s : samples) {
    scored.emplace_back(w.Score(s.cues), s.door);
    if (s.door) door_scores.push_back(scored.back().first);
  }
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  double tp = 0, fp = 0, best_j = -1;
  w.threshold = scored.front().first;
  for (std::size_t k = 0; k < scored.size(); ++k) {
    (scored[k].second ? tp : fp) += 1;
    if (k + 1 < scored.size() && scored[k + 1].first == scored[k].first) continue;
    const double j = tp / n_pos - fp / n_neg;
    if (j > best_j) {
      best_j = j;
      w.threshold = k + 1 < scored.size() ? 0.5 * (scored[k].first + scored[k + 1].first) : scored[k].first;
    }
  }
  std::nth_element(door_scores.begin(), door_scores.begin() + door_scores.size() / 2, door_scores.end());
  w.typical_door_score = door_scores[door_scores.size() / 2];
  return w;
}

std::vector<TrainingSample> CollectTrainingSamples(const DoorScene& scene, const std::vector<DoorHypothesis>& doors,
                                                   const SampleOptions& options, std::uint32_t image_seed) {
  std::vector<TrainingSample> out;
  for (const auto& d : doors) out.push_back({ComputeCues(scene, d), true});
  std::vector<DoorHypothesis> negatives;
  for (const DoorHypothesis& c : LinePairHypotheses(scene, {})) {
    double best_iou = 0;
    for (const auto& d : doors) best_iou = std::max(best_iou, HypothesisIou(c, d, scene.width, scene.height));
    if (best_iou >= options.positive_iou) {
      out.push_back({ComputeCues(scene, c), true});
    } else if (best_iou < options.negative_iou) {
      negatives.push_back(c);
    }
  }
  std::mt19937 rng(options.seed * 7919u + image_seed);
  std::shuffle(negatives.begin(), negatives.end(), rng);
  if (static_cast<int>(negatives.size()) > options.max_negatives_per_image) {
    negatives.resize(options.max_negatives_per_image);
  }
  for (int k = 0; k < options.random_negatives_per_image; ++k) {
    const DoorHypothesis r = UniformHypothesis(scene, 8.0, rng);
    double best_iou = 0;
    for (const auto& d : doors) best_iou = std::max(best_iou, HypothesisIou(r, d, scene.width, scene.height));
    if (best_iou < options.negative_iou) negatives.push_back(r);
  }
  for (const auto& n : negatives) out.push_back({ComputeCues(scene, n), false});
  return out;
}

}  // namespace otsv::doors
