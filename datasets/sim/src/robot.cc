#include "otsv/sim/robot.h"

#include <algorithm>
#include <cmath>

#include "otsv/sim/world.h"

namespace otsv::sim {
namespace {

// Exact integration of a constant (v, omega) over dt: a straight line or a circular arc.
void Integrate(double v, double omega, double dt, Pose2* p) {
  const double dtheta = omega * dt;
  if (std::abs(dtheta) < 1e-9) {
    p->x_m += v * dt * std::cos(p->theta_rad);
    p->y_m += v * dt * std::sin(p->theta_rad);
  } else {
    const double r = v / omega;
    p->x_m += r * (std::sin(p->theta_rad + dtheta) - std::sin(p->theta_rad));
    p->y_m -= r * (std::cos(p->theta_rad + dtheta) - std::cos(p->theta_rad));
  }
  p->theta_rad = std::remainder(p->theta_rad + dtheta, 2.0 * std::numbers::pi);
}

}  // namespace

bool RobotOptions::Check(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(max_speed_mps > 0) || !(max_turn_radps > 0)) return fail("robot limits must be > 0");
  if (!(speed_noise_frac >= 0) || !(turn_noise_frac >= 0)) return fail("noise must be >= 0");
  if (!std::isfinite(turn_bias_radps)) return fail("turn bias must be finite");
  if (!(slip_frac >= 0 && slip_frac < 1)) return fail("slip must be in [0, 1)");
  return true;
}

SimRobot::SimRobot(const Pose2& start, const RobotOptions& options, std::uint32_t seed)
    : options_(options), pose_(start), odom_(start), rng_(seed) {}

Eigen::Vector2d SimRobot::Step(double v_mps, double omega_radps, double dt_s) {
  if (!std::isfinite(v_mps) || !std::isfinite(omega_radps)) v_mps = omega_radps = 0;
  const double v = std::clamp(v_mps, -options_.max_speed_mps, options_.max_speed_mps);
  const double w = std::clamp(omega_radps, -options_.max_turn_radps, options_.max_turn_radps);
  const double keep = 1.0 - options_.slip_frac;
  Integrate(v * keep, w * keep, dt_s, &pose_);
  // Odometry measures the commanded wheel motion with noise and a turn bias.
  std::normal_distribution<double> n(0.0, 1.0);
  const double v_meas = v * (1.0 + options_.speed_noise_frac * n(rng_));
  const double w_meas = w * (1.0 + options_.turn_noise_frac * n(rng_)) + options_.turn_bias_radps;
  Integrate(v_meas, w_meas, dt_s, &odom_);
  return {v, w};
}

Eigen::Isometry3d WorldFromCamera(const Pose2& robot, const CameraMount& mount) {
  PoseRpy body;
  body.x_m = robot.x_m;
  body.y_m = robot.y_m;
  body.yaw_rad = robot.theta_rad;
  return WorldFromCamera(body, mount);
}

Eigen::Isometry3d WorldFromCamera(const PoseRpy& body, const CameraMount& mount) {
  // Camera axes in the robot frame for a level, forward camera: x right = -y, y down = -z,
  // z forward = x.
  Eigen::Matrix3d axes;
  axes << 0, 0, 1,  //
      -1, 0, 0,     //
      0, -1, 0;
  const Eigen::Matrix3d mount_rotation =
      (Eigen::AngleAxisd(mount.yaw_rad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(mount.pitch_rad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(mount.roll_rad, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  Eigen::Isometry3d robot_from_camera = Eigen::Isometry3d::Identity();
  robot_from_camera.linear() = mount_rotation * axes;
  robot_from_camera.translation() = Eigen::Vector3d(mount.x_m, mount.y_m, mount.z_m);
  Eigen::Isometry3d world_from_robot = Eigen::Isometry3d::Identity();
  world_from_robot.linear() = (Eigen::AngleAxisd(body.yaw_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(body.pitch_rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(body.roll_rad, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
  world_from_robot.translation() = Eigen::Vector3d(body.x_m, body.y_m, body.z_m);
  return world_from_robot * robot_from_camera;
}

PoseRpy BodyPoseOnGround(const GroundModel* ground, const Pose2& robot,
                         const Footprint& footprint) {
  PoseRpy body;
  body.x_m = robot.x_m;
  body.y_m = robot.y_m;
  body.yaw_rad = robot.theta_rad;
  if (ground == nullptr) return body;
  const double c = std::cos(robot.theta_rad), s = std::sin(robot.theta_rad);
  const double hl = 0.5 * footprint.length_m, hw = 0.5 * footprint.width_m;
  // Heights of the wheel contacts: front/rear (+-hl along the heading), left/right (+-hw).
  auto h = [&](double fwd, double left) {
    return ground->HeightAt(robot.x_m + c * fwd - s * left, robot.y_m + s * fwd + c * left);
  };
  const double fl = h(hl, hw), fr = h(hl, -hw), rl = h(-hl, hw), rr = h(-hl, -hw);
  body.z_m = 0.25 * (fl + fr + rl + rr);
  body.pitch_rad = std::atan2(0.5 * ((rl + rr) - (fl + fr)), footprint.length_m);
  body.roll_rad = std::atan2(0.5 * ((fl + rl) - (fr + rr)), footprint.width_m);
  return body;
}

}  // namespace otsv::sim
