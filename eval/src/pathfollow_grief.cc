#include "otsv/eval/pathfollow_grief.h"

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/base/progress.h"
#include "otsv/datasets/place_pairs.h"
#include "otsv/image/image_io.h"
#include "otsv/image/pyramid.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"
#include "otsv/pathfollow/funnel_lane.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr GriefMethod kAllMethods[] = {GriefMethod::kKlt, GriefMethod::kShiftKlt,
                                       GriefMethod::kSiftFunnel, GriefMethod::kHistogram};

// The heading Eq. (3.1) gives for a uniform image shift s when half of the features lie on
// each side of the image: the right-half ones contribute gamma * phi = gamma * s / sqrt 2
// (for s > 0 and u_c > s / sqrt 2), the left-half ones 0; so theta_d = gamma * s / (2 sqrt 2).
constexpr double kShiftToHeading = 0.35355339059327373;  // 1 / (2 sqrt 2)

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

TurnDecision DecisionFromHeading(double heading, const GriefTurnOptions& o) {
  const double dead = o.gamma_rad_per_px * o.dead_band_shift_px * kShiftToHeading;
  if (std::abs(heading) < dead) return TurnDecision::kNone;
  return heading > 0 ? TurnDecision::kRight : TurnDecision::kLeft;
}

// Zero-mean normalised cross-correlation of a (milestone) and b (current) over their
// overlap when b is displaced by (sx, sy): a(x, y) is compared with b(x + sx, y + sy), so a
// positive sx means the scene appears shifted right in b (dx = x(current) - x(milestone)).
// Multi-channel images (CV_32FC2..4) give the mean of the per-channel ZNCCs.
double ZnccAt(const cv::Mat& a, const cv::Mat& b, int sx, int sy) {
  const int cn = a.channels();
  const int x0 = std::max(0, -sx), x1 = std::min(a.cols, b.cols - sx);
  const int y0 = std::max(0, -sy), y1 = std::min(a.rows, b.rows - sy);
  if (x1 - x0 < 4 || y1 - y0 < 4) return -1.0;
  double sa[4] = {}, sb[4] = {}, saa[4] = {}, sbb[4] = {}, sab[4] = {};
  for (int y = y0; y < y1; ++y) {
    const float* pa = a.ptr<float>(y);
    const float* pb = b.ptr<float>(y + sy) + static_cast<std::ptrdiff_t>(sx) * cn;
    for (int k = 0; k < cn; ++k) {
      float ra = 0, rb = 0, raa = 0, rbb = 0, rab = 0;  // per row in float, summed in double
      for (int x = x0; x < x1; ++x) {
        const float va = pa[x * cn + k], vb = pb[x * cn + k];
        ra += va;
        rb += vb;
        raa += va * va;
        rbb += vb * vb;
        rab += va * vb;
      }
      sa[k] += ra;
      sb[k] += rb;
      saa[k] += raa;
      sbb[k] += rbb;
      sab[k] += rab;
    }
  }
  const double n = static_cast<double>(x1 - x0) * (y1 - y0);
  double total = 0;
  for (int k = 0; k < cn; ++k) {
    const double cov = sab[k] - sa[k] * sb[k] / n;
    const double va = saa[k] - sa[k] * sa[k] / n, vb = sbb[k] - sb[k] * sb[k] / n;
    total += (va <= 1e-9 || vb <= 1e-9) ? -1.0 : cov / std::sqrt(va * vb);
  }
  return total / cn;
}

