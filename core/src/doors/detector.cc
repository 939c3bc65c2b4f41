#include "otsv/doors/detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "otsv/base/error.h"

namespace otsv::doors {
namespace {

constexpr double kLogSqrt2Pi = 0.91893853320467274178;

double LogGauss(double d, double sigma) { return -d * d / (2 * sigma * sigma) - kLogSqrt2Pi - std::log(sigma); }

double LogSumExp(const std::vector<double>& v) {
  if (v.empty()) return -std::numeric_limits<double>::infinity();
  const double m = *std::max_element(v.begin(), v.end());
  if (!std::isfinite(m)) return m;
  double sum = 0;
  for (double x : v) sum += std::exp(x - m);
  return m + std::log(sum);
}

bool Overlaps(const DoorHypothesis& d, const std::vector<DoorHypothesis>& excluded, double frac) {
  for (const auto& e : excluded) {
    const double overlap = std::min(d.x_r, e.x_r) - std::max(d.x_l, e.x_l);
    if (overlap > frac * std::min(d.Width(), e.Width())) return true;
  }
  return false;
}

// The data-driven proposal of Eq. (5.26)-(5.28) as an independence sampler with a density,
// so that the Metropolis-Hastings ratio of Eq. (5.25) can be evaluated exactly.
class DataDrivenProposal {
 public:
  DataDrivenProposal(const DoorScene& s, const McmcOptions& o) : s_(s), o_(o) {
    for (std::size_t i = 0; i < s.candidates.size(); ++i) {
      for (std::size_t j = i + 1; j < s.candidates.size(); ++j) {
        const double w = s.candidates[j].MeanX() - s.candidates[i].MeanX();
        if (w >= o.min_width_px) pairs_.emplace_back(s.candidates[i].MeanX(), s.candidates[j].MeanX());
      }
    }
    terms_.reserve(pairs_.size());
  }
  bool empty() const { return pairs_.empty(); }

  DoorHypothesis Sample(std::mt19937& rng) const {
    // q(l): a pair of candidate lines, uniformly; q(x | l): Gaussian about it (Eq. 5.27).
    std::uniform_int_distribution<std::size_t> pick(0, pairs_.size() - 1);
    std::normal_distribution<double> nx(0.0, o_.delta_x_px), ny(0.0, o_.delta_y_px);
    const auto& [xl, xr] = pairs_[pick(rng)];
    DoorHypothesis d;
    d.x_l = xl + nx(rng);
    d.x_r = xr + nx(rng);
    d.y_lt = TopStar(d.x_l) + ny(rng);
    d.y_rt = TopStar(d.x_r) + ny(rng);
    d.y_lb = BottomStar(d.x_l) + ny(rng);
    d.y_rb = BottomStar(d.x_r) + ny(rng);
    return d;
  }

  double LogDensity(const DoorHypothesis& d) {
    terms_.clear();
    for (const auto& [xl, xr] : pairs_) {
      terms_.push_back(LogGauss(d.x_l - xl, o_.delta_x_px) + LogGauss(d.x_r - xr, o_.delta_x_px));
    }
    const double log_x = LogSumExp(terms_) - std::log(static_cast<double>(pairs_.size()));
    return log_x + LogGauss(d.y_lt - TopStar(d.x_l), o_.delta_y_px) + LogGauss(d.y_rt - TopStar(d.x_r), o_.delta_y_px) +
           LogGauss(d.y_lb - BottomStar(d.x_l), o_.delta_y_px) + LogGauss(d.y_rb - BottomStar(d.x_r), o_.delta_y_px);
  }

 private:
  int Column(double x) const { return std::clamp(static_cast<int>(std::lround(x)), 0, s_.width - 1); }
  // y_k^+: L_t where the lintel is seen, 0 where it is occluded (Eq. 5.28).
  double TopStar(double x) const { return s_.top_y[Column(x)]; }
  // y_k^-: L_f; where it is unknown, the bottom of the nearest candidate line.
  double BottomStar(double x) const {
    const double f = s_.floor_y[Column(x)];
    if (!std::isnan(f)) return f;
    double best = std::numeric_limits<double>::infinity(), y = s_.height - 1.0;
    for (const auto& c : s_.candidates) {
      if (std::abs(c.MeanX() - x) < best) {
        best = std::abs(c.MeanX() - x);
        y = c.BottomY();
      }
    }
    return y;
  }

