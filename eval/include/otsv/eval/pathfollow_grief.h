#pragma once

// `otsv eval pathfollow --grief DIR`: the funnel-lane turn decision (Sec. 3.1.2, Eq. 3.1) on
// real place pairs seen in different seasons (GRIEF Stromovka, otsv/datasets/place_pairs.h).
//
// Each pair is a milestone image (summer, or month 01) and a current image of the same place
// (winter, or month MM) with the known horizontal offset dx = x(current) - x(milestone) of
// the same scene point. dx > 0: the scene appears shifted right in the current view, so the
// robot points left of the taught heading and must turn right. Up to 60 features (Sec. 3.4)
// are selected in the milestone image, put in correspondence with the current image by one
// of the methods below, and the funnel lane (vision only, beta = 1 in Eq. 3.1) gives the
// combined heading theta_d (positive: turn right). Inside a dead band around 0 the decision
// is "do not turn". The ground-truth dx is only used to score, never by a method.
//
// Metrics, per set and over all pairs, per method:
//   turn_direction_accuracy: the share of pairs with |dx| >= turn_min_dx_px (20) where the
//     decision is the sign of dx ("do not turn" counts as wrong);
//   dont_turn_share: the share of pairs with |dx| < still_max_dx_px (10) where the decision
//     is "do not turn".
//
// Methods (correspondence, then decision):
//   klt:         our KLT (Sec. 3.2) from the milestone's patches with no prior, as Sec. 3.3
//                establishes correspondence at a segment start; then the funnel lane.
//   shift_klt:   a coarse-to-fine global 2-D image shift (exhaustive ZNCC over a search
//                range at ~128 px width, of the intensity and of the vertically smoothed
//                |dI/dx| image, then +-2 px per finer level) as the KLT initial guess, then
//                our KLT with the gain model of Sec. 3.2, features whose displacement
//                disagrees with the global shift dropped; then the funnel lane. The default
//                method. Its parameters were chosen on summer/winter places 0-29 only.
//   sift_funnel: SIFT matches (Lowe ratio test) as correspondences, the best max_features
//                of them; then the funnel lane.
//   histogram:   the BearNav-style baseline: SIFT matches, the mode of their horizontal
//                shifts in a histogram; the decision is the sign of the mode shift, with the
//                same dead band (see dead_band_shift_px).

#include <opencv2/core/mat.hpp>

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"

namespace otsv::eval {

enum class GriefMethod { kKlt, kShiftKlt, kSiftFunnel, kHistogram };

// "klt", "shift_klt", "sift_funnel", "histogram".
std::string_view ToString(GriefMethod method);
// The inverse of ToString; throws InputError naming the unknown method and the valid ones.
GriefMethod ParseGriefMethod(std::string_view name);
// A comma-separated list ("klt,histogram"); throws InputError on an unknown or repeated
// name or an empty list.
std::vector<GriefMethod> ParseGriefMethods(std::string_view comma_separated);

// What the global shift search compares (method shift_klt).
enum class ShiftChannel {
  kIntensity,          // the grey image itself
  kGradientMagnitude,  // |grad I| of the blurred image
  kNormalizedGradient, // |grad I| divided by its local mean: every region's edges count alike
  kGradientX,          // signed dI/dx smoothed along y: vertical structures (tree trunks,
                       // posts) keep their polarity across seasons, foliage and snow do not
  kAbsGradientX,       // |dI/dx| smoothed along y
  kIntensityAndAbsGradientX,  // both, the mean of their ZNCCs
};
std::string_view ToString(ShiftChannel channel);

enum class TurnDecision { kLeft = -1, kNone = 0, kRight = 1 };
std::string_view ToString(TurnDecision decision);  // "left", "none", "right"

struct GriefTurnOptions {
  // A data root (the GRIEF sets are found under it, or under its pathfollow/ folder: every
  // sub-folder that holds pairs.csv or ground_truth/angles.txt), or one GRIEF folder of
  // either layout.
  std::filesystem::path grief_path;
  // Methods to run, side by side, on every pair. The metric `turn_direction_accuracy` is
  // that of shift_klt when it is listed, else of the first method listed.
  std::vector<GriefMethod> methods = {GriefMethod::kShiftKlt, GriefMethod::kKlt,
                                      GriefMethod::kSiftFunnel, GriefMethod::kHistogram};
  // Worker threads over pairs; the results do not depend on it.
  int jobs = 1;
  // Only the K-th of N contiguous blocks of the pairs (then eval merge).
  Shard shard;
  // Only the first this many pairs of every set (0: all); for quick runs and tests.
  int max_pairs_per_set = 0;
  // Progress lines ("[i/N] ...") go here; null for none.
  std::ostream* progress = nullptr;

  // --- scoring (the definitions)
  double turn_min_dx_px = 20.0;   // pairs scored for turn_direction_accuracy: |dx| >= this
  double still_max_dx_px = 10.0;  // pairs scored for dont_turn_share: |dx| < this

  // --- the funnel-lane decision
  // Maximum number of features per milestone image (Sec. 3.4: "a maximum of 60 features").
  int max_features = 60;
  // gamma of Sec. 3.1.2, pixels (of the original image) to radians. The GRIEF camera is not
  // calibrated; 1 mrad/px is about a 59 degree field of view over 1024 px. The decision's
  // sign does not depend on gamma and the dead band scales with it, so gamma only sets the
  // unit of the reported heading.
  double gamma_rad_per_px = 0.001;
  // beta of Eq. (3.1): 1, vision only (the pairs have no odometry).
  double beta = 1.0;
  // "Do not turn" when |theta_d| < gamma * dead_band_shift_px / (2 sqrt 2): the heading that
  // Eq. (3.1) gives for a uniform image shift of dead_band_shift_px when half the features
  // lie on each side of the image (each right-half feature then contributes
  // gamma * phi = gamma * shift / sqrt 2, each left-half one 0). 15 px sits between the
  // "still" (< 10 px) and "turn" (>= 20 px) classes. The histogram baseline's heading is
  // put on the same scale: gamma * mode_shift / (2 sqrt 2), so the same rule applies.
  double dead_band_shift_px = 15.0;