// The image the shift search compares, CV_32F.
cv::Mat ShiftChannelImage(const cv::Mat& gray, ShiftChannel channel) {
  cv::Mat f;
  gray.convertTo(f, CV_32F);
  if (channel == ShiftChannel::kIntensity) return f;
  if (channel == ShiftChannel::kIntensityAndAbsGradientX) {
    cv::Mat both;
    cv::merge(std::vector<cv::Mat>{f, ShiftChannelImage(gray, ShiftChannel::kAbsGradientX)}, both);
    return both;
  }
  cv::GaussianBlur(f, f, cv::Size(0, 0), 1.0);
  if (channel == ShiftChannel::kGradientX || channel == ShiftChannel::kAbsGradientX) {
    cv::Mat gx;
    cv::Sobel(f, gx, CV_32F, 1, 0, 3);
    if (channel == ShiftChannel::kAbsGradientX) gx = cv::abs(gx);
    // Smoothing along y over about a twentieth of the height keeps vertical structures and
    // averages out short, texture-like ones.
    cv::GaussianBlur(gx, gx, cv::Size(0, 0), 0.5, std::max(1.0, gray.rows / 20.0));
    return gx;
  }
  cv::Mat gx, gy, mag;
  cv::Sobel(f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  if (channel == ShiftChannel::kGradientMagnitude) return mag;
  // Local mean over about a tenth of the image width.
  const int k = std::max(3, (gray.cols / 10) | 1);
  cv::Mat local;
  cv::boxFilter(mag, local, CV_32F, cv::Size(k, k));
  cv::Mat out;
  cv::divide(mag, local + 4.0f, out);
  return out;
}

// Everything one pair needs, computed once and shared by the methods.
class PairContext {
 public:
  PairContext(const cv::Mat& milestone, const cv::Mat& current, const GriefTurnOptions& o)
      : o_(o), milestone_(milestone), current_(current) {
    if (milestone.empty() || current.empty()) throw InputError("grief: empty image");
    if (milestone.type() != CV_8UC1 || current.type() != CV_8UC1) {
      throw InputError("grief: images must be 8-bit grey");
    }
    if (milestone.size() != current.size()) {
      throw InputError(fmt::format("grief: current image {}x{} differs from the milestone's {}x{}",
                                   current.cols, current.rows, milestone.cols, milestone.rows));
    }
    if (o.working_width > 0 && o.working_width < milestone.cols) {
      scale_ = static_cast<double>(milestone.cols) / o.working_width;
      const cv::Size ws(o.working_width,
                        std::max(16, static_cast<int>(std::lround(milestone.rows / scale_))));
      cv::resize(milestone, work_m_, ws, 0, 0, cv::INTER_AREA);
      cv::resize(current, work_c_, ws, 0, 0, cv::INTER_AREA);
      scale_ = static_cast<double>(milestone.cols) / ws.width;
    } else {
      work_m_ = milestone;
      work_c_ = current;
    }
    principal_x_ = (milestone.cols - 1) / 2.0;
  }

  GriefPairOutcome Run(GriefMethod method) {
    const auto t0 = Clock::now();
    double shared_s = 0;  // time of shared work done for this method (SIFT)
    GriefPairOutcome out;
    switch (method) {
      case GriefMethod::kKlt: out = RunKlt(false); break;
      case GriefMethod::kShiftKlt: out = RunKlt(true); break;
      case GriefMethod::kSiftFunnel: shared_s = EnsureSift(); out = RunSiftFunnel(); break;
      case GriefMethod::kHistogram: shared_s = EnsureSift(); out = RunHistogram(); break;
    }
    // SIFT is computed once per pair; each SIFT method is charged its full cost.
    out.seconds = Seconds(t0, Clock::now()) + shared_s;
    return out;
  }

 private:
  // x at working size -> u of Sec. 3.1 in original pixels (relative to the principal point,
  // taken as the image centre: the camera is not calibrated).
  double ToU(float x_work) const { return (x_work + 0.5) * scale_ - 0.5 - principal_x_; }

  void EnsureFeatures() {
    if (features_ready_) return;
    klt::SelectorOptions sel;
    sel.max_features = o_.max_features;  // Sec. 3.4
    sel.window_size = o_.window_size;
    sel.min_eigenvalue = o_.min_eigenvalue;
    sel.min_distance_px = o_.min_distance_px;
    sel.border_px = std::max(8, o_.window_size);
    for (const auto& f : klt::SelectFeatures(work_m_, sel)) features_.push_back(f.pt);
    const int levels = std::max(o_.klt_pyramid_levels, o_.shift_klt_pyramid_levels);
    pyr_m_.Build(work_m_, levels);
    pyr_c_.Build(work_c_, levels);
    features_ready_ = true;
  }

  GriefPairOutcome FunnelOutcome(const std::vector<pathfollow::FeaturePair>& pairs,
                                 int selected) const {
    GriefPairOutcome out;
    out.features_selected = selected;
    out.features_used = static_cast<int>(pairs.size());
    // Eq. (3.1) with beta = 1 (vision only); theta_o = 0 since there is no odometry.
    out.heading_right_rad =
        pathfollow::CombinedHeadingRight(pairs, o_.gamma_rad_per_px, o_.beta, 0.0);
    out.decision = DecisionFromHeading(out.heading_right_rad, o_);
    std::vector<double> shifts;
    for (const auto& p : pairs) shifts.push_back(p.u_current_px - p.u_milestone_px);
    out.shift_estimate_px = Median(shifts);
    return out;
  }

  GriefPairOutcome RunKlt(bool with_shift) {
    EnsureFeatures();
    klt::TrackerOptions to;
    to.window_size = o_.window_size;
    to.pyramid_levels = with_shift ? o_.shift_klt_pyramid_levels : o_.klt_pyramid_levels;
    to.gain_model = klt::GainModel::kDissertation;  // Sec. 3.2
    to.affine_check = o_.affine_check;
    to.max_residue = o_.max_residue;
    klt::Tracker tracker(to);
    std::vector<klt::TrackResult> results(features_.size());
    GlobalShift shift;
    std::vector<cv::Point2f> guess;
    if (with_shift) {
      shift = EstimateGlobalShift(work_m_, work_c_, o_);
      for (const cv::Point2f& p : features_) {
        guess.emplace_back(p.x + static_cast<float>(shift.dx_px),
                           p.y + static_cast<float>(shift.dy_px));
      }
    }
    tracker.Track(pyr_m_, pyr_c_, features_, results, guess);
    std::vector<pathfollow::FeaturePair> pairs;
    for (std::size_t i = 0; i < features_.size(); ++i) {
      if (results[i].status != klt::TrackStatus::kTracked) continue;
      if (with_shift) {
        const double ex = results[i].pt.x - features_[i].x - shift.dx_px;
        const double ey = results[i].pt.y - features_[i].y - shift.dy_px;
        if (std::hypot(ex, ey) > o_.shift_gate_px) continue;
      }
      pairs.push_back({ToU(results[i].pt.x), ToU(features_[i].x)});
    }
    GriefPairOutcome out = FunnelOutcome(pairs, static_cast<int>(features_.size()));
    if (with_shift) out.shift_estimate_px = shift.dx_px * scale_;
    return out;
  }

  // Returns the seconds SIFT took when it was computed earlier for another method (so that
  // each SIFT method is charged its full cost), 0 when computed now (the caller's clock
  // already holds that time).
  double EnsureSift() {
    if (sift_ready_) return sift_seconds_;
    const auto t0 = Clock::now();
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create(o_.sift_features);
    std::vector<cv::KeyPoint> kp_m, kp_c;
    cv::Mat desc_m, desc_c;
    sift->detectAndCompute(milestone_, cv::noArray(), kp_m, desc_m);
    sift->detectAndCompute(current_, cv::noArray(), kp_c, desc_c);
    if (!desc_m.empty() && !desc_c.empty() && kp_c.size() >= 2) {
      cv::BFMatcher matcher(cv::NORM_L2);
      std::vector<std::vector<cv::DMatch>> knn;
      matcher.knnMatch(desc_m, desc_c, knn, 2);
      for (const auto& m : knn) {
        if (m.size() < 2) continue;
        const double ratio = m[0].distance / std::max(1e-9f, m[1].distance);
        if (ratio < o_.sift_ratio) {  // Lowe's ratio test
          const cv::KeyPoint& km = kp_m[static_cast<std::size_t>(m[0].queryIdx)];
          sift_matches_.push_back(
              {km.pt, kp_c[static_cast<std::size_t>(m[0].trainIdx)].pt, ratio, km.response});
        }
      }
    }
    // Best ratio first. Ties (exact matches, ratio 0) by the keypoint's strength, not by
    // position: a position order would take the first max_features from one side of the
    // image, and the funnel lane needs features on both sides (Sec. 3.1.1, Fig. 3.3).
    std::sort(sift_matches_.begin(), sift_matches_.end(), [](const SiftMatch& a, const SiftMatch& b) {
      if (a.ratio != b.ratio) return a.ratio < b.ratio;
      if (a.response != b.response) return a.response > b.response;
      if (a.m.x != b.m.x) return a.m.x < b.m.x;
      return a.m.y < b.m.y;
    });
    sift_ready_ = true;
    sift_seconds_ = Seconds(t0, Clock::now());
    return 0.0;
  }

  GriefPairOutcome RunSiftFunnel() const {
    std::vector<pathfollow::FeaturePair> pairs;
    for (const SiftMatch& s : sift_matches_) {
      if (static_cast<int>(pairs.size()) >= o_.max_features) break;
      pairs.push_back({s.c.x - principal_x_, s.m.x - principal_x_});
    }
    return FunnelOutcome(pairs, static_cast<int>(sift_matches_.size()));
  }

  // BearNav-style histogram vote: bins of histogram_bin_px centred on multiples of it; the
  // mode bin's centre is the shift. Ties go to the bin nearest 0 (then the left one).
  GriefPairOutcome RunHistogram() const {
    GriefPairOutcome out;
    out.features_selected = static_cast<int>(sift_matches_.size());
    std::map<long, int> bins;
    for (const SiftMatch& s : sift_matches_) {
      ++bins[std::lround((s.c.x - s.m.x) / o_.histogram_bin_px)];
    }
    if (bins.empty()) {
      out.shift_estimate_px = std::nan("");
      return out;
    }
    long best = 0;
    int best_count = -1;
    for (const auto& [k, n] : bins) {
      if (n > best_count || (n == best_count && std::labs(k) < std::labs(best))) {
        best = k;
        best_count = n;
      }
    }
    out.features_used = best_count;
    out.shift_estimate_px = static_cast<double>(best) * o_.histogram_bin_px;
    out.heading_right_rad = o_.gamma_rad_per_px * out.shift_estimate_px * kShiftToHeading;
    out.decision = DecisionFromHeading(out.heading_right_rad, o_);
    return out;
  }

  struct SiftMatch {
    cv::Point2f m, c;
    double ratio;
    float response;  // of the milestone keypoint
  };

  const GriefTurnOptions& o_;
  cv::Mat milestone_, current_, work_m_, work_c_;
  double scale_ = 1.0;
  double principal_x_ = 0.0;
  bool features_ready_ = false;
  std::vector<cv::Point2f> features_;
  image::Pyramid pyr_m_, pyr_c_;
  bool sift_ready_ = false;
  double sift_seconds_ = 0.0;
  std::vector<SiftMatch> sift_matches_;
};

struct GriefSet {
  std::string name;
  fs::path dir;
  datasets::PlacePairSet pairs;
};

bool IsGriefFolder(const fs::path& d) {
  return fs::is_regular_file(d / "pairs.csv") || fs::is_regular_file(d / "ground_truth" / "angles.txt");
}

std::vector<GriefSet> FindGriefSets(const fs::path& path) {
  if (path.empty()) throw InputError("grief: no data path given");
  if (!fs::is_directory(path)) throw InputError(path, "not a folder");
  std::vector<fs::path> dirs;
  if (IsGriefFolder(path)) {
    dirs.push_back(path);
  } else {
    for (const fs::path& base : {path, path / "pathfollow"}) {
      if (!fs::is_directory(base)) continue;
      std::vector<fs::path> found;
      for (const auto& e : fs::directory_iterator(base)) {
        if (e.is_directory() && IsGriefFolder(e.path())) found.push_back(e.path());
      }
      std::sort(found.begin(), found.end());
      dirs.insert(dirs.end(), found.begin(), found.end());
    }
  }
  if (dirs.empty()) {
    throw InputError(path, "no GRIEF set: expected pairs.csv or ground_truth/angles.txt in it, "
                           "in a sub-folder of it or of its pathfollow/ folder");
  }
  std::vector<GriefSet> sets;
  for (const fs::path& d : dirs) {
    sets.push_back({d.filename().string(), d, datasets::ReadGriefFolder(d)});
  }
  return sets;
}

struct Tally {
  int pairs = 0, turn_pairs = 0, turn_correct = 0, turn_none = 0, turn_wrong_side = 0;
  int still_pairs = 0, still_none = 0, within_35px = 0, shift_estimates = 0;
  std::vector<double> abs_shift_error;
  double seconds = 0;
  double Accuracy() const { return turn_pairs ? static_cast<double>(turn_correct) / turn_pairs : std::nan(""); }
  double DontTurnShare() const { return still_pairs ? static_cast<double>(still_none) / still_pairs : std::nan(""); }
  double Within35() const { return pairs ? static_cast<double>(within_35px) / pairs : std::nan(""); }
};

// NaN is not JSON; nlohmann writes it as null, which is what a missing share should read.
nlohmann::json JsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

std::string_view ToString(GriefMethod method) {
  switch (method) {
    case GriefMethod::kKlt: return "klt";
    case GriefMethod::kShiftKlt: return "shift_klt";
    case GriefMethod::kSiftFunnel: return "sift_funnel";
    case GriefMethod::kHistogram: return "histogram";
  }
  return "?";
}

GriefMethod ParseGriefMethod(std::string_view name) {
  for (GriefMethod m : kAllMethods) {
    if (ToString(m) == name) return m;
  }
  throw InputError(fmt::format("unknown GRIEF method '{}' (valid: klt, shift_klt, sift_funnel, histogram)", name));
}

std::vector<GriefMethod> ParseGriefMethods(std::string_view list) {
  std::vector<GriefMethod> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view name = list.substr(start, comma - start);
    const GriefMethod m = ParseGriefMethod(name);
    if (std::find(out.begin(), out.end(), m) != out.end()) {
      throw InputError(fmt::format("GRIEF method '{}' listed twice", name));
    }
    out.push_back(m);
    start = comma + 1;
  }
  return out;
}

