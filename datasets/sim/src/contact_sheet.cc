#include "otsv/sim/contact_sheet.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "otsv/sim/scenario.h"
#include "otsv/sim/sensor.h"
#include "otsv/sim/sim_camera.h"

namespace otsv::sim {
namespace {

// The poses of a teach run of the scenario, driven by its script (as `otsv sim render`).
std::vector<Pose2> DrivePath(const Scenario& s, std::uint32_t seed) {
  RobotOptions options;
  SimRobot robot(s.start, options, seed);
  TeleopDriver driver(s.teleop);
  std::vector<Pose2> poses = {robot.true_pose()};
  for (int k = 0; k < static_cast<int>(600 * s.rate_hz); ++k) {
    const Eigen::Vector2d cmd = driver.Command(robot.true_pose(), options);
    if (driver.done()) break;
    robot.Step(cmd.x(), cmd.y(), 1.0 / s.rate_hz);
    poses.push_back(robot.true_pose());
  }
  return poses;
}

}  // namespace

cv::Mat MakeContactSheet(const std::vector<std::string>& scenarios, std::uint32_t seed,
                         int frames_per_row) {
  constexpr int kW = 320, kH = 240;
  frames_per_row = std::max(frames_per_row, 1);
  std::vector<cv::Mat> rows;
  for (const std::string& name : scenarios) {
    const Scenario s = MakeScenario(name, seed);
    SimCameraSpec spec;
    spec.width_px = kW;
    spec.height_px = kH;
    spec.hfov_deg = s.hfov_deg;
    SimCamera camera(spec, s.world);
    // The first camera of scenarios with several (corridor_doors: the left one).
    const CameraMount mount = s.cameras.empty() ? s.mount : s.cameras.front().mount;
    const std::vector<Pose2> path = DrivePath(s, seed);
    std::vector<cv::Mat> tiles;
    for (int k = 0; k < frames_per_row; ++k) {
      const std::size_t i = frames_per_row == 1 ? 0 : (path.size() - 1) * k / (frames_per_row - 1);
      const double t_s = i / s.rate_hz;
      // As SimSession renders: the body on the ground, the actors where they are at t_s,
      // and the webcam's sensor model (its auto-gain settles over the tile's first 2 s).
      std::vector<WorldQuad> actors;
      for (const auto& actor : s.world.actors) actor->QuadsAt(t_s, &actors);
      for (const auto& actor : s.world.reactive_actors) actor->QuadsAt(t_s, &actors);
      const cv::Mat render = camera.Capture(WorldFromCamera(BodyPoseOnGround(s.world.ground.get(), path[i]), mount), actors);
      SensorModel sensor(s.sensor, seed);
      cv::Mat tile;
      for (double t = std::max(0.0, t_s - 2.0); t <= t_s + 1e-9; t += 0.1) tile = sensor.Apply(render, t);
      const std::string label = cv::format("%s, t = %.1f s", s.name.c_str(), i / s.rate_hz);
      cv::rectangle(tile, cv::Rect(0, 0, kW, 18), cv::Scalar(0, 0, 0), cv::FILLED);
      cv::putText(tile, label, {4, 13}, cv::FONT_HERSHEY_SIMPLEX, 0.38, {255, 255, 255}, 1,
                  cv::LINE_AA);
      tiles.push_back(tile);
    }
    cv::Mat row;
    cv::hconcat(tiles, row);
    rows.push_back(row);
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  return sheet;
}

}  // namespace otsv::sim