  // --- images and KLT
  // Images are processed at this width (aspect kept; 0: full size); feature coordinates are
  // scaled back to the original pixels for the funnel lane and the CSV.
  int working_width = 512;
  // Shi-Tomasi selection (Appendix A.2) in the milestone image, at working size.
  double min_eigenvalue = 20.0;
  double min_distance_px = 12.0;  // spreads the 60 features over the image
  // Our tracker (otsv/klt/tracker.h): window 7x7 (Sec. 3.4), the gain model of Sec. 3.2.
  int window_size = 7;
  int klt_pyramid_levels = 3;        // method klt: no prior, the pyramid alone has to reach
  int shift_klt_pyramid_levels = 2;  // shift_klt: the prior is close, fewer levels suffice
  // The tracker's affine dissimilarity check (Appendix A.3, tracker.h) and its limit (mean
  // absolute grey levels). Off by default for both KLT methods: across seasons the residue
  // of a correct match is far above the lighting-only limit of 12, and on the tuning set
  // (summer/winter places 0-29) the check dropped nearly every feature (shift_klt 0.19 ->
  // 0.74 turn accuracy without it, at the gradient-magnitude channel); shift_klt's gate
  // below takes its place as the outlier test.
  bool affine_check = false;
  double max_residue = 12.0;

  // --- global shift (shift_klt)
  // Chosen on the tuning set (summer/winter places 0-29; share of global shifts within
  // 35 px of dx: gradient magnitude 0.50, normalised gradient 0.37, intensity 0.63,
  // |dI/dx| 0.60, intensity and |dI/dx| together 0.83).
  ShiftChannel shift_channel = ShiftChannel::kIntensityAndAbsGradientX;
  // Search range as a fraction of the image width (horizontal) and height (vertical). The
  // GRIEF pairs have vertical offsets up to 89 of 384 px (the robot's pitch); on the tuning
  // set 0.25 instead of 0.15 got one more pair right (26 of 27).
  double max_shift_fraction_x = 0.35;
  double max_shift_fraction_y = 0.25;
  // The exhaustive search runs at about this width, then refines level by level (+-2 px).
  int shift_coarse_width = 128;
  // Features whose KLT displacement is farther than this (working px) from the global shift
  // are dropped (they converged on another structure). On the tuning set 6, 12 and 24 gave
  // 23, 25 and 25 of 27 pairs right; 24 keeps more features for the vote.
  double shift_gate_px = 24.0;

  // --- SIFT (histogram baseline and sift_funnel): cv::SIFT on the original image
  int sift_features = 1000;
  double sift_ratio = 0.8;          // Lowe's ratio test
  double histogram_bin_px = 10.0;   // bins centred on multiples of this

  bool Check(std::string* error) const;
};

// The outcome of one method on one pair.
struct GriefPairOutcome {
  TurnDecision decision = TurnDecision::kNone;
  double heading_right_rad = 0.0;  // theta_d of Eq. (3.1), or the histogram's equivalent
  int features_selected = 0;       // milestone features (or SIFT matches for histogram)
  int features_used = 0;           // correspondences the decision rests on
  double shift_estimate_px = 0.0;  // estimated image shift (original px): global shift for
                                   // shift_klt, median feature shift for klt / sift_funnel,
                                   // mode for histogram; NaN when nothing was matched
  double seconds = 0.0;            // wall time of this method on this pair
};

// Runs one method on one image pair (8-bit grey, same size): milestone first. Exposed for
// tests and drivers; RunGriefTurnEval calls it per pair. Throws InputError on empty images
// or different sizes, std::invalid_argument when !options.Check().
GriefPairOutcome DecideGriefPair(const cv::Mat& milestone_gray, const cv::Mat& current_gray,
                                 GriefMethod method, const GriefTurnOptions& options);

// The global horizontal and vertical image shift (current minus milestone, in the pixels of
// the images given) by coarse-to-fine ZNCC; exposed for tests.
struct GlobalShift {
  double dx_px = 0.0;
  double dy_px = 0.0;
  double score = 0.0;  // ZNCC at the optimum, finest level
};
GlobalShift EstimateGlobalShift(const cv::Mat& milestone_gray, const cv::Mat& current_gray,
                                const GriefTurnOptions& options);

struct GriefTurnResult {
  Summary summary;
  CsvTable pairs{{}};  // grief_pairs.csv: one row per pair and method
  CsvTable sets{{}};   // grief_sets.csv: one row per set (and "all") and method
  std::string BriefReport() const;
};

// Reads every GRIEF set found at options.grief_path, runs the methods on every pair and
// writes grief_pairs.csv, grief_sets.csv and summary.json (last) into out_dir. Throws
// InputError for a path with no GRIEF set, a bad set (place_pairs.h) or an unreadable image,
// std::invalid_argument when !options.Check().
GriefTurnResult RunGriefTurnEval(const GriefTurnOptions& options,
                                 const std::filesystem::path& out_dir);

// `otsv eval merge` of --grief shards (ordered by shard index): one run's files and metrics.
// The pairs are read again from the data folder that the shards' config names.
GriefTurnResult MergeGriefShards(const std::vector<std::filesystem::path>& shard_dirs,
                                 const std::filesystem::path& out_dir);

}  // namespace otsv::eval