std::string_view ToString(ShiftChannel channel) {
  switch (channel) {
    case ShiftChannel::kIntensity: return "intensity";
    case ShiftChannel::kGradientMagnitude: return "gradient_magnitude";
    case ShiftChannel::kNormalizedGradient: return "normalized_gradient";
    case ShiftChannel::kGradientX: return "gradient_x";
    case ShiftChannel::kAbsGradientX: return "abs_gradient_x";
    case ShiftChannel::kIntensityAndAbsGradientX: return "intensity_and_abs_gradient_x";
  }
  return "?";
}

std::string_view ToString(TurnDecision d) {
  switch (d) {
    case TurnDecision::kLeft: return "left";
    case TurnDecision::kNone: return "none";
    case TurnDecision::kRight: return "right";
  }
  return "?";
}

bool GriefTurnOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (methods.empty()) return fail("--methods: at least one method");
  for (std::size_t i = 0; i < methods.size(); ++i) {
    for (std::size_t j = i + 1; j < methods.size(); ++j) {
      if (methods[i] == methods[j]) return fail("--methods: a method listed twice");
    }
  }
  if (jobs < 1) return fail("--jobs must be >= 1");
  if (max_pairs_per_set < 0) return fail("max_pairs_per_set must be >= 0");
  if (!(turn_min_dx_px > 0) || !(still_max_dx_px > 0)) return fail("dx thresholds must be > 0");
  if (max_features < 1) return fail("max_features must be >= 1");
  if (!(gamma_rad_per_px > 0)) return fail("gamma must be > 0");
  if (!(beta >= 0 && beta <= 1)) return fail("beta must be in [0, 1] (Eq. 3.1)");
  if (!(dead_band_shift_px >= 0)) return fail("dead_band_shift_px must be >= 0");
  if (working_width != 0 && working_width < 64) return fail("working_width must be 0 or >= 64");
  if (window_size < 3 || window_size % 2 == 0) return fail("window_size must be odd and >= 3");
  if (klt_pyramid_levels < 0 || klt_pyramid_levels > 6 || shift_klt_pyramid_levels < 0 ||
      shift_klt_pyramid_levels > 6) {
    return fail("pyramid levels must be 0..6");
  }
  if (!(min_eigenvalue > 0) || !(min_distance_px >= 0) || !(max_residue > 0)) {
    return fail("min_eigenvalue and max_residue must be > 0, min_distance_px >= 0");
  }
  if (!(max_shift_fraction_x > 0 && max_shift_fraction_x < 0.9) ||
      !(max_shift_fraction_y >= 0 && max_shift_fraction_y < 0.9)) {
    return fail("shift search fractions must be in (0, 0.9) and [0, 0.9)");
  }
  if (shift_coarse_width < 16) return fail("shift_coarse_width must be >= 16");
  if (!(shift_gate_px > 0)) return fail("shift_gate_px must be > 0");
  if (sift_features < 1 || !(sift_ratio > 0 && sift_ratio <= 1)) {
    return fail("sift_features must be >= 1 and sift_ratio in (0, 1]");
  }
  if (!(histogram_bin_px > 0)) return fail("histogram_bin_px must be > 0");
  return true;
}

