#include "otsv/sim/teach_run.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <memory>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/io/logged_run.h"
#include "otsv/sim/renderer.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/wide_camera.h"

namespace otsv::sim {

bool TeachRunOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (width_px < 16 || height_px < 16 || width_px > 4096 || height_px > 4096) {
    return fail("--width and --height must be 16..4096");
  }
  if (camera != "pinhole" && camera != "wide") return fail("--camera must be pinhole or wide");
  if (max_frames < 0) return fail("--frames must be >= 0");
  return true;
}

TeachRunResult RenderTeachRun(const TeachRunOptions& o, const std::filesystem::path& out_dir) {
  const Scenario scenario = MakeScenario(o.scenario, o.seed);
  const bool wide = o.camera == "wide";
  const PinholeCamera pinhole = PinholeCamera::FromHorizontalFov(o.width_px, o.height_px, scenario.hfov_deg);
  std::unique_ptr<WideCamera> wide_camera;
  if (wide) wide_camera = std::make_unique<WideCamera>(o.width_px, o.height_px, 110.0);
  const PinholeCamera& render_camera = wide ? wide_camera->render_camera() : pinhole;

  io::RunInfo info;
  info.source = "sim";
  info.scenario = scenario.name;
  info.seed = o.seed;
  info.rate_hz = scenario.rate_hz;
  io::CameraInfo cam;
  cam.name = "front";
  cam.width_px = o.width_px;
  cam.height_px = o.height_px;
  cam.model = wide ? io::CameraModel::kWide : io::CameraModel::kPinhole;
  cam.fx_px = wide ? wide_camera->f_px() : pinhole.fx_px;
  cam.fy_px = wide ? wide_camera->f_px() : pinhole.fy_px;
  cam.cx_px = wide ? wide_camera->cx_px() : pinhole.cx_px;
  cam.cy_px = wide ? wide_camera->cy_px() : pinhole.cy_px;
  cam.mount = scenario.mount;
  info.cameras = {cam};
  const RobotOptions robot_options;
  info.robot_json = nlohmann::json{{"model", "differential drive, Pioneer P3-AT limits"},
                                    {"max_speed_mps", robot_options.max_speed_mps},
                                    {"max_turn_radps", robot_options.max_turn_radps},
                                    {"speed_noise_frac", robot_options.speed_noise_frac},
                                    {"turn_noise_frac", robot_options.turn_noise_frac},
                                    {"turn_bias_radps", robot_options.turn_bias_radps}}
                        .dump();
  io::LoggedRunWriterOptions writer_options;
  writer_options.overwrite = o.overwrite;
  io::LoggedRunWriter writer = io::LoggedRunWriter::Create(out_dir, info, writer_options);

  Renderer renderer(render_camera.width_px, render_camera.height_px);
  AddWorldToRenderer(scenario.world, &renderer);
  SimRobot robot(scenario.start, robot_options, o.seed);
  SensorModel sensor(scenario.sensor, o.seed);
  TeleopDriver driver(scenario.teleop);

  // The script's length bounds the run: at most 10 minutes of simulated time.
  const double dt = 1.0 / scenario.rate_hz;
  const int limit = o.max_frames > 0 ? o.max_frames : static_cast<int>(600.0 * scenario.rate_hz);
  Progress progress("sim render " + scenario.name, static_cast<std::size_t>(limit), o.progress);
  TeachRunResult result;
  double render_s = 0;
  for (int k = 0; k < limit; ++k) {
    const Pose2 pose = robot.true_pose();
    const auto t0 = std::chrono::steady_clock::now();
    cv::Mat image = renderer.Render(WorldFromCamera(pose, scenario.mount), render_camera);
    if (wide) image = wide_camera->Distort(image);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    image = sensor.Apply(image, k * dt);

    io::FrameRecord record;
    record.t_ns = static_cast<std::int64_t>(std::llround(k * dt * 1e9));
    record.odom = {robot.odometry().x_m, robot.odometry().y_m, robot.odometry().theta_rad};
    record.gt = io::GroundTruthPose{pose.x_m, pose.y_m, 0.0, 0.0, 0.0, pose.theta_rad};
    writer.AppendFrame(record, {image});
    ++result.frames;
    progress.Tick();

    const Eigen::Vector2d cmd = driver.Command(pose, robot_options);
    if (driver.done()) break;  // the operator has reached the end of the path
    robot.Step(cmd.x(), cmd.y(), dt);
    result.path_length_m +=
        std::hypot(robot.true_pose().x_m - pose.x_m, robot.true_pose().y_m - pose.y_m);
  }
  writer.Close();
  result.duration_s = (result.frames - 1) * dt;
  result.render_fps = render_s > 0 ? result.frames / render_s : 0;
  return result;
}

}  // namespace otsv::sim
