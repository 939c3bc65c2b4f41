// The runner in closed loop with the simulator (issue 7): `run replay --sim lab` drives the
// simulated robot along the taught path through the same code as `eval pathfollow --sim
// lab`, so on the same seed it must end where the eval's replay ends (and as close to the
// goal); `run teach` builds the teach database that the eval builds from the same frames;
// `run follow --sim person_follow` follows the person as `eval person --sim` does.

#include <Eigen/LU>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "otsv/doors/default_weights.h"
#include "otsv/doors/floor_calibration.h"
#include "otsv/doors/weights.h"
#include "otsv/eval/pathfollow.h"
#include "otsv/eval/person.h"
#include "otsv/io/logged_run.h"
#include "otsv/io/teach_db.h"
#include "otsv/runner/modes.h"
#include "otsv/sim/door.h"
#include "test_util.h"

namespace otsv::runner {
namespace {

namespace fs = std::filesystem;

class ClosedLoopTest : public otsv::testing::TempDirTest {};

// The row of trials.csv: column name -> value.
std::map<std::string, std::string> TrialRow(const fs::path& csv) {
  std::ifstream in(csv);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  std::map<std::string, std::string> out;
  std::stringstream h(header), r(row);
  std::string name, value;
  while (std::getline(h, name, ',') && std::getline(r, value, ',')) out[name] = value;
  return out;
}

TEST_F(ClosedLoopTest, ReplayThroughTheRunnerMatchesEvalPathfollowOnLab) {
  // The eval: teach by the teleop script, one replay from the taught start (no start
  // error, so that the runner can start from the same pose).
  eval::PathfollowSimOptions eo;
  eo.scenario = "lab";
  eo.trials = 1;
  eo.seed = 1;
  eo.variants = {pathfollow::Variant::kCombination};
  eo.start_lateral_sigma_m = eo.start_along_sigma_m = eo.start_heading_sigma_deg = 0.0;
  eval::RunPathfollowSim(eo, dir_ / "eval");
  const auto trial = TrialRow(dir_ / "eval" / "trials.csv");
  ASSERT_EQ(trial.at("completed"), "1");
  const double eval_x = std::stod(trial.at("final_x_m")), eval_y = std::stod(trial.at("final_y_m"));
  const double eval_error = std::stod(trial.at("final_error_m"));

  // The runner: the eval's teach.db, the same scenario seed and session seed (the eval's
  // first trial), lockstep so that the run does not depend on this machine's load.
  RunOptions o;
  o.sim_scenario = "lab";
  o.seed = 1;
  o.lockstep = true;
  o.teach = dir_ / "eval";
  // Beside the eval's own replay, so that `eval pathfollow --runs` evaluates both.
  o.out = dir_ / "eval" / "replays" / "runner" / "trial_00";
  o.image_extension = ".jpg";
  const RunResult r = RunReplay(o);
  ASSERT_TRUE(r.final_truth.has_value());
  EXPECT_EQ(r.stats.end_reason.rfind("finished", 0), 0u) << r.stats.end_reason;
  EXPECT_EQ(r.stats.frames_dropped, 0);
  // Every step had the command of the frame before it (else the run would depend on timing).
  EXPECT_EQ(r.stats.link_counters.at("lockstep_timeouts"), 0);
  EXPECT_EQ(r.stats.frames_recorded, r.stats.frames_captured);
  EXPECT_NEAR(r.final_truth->x_m, eval_x, 1e-3);
  EXPECT_NEAR(r.final_truth->y_m, eval_y, 1e-3);

  // The recorded run is one that `eval pathfollow --runs` reads: the same accuracy.
  const eval::PathfollowResult from_runs = eval::EvaluatePathfollowRuns(dir_ / "eval", dir_ / "runs_eval", "lab");
  const auto& m = from_runs.summary.metrics;
  const double runner_error = m.at("runner").at("accuracy_m").get<double>();
  EXPECT_EQ(m.at("runner").at("trials_completed").get<int>(), 1);
  EXPECT_NEAR(runner_error, m.at("combination").at("accuracy_m").get<double>(), 1e-3);
  EXPECT_NEAR(runner_error, eval_error, 1e-3);
  EXPECT_LT(runner_error, 0.3);  // README, Table 3.1: lab accuracy 0.19 m over 10 trials
}

TEST_F(ClosedLoopTest, TeachThroughTheRunnerBuildsTheEvalsTeachDatabase) {
  RunOptions o;
  o.sim_scenario = "lab";
  o.seed = 1;
  o.lockstep = true;
  o.max_frames = 100;  // 3.3 s of the lab's teleop script
  o.out = dir_ / "teach";
  const RunResult r = RunTeach(o);
  EXPECT_EQ(r.stats.frames_captured, 100);
  EXPECT_EQ(r.stats.frames_recorded, 100);
  const io::TeachDatabase live = io::ReadTeachDatabase(dir_ / "teach" / "teach.db");
  // The eval's way: from the recorded run's (lossless PNG) frames.
  const io::TeachDatabase from_files = eval::TeachFromLoggedRun(dir_ / "teach", pathfollow::TeachOptions());
  ASSERT_EQ(live.segments.size(), from_files.segments.size());
  ASSERT_GE(live.segments.size(), 3u);
  for (std::size_t s = 0; s < live.segments.size(); ++s) {
    EXPECT_EQ(live.segments[s].features.size(), from_files.segments[s].features.size()) << "segment " << s;
    EXPECT_NEAR(live.segments[s].length_m, from_files.segments[s].length_m, 1e-9);
  }
  // The robot drove: the teleop script's commands went through the pipeline to the robot.
  EXPECT_GT(live.segments.back().profile.back().distance_m + live.segments.front().length_m, 0.5);
  const io::LoggedRun run = io::ReadLoggedRun(dir_ / "teach");
  EXPECT_FALSE(run.cut_short);
  EXPECT_GT(std::hypot(run.frames.back().gt->x_m - run.frames.front().gt->x_m,
                       run.frames.back().gt->y_m - run.frames.front().gt->y_m),
            0.5);
}

TEST_F(ClosedLoopTest, FollowThroughTheRunnerMatchesEvalPersonOnTheSameTrial) {
  // The eval's trial 0: person 0 (white shirt) at 0.5 m/s, scenario and session seed 1,
  // BSFS started from the first frame's true box.
  eval::PersonSimOptions eo;
  eo.trials = 1;
  eo.seed = 1;
  eo.duration_s = 6.0;
  eval::RunPersonSimEval(eo, dir_ / "eval");
  const auto trial = TrialRow(dir_ / "eval" / "trials.csv");
  ASSERT_EQ(trial.at("person"), "0");
  ASSERT_EQ(trial.at("speed_mps"), "0.5");

  RunOptions o;
  o.sim_scenario = "person_follow";
  o.seed = 1;
  o.lockstep = true;
  o.person_follow.person = 0;
  o.person_follow.speed_mps = 0.5;
  o.person_follow.duration_s = 6.0;
  o.init_from_truth = true;
  o.out = dir_ / "follow";
  o.image_extension = ".jpg";
  const RunResult r = RunFollow(o);
  EXPECT_EQ(r.stats.end_reason, "source ended");
  EXPECT_EQ(r.stats.link_counters.at("lockstep_timeouts"), 0);
  EXPECT_EQ(r.stats.frames_dropped, 0);
  EXPECT_EQ(r.stats.frames_captured, 181);  // frames 0 .. 6 s at 30 Hz
  ASSERT_TRUE(r.follow_truth.has_value());
  const RunResult::FollowTruth& t = *r.follow_truth;
  // The same trial, step for step: the robot drove the same path and kept the same distance.
  EXPECT_EQ(t.succeeded ? "1" : "0", trial.at("succeeded"));
  EXPECT_NEAR(t.time_followed_s, std::stod(trial.at("time_followed_s")), 1e-6);
  EXPECT_NEAR(t.path_length_m, std::stod(trial.at("path_length_m")), 1e-4);
  EXPECT_NEAR(t.mean_distance_m, std::stod(trial.at("mean_distance_m")), 1e-4);
  // And it followed: the robot drove after the walker, who stayed in view and close.
  EXPECT_TRUE(t.succeeded) << t.failure;
  EXPECT_GT(t.path_length_m, 0.5);  // 0.98 m in these 6 s
  EXPECT_LT(t.max_distance_m, 4.0);
  // The recorded run reads back with both cameras, and decisions.csv holds BSFS's columns.
  const io::LoggedRun run = io::ReadLoggedRun(dir_ / "follow");
  EXPECT_EQ(run.info.cameras.size(), 2u);
  EXPECT_EQ(static_cast<int>(run.frames.size()), 181);
  std::ifstream decisions(dir_ / "follow" / "decisions.csv");
  std::string header;
  std::getline(decisions, header);
  EXPECT_NE(header.find("disparity_px"), std::string::npos) << header;
}

TEST_F(ClosedLoopTest, FollowNeedsAStereoPairAndAPersonToFollow) {
  RunOptions o;
  o.sim_scenario = "lab";
  o.out = dir_ / "follow";
  EXPECT_THROW(
      {
        try {
          RunFollow(o);
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("only person_follow has a person to follow"), std::string::npos)
              << e.what();
          throw;
        }
      },
      InputError);
  EXPECT_FALSE(fs::exists(dir_ / "follow" / "run.json"));
}

// The doors tracked while the corridor's teleop script drives past them: each one's
// position on the floor (from the simulator camera's floor calibration and the robot's true
// pose at its last detection) is compared with the scenario's true doors.
TEST_F(ClosedLoopTest, DoorsThroughTheRunnerAreTheCorridorsDoors) {
  RunOptions o;
  o.sim_scenario = "corridor_doors";
  o.seed = 1;
  o.lockstep = true;
  o.max_frames = 50;  // 5 s at 10 Hz: 1 m of the corridor, past its first door on either side
  o.start_along_m = 1.6;
  o.out = dir_ / "doors";
  o.image_extension = ".jpg";
  const RunResult r = RunDoors(o);
  EXPECT_EQ(r.stats.frames_captured, 50);
  EXPECT_EQ(r.stats.link_counters.at("lockstep_timeouts"), 0);
  ASSERT_GT(r.doors_seen, 0);
  const std::vector<sim::BuiltDoor> truth = sim::CorridorDoors(1);
  std::ifstream csv(dir_ / "doors" / "doors.csv");
  std::string line;
  std::getline(csv, line);
  const std::string header = line;
  int rows = 0, on_a_door = 0;
  std::set<std::size_t> doors_found;
  while (std::getline(csv, line)) {
    ++rows;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string v;
    while (std::getline(ss, v, ',')) f.push_back(v);
    ASSERT_EQ(f.size(), 21u) << line;
    // floor_x_m, floor_y_m (robot frame) at columns 13, 14; gt_x_m, gt_y_m, gt_yaw_rad at 18-20.
    const double fx = std::stod(f[13]), fy = std::stod(f[14]);
    const double gx = std::stod(f[18]), gy = std::stod(f[19]), yaw = std::stod(f[20]);
    const Eigen::Vector2d world(gx + std::cos(yaw) * fx - std::sin(yaw) * fy, gy + std::sin(yaw) * fx + std::cos(yaw) * fy);
    double best = 1e9;
    std::size_t best_k = 0;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const Eigen::Vector3d mid = 0.5 * (truth[k].corners_m[1] + truth[k].corners_m[3]);
      const double d = (mid.head<2>() - world).norm();
      if (d < best) {
        best = d;
        best_k = k;
      }
    }
    std::cout << line << " -> door " << best_k << " at " << best << " m\n";
    if (best < 0.6) {  // within about half a door's width of the middle of its bottom edge
      ++on_a_door;
      doors_found.insert(best_k);
    }
  }
  EXPECT_EQ(rows, r.doors_seen);
  // Measured (README): 2 of the 3 tracks lie on the left wall's first door (one door
  // tracked twice: its track broke for over 1 s), one is a false door on the right wall,
  // whose first door was not found. The bounds below leave room for a little noise, no
  // more.
  EXPECT_GE(static_cast<double>(on_a_door), 0.5 * rows);
  EXPECT_GE(doors_found.size(), 1u);
}