GlobalShift EstimateGlobalShift(const cv::Mat& milestone, const cv::Mat& current,
                                const GriefTurnOptions& o) {
  if (milestone.empty() || milestone.size() != current.size()) {
    throw InputError("grief: global shift needs two images of the same size");
  }
  // Levels from fine (0) to coarse, halving until about shift_coarse_width.
  std::vector<cv::Mat> lm = {ShiftChannelImage(milestone, o.shift_channel)};
  std::vector<cv::Mat> lc = {ShiftChannelImage(current, o.shift_channel)};
  while (lm.back().cols / 2 >= o.shift_coarse_width && lm.back().rows / 2 >= 8) {
    cv::Mat a, b;
    cv::resize(lm.back(), a, cv::Size(lm.back().cols / 2, lm.back().rows / 2), 0, 0, cv::INTER_AREA);
    cv::resize(lc.back(), b, cv::Size(lc.back().cols / 2, lc.back().rows / 2), 0, 0, cv::INTER_AREA);
    lm.push_back(a);
    lc.push_back(b);
  }
  const int top = static_cast<int>(lm.size()) - 1;
  const cv::Mat& am = lm[static_cast<std::size_t>(top)];
  const cv::Mat& ac = lc[static_cast<std::size_t>(top)];
  const int rx = static_cast<int>(o.max_shift_fraction_x * am.cols);
  const int ry = static_cast<int>(o.max_shift_fraction_y * am.rows);
  int bx = 0, by = 0;
  double best = -2.0;
  for (int sy = -ry; sy <= ry; ++sy) {
    for (int sx = -rx; sx <= rx; ++sx) {
      const double s = ZnccAt(am, ac, sx, sy);
      // Ties (rare in floating point) go to the smaller shift: the loop order is fixed.
      if (s > best) {
        best = s;
        bx = sx;
        by = sy;
      }
    }
  }
  for (int level = top - 1; level >= 0; --level) {
    const cv::Mat& a = lm[static_cast<std::size_t>(level)];
    const cv::Mat& c = lc[static_cast<std::size_t>(level)];
    const int cx = 2 * bx, cy = 2 * by;
    best = -2.0;
    for (int sy = cy - 2; sy <= cy + 2; ++sy) {
      for (int sx = cx - 2; sx <= cx + 2; ++sx) {
        const double s = ZnccAt(a, c, sx, sy);
        if (s > best) {
          best = s;
          bx = sx;
          by = sy;
        }
      }
    }
  }
  return {static_cast<double>(bx), static_cast<double>(by), best};
}

