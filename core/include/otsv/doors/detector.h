#pragma once

// Door detectors of Sec. 5.4-5.5 of the dissertation:
//   - kAdaboost: the earlier line-pair classifier [24]: every pair of door-candidate
//     vertical lines is a hypothesis with the lines' own end points, scored by the strong
//     classifier of Eq. (5.21) over the cue stumps; non-maximum suppression.
//   - kMcmc: the score E(d) maximised by a Metropolis-Hastings chain with uniform
//     proposals (global: all six parameters drawn uniformly; local: all six moved by a
//     uniform step), Eq. (5.24).
//   - kDdmcmc: the same chain whose global proposals are data driven: x_l, x_r near
//     door-candidate lines (Eq. 5.26-5.27), the tops near the topmost horizontal line L_t
//     (0 when the lintel is occluded) and the bottoms near the wall-floor boundary L_f
//     (Eq. 5.28), accepted by Eq. (5.25).
// The chains stop after a number of consecutive rejections, or (early stop) once the best
// score reaches a fraction of the score of a typical training door ("90% maximised",
// Sec. 5.9). Several doors are found one after the other, the zone of each found door
// excluded from the next search, until the best score is below a threshold (Sec. 5.5).

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/door_model.h"
#include "otsv/doors/weights.h"

namespace otsv::doors {

enum class DetectorMethod { kAdaboost, kMcmc, kDdmcmc };
// "adaboost", "mcmc", "ddmcmc".
std::string ToString(DetectorMethod method);
// Throws std::invalid_argument for another name.
DetectorMethod ParseDetectorMethod(const std::string& name);

struct McmcOptions {
  int max_iterations = 3000;
  // Sec. 5.5: stop when this many proposals in a row were rejected.
  int max_consecutive_rejections = 250;
  // p(d | I) = exp(E(d) / temperature) for the acceptance ratio of Eq. (5.24).
  double temperature = 0.02;
  // Share of local moves (all six parameters moved by up to local_step_px).
  double p_local = 0.4;
  double local_step_px = 4.0;
  // Eq. (5.27) and (5.28): spreads of the data-driven proposals.
  double delta_x_px = 2.0;
  double delta_y_px = 3.0;
  // Early stop once the best score >= early_stop_fraction * typical_door_score of the
  // weights; 0 disables it (full maximisation).
  double early_stop_fraction = 0.0;
  double min_width_px = 8.0;
};

// What a chain's detections (kMcmc, kDdmcmc) report as their score:
//   - kScore: E(d) of Eq. (5.8), which the chain maximises;
//   - kVote (ours): the strong classifier of Eq. (5.21) on the detection's cues, as
//     0.5 (1 + margin) in [0, 1] (>= 0.5: the classifier says door), the line-pair
//     method's score. It needs weights with stumps (else the score stays E). The line-pair
//     vote does better than E at low false-positive rates (README, "Door detection"), and
//     ranking the chains' detections by it does too.
//   - kVerify (ours): the weights' verifier (weights.h), gradient-boosted trees trained on
//     DDMCMC's own detections, as its probability of a door in [0, 1] (>= 0.5: door); it
//     needs weights with a verifier (DetectDoors throws std::invalid_argument otherwise).
//     It ranks the chains' detections best (README).
// With kVote and kVerify the chain still maximises E and the sequential search still
// stops on E; the classifier only ranks what was found. The line-pair method (kAdaboost)
// reports its stumps' vote whatever this says.
enum class DoorConfidence { kScore, kVote, kVerify };
// "score", "vote", "verify".
std::string ToString(DoorConfidence confidence);
// Throws std::invalid_argument for another name.
DoorConfidence ParseDoorConfidence(const std::string& name);

struct DetectorOptions {
  DetectorMethod method = DetectorMethod::kDdmcmc;
  McmcOptions mcmc;
  DoorConfidence confidence = DoorConfidence::kScore;
  // With kVote or kVerify: detections whose vote (or probability) is below this are dropped (after the
  // search, so a dropped door's zone is still excluded from the next chain); 0 keeps all.
  double min_vote = 0.0;
  int max_doors = 3;
  // The sequential search stops at a door scoring below this; < 0: the weights' threshold
  // less 0.1 (so that a ROC can sweep thresholds above it).
  double min_score = -1.0;
  // Two detections overlapping more than this (box IoU) are one (line-pair NMS, and the
  // excluded zone of the sequential search as a fraction of the width).
  double nms_iou = 0.3;
  std::uint32_t seed = 1;
};

// `base` with the method of a name the evals and the runner take: "adaboost", "mcmc",
// "ddmcmc" (full maximisation) or "ddmcmc_90" (DDMCMC with the 90%-maximised early stop,
// Sec. 5.9). Throws std::invalid_argument for another name.
DetectorOptions DetectorOptionsFor(const std::string& method, DetectorOptions base);

// The score from which a detection of DetectDoors says "door": 0.5 where it reports a
// classifier's vote (kAdaboost or kVote with weights that have stumps, kVerify), else the
// weights' operating threshold on E.
double OperatingThreshold(const DetectorOptions& options, const DoorWeights& weights);

// Throws InputError naming `source` (where the weights came from) when `options` ask for
// the verifier (kVerify with a chain method) and `weights` have none; callers check before
// their first image (DetectDoors itself throws std::invalid_argument).
void RequireVerifier(const DetectorOptions& options, const DoorWeights& weights, const std::filesystem::path& source);

// The best score after each iteration of one chain (Fig. 5.14).
struct ChainTrace {
  std::vector<double> best_score;
  int iterations = 0;
};

// Finds doors left to right in order of discovery; each with its score and cues.
// `trace` (optional) records the first chain.
std::vector<DoorHypothesis> DetectDoors(const DoorScene& scene, const DoorWeights& weights,
                                        const DetectorOptions& options, ChainTrace* trace = nullptr);

// One chain of kMcmc or kDdmcmc from a random start, avoiding the x intervals of
// `excluded` doors; returns the best state visited (score and cues filled in).
DoorHypothesis RunChain(const DoorScene& scene, const DoorWeights& weights, DetectorMethod method,
                        const McmcOptions& options, const std::vector<DoorHypothesis>& excluded, std::mt19937* rng,
                        ChainTrace* trace = nullptr);

struct LinePairOptions {
  double min_width_px = 8.0;
  double max_width_frac = 0.95;  // of the image width
};
// Every pair of door-candidate lines as a hypothesis with the lines' end points (the
// candidates of [24]); score and cues not filled in.
std::vector<DoorHypothesis> LinePairHypotheses(const DoorScene& scene, const LinePairOptions& options);

// A hypothesis drawn uniformly: columns over the image, tops above the horizon, bottoms
// below it, at least min_width_px wide.
DoorHypothesis UniformHypothesis(const DoorScene& scene, double min_width_px, std::mt19937& rng);

}  // namespace otsv::doors