// run doors --confidence verify with weights that have no verifier: one error naming the
// file before the source starts, and no output folder.
TEST_F(ClosedLoopTest, DoorsByTheVerifierNeedWeightsWithOne) {
  doors::DoorWeights w = doors::DefaultDoorWeights(true);
  w.verifier = {};
  doors::WriteDoorWeights(dir_ / "w.json", w);
  RunOptions o;
  o.sim_scenario = "corridor_doors";
  o.lockstep = true;
  o.max_frames = 5;
  o.door_weights = dir_ / "w.json";
  o.door_detector.confidence = doors::DoorConfidence::kVerify;
  o.out = dir_ / "doors";
  const std::string msg = testing::InputErrorOf([&] { RunDoors(o); });
  EXPECT_NE(msg.find("w.json: verifier: none"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "doors"));
}

// run doors with a floor calibration file per camera (otsv calib floor) instead of the
// simulator's own: each camera's made from four floor marks 1 x 0.8 m, in a floor frame
// 10 m and 20 m off the robot's. Every door's floor position in doors.csv must then be
// the exact calibration's position of its bottom edge's middle, moved by (10, 20): the
// files are read and used. A file of another image size is refused, naming it.
TEST_F(ClosedLoopTest, DoorsWithFloorCalibrationFilesAreInTheFilesFrame) {
  RunOptions o;
  o.sim_scenario = "corridor_doors";
  o.seed = 1;
  o.lockstep = true;
  o.max_frames = 1;
  o.start_along_m = 1.6;
  o.out = dir_ / "probe";
  const RunResult probe = RunDoors(o);
  const io::LoggedRun run = io::ReadLoggedRun(probe.out);
  ASSERT_EQ(run.info.cameras.size(), 2u);
  const Eigen::Vector2d offset(10.0, 20.0);
  std::vector<Eigen::Matrix3d> exact;
  for (std::size_t c = 0; c < run.info.cameras.size(); ++c) {
    const io::CameraInfo& cam = run.info.cameras[c];
    exact.push_back(sim::ImageFromRobotFloor(cam));
    // Four marks on the floor where the camera sees them (near its image's bottom).
    const std::vector<Eigen::Vector2d> image = {{60, 225}, {260, 225}, {240, 170}, {80, 170}};
    std::vector<Eigen::Vector2d> file_floor;
    for (const Eigen::Vector2d& u : image) {
      const Eigen::Vector3d p = exact.back().inverse() * Eigen::Vector3d(u.x(), u.y(), 1.0);
      file_floor.push_back(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()) + offset);
    }
    doors::WriteFloorCalibration(dir_ / ("floor" + std::to_string(c) + ".json"),
                                 doors::CalibrateFloor(file_floor, image, cam.width_px, cam.height_px, cam.mount.z_m));
  }
  o.max_frames = 50;
  o.out = dir_ / "doors";
  o.floor_calibrations = {dir_ / "floor0.json", dir_ / "floor1.json"};
  const RunResult r = RunDoors(o);
  ASSERT_GT(r.doors_seen, 0);
  std::ifstream csv(dir_ / "doors" / "doors.csv");
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string v;
    while (std::getline(ss, v, ',')) f.push_back(v);
    ASSERT_EQ(f.size(), 21u) << line;
    ++rows;
    // camera (its name), id, ..., x_l, x_r at 7, 8, y_lb, y_rb at 10, 12; floor_x_m,
    // floor_y_m at 13, 14.
    std::size_t c = 0;
    while (c < run.info.cameras.size() && run.info.cameras[c].name != f[0]) ++c;
    ASSERT_LT(c, exact.size()) << line;
    const double u = 0.5 * (std::stod(f[7]) + std::stod(f[8])), vb = 0.5 * (std::stod(f[10]) + std::stod(f[12]));
    const Eigen::Vector3d p = exact[c].inverse() * Eigen::Vector3d(u, vb, 1.0);
    const Eigen::Vector2d expected = Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()) + offset;
    // doors.csv rounds the box to 0.1 px and the floor position to 1 mm.
    EXPECT_NEAR(std::stod(f[13]), expected.x(), 0.02) << line;
    EXPECT_NEAR(std::stod(f[14]), expected.y(), 0.02) << line;
  }
  EXPECT_EQ(rows, r.doors_seen);

  doors::FloorCalibrationFile wrong = doors::ReadFloorCalibration(dir_ / "floor1.json");
  wrong.image_width_px = 640;
  wrong.image_height_px = 480;
  doors::WriteFloorCalibration(dir_ / "floor640.json", wrong);
  o.max_frames = 1;
  o.out = dir_ / "wrong";
  o.floor_calibrations = {dir_ / "floor0.json", dir_ / "floor640.json"};
  EXPECT_THAT(testing::InputErrorOf([&] { RunDoors(o); }),
              ::testing::HasSubstr("floor640.json: calibrated at 640x480, but camera 2"));
}

}  // namespace
}  // namespace otsv::runner