GriefPairOutcome DecideGriefPair(const cv::Mat& milestone, const cv::Mat& current,
                                 GriefMethod method, const GriefTurnOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument("grief options: " + error);
  PairContext ctx(milestone, current, options);
  return ctx.Run(method);
}

namespace {

// One pair of one set: the unit of --jobs and --shard.
struct GriefJob {
  std::size_t set;
  const datasets::PlacePair* pair;
};

std::vector<GriefJob> GriefJobs(const std::vector<GriefSet>& sets, int max_pairs_per_set) {
  std::vector<GriefJob> jobs;
  for (std::size_t si = 0; si < sets.size(); ++si) {
    const auto& pairs = sets[si].pairs.pairs;
    const std::size_t n = max_pairs_per_set > 0 ? std::min(pairs.size(), static_cast<std::size_t>(max_pairs_per_set))
                                                : pairs.size();
    for (std::size_t k = 0; k < n; ++k) jobs.push_back({si, &pairs[k]});
  }
  return jobs;
}

constexpr const char* kGriefShardStateFile = "grief_shard_state.json";

// The pairs' outcomes into the two tables and summary.json (one run, or the merged shards).
// `outcomes[job][method index]`; `config`: the summary's config.
GriefTurnResult SummariseGrief(const std::vector<GriefMethod>& methods, double turn_min_dx_px, double still_max_dx_px,
                               const std::vector<GriefSet>& sets, const std::vector<GriefJob>& jobs,
                               const std::vector<std::vector<GriefPairOutcome>>& outcomes, nlohmann::json config,
                               const fs::path& out_dir);

}  // namespace

