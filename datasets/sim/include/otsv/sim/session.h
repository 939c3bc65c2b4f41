#pragma once

// The simulator in closed loop: the library API that the evals and the runner drive.
//
//   SimSession session(MakeScenario("lab", seed), options);
//   const SimFrame* f = &session.frame();          // frame 0, at the start pose
//   while (...) f = &session.Step(v_mps, omega_radps);   // one time step, the next frame
//
// Each step applies the command to the robot for 1 / rate seconds (clamped to its limits,
// with slip and odometry drift, robot.h), puts the body on the ground (ramps, rough
// terrain), moves the actors, renders every camera and applies the webcam's sensor model;
// with a geodetic origin it also gives GNSS fixes. The same scenario, options and commands
// give byte-identical frames.

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "otsv/io/logged_run.h"
#include "otsv/sim/robot.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/sensor.h"
#include "otsv/sim/sim_camera.h"

namespace otsv::sim {

struct SessionOptions {
  std::uint32_t seed = 1;
  // The camera model and image size of each camera; the field of view is the scenario's.
  std::string camera = "pinhole";
  int width_px = 320;
  int height_px = 240;
  // A stereo rig instead of one camera: "left" and "right", stereo_baseline_m apart
  // across the scenario's mount, the right one slightly misaligned (a few tenths of a
  // degree, fixed by the seed), and exposed stereo_lag_frames (0..1) of a step earlier
  // than the left one: the unsynchronised pair of two webcams.
  bool stereo = false;
  double stereo_baseline_m = 0.055;
  double stereo_lag_frames = 0.0;
  RobotOptions robot;
  // Photo textures for the scenario's world (World::photo_textures_dir); empty: none.
  std::filesystem::path textures_dir;
  // A replay: the scenario's replay_sensor (its light for replays) instead of its sensor.
  bool replay = false;
  // Where the robot starts; none: the scenario's start.
  std::optional<Pose2> start;
  // Simulated GNSS (only where the world has a geodetic origin): fixes at this rate with
  // white noise and a slowly wandering bias (first-order Gauss-Markov, 60 s), horizontal
  // sigmas in metres; altitude gets twice the noise.
  double gnss_rate_hz = 5.0;
  double gnss_noise_m = 0.8;
  double gnss_bias_m = 1.5;

  bool Check(std::string* error) const;
};

struct SimFrame {
  int index = 0;
  double t_s = 0.0;
  std::vector<cv::Mat> images;  // one per camera, in SimSession::cameras() order
  Pose2 odometry;               // the robot's dead reckoning
  Pose2 truth;                  // the true planar pose
  PoseRpy body;                 // the true body pose, on the ground
  std::optional<io::GnssFix> gnss;  // on frames where a fix arrives
};

class SimSession {
 public:
  // Throws InputError for options that fail Check().
  SimSession(Scenario scenario, const SessionOptions& options);
  ~SimSession();
  SimSession(const SimSession&) = delete;
  SimSession& operator=(const SimSession&) = delete;

  const SimFrame& frame() const { return frame_; }
  // Applies (v, omega) for one step; returns the next frame.
  const SimFrame& Step(double v_mps, double omega_radps);
  // The command the robot actually applied in the last step (after its limits).
  const Eigen::Vector2d& applied_command() const { return applied_; }

  double dt_s() const { return 1.0 / scenario_.rate_hz; }
  const Scenario& scenario() const { return scenario_; }
  const std::vector<io::CameraInfo>& cameras() const { return camera_infos_; }
  const SimCamera& camera(std::size_t i) const { return *cameras_[i]; }
  // Where camera i is at the current frame (for projecting known points in tests).
  Eigen::Isometry3d WorldFromCamera(std::size_t i) const;

  // run.json's contents for a run recorded from this session.
  io::RunInfo RunInfo() const;
  // The current frame's line of frames.csv (image paths are the writer's to fill in).
  io::FrameRecord Record() const;

  double path_length_m() const { return path_length_m_; }
  // Wall time spent rendering and reading back, all cameras (for fps figures).
  double render_seconds() const { return render_s_; }

 private:
  void RenderFrame();
  std::optional<io::GnssFix> GnssAt(double t_s, const PoseRpy& body);

  Scenario scenario_;
  SessionOptions options_;
  SimRobot robot_;
  std::vector<std::unique_ptr<SimCamera>> cameras_;
  std::vector<io::CameraInfo> camera_infos_;
  std::vector<SensorModel> sensors_;
  SimFrame frame_;
  PoseRpy previous_body_;
  Eigen::Vector2d applied_ = Eigen::Vector2d::Zero();
  double path_length_m_ = 0.0;
  double render_s_ = 0.0;
  // GNSS state.
  struct Gnss;
  std::unique_ptr<Gnss> gnss_;
};

}  // namespace otsv::sim
