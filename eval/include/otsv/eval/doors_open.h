#pragma once

// `otsv eval doors --open`: the open-door test of Sec. 5.7 (Fig. 5.28) on the simulator.
// Each image of a generated door database is rendered twice, the second time with the
// camera moved sideways (DoorDbOptions::second_view_step_m); every labelled door is put to
// otsv/doors/open_door.h's post-plane test between the two views, and the share of points
// between its posts that the posts' homography does not explain is its score. Positives are
// doors not in the post plane (open or ajar), negatives closed ones.
//
// Writes into --out:
//   open_doors.csv  image, door, state, open angle, valid, post/inner points, score
//   open_roc.csv    true against false positive rate as the score threshold sweeps
//   summary.json    metrics open_door_eer and open_door_auc (open or ajar against closed),
//                   the same _open_only (open against closed, ajar left out), counts;
//                   timing ms_per_test

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <vector>

#include "otsv/doors/open_door.h"
#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"

namespace otsv::eval {

struct OpenDoorEvalOptions {
  int images = 200;
  std::uint32_t seed = 1;
  double step_m = 0.10;  // the second view's sideways move
  // More doors not closed than in the door database, so that both classes are well filled.
  double p_ajar = 0.3;
  double p_open = 0.3;
  // The simulator's walls and doors are plainer than the dissertation's: weaker corners
  // and a wider band beside the posts are kept, so that most doors have enough points.
  doors::OpenDoorOptions test = [] {
    doors::OpenDoorOptions t;
    t.post_band_px = 20.0;
    t.min_post_points = 6;
    t.selector.max_features = 800;
    t.selector.min_distance_px = 3.0;
    t.selector.min_eigenvalue = 2.0;
    return t;
  }();
  // Images rendered and tested in parallel (contiguous pieces, each with its own renderer);
  // the results do not depend on it.
  int jobs = 1;
  // Only the K-th contiguous block of the images; the shard writes open_shard_state.json
  // (the exact scores) for MergeOpenDoorShards.
  Shard shard;
  std::ostream* progress = nullptr;

  bool Check(std::string* error) const;
};

// Throws InputError for options that fail Check().
Summary RunOpenDoorEval(const OpenDoorEvalOptions& options, const std::filesystem::path& out_dir);

// `otsv eval merge` of --shard K/N folders (in shard order): open_doors.csv's rows
// concatenated, the ROC and metrics from every shard's exact scores.
bool IsOpenDoorShard(const std::filesystem::path& dir);
Summary MergeOpenDoorShards(const std::vector<std::filesystem::path>& shard_dirs,
                            const std::filesystem::path& out_dir);

}  // namespace otsv::eval
