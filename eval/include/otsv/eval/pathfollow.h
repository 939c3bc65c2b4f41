#pragma once

// `otsv eval pathfollow`: Table 3.1 of the dissertation (accuracy and repeatability of
// teach-and-replay path following, vision only [23] against the combination), measured
//   --sim SCENARIO: in closed loop in the simulator (teach once by the scenario's teleop
//                   script, replay N times per variant from small random start errors),
//                   writing every run in the logged-run format and evaluating those files;
//   --runs DIR:     on logged runs someone else recorded (the runner on a robot).
//
// A runs folder: DIR/teach/ (the teach run) and replay runs in any other sub-folders holding
// a run.json; replays are grouped by the folder they sit in relative to DIR (the simulator
// writes DIR/replays/<variant>/trial_NN/). Positions come from each frame's ground-truth
// pose, or where a run has none, from its GNSS fixes converted to local metres by
// GeographicLib's LocalCartesian at the teach run's first fix.
//
// Metrics (Sec. 3.4.4), over the final positions x_i of a group's replays and the teach
// run's final position x_gt: accuracy sqrt(mean |x_i - x_gt|^2), repeatability
// sqrt(mean |x_i - mu|^2), the largest |x_i - x_gt|, and per run the distance to the taught
// path against the distance travelled (Fig. 3.8 and 3.11).

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"
#include "otsv/pathfollow/replay.h"
#include "otsv/pathfollow/teach.h"

namespace otsv::eval {

struct PathfollowSimOptions {
  std::string scenario = "lab";
  int trials = 10;
  std::uint32_t seed = 1;
  std::vector<pathfollow::Variant> variants = {pathfollow::Variant::kCombination,
                                               pathfollow::Variant::kVisionOnly};
  // "Small random errors" of the replay start: Gaussian sigmas across and along the path
  // and of the heading.
  double start_lateral_sigma_m = 0.05;
  double start_along_sigma_m = 0.05;
  double start_heading_sigma_deg = 1.0;
  // Fixed start offsets on top (Fig. 3.17: 0 to 2 m to the side with 0 to 4.5 degrees of
  // heading; 0 to 2 m ahead, negative behind). Lateral is to the left of the start heading,
  // the heading counter-clockwise.
  double start_offset_lateral_m = 0.0;
  double start_offset_along_m = 0.0;
  double start_offset_heading_deg = 0.0;
  std::string camera = "pinhole";  // a SimCameraModels() name
  // The replays' camera when it differs from the teach run's (Sec. 3.4.3, two cameras); it
  // must give images of the same size. Empty: `camera`.
  std::string replay_camera;
  int width_px = 320;
  int height_px = 240;
  pathfollow::TeachOptions teach;
  pathfollow::ReplayOptions replay;
  // A replay that has not finished after this multiple of the teach run's frames (plus
  // 10 s) counts as not completed.
  double timeout_factor = 2.0;
  // Trials run in parallel; the results are the same for any value.
  int jobs = 1;
  // Only this part of the (variant, trial) list, round-robin (--shard K/N); every shard
  // teaches (the same run) and evaluates its own replays; MergePathfollowShards combines them.
  Shard shard;
  // Frames of the written runs (".jpg" keeps a full eval to a few hundred MB).
  std::string image_extension = ".jpg";
  std::ostream* progress = nullptr;

  bool Check(std::string* error) const;
};

struct PathfollowResult {
  Summary summary;
  CsvTable table{{}};  // Table 3.1: one row per group (variant)
  std::string BriefReport() const;
};

// Teaches, replays, writes the runs under out_dir, then evaluates them as
// EvaluatePathfollowRuns does; also writes teach.db and per-trial decisions.csv.
PathfollowResult RunPathfollowSim(const PathfollowSimOptions& options, const std::filesystem::path& out_dir);

struct PathfollowRunsOptions {
  // Labels the rows and picks the dissertation's reference numbers (lab, parking, rough);
  // may be empty.
  std::string scenario;
  int jobs = 1;  // replay runs read and measured in parallel; the results do not depend on it
  // Only a contiguous block of the replay runs (groups by name, runs by path); the shard
  // also writes runs_shard_state.json for MergePathfollowRunsShards.
  Shard shard;
  std::ostream* progress = nullptr;
  bool Check(std::string* error) const;
};

// Evaluates a runs folder (see above) into out_dir: table_3_1.csv, trials.csv,
// error_vs_distance.csv, paths.csv and summary.json. GNSS positions are placed in the
// east-north-up frame at the teach run's first fix; a run with GNSS only, when the teach run
// has no fix, is an InputError.
PathfollowResult EvaluatePathfollowRuns(const std::filesystem::path& runs_dir,
                                        const std::filesystem::path& out_dir,
                                        const PathfollowRunsOptions& options);
PathfollowResult EvaluatePathfollowRuns(const std::filesystem::path& runs_dir,
                                        const std::filesystem::path& out_dir,
                                        const std::string& scenario = "");

// `otsv eval merge` of `eval pathfollow --runs --shard K/N` folders (in shard order): the
// rows concatenated, Table 3.1 and the metrics from the runs' exact final positions.
bool IsPathfollowRunsShard(const std::filesystem::path& dir);
PathfollowResult MergePathfollowRunsShards(const std::vector<std::filesystem::path>& shard_dirs,
                                           const std::filesystem::path& out_dir);

// Combines `eval pathfollow --sim --shard K/N` folders (all K of one N): links or copies their
// teach run and replays into out_dir and evaluates them there, giving one run's CSVs and
// metrics; timing adds up the shards'. Throws InputError naming a folder that does not match.
PathfollowResult MergePathfollowShards(const std::vector<std::filesystem::path>& shard_dirs,
                                       const std::filesystem::path& out_dir);

// Builds a teach database from a logged run's frames (camera `camera_index`).
io::TeachDatabase TeachFromLoggedRun(const std::filesystem::path& run_dir,
                                     const pathfollow::TeachOptions& options,
                                     std::size_t camera_index = 0);

}  // namespace otsv::eval
