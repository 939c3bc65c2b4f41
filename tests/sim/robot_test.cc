#include "otsv/sim/robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "otsv/sim/pinhole_camera.h"

namespace otsv::sim {
namespace {

RobotOptions Noiseless() {
  RobotOptions o;
  o.speed_noise_frac = o.turn_noise_frac = o.turn_bias_radps = 0;
  return o;
}

TEST(SimRobotTest, ConstantCommandDrivesTheExactArc) {
  // v = 0.5 m/s, omega = 0.2 rad/s for 10 s: a circle of radius 2.5 m through 2 rad,
  // whatever the step size.
  for (double dt : {1.0 / 30, 0.5}) {
    SimRobot robot({1.0, 2.0, 0.0}, Noiseless(), 1);
    for (int k = 0; k < static_cast<int>(std::round(10.0 / dt)); ++k) robot.Step(0.5, 0.2, dt);
    const Pose2& p = robot.true_pose();
    EXPECT_NEAR(p.x_m, 1.0 + 2.5 * std::sin(2.0), 1e-9) << dt;
    EXPECT_NEAR(p.y_m, 2.0 + 2.5 * (1 - std::cos(2.0)), 1e-9) << dt;
    EXPECT_NEAR(p.theta_rad, 2.0, 1e-9) << dt;
    EXPECT_NEAR(robot.odometry().x_m, p.x_m, 1e-12);  // no noise: odometry is the truth
  }
}

TEST(SimRobotTest, CommandsAreClampedAndFaultsStopTheRobot) {
  SimRobot robot({0, 0, 0}, Noiseless(), 1);
  const Eigen::Vector2d applied = robot.Step(5.0, -3.0, 0.1);
  EXPECT_DOUBLE_EQ(applied.x(), 0.75);
  EXPECT_NEAR(applied.y(), -30.0 * std::numbers::pi / 180.0, 1e-12);
  const Pose2 before = robot.true_pose();
  const Eigen::Vector2d nan_cmd = robot.Step(std::nan(""), 0.1, 0.1);
  EXPECT_EQ(nan_cmd, Eigen::Vector2d::Zero());
  EXPECT_EQ(robot.true_pose().x_m, before.x_m);
  EXPECT_EQ(robot.true_pose().theta_rad, before.theta_rad);
}

TEST(SimRobotTest, OdometryDriftsDeterministicallyPerSeed) {
  RobotOptions o;  // default noise and bias
  auto drive = [&](std::uint32_t seed) {
    SimRobot robot({0, 0, 0}, o, seed);
    for (int k = 0; k < 900; ++k) robot.Step(0.5, 0.0, 1.0 / 30);  // 15 m straight
    return robot;
  };
  const SimRobot a = drive(3), b = drive(3), c = drive(4);
  EXPECT_EQ(a.odometry().x_m, b.odometry().x_m);
  EXPECT_NE(a.odometry().x_m, c.odometry().x_m);
  EXPECT_NEAR(a.true_pose().x_m, 15.0, 1e-9);
  // The 0.002 rad/s bias turns the odometry by 0.06 rad over 30 s; the truth stays straight.
  EXPECT_NEAR(a.odometry().theta_rad, 0.06, 0.01);
  EXPECT_GT(std::abs(a.odometry().y_m), 0.2);
}

TEST(CameraMountTest, ForwardCameraLooksAlongTheRobotHeading) {
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  const Pose2 robot{1.0, 2.0, std::numbers::pi / 2};  // facing +y
  const CameraMount mount = DefaultCameraMount();       // 0.30 m high, level
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(robot, mount);
  // A point 2 m ahead at camera height lands at the image centre; one to the robot's left
  // (world -x here) lands left of centre, one higher lands above.
  const auto centre = cam.Project(world_from_camera.inverse() * Eigen::Vector3d(1.0, 4.0, 0.3));
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), cam.cx_px, 1e-9);
  EXPECT_NEAR(centre->y(), cam.cy_px, 1e-9);
  const auto left = cam.Project(world_from_camera.inverse() * Eigen::Vector3d(0.5, 4.0, 0.3));
  EXPECT_LT(left->x(), cam.cx_px - 10);
  const auto up = cam.Project(world_from_camera.inverse() * Eigen::Vector3d(1.0, 4.0, 0.8));
  EXPECT_LT(up->y(), cam.cy_px - 10);
  // Pitched down by 10 degrees, the point ahead moves up in the image by fy tan(10 deg).
  CameraMount down = mount;
  down.pitch_rad = 10.0 * std::numbers::pi / 180.0;
  const auto pitched =
      cam.Project(WorldFromCamera(robot, down).inverse() * Eigen::Vector3d(1.0, 4.0, 0.3));
  EXPECT_NEAR(pitched->y(), cam.cy_px - cam.fy_px * std::tan(down.pitch_rad), 1e-6);
}

}  // namespace
}  // namespace otsv::sim
