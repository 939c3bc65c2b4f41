#pragma once

// Segment transitions on a real drive: `otsv eval pathfollow --corridor DIR`. The VPR-Bench
// corridor (datasets/vpr_corridor.h) was driven twice, frame-aligned (query i is the place
// of ref i, within 2 frames). We teach on ref/ and replay open loop on query/ (the images
// go through the same Replayer as in closed loop; its commands move nothing), and measure
// how far each segment transition (Eq. 3.2, the 5-frame test of Sec. 3.3) falls from the
// frame where the query drive reaches the segment's milestone, which frame alignment makes
// the milestone's own ref index.
//
// The data has no odometry and no frame rate. Both drives are given the same assumed rate
// and a constant speed, so the odometry term of delta (and the time gate of the
// transition rule) are right by construction; the test of vision is how much earlier or
// later the image evidence moves the transition. To let vision decide, each variant is
// also run with a low min_progress (the earliest a transition may come, as a share of the
// segment's taught time) and a high max_progress.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"
#include "otsv/pathfollow/replay.h"
#include "otsv/pathfollow/teach.h"

namespace otsv::eval {

struct CorridorTransitionOptions {
  // A data root holding pathfollow/vprbench_corridor, or that folder itself.
  std::filesystem::path corridor_path;
  // Assumed for both drives (the data says neither).
  double rate_hz = 10.0;
  double speed_mps = 0.5;
  pathfollow::TeachOptions teach = [] {
    pathfollow::TeachOptions t;
    t.segment_s = 1.0;
    return t;
  }();
  pathfollow::ReplayOptions replay;
  std::vector<pathfollow::Variant> variants = {pathfollow::Variant::kCombination,
                                               pathfollow::Variant::kVisionOnly};
  // Each variant runs once per gate: the replay's own min_progress, and these.
  std::vector<double> min_progress_gates = {0.25};
  // The items (each variant with each gate) replayed in parallel; the results do not depend
  // on it (the measured step time does).
  int jobs = 1;
  Shard shard;  // only the items i with i % N == K - 1 (round-robin); then eval merge
  std::ostream* progress = nullptr;

  bool Check(std::string* error) const;
};

struct CorridorTransitionResult {
  Summary summary;
  CsvTable transitions{{}};  // transitions.csv: one row per variant, gate and segment
  CsvTable decisions{{}};    // decisions.csv: one row per variant, gate and query frame
  std::string BriefReport() const;
};

// Writes transitions.csv, decisions.csv and summary.json (last) into out_dir. Throws InputError for a
// path without the corridor or a bad image, std::invalid_argument when !options.Check(). A
// shard teaches as one run does and replays its own items.
CorridorTransitionResult RunCorridorTransitionEval(const CorridorTransitionOptions& options,
                                                   const std::filesystem::path& out_dir);

// `otsv eval merge` of --shard K/N folders: the rows in one run's order (config.items), the
// metrics of every item; the step time averaged over the shards' steps.
CorridorTransitionResult MergeCorridorTransitionShards(const std::vector<std::filesystem::path>& shard_dirs,
                                                       const std::filesystem::path& out_dir);

// The transitions of one open-loop replay: for segment k >= 1, the replay frame at which
// the replayer entered it (-1 when it never did). Frames are 8-bit grey; odometry moves
// straight ahead at speed_mps. Exposed for tests.
// `decisions` (may be null) gets every step's decision.
std::vector<int> ReplayTransitions(const io::TeachDatabase& db, const std::vector<cv::Mat>& frames,
                                   const pathfollow::ReplayOptions& options, double rate_hz,
                                   double speed_mps,
                                   std::vector<pathfollow::ReplayDecision>* decisions = nullptr);

// Teaches from frames with the same straight constant-speed odometry.
io::TeachDatabase TeachFromFrames(const std::vector<cv::Mat>& frames, const pathfollow::TeachOptions& options,
                                  double rate_hz, double speed_mps, const std::string& source);

}  // namespace otsv::eval