namespace {

GriefTurnResult SummariseGrief(const std::vector<GriefMethod>& methods, double turn_min_dx_px, double still_max_dx_px,
                               const std::vector<GriefSet>& sets, const std::vector<GriefJob>& jobs,
                               const std::vector<std::vector<GriefPairOutcome>>& outcomes, nlohmann::json config,
                               const fs::path& out_dir) {
  GriefTurnResult out;
  out.pairs = CsvTable({"set", "place", "label", "dx_px", "dy_px", "method", "decision",
                        "correct", "heading_right_rad", "features_selected", "features_used",
                        "shift_estimate_px", "ms"});
  const std::size_t nm = methods.size();
  std::vector<std::vector<Tally>> tallies(sets.size() + 1, std::vector<Tally>(nm));  // last: all
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const datasets::PlacePair& p = *jobs[j].pair;
    for (std::size_t mi = 0; mi < nm; ++mi) {
      const GriefPairOutcome& r = outcomes[j][mi];
      const bool turn = std::abs(p.dx_px) >= turn_min_dx_px;
      const bool still = std::abs(p.dx_px) < still_max_dx_px;
      const TurnDecision truth = p.dx_px > 0 ? TurnDecision::kRight : TurnDecision::kLeft;
      const char* correct = "";  // scored only in the two classes
      if (turn) correct = r.decision == truth ? "1" : "0";
      else if (still) correct = r.decision == TurnDecision::kNone ? "1" : "0";
      for (Tally* t : {&tallies[jobs[j].set][mi], &tallies[sets.size()][mi]}) {
        ++t->pairs;
        t->seconds += r.seconds;
        if (turn) {
          ++t->turn_pairs;
          if (r.decision == truth) ++t->turn_correct;
          else if (r.decision == TurnDecision::kNone) ++t->turn_none;
          else ++t->turn_wrong_side;
        }
        if (still) {
          ++t->still_pairs;
          if (r.decision == TurnDecision::kNone) ++t->still_none;
        }
        if (std::isfinite(r.shift_estimate_px)) {
          ++t->shift_estimates;
          const double err = std::abs(r.shift_estimate_px - p.dx_px);
          t->abs_shift_error.push_back(err);
          if (err <= 35.0) ++t->within_35px;
        }
      }
      out.pairs.AddRow({sets[jobs[j].set].name, p.place, p.label, FormatNumber(p.dx_px),
                        p.dy_px ? FormatNumber(*p.dy_px) : "", std::string(ToString(methods[mi])),
                        std::string(ToString(r.decision)), correct, FormatNumber(r.heading_right_rad),
                        std::to_string(r.features_selected), std::to_string(r.features_used),
                        FormatNumber(r.shift_estimate_px), FormatNumber(r.seconds * 1e3, 4)});
    }
  }

  out.sets = CsvTable({"set", "method", "pairs", "turn_pairs", "turn_correct", "turn_none",
                       "turn_wrong_side", "turn_direction_accuracy", "still_pairs", "still_none",
                       "dont_turn_share", "shift_within_35px_share", "median_abs_shift_error_px",
                       "ms_per_pair"});
  nlohmann::json& metrics = out.summary.metrics;
  nlohmann::json& timing = out.summary.timing;
  std::size_t default_mi = 0;
  for (std::size_t mi = 0; mi < nm; ++mi) {
    if (methods[mi] == GriefMethod::kShiftKlt) default_mi = mi;
  }
  for (std::size_t si = 0; si <= sets.size(); ++si) {
    const std::string set_name = si < sets.size() ? sets[si].name : "all";
    for (std::size_t mi = 0; mi < nm; ++mi) {
      const Tally& t = tallies[si][mi];
      const std::string method(ToString(methods[mi]));
      const double ms = t.pairs ? 1e3 * t.seconds / t.pairs : std::nan("");
      out.sets.AddRow({set_name, method, std::to_string(t.pairs), std::to_string(t.turn_pairs),
                       std::to_string(t.turn_correct), std::to_string(t.turn_none),
                       std::to_string(t.turn_wrong_side), FormatNumber(t.Accuracy()),
                       std::to_string(t.still_pairs), std::to_string(t.still_none),
                       FormatNumber(t.DontTurnShare()), FormatNumber(t.Within35()),
                       FormatNumber(Median(t.abs_shift_error)), FormatNumber(ms, 4)});
      if (si == sets.size()) {
        metrics["turn_direction_accuracy_" + method] = JsonNumber(t.Accuracy());
        metrics["dont_turn_share_" + method] = JsonNumber(t.DontTurnShare());
        metrics["shift_within_35px_share_" + method] = JsonNumber(t.Within35());
        timing["ms_per_pair_" + method] = JsonNumber(ms);
        if (mi == default_mi) {
          metrics["turn_direction_accuracy"] = JsonNumber(t.Accuracy());
          metrics["dont_turn_share"] = JsonNumber(t.DontTurnShare());
          metrics["pairs"] = t.pairs;
          metrics["turn_pairs"] = t.turn_pairs;
          metrics["still_pairs"] = t.still_pairs;
        }
      } else {
        metrics["turn_direction_accuracy_" + method + "_" + set_name] = JsonNumber(t.Accuracy());
        metrics["dont_turn_share_" + method + "_" + set_name] = JsonNumber(t.DontTurnShare());
      }
    }
  }
  metrics["default_method"] = std::string(ToString(methods[default_mi]));
  timing["note"] = "ms_per_pair: wall time of one method on one pair at one thread, image "
                   "decoding excluded; the SIFT methods each include the full SIFT cost";

  out.summary.config = std::move(config);
  EnsureOutputDir(out_dir);
  out.pairs.Write(out_dir / "grief_pairs.csv");
  out.sets.Write(out_dir / "grief_sets.csv");
  return out;
}

}  // namespace

