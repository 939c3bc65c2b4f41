#pragma once

// `otsv eval doors` and `otsv train doors` (Ch. 5 of the dissertation): the door detectors
// of otsv/doors/detector.h on the simulator's door database or a YOLO folder.
//
// eval writes into --out:
//   detections_<method>.csv  image, x_l x_r y_lt y_lb y_rt y_rb, box, score, match
//   roc_<method>.csv         detection rate and false positives per image as the score
//                            threshold sweeps, one-to-one matching at box IoU 0.5 and 0.3
//   candidates_roc.csv       the line-pair candidates scored by E(d): TPR against FPR
//   table_5_1.csv            TP and FP of each method at its operating threshold
//   ablation.csv             (--ablation) single-cue and K1..K8 candidate-level EERs
//   ablation_roc.csv         (--ablation) the candidate ROC of each single cue and K
//   convergence.csv          (--convergence) mean best score against iteration
//   examples.csv, examples/  images drawn with one method's detections: hits, misses and
//                            false positives (the report's example page)
//   summary.json             metrics per method, timing, config
//
// --jobs N processes N images at once and --shard K/N the K-th block of the images (then
// `otsv eval merge`); both give the files and metrics of one --jobs 1 run.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "otsv/doors/adaboost.h"
#include "otsv/doors/boosted_trees.h"
#include "otsv/doors/cues.h"
#include "otsv/doors/detector.h"
#include "otsv/doors/weights.h"
#include "otsv/eval/door_dataset.h"
#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"

namespace otsv::eval {

struct DoorEvalOptions {
  std::filesystem::path db;  // empty: generate the simulator database into OUT/db
  int sim_n = 600;           // images of the generated database
  std::uint32_t sim_seed = 1;
  DoorDatasetOptions dataset;
  std::string split = "test";
  // adaboost, mcmc, ddmcmc, ddmcmc_90 (DDMCMC with the 90% early stop).
  std::vector<std::string> methods = {"adaboost", "mcmc", "ddmcmc", "ddmcmc_90"};
  std::filesystem::path weights;  // empty: the shipped default for the calibration
  // "calibrated" uses the floor homography when the data has one; "uncalibrated" never;
  // "both" runs DDMCMC both ways (Fig. 5.19) besides the methods.
  std::string calibration = "calibrated";
  bool ablation = false;
  bool convergence = false;
  int convergence_images = 10;
  int convergence_iterations = 2000;
  int max_images = 0;      // 0: all of the split
  int max_width_px = 320;  // larger images are scaled down to this width first
  doors::CueOptions scene;  // the scene's lines and cues (colour_edges: --colour-edges)
  doors::DetectorOptions detector;
  int jobs = 1;  // images in parallel
  Shard shard;   // this run's block of the images; a shard leaves the merge to eval merge
  std::ostream* progress = nullptr;

  bool Check(std::string* error) const;
};

struct DoorMethodResult {
  std::string method;
  int images = 0, gt_doors = 0, tp = 0, fp = 0;
  double detection_rate = 0, fp_per_image = 0;
  double detection_rate_iou30 = 0, fp_per_image_iou30 = 0;
  double detection_rate_at_005_fppi = 0;  // best rate on the ROC with <= 0.05 FP/image
  double fps = 0;       // images per second of thread CPU time, scene + detection, one core
  double fps_wall = 0;  // the same in wall time (slower on a loaded machine)
  double operating_threshold = 0;
};

struct DoorEvalResult {
  std::vector<DoorMethodResult> methods;
  double candidate_eer = 0;
  Summary summary;
  std::string BriefReport() const;
};

// A shard (options.shard.count > 1) writes its detections, examples and a state file for
// MergeDoorShards; its result and summary hold its own images only.
DoorEvalResult RunDoorEval(const DoorEvalOptions& options, const std::filesystem::path& out_dir);

// `otsv eval merge` of eval doors --db shards (ordered by shard index): what one run writes.
void MergeDoorShards(const std::vector<std::filesystem::path>& shard_dirs, const std::filesystem::path& out_dir);

struct DoorTrainOptions {
  std::filesystem::path db;  // empty: generate a simulator database into a temp folder
  int sim_n = 600;
  std::uint32_t sim_seed = 7;
  DoorDatasetOptions dataset;
  std::string split = "train";
  bool calibrated = true;
  doors::AdaboostOptions adaboost;
  doors::SampleOptions samples;
  doors::CueOptions scene;  // as DoorEvalOptions::scene
  int max_width_px = 320;
  // Hard negatives: after training, DDMCMC runs on every mining_stride-th training image
  // and its detections away from every door join the non-doors; then train again.
  int mining_rounds = 2;
  int mining_stride = 2;
  // The verifier (doors/weights.h): gradient-boosted trees (doors/boosted_trees.h) on the
  // final weights' DDMCMC detections of every training image; rounds 0 trains none.
  doors::BoostedTreesOptions verifier;
  // Non-empty: keep this file's cue weights and stumps (and its "training" record) and
  // train only the verifier.
  std::filesystem::path base_weights;
  std::string command_line;  // recorded in the weights file
  std::ostream* progress = nullptr;
};

struct DoorTrainResult {
  doors::DoorWeights weights;
  int images = 0, positives = 0, negatives = 0;  // positives, negatives: 0 with base_weights
  int verifier_doors = 0, verifier_non_doors = 0;
};

DoorTrainResult TrainDoorWeights(const DoorTrainOptions& options, const std::filesystem::path& out_weights);

}  // namespace otsv::eval
