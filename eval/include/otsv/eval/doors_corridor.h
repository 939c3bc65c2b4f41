#pragma once

// `otsv eval doors --sim corridor_doors`: doors detected and tracked while the robot drives
// the corridor of Sec. 5.9 (Fig. 5.25) with its two side webcams, against the scenario's
// true doors.
//
// Trial t drives the corridor of seed + t (its own door layout, light and noise) by the
// scenario's teleop script. On every frame and camera: the scene with the camera's exact
// floor calibration, the detector, and a door tracker per camera (Sec. 5.8). A tracked
// door's frame matches a true door when their boxes overlap with IoU >= 0.5 (the door's
// label clipped to the image, sim::LabelDoor); a true door is found when some track matched
// it in a frame, and counts (is "passed") when it was fully in view of that camera in some
// frame. A track that never matched a true door is a false positive. Per trial and overall:
//     detection_rate_corridor = doors found / doors passed,
//     fp_per_m = false tracks / metres driven.
// Writes trials.csv, tracks.csv (one row per track) and summary.json.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/detector.h"
#include "otsv/doors/tracker.h"
#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"

namespace otsv::eval {

struct DoorCorridorOptions {
  std::string scenario = "corridor_doors";
  int trials = 5;
  std::uint32_t seed = 1;
  // Start this far ahead along the scenario's start heading (the teleop script then drives
  // on from there), and stop each trial after this much driving (0: the whole script, about
  // 53 m from the start).
  double start_along_m = 0.0;
  double max_distance_m = 0.0;
  // adaboost, mcmc, ddmcmc or ddmcmc_90.
  std::string method = "ddmcmc_90";
  std::filesystem::path weights;  // empty: the shipped calibrated weights
  doors::CueOptions scene;  // the scene's lines and cues (colour_edges: --colour-edges)
  doors::DetectorOptions detector;
  doors::DoorTrackerOptions tracker;
  double match_iou = 0.5;
  int jobs = 1;  // trials in parallel; the results do not depend on it
  Shard shard;   // only the trials i with i % N == K - 1 (round-robin); then eval merge
  std::ostream* progress = nullptr;

  bool Check(std::string* error) const;
};

struct DoorCorridorResult {
  Summary summary;
  CsvTable trials{{}};
  std::string BriefReport() const;
};

DoorCorridorResult RunDoorCorridorEval(const DoorCorridorOptions& options, const std::filesystem::path& out_dir);

// `otsv eval merge` of eval doors --sim shards: the files and metrics of one run.
void MergeDoorCorridorShards(const std::vector<std::filesystem::path>& shard_dirs,
                             const std::filesystem::path& out_dir);

}  // namespace otsv::eval
