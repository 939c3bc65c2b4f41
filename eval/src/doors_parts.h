#pragma once

// Internal to eval/src/doors*.cc: what `otsv eval doors` keeps of each image, and how it
// turns into the output files. One run, its --jobs threads and its --shard parts all go
// through the same two steps, so that the merged shards write what one run writes:
//   1. each image gives its detections, candidates and convergence traces (doors.cc);
//   2. FinishDoorEval builds the ROCs, tables and summary from the parts, in image order
//      (doors_summary.cc). A shard writes its parts to shard_state.json instead of
//      finishing; MergeDoorShards reads them back and finishes.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/weights.h"
#include "otsv/eval/doors.h"
#include "otsv/eval/output.h"

namespace otsv::eval::door_parts {

enum class Match { kTp, kFp, kIgnored };

struct ScoredMatch {
  double score = 0;
  Match m50 = Match::kFp, m30 = Match::kFp;
};

// A line-pair candidate scored by its cues, labelled by box IoU >= 0.5 with a door.
struct Candidate {
  doors::CueVector cues{};
  bool door = false;
};

// One method over a set of images, in image order.
struct MethodPart {
  int images = 0;
  double cpu_s = 0, wall_s = 0;  // scene + detection, summed over images
  std::vector<ScoredMatch> scored;
  std::vector<std::vector<std::string>> rows;  // detections_<method>.csv rows
};

// Fig. 5.14 on one image: per variant, the best score after each iteration.
struct ConvergenceTrace {
  std::vector<std::vector<double>> best;  // [variant][iteration]
  std::vector<double> seconds;            // [variant] wall time of the chain
};

// An image drawn with its detections for the report (examples/).
struct Example {
  std::string file;      // relative to the output folder
  std::string image;
  std::string category;  // false_positive, missed or hit
  int tp = 0, fp = 0, missed = 0;
};

// The convergence variants (Fig. 5.14), in the order of ConvergenceTrace::best.
struct ConvergenceVariant {
  const char* name;
  bool ddmcmc;
  bool weighted;
};
inline constexpr ConvergenceVariant kConvergenceVariants[] = {{"mcmc_weighted", false, true},
                                                              {"ddmcmc_weighted", true, true},
                                                              {"mcmc_unweighted", false, false},
                                                              {"ddmcmc_unweighted", true, false}};
// Examples drawn per category.
inline constexpr int kExamplesPerCategory = 4;

struct DoorEvalParts {
  std::vector<MethodPart> methods;  // in DoorEvalSetup::methods order
  std::vector<Candidate> candidates;
  std::vector<ConvergenceTrace> convergence;  // this part's convergence images, in order
  std::vector<Example> examples;  // per category, at most kExamplesPerCategory, image order
  int gt_doors = 0;               // labelled doors of the images not skipped
  int skipped_images = 0;

  // Appends `later` (the parts of later images).
  void Append(DoorEvalParts later);
};

// What the whole run shares; the same in every shard.
struct DoorEvalSetup {
  std::vector<std::string> methods;       // incl. ddmcmc_uncalibrated with --calibration both
  std::vector<double> thresholds;         // the operating threshold of each method
  doors::DoorWeights weights;             // for the candidate scores and the K order
  std::string example_method;             // drawn in examples/ (empty: none)
  bool ablation = false;
  bool convergence = false;
  int convergence_images = 0;  // of the whole run (the shards' traces add up to it)
  int convergence_iterations = 0;
  cv::Size image_size;         // for the timing keys
  nlohmann::json config;       // summary.json's config
};

// Writes every output file but the example images (already there) and summary.json;
// returns the result with its summary (not yet written).
DoorEvalResult FinishDoorEval(const DoorEvalSetup& setup, const DoorEvalParts& parts,
                       const std::filesystem::path& out_dir);

// A shard's setup and parts into shard_dir/door_shard_state.json (doubles exact) and its
// weights into shard_dir/door_shard_weights.json; read back by ReadShardState, which throws
// InputError naming the file when one is missing or malformed.
void WriteShardState(const DoorEvalSetup& setup, const DoorEvalParts& parts, const std::filesystem::path& shard_dir);
void ReadShardState(const std::filesystem::path& shard_dir, DoorEvalSetup* setup, DoorEvalParts* parts);

inline constexpr const char* kShardStateFile = "door_shard_state.json";
inline constexpr const char* kShardWeightsFile = "door_shard_weights.json";

}  // namespace otsv::eval::door_parts