GriefTurnResult RunGriefTurnEval(const GriefTurnOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw std::invalid_argument("grief options: " + error);
  const auto t_start = Clock::now();
  std::vector<GriefSet> sets = FindGriefSets(o.grief_path);

  const std::vector<GriefJob> jobs = GriefJobs(sets, o.max_pairs_per_set);
  // This shard's block of the pairs.
  const std::size_t begin = o.shard.BlockBegin(jobs.size()), end = o.shard.BlockEnd(jobs.size());

  // outcomes[job][method index]
  std::vector<std::vector<GriefPairOutcome>> outcomes(jobs.size());
  std::vector<std::optional<std::string>> failures(jobs.size());
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);  // parallelism is ours, over pairs; OpenCV stays on one core per pair
  Progress progress("grief turn", end - begin, o.progress);
  std::mutex progress_mutex;
  std::atomic<std::size_t> next{begin};
  auto worker = [&] {
    for (std::size_t j = next++; j < end; j = next++) {
      try {
        const cv::Mat m = image::ReadImage(jobs[j].pair->image_a, image::ColorMode::kGray);
        const cv::Mat c = image::ReadImage(jobs[j].pair->image_b, image::ColorMode::kGray);
        if (m.size() != c.size()) {
          throw InputError(jobs[j].pair->image_b,
                           fmt::format("size {}x{} differs from the milestone image {} ({}x{})",
                                       c.cols, c.rows, jobs[j].pair->image_a.string(), m.cols, m.rows));
        }
        PairContext ctx(m, c, o);
        for (GriefMethod method : o.methods) outcomes[j].push_back(ctx.Run(method));
      } catch (const std::exception& e) {
        failures[j] = e.what();
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress.Tick();
    }
  };
  const int nthreads = std::min<int>(o.jobs, std::max<int>(1, static_cast<int>(end - begin)));
  std::vector<std::thread> threads;
  for (int t = 1; t < nthreads; ++t) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  cv::setNumThreads(saved_threads);
  for (std::size_t j = begin; j < end; ++j) {
    if (failures[j]) throw InputError(*failures[j]);  // the first failing pair, in file order
  }

  nlohmann::json methods = nlohmann::json::array();
  for (GriefMethod m : o.methods) methods.push_back(std::string(ToString(m)));
  nlohmann::json set_json = nlohmann::json::array();
  for (const GriefSet& s : sets) {
    set_json.push_back({{"name", s.name}, {"dir", s.dir.string()},
                        {"pairs", s.pairs.pairs.size()}});
  }
  nlohmann::json config = {
      {"grief_path", o.grief_path.string()},
      {"sets", set_json},
      {"methods", methods},
      {"max_pairs_per_set", o.max_pairs_per_set},
      {"turn_min_dx_px", o.turn_min_dx_px},
      {"still_max_dx_px", o.still_max_dx_px},
      {"max_features", o.max_features},
      {"gamma_rad_per_px", o.gamma_rad_per_px},
      {"beta", o.beta},
      {"dead_band_shift_px", o.dead_band_shift_px},
      {"dead_band_heading_rad", o.gamma_rad_per_px * o.dead_band_shift_px * kShiftToHeading},
      {"working_width", o.working_width},
      {"min_eigenvalue", o.min_eigenvalue},
      {"min_distance_px", o.min_distance_px},
      {"window_size", o.window_size},
      {"klt_pyramid_levels", o.klt_pyramid_levels},
      {"shift_klt_pyramid_levels", o.shift_klt_pyramid_levels},
      {"affine_check", o.affine_check},
      {"max_residue", o.max_residue},
      {"gain_model", "dissertation (Sec. 3.2)"},
      {"shift_channel", std::string(ToString(o.shift_channel))},
      {"max_shift_fraction_x", o.max_shift_fraction_x},
      {"max_shift_fraction_y", o.max_shift_fraction_y},
      {"shift_coarse_width", o.shift_coarse_width},
      {"shift_gate_px", o.shift_gate_px},
      {"sift_features", o.sift_features},
      {"sift_ratio", o.sift_ratio},
      {"histogram_bin_px", o.histogram_bin_px},
      {"definitions",
       {{"dx", "x(current) - x(milestone) of the same scene point, original pixels; > 0: turn right"},
        {"turn_direction_accuracy", "share of pairs with |dx| >= turn_min_dx_px whose decision is "
                                    "the sign of dx; 'none' counts as wrong"},
        {"dont_turn_share", "share of pairs with |dx| < still_max_dx_px decided 'none'"},
        {"decision", "'none' when |theta_d| < gamma * dead_band_shift_px / (2 sqrt 2), else the "
                     "sign of theta_d (Eq. 3.1, beta = 1); histogram: theta = gamma * mode / (2 sqrt 2)"},
        {"shift_within_35px_share", "share of pairs whose shift estimate is within 35 px of dx "
                                    "(the upstream GRIEF registration criterion), a diagnostic"}}}};

  if (!o.shard.All()) {
    // The shard's outcomes, exact, for eval merge; its own tables cover its pairs only.
    config["shard"] = o.shard.ToString();
    nlohmann::json rows = nlohmann::json::array();
    for (std::size_t j = begin; j < end; ++j) {
      nlohmann::json per_method = nlohmann::json::array();
      for (const GriefPairOutcome& r : outcomes[j]) {
        per_method.push_back({static_cast<int>(r.decision), JsonNumber(r.heading_right_rad), r.features_selected,
                              r.features_used, JsonNumber(r.shift_estimate_px), r.seconds});
      }
      rows.push_back(per_method);
    }
    EnsureOutputDir(out_dir);
    WriteFileAtomic(out_dir / kGriefShardStateFile,
                    nlohmann::json({{"format", "otsv-grief-shard-state"},
                                    {"version", 1},
                                    {"begin", begin},
                                    {"end", end},
                                    {"jobs", jobs.size()},
                                    {"outcomes", rows}})
                            .dump() +
                        "\n");
  }
  std::vector<GriefJob> own(jobs.begin() + static_cast<std::ptrdiff_t>(begin), jobs.begin() + static_cast<std::ptrdiff_t>(end));
  std::vector<std::vector<GriefPairOutcome>> own_outcomes(outcomes.begin() + static_cast<std::ptrdiff_t>(begin),
                                                          outcomes.begin() + static_cast<std::ptrdiff_t>(end));
  GriefTurnResult out = SummariseGrief(o.methods, o.turn_min_dx_px, o.still_max_dx_px, sets, own, own_outcomes,
                                       std::move(config), out_dir);
  out.summary.timing["total_s"] = Seconds(t_start, Clock::now());
  out.summary.timing["jobs"] = o.jobs;
  WriteSummary(out_dir, out.summary);  // last: its presence marks a complete output
  return out;
}

