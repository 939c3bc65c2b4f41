#pragma once

// The simulated robot: a differential-drive base on the floor (z = 0) with velocity limits,
// odometry that drifts (noise and bias on the measured wheel speeds), and cameras mounted
// on it. Robot frame: x forward, y left, z up; the pose is (x_m, y_m, theta_rad) in the
// world frame of otsv/sim/world.h.

#include <Eigen/Geometry>

#include <cstdint>
#include <numbers>
#include <random>
#include <string>

#include "otsv/base/pose.h"
#include "otsv/io/logged_run.h"

namespace otsv::sim {

struct RobotOptions {
  // Pioneer P3-AT, the dissertation's robot (Ch. 3): 0.75 m/s, 30 deg/s.
  double max_speed_mps = 0.75;
  double max_turn_radps = 30.0 * std::numbers::pi / 180.0;
  // Odometry: relative noise of each measured speed (per step, Gaussian), and a constant
  // turn-rate bias, the usual cause of heading drift in wheel odometry.
  double speed_noise_frac = 0.02;
  double turn_noise_frac = 0.02;
  double turn_bias_radps = 0.002;
  // Wheel slip: the true motion falls short of the commanded one by this fraction.
  double slip_frac = 0.0;

  bool Check(std::string* error) const;
};

class SimRobot {
 public:
  SimRobot(const Pose2& start, const RobotOptions& options, std::uint32_t seed);

  // Applies a command for dt_s seconds: clamped to the limits, integrated exactly along
  // the arc it describes. Non-finite commands are treated as zero (a fault never moves the
  // robot). Returns the command actually applied.
  Eigen::Vector2d Step(double v_mps, double omega_radps, double dt_s);

  const Pose2& true_pose() const { return pose_; }
  const Pose2& odometry() const { return odom_; }

 private:
  RobotOptions options_;
  Pose2 pose_, odom_;
  std::mt19937 rng_;
};

// Where a camera sits on the robot: the logged-run format's mount (position in the robot
// frame; yaw turns it left about the robot's z, pitch tilts it down, roll turns it about
// its optical axis, clockwise as seen from behind; all zero: straight ahead, level).
using CameraMount = io::CameraMount;

// The default: 30 cm above the floor, looking forward.
inline CameraMount DefaultCameraMount() {
  CameraMount m;
  m.z_m = 0.30;
  return m;
}

// Camera axes as the renderer takes them (x right, y down, z forward) in the world, for a
// robot on the flat floor ...
Eigen::Isometry3d WorldFromCamera(const Pose2& robot, const CameraMount& mount);
// ... and for a robot body anywhere in space (on a ramp or rough ground).
Eigen::Isometry3d WorldFromCamera(const PoseRpy& body, const CameraMount& mount);

class GroundModel;
// The P3-AT's footprint between its wheel contacts (metres).
struct Footprint {
  double length_m = 0.40;
  double width_m = 0.40;
};

// The robot body's pose when its planar pose is `robot` and its wheels stand on `ground`
// (null: the flat floor): height from the mean of the four wheel contacts, pitch from the
// front and rear pairs (nose down positive, as in CameraMount), roll from the left and
// right pairs (left side up positive); yaw is the planar heading.
PoseRpy BodyPoseOnGround(const GroundModel* ground, const Pose2& robot,
                         const Footprint& footprint = {});

}  // namespace otsv::sim