  const DoorScene& s_;
  const McmcOptions& o_;
  std::vector<std::pair<double, double>> pairs_;
  std::vector<double> terms_;
};

std::vector<DoorHypothesis> Suppress(std::vector<DoorHypothesis> hyps, double iou, int width, int height) {
  std::sort(hyps.begin(), hyps.end(), [](const DoorHypothesis& a, const DoorHypothesis& b) { return a.score > b.score; });
  std::vector<DoorHypothesis> kept;
  for (const auto& h : hyps) {
    bool ok = true;
    for (const auto& k : kept) {
      if (HypothesisIou(h, k, width, height) > iou) {
        ok = false;
        break;
      }
    }
    if (ok) kept.push_back(h);
  }
  return kept;
}

}  // namespace

std::string ToString(DetectorMethod method) {
  switch (method) {
    case DetectorMethod::kAdaboost:
      return "adaboost";
    case DetectorMethod::kMcmc:
      return "mcmc";
    case DetectorMethod::kDdmcmc:
      return "ddmcmc";
  }
  return "?";
}

DetectorMethod ParseDetectorMethod(const std::string& name) {
  if (name == "adaboost") return DetectorMethod::kAdaboost;
  if (name == "mcmc") return DetectorMethod::kMcmc;
  if (name == "ddmcmc") return DetectorMethod::kDdmcmc;
  throw std::invalid_argument("unknown door detector '" + name + "' (adaboost, mcmc, ddmcmc, ddmcmc_90)");
}

std::string ToString(DoorConfidence confidence) {
  switch (confidence) {
    case DoorConfidence::kVote:
      return "vote";
    case DoorConfidence::kVerify:
      return "verify";
    case DoorConfidence::kScore:
      break;
  }
  return "score";
}

DoorConfidence ParseDoorConfidence(const std::string& name) {
  if (name == "score") return DoorConfidence::kScore;
  if (name == "vote") return DoorConfidence::kVote;
  if (name == "verify") return DoorConfidence::kVerify;
  throw std::invalid_argument("unknown door confidence '" + name + "' (score, vote or verify)");
}

namespace {
// What DetectDoors reports as its detections' score: E, the stumps' vote or the verifier.
enum class Reported { kScore, kVote, kVerifier };

Reported ReportedBy(const DetectorOptions& o, const DoorWeights& weights) {
  if (o.method != DetectorMethod::kAdaboost && o.confidence == DoorConfidence::kVerify) return Reported::kVerifier;
  const bool vote = o.method == DetectorMethod::kAdaboost || o.confidence == DoorConfidence::kVote;
  return vote && !weights.stumps.empty() ? Reported::kVote : Reported::kScore;
}

// The vote as 0.5 (1 + margin) and the verifier's probability, both in [0, 1] with 0.5 for
// "door"; E otherwise.
double ReportedScore(Reported r, const DoorWeights& weights, const CueVector& cues) {
  switch (r) {
    case Reported::kVote: return 0.5 * (1.0 + weights.StumpMargin(cues));
    case Reported::kVerifier: return weights.VerifierProbability(cues);
    case Reported::kScore: break;
  }
  return weights.Score(cues);
}
}  // namespace

double OperatingThreshold(const DetectorOptions& options, const DoorWeights& weights) {
  return ReportedBy(options, weights) != Reported::kScore ? 0.5 : weights.threshold;
}

void RequireVerifier(const DetectorOptions& options, const DoorWeights& weights, const std::filesystem::path& source) {
  if (ReportedBy(options, weights) == Reported::kVerifier && weights.verifier.empty()) {
    throw InputError(source, "verifier: none, which --confidence verify needs (otsv train doors trains one)");
  }
}

DetectorOptions DetectorOptionsFor(const std::string& method, DetectorOptions base) {
  const bool early = method == "ddmcmc_90";
  base.method = ParseDetectorMethod(early ? "ddmcmc" : method);
  base.mcmc.early_stop_fraction = early ? 0.9 : 0.0;
  return base;
}

DoorHypothesis UniformHypothesis(const DoorScene& s, double min_width_px, std::mt19937& rng) {
  std::uniform_real_distribution<double> ux(0.0, s.width - 1.0);
  std::uniform_real_distribution<double> top(0.0, std::max(1.0, s.horizon_row));
  std::uniform_real_distribution<double> bottom(std::min(s.height - 2.0, s.horizon_row), s.height - 1.0);
  DoorHypothesis d;
  for (int tries = 0; tries < 100; ++tries) {
    d.x_l = ux(rng);
    d.x_r = ux(rng);
    if (d.x_l > d.x_r) std::swap(d.x_l, d.x_r);
    if (d.x_r - d.x_l >= min_width_px) break;
  }
  d.y_lt = top(rng);
  d.y_rt = top(rng);
  d.y_lb = bottom(rng);
  d.y_rb = bottom(rng);
  return d;
}

std::vector<DoorHypothesis> LinePairHypotheses(const DoorScene& s, const LinePairOptions& o) {
  std::vector<DoorHypothesis> out;
  for (std::size_t i = 0; i < s.candidates.size(); ++i) {
    for (std::size_t j = i + 1; j < s.candidates.size(); ++j) {
      const LineSegment& l = s.candidates[i];
      const LineSegment& r = s.candidates[j];
      const double w = r.MeanX() - l.MeanX();
      if (w < o.min_width_px || w > o.max_width_frac * s.width) continue;
      DoorHypothesis d;
      d.x_l = l.MeanX();
      d.x_r = r.MeanX();
      d.y_lt = l.TopY();
      d.y_lb = l.BottomY();
      d.y_rt = r.TopY();
      d.y_rb = r.BottomY();
      out.push_back(d);
    }
  }
  return out;
}

DoorHypothesis RunChain(const DoorScene& s, const DoorWeights& weights, DetectorMethod method,
                        const McmcOptions& o, const std::vector<DoorHypothesis>& excluded, std::mt19937* rng,
                        ChainTrace* trace) {
  auto score = [&](DoorHypothesis* d) {
    // Both edges inside the image (the database labels only whole doors; Sec. 5.1's
    // model has both vertical lines in view).
    if (d->x_r - d->x_l < o.min_width_px || d->x_l < 0 || d->x_r > s.width - 1.0 || Overlaps(*d, excluded, 0.2)) {
      d->cues = {};
      d->score = 0;
      return;
    }
    d->cues = ComputeCues(s, *d);
    d->score = weights.Score(d->cues);
  };
  DataDrivenProposal dd(s, o);
  const bool data_driven = method == DetectorMethod::kDdmcmc && !dd.empty();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_real_distribution<double> step(-o.local_step_px, o.local_step_px);

  DoorHypothesis cur = data_driven ? dd.Sample(*rng) : UniformHypothesis(s, o.min_width_px, *rng);
  score(&cur);
  DoorHypothesis best = cur;
  int rejections = 0;
  if (trace != nullptr) trace->best_score.clear();
  int it = 0;
  for (; it < o.max_iterations; ++it) {
    DoorHypothesis next;
    double log_q_ratio = 0;  // log q(S | S') - log q(S' | S)
    if (u01(*rng) < o.p_local) {
      // Symmetric local move: all parameters at once (Sec. 5.5).
      next = cur;
      for (double* p : {&next.x_l, &next.x_r, &next.y_lt, &next.y_lb, &next.y_rt, &next.y_rb}) *p += step(*rng);
    } else if (data_driven) {
      next = dd.Sample(*rng);
      log_q_ratio = dd.LogDensity(cur) - dd.LogDensity(next);
    } else {
      next = UniformHypothesis(s, o.min_width_px, *rng);
    }
    score(&next);
    // Eq. (5.24)/(5.25) with p = exp(E / T).
    const double log_a = (next.score - cur.score) / o.temperature + log_q_ratio;
    if (log_a >= 0 || std::log(u01(*rng)) < log_a) {
      cur = next;
      rejections = 0;
    } else {
      ++rejections;
    }
    if (cur.score > best.score) best = cur;
    if (trace != nullptr) trace->best_score.push_back(best.score);
    if (rejections >= o.max_consecutive_rejections) break;
    if (o.early_stop_fraction > 0 && best.score >= o.early_stop_fraction * weights.typical_door_score) break;
  }
  if (trace != nullptr) trace->iterations = std::min(it + 1, o.max_iterations);
  return best;
}

std::vector<DoorHypothesis> DetectDoors(const DoorScene& s, const DoorWeights& weights, const DetectorOptions& o,
                                        ChainTrace* trace) {
  const Reported reported = ReportedBy(o, weights);
  if (reported == Reported::kVerifier && weights.verifier.empty()) {
    throw std::invalid_argument("door confidence 'verify' needs weights with a verifier (otsv train doors adds one)");
  }
  if (o.method == DetectorMethod::kAdaboost) {
    const double min_score = o.min_score >= 0 ? o.min_score : 0.35;
    std::vector<DoorHypothesis> hyps;
    for (DoorHypothesis d : LinePairHypotheses(s, {o.mcmc.min_width_px, 0.95})) {
      d.cues = ComputeCues(s, d);
      // Eq. (5.21) as a score in [0, 1]: sign >= 0 is score >= 0.5.
      d.score = ReportedScore(reported, weights, d.cues);
      if (d.score >= min_score) hyps.push_back(d);
    }
    auto kept = Suppress(std::move(hyps), o.nms_iou, s.width, s.height);
    if (static_cast<int>(kept.size()) > o.max_doors) kept.resize(o.max_doors);
    return kept;
  }
  const double min_score = o.min_score >= 0 ? o.min_score : std::max(0.0, weights.threshold - 0.1);
  std::mt19937 rng(o.seed);
  std::vector<DoorHypothesis> found;
  for (int k = 0; k < o.max_doors; ++k) {
    DoorHypothesis d = RunChain(s, weights, o.method, o.mcmc, found, &rng, k == 0 ? trace : nullptr);
    // Score 0: the chain never left the excluded zones or invalid states.
    if (d.score <= 0 || d.score < min_score) break;
    found.push_back(d);
  }
  if (reported != Reported::kScore) {
    std::vector<DoorHypothesis> voted;
    for (DoorHypothesis& d : found) {
      d.score = ReportedScore(reported, weights, d.cues);
      if (d.score >= o.min_vote) voted.push_back(d);
    }
    return voted;
  }
  return found;
}

}  // namespace otsv::doors
