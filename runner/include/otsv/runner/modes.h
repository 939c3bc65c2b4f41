#pragma once

// `otsv run teach` and `otsv run replay`: a source, a robot link, a capability and the
// recorder put together and run through the pipeline. The CLI fills RunOptions.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "otsv/pathfollow/replay.h"
#include "otsv/pathfollow/teach.h"
#include "otsv/runner/pipeline.h"
#include "otsv/runner/udp.h"

namespace otsv::runner {

struct RunOptions {
  // The source: exactly one of sim_scenario, cameras, video, images, logged.
  std::string sim_scenario;
  std::uint32_t seed = 1;        // the scenario's seed (its world), as `eval pathfollow --seed`
  std::int64_t sim_seed = -1;    // the session's (noise, light); -1: teach: seed, replay:
                                 // seed + 1000, the session of `eval pathfollow`'s first trial
  bool lockstep = false;         // see otsv/runner/sim_link.h
  std::string sim_camera = "pinhole";
  int max_frames = 0;            // simulator: stop after this many frames (0: teach: the
                                 // script's end; replay: eval pathfollow's limit)
  double start_lateral_m = 0.0, start_along_m = 0.0, start_heading_deg = 0.0;  // replay start
  // Replay in the simulator: follow the path this many times; after each lap the robot
  // starts again at the start (a fresh session, SimSource::RestartLap). For soak runs.
  int laps = 1;
  std::vector<std::string> cameras;  // V4L2 devices; two make a stereo pair
  std::string video;
  std::string images;
  std::string logged;
  bool fast = false;  // logged runs and image folders: as fast as processed
  int width_px = 320, height_px = 240;
  double rate_hz = 30.0;
  double hfov_deg = 60.0;
  // "sim", "udp" or "none"; empty: "sim" with a simulator source, else "none".
  std::string robot;
  UdpLinkOptions udp;
  PipelineOptions pipeline;
  std::filesystem::path out;
  std::filesystem::path teach;  // replay: a teach run folder holding teach.db, or the file
  bool overwrite = false;
  std::string image_extension = ".png";
  pathfollow::TeachOptions teach_options;
  pathfollow::ReplayOptions replay_options;

  bool Check(std::string* error) const;
};

struct RunResult {
  RunStats stats;
  std::filesystem::path out;
  int teach_segments = 0;             // teach: segments in teach.db
  std::optional<Pose2> final_truth;   // simulator: the robot's true pose at the end
};

// Records a teach run into options.out and writes options.out/teach.db; stats.json beside.
RunResult RunTeach(const RunOptions& options);
// Replays options.teach; the replay is recorded into options.out with stats.json.
RunResult RunReplay(const RunOptions& options);

}  // namespace otsv::runner
