#pragma once

// `otsv bench klt`: our illumination-robust KLT tracker (otsv/klt) against OpenCV's
// cv::calcOpticalFlowPyrLK with matched settings, on real images warped by known motions
// and brightness changes, so that the true displacement of every feature is known.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"

namespace otsv::eval {

struct KltBenchOptions {
  // Data root holding stereo_flow/ and pathfollow/grief_*; when it is missing (or
  // use_data is false) a built-in synthetic textured image is used instead.
  std::filesystem::path data_root;
  bool use_data = true;
  // When set, every image in this folder is used instead (e.g. a held-out set, or frames of
  // your own camera); data_root and use_data are then ignored.
  std::filesystem::path images_dir;
  // Features per frame and frame size of the timing measurement (issue: 60 at 320x240).
  int num_features = 60;
  int width = 320;
  int height = 240;
  // Matched settings for both trackers: window 7x7, same pyramid depth.
  int window_size = 7;
  int pyramid_levels = 3;
  // Known warps drawn per source image and per brightness condition.
  int warps_per_image = 4;
  // Repeats of the per-frame timing loop.
  int timing_frames = 200;
  std::uint32_t seed = 1;
  // Source images tracked in parallel (the accuracy part; the results do not depend on it).
  // The timing loop runs alone afterwards, on one core.
  int jobs = 1;
  // Only this contiguous block of the source images (--shard K/N). The warps are drawn for
  // every image in order, so each image sees the warps of an unsharded run.
  Shard shard;
  // Progress lines ("[i/N] ...") go here; null for none.
  std::ostream* progress = nullptr;

  bool Check(std::string* error) const;
};

struct KltBenchResult {
  Summary summary;
  CsvTable per_condition{{}};  // one row per brightness condition and tracker
  CsvTable per_image{{}};      // one row per source image
  // Sharded runs only: the raw tallies (counts and every end-point error) that
  // MergeKltBenchShards adds up; written as shard_tallies.json. Null otherwise.
  nlohmann::json shard_tallies;
  std::string BriefReport() const;
};

KltBenchResult RunKltBench(const KltBenchOptions& options);

// Combines the results of --shard 1/N .. N/N (their summaries and shard_tallies.json, in
// shard order) into one run's metrics and tables; timing is shard 1's. Throws InputError
// naming the folder when a shard is missing or does not match.
KltBenchResult MergeKltBenchShards(const std::vector<std::filesystem::path>& shard_dirs);

// Writes summary.json, conditions.csv, images.csv (and shard_tallies.json) into out_dir.
void WriteKltBench(const KltBenchResult& result, const std::filesystem::path& out_dir);

}  // namespace otsv::eval
