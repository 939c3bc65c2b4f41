#pragma once

// `otsv run teach`, `replay`, `follow` and `doors`: a source, a robot link, a capability and the
// recorder put together and run through the pipeline. The CLI fills RunOptions.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/detector.h"
#include "otsv/doors/tracker.h"
#include "otsv/pathfollow/replay.h"
#include "otsv/pathfollow/teach.h"
#include "otsv/person/bsfs.h"
#include "otsv/runner/pipeline.h"
#include "otsv/runner/ros.h"
#include "otsv/runner/udp.h"
#include "otsv/sim/person.h"

namespace otsv::runner {

struct RunOptions {
  // The source: exactly one of sim_scenario, cameras, video, images, logged, ros.image_topics.
  std::string sim_scenario;
  std::uint32_t seed = 1;        // the scenario's seed (its world), as `eval pathfollow --seed`
  std::int64_t sim_seed = -1;    // the session's (noise, light); -1: teach: seed, replay:
                                 // seed + 1000, the session of `eval pathfollow`'s first trial
  bool lockstep = false;         // see otsv/runner/sim_link.h
  std::string sim_camera = "pinhole";
  int max_frames = 0;            // simulator: stop after this many frames (0: teach: the
                                 // script's end; replay: eval pathfollow's limit)
  double start_lateral_m = 0.0, start_along_m = 0.0, start_heading_deg = 0.0;  // replay, doors start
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
  // "sim", "udp", "ros" or "none"; empty: "sim" with a simulator source, else "none".
  std::string robot;
  UdpLinkOptions udp;
  // The ROS node (otsv/runner/ros.h): the image topics of the source, the odometry and
  // cmd_vel topics of `--robot ros`. Its hfov and rate are this struct's.
  RosOptions ros;
  PipelineOptions pipeline;
  std::filesystem::path out;
  std::filesystem::path teach;  // replay: a teach run folder holding teach.db, or the file
  bool overwrite = false;
  std::string image_extension = ".png";
  pathfollow::TeachOptions teach_options;
  pathfollow::ReplayOptions replay_options;
  // follow: BSFS, and in the simulator the person_follow scenario's walker (who, how fast,
  // for how long: the run's length), whether BSFS starts from the person's true box in the
  // first frame (as `eval person --sim`), and the rule the run is judged by.
  person::BsfsOptions bsfs;
  sim::PersonFollowOptions person_follow;
  bool init_from_truth = false;
  sim::FollowCriterion follow_criterion;
  // doors: the detector, the tracker, and weights (empty: the shipped ones). Camera i gets
  // floor_calibrations[i] when given (`otsv calib floor`; its image size must be the
  // camera's); else simulator cameras the exact floor calibration of their mount
  // (sim::ImageFromRobotFloor), others none (the uncalibrated cues).
  doors::CueOptions door_scene;
  doors::DetectorOptions door_detector;
  doors::DoorTrackerOptions door_tracker;
  std::filesystem::path door_weights;
  std::vector<std::filesystem::path> floor_calibrations;

  bool Check(std::string* error) const;
};

struct RunResult {
  RunStats stats;
  std::filesystem::path out;
  int teach_segments = 0;             // teach: segments in teach.db
  std::optional<Pose2> final_truth;   // simulator: the robot's true pose at the end
  // follow in the simulator: the run judged against the ground truth (FollowJudge).
  struct FollowTruth {
    bool succeeded = false;
    std::string failure;  // "out of view", "too far" or ""
    double time_followed_s = 0, mean_distance_m = 0, max_distance_m = 0, path_length_m = 0;
    int frames = 0, frames_in_view = 0;
  };
  std::optional<FollowTruth> follow_truth;
  int doors_seen = 0;  // doors: doors tracked (doors.csv)
};

// Records a teach run into options.out and writes options.out/teach.db; stats.json beside.
RunResult RunTeach(const RunOptions& options);
// Replays options.teach; the replay is recorded into options.out with stats.json.
RunResult RunReplay(const RunOptions& options);
// Follows a person with BSFS on a stereo pair (two cameras, or the simulator's
// person_follow scenario with its stereo rig); recorded into options.out with stats.json.
RunResult RunFollow(const RunOptions& options);
// Detects and tracks doors on every camera of the source (in the simulator, the scenario's
// teleop script drives); writes options.out/doors.csv (one row per door tracked) beside the
// recorded run and stats.json.
RunResult RunDoors(const RunOptions& options);

}  // namespace otsv::runner