GriefTurnResult MergeGriefShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  const Summary first = ReadSummary(shard_dirs.front() / "summary.json");
  nlohmann::json config = first.config;
  std::vector<GriefMethod> methods;
  double turn_min_dx_px = 0, still_max_dx_px = 0;
  std::vector<GriefSet> sets;
  std::vector<GriefJob> jobs;
  try {
    for (const auto& m : config.at("methods")) methods.push_back(ParseGriefMethod(m.get<std::string>()));
    turn_min_dx_px = config.at("turn_min_dx_px").get<double>();
    still_max_dx_px = config.at("still_max_dx_px").get<double>();
    // The pairs are read again from the data (which the shards' machines shared).
    sets = FindGriefSets(config.at("grief_path").get<std::string>());
    jobs = GriefJobs(sets, config.at("max_pairs_per_set").get<int>());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(shard_dirs.front() / "summary.json", std::string("config: ") + e.what());
  }
  std::vector<std::vector<GriefPairOutcome>> outcomes(jobs.size());
  std::size_t next = 0;
  double total_s = 0;
  for (const fs::path& dir : shard_dirs) {
    const fs::path path = dir / kGriefShardStateFile;
    const nlohmann::json state = ReadJsonFile(path, "the shard state (not an eval pathfollow --grief --shard output?)");
    try {
      const std::size_t begin = state.at("begin").get<std::size_t>(), end = state.at("end").get<std::size_t>();
      if (state.at("format") != "otsv-grief-shard-state" || state.at("jobs").get<std::size_t>() != jobs.size() ||
          begin != next || end < begin || end > jobs.size() || state.at("outcomes").size() != end - begin) {
        throw InputError(path, fmt::format("not pairs {}.. of the {} pairs the data holds now", next, jobs.size()));
      }
      for (std::size_t j = begin; j < end; ++j) {
        const auto& per_method = state["outcomes"][j - begin];
        if (per_method.size() != methods.size()) throw InputError(path, "outcomes: not one per method");
        for (const auto& x : per_method) {
          GriefPairOutcome r;
          const int d = x.at(0).get<int>();
          if (d < -1 || d > 1) throw InputError(path, "outcomes: decision not -1, 0 or 1");
          r.decision = static_cast<TurnDecision>(d);
          r.heading_right_rad = x.at(1).is_null() ? std::nan("") : x.at(1).get<double>();
          r.features_selected = x.at(2).get<int>();
          r.features_used = x.at(3).get<int>();
          r.shift_estimate_px = x.at(4).is_null() ? std::nan("") : x.at(4).get<double>();
          r.seconds = x.at(5).get<double>();
          outcomes[j].push_back(r);
        }
      }
      next = end;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path, std::string("malformed shard state: ") + e.what());
    }
    total_s += ReadSummary(dir / "summary.json").timing.value("total_s", 0.0);
  }
  if (next != jobs.size()) throw InputError(shard_dirs.back(), "the shards end before the last pair");
  config.erase("shard");
  config.erase("command");
  config["merged_shards"] = shard_dirs.size();
  GriefTurnResult out =
      SummariseGrief(methods, turn_min_dx_px, still_max_dx_px, sets, jobs, outcomes, std::move(config), out_dir);
  out.summary.timing["total_s_sum_over_shards"] = total_s;
  WriteSummary(out_dir, out.summary);
  return out;
}

std::string GriefTurnResult::BriefReport() const {
  const auto& m = summary.metrics;
  std::string s = fmt::format("GRIEF turn direction ({} pairs, {} with |dx| >= 20 px):",
                              m.value("pairs", 0), m.value("turn_pairs", 0));
  for (const auto& name : summary.config.value("methods", nlohmann::json::array())) {
    const std::string n = name.get<std::string>();
    const auto acc = m.value("turn_direction_accuracy_" + n, nlohmann::json());
    const auto still = m.value("dont_turn_share_" + n, nlohmann::json());
    s += fmt::format(" {} {}/{};", n, acc.is_number() ? fmt::format("{:.3f}", acc.get<double>()) : "n/a",
                     still.is_number() ? fmt::format("{:.2f}", still.get<double>()) : "n/a");
  }
  s += " (accuracy / do-not-turn share)";
  return s;
}

}  // namespace otsv::eval
