#pragma once

// `otsv eval person` (issue 6): BSFS stereo person following (Ch. 4), measured
//   --seq DIR:  open loop on a stereo sequence with ground truth (`otsv sim person` output,
//               or any folder in that format): BSFS beside OpenCV CamShift (the
//               dissertation's comparison, Sec. 4.5), KCF and CSRT, all initialised from the
//               first ground-truth box, on the left images; OTB-style metrics
//               (tracking_metrics.h);
//   --otb DIR:  the same metrics on OTB's mono sequences (BSFS's tracking mode on one camera,
//               motion only, the three baselines, and the stored STRUCK / MEEM / MUSTer
//               results);
//   --sim person_follow: closed loop, the robot driven by the BSFS command (Eq. 4.5)
//               through the simulator's stereo rig (Sec. 4.5's trials).

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"
#include "otsv/person/bsfs.h"
#include "otsv/sim/person.h"

namespace otsv::eval {

// The OpenCV trackers run beside BSFS.
std::vector<std::string> PersonBaselineNames();  // camshift, kcf, csrt

struct PersonSeqOptions {
  person::BsfsOptions bsfs;
  std::vector<std::string> baselines = PersonBaselineNames();
  // Also run BSFS without the first box: it finds the person itself (face, motion).
  bool bsfs_auto = true;
  int jobs = 1;  // trackers in parallel; the results do not depend on it (their measured speed does)
  Shard shard;   // only the trackers i with i % N == K - 1 (of Trackers()); then eval merge
  std::ostream* progress = nullptr;
  bool Check(std::string* error) const;
  // The run's trackers in table order: bsfs, bsfs_auto (when on), the baselines.
  std::vector<std::string> Trackers() const;
};

struct PersonOtbOptions {
  person::BsfsOptions bsfs = [] {
    person::BsfsOptions o;
    o.use_face = false;            // a couple walking: not the face of one person
    o.track_motion_check = true;   // one camera: motion only
    // OTB's people are small (Crossing's is 17 x 50 px): denser, weaker features.
    o.track_min_features = 3;
    o.top_up_selector.min_distance_px = 3.0;
    o.top_up_selector.min_eigenvalue = 5.0;
    o.top_up_selector.border_px = 4;
    // No cap on a top-up's new features: the motion check drops an intruder's, and the
    // cap halved Couple's precision (0.643 to 0.150).
    o.top_up_max_share = 0;
    return o;
  }();
  std::vector<std::string> baselines = PersonBaselineNames();
  std::vector<std::string> references = {"STRUCK", "MEEM", "MUSTer"};
  // Items (a tracker on a sequence: the stored results a sequence has, BSFS, the baselines)
  // in parallel; the results do not depend on it (the measured speeds do).
  int jobs = 1;
  Shard shard;  // only the items i with i % N == K - 1 (round-robin); then eval merge
  std::ostream* progress = nullptr;
  bool Check(std::string* error) const;
  // A sequence's trackers in table order (lower case): references, bsfs_mono, baselines.
  std::vector<std::string> Trackers() const;
};

struct PersonSimOptions {
  std::string scenario = "person_follow";
  int trials = 10;
  std::uint32_t seed = 1;
  double duration_s = 300.0;  // Sec. 4.5: "approximately five minutes"
  int other_walkers = 3;
  bool walkers_yield = true;  // sim::PersonFollowOptions::walkers_yield
  int width_px = 320;
  int height_px = 240;
  person::BsfsOptions bsfs;
  // Who drives the robot: BSFS from the images (kBsfs), or the perfect follower of
  // otsv/sim/person_sequence.h from the ground truth, keeping perfect_distance_m from the
  // person (kPerfect; no vision: what the robot's limits allow on the scenario).
  enum class Follower { kBsfs, kPerfect };
  Follower follower = Follower::kBsfs;
  double perfect_distance_m = 2.0;
  // Start BSFS from the person's true box in the first frame (the dissertation's person
  // faced the robot to initialise, Sec. 4.5; persons 1 and 5 here rarely face it). Off:
  // BSFS must find the person itself (face or motion).
  bool init_from_truth = true;
  // Success (ours; Sec. 4.5 gives none; otsv/sim/person.h, FollowJudge): the person's
  // torso never leaves the left image, nor the person the following distance, for longer
  // than lost_timeout_s at a time.
  sim::FollowCriterion criterion;
  // Every this many frames a line of trial_NN.csv.
  int log_every = 10;
  int jobs = 1;  // trials in parallel; the results do not depend on it
  Shard shard;   // only the trials i with i % N == K - 1 (round-robin); then eval merge
  std::ostream* progress = nullptr;
  bool Check(std::string* error) const;
};

struct PersonEvalResult {
  Summary summary;
  CsvTable table{{}};
  std::string BriefReport() const;
};

// Writes trackers.csv (one row per tracker), frames.csv (per frame and tracker) and
// summary.json into out_dir. A tracker's frame rate is in trackers.csv and the timing, not in
// the metrics (it depends on the machine and on --jobs). A shard writes its trackers' rows. Throws InputError for a bad sequence (a missing right frame,
// left and right images of different sizes, person.csv with fewer lines than frames).
PersonEvalResult RunPersonSeqEval(const std::filesystem::path& seq_dir, const PersonSeqOptions& options,
                                  const std::filesystem::path& out_dir);

// `otb_dir` holds sequence folders and reference_results/ (a data root's person/otb).
PersonEvalResult RunPersonOtbEval(const std::filesystem::path& otb_dir, const PersonOtbOptions& options,
                                  const std::filesystem::path& out_dir);

// `otsv eval merge` of eval person --seq or --otb shards: the rows of trackers.csv and
// frames.csv in one run's order (config.sequences, config.trackers) and the metrics' union;
// timing is the shards'. Throws InputError naming a file with a tracker given twice.
PersonEvalResult MergePersonTrackerShards(const std::vector<std::filesystem::path>& shard_dirs,
                                          const std::filesystem::path& out_dir);

// Writes trials.csv, trial_NN.csv and summary.json. A shard writes its own trials only.
PersonEvalResult RunPersonSimEval(const PersonSimOptions& options, const std::filesystem::path& out_dir);

// `otsv eval merge` of eval person --sim shards: the files and metrics of one run.
void MergePersonSimShards(const std::vector<std::filesystem::path>& shard_dirs, const std::filesystem::path& out_dir);

}  // namespace otsv::eval
