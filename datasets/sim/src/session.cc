#include "otsv/sim/session.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <numbers>

#include "otsv/base/error.h"

namespace otsv::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

double LerpAngle(double a, double b, double s) {
  return a + s * std::remainder(b - a, 2.0 * std::numbers::pi);
}

PoseRpy Lerp(const PoseRpy& a, const PoseRpy& b, double s) {
  PoseRpy p;
  p.x_m = a.x_m + s * (b.x_m - a.x_m);
  p.y_m = a.y_m + s * (b.y_m - a.y_m);
  p.z_m = a.z_m + s * (b.z_m - a.z_m);
  p.roll_rad = LerpAngle(a.roll_rad, b.roll_rad, s);
  p.pitch_rad = LerpAngle(a.pitch_rad, b.pitch_rad, s);
  p.yaw_rad = LerpAngle(a.yaw_rad, b.yaw_rad, s);
  return p;
}

}  // namespace

bool SessionOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  SimCameraSpec spec;
  spec.model = camera;
  spec.width_px = width_px;
  spec.height_px = height_px;
  if (!spec.Check(error)) return false;
  if (!(stereo_baseline_m > 0 && stereo_baseline_m < 2)) return fail("stereo baseline must be 0..2 m");
  if (!(stereo_lag_frames >= 0 && stereo_lag_frames <= 1)) return fail("stereo lag must be 0..1 frames");
  if (!robot.Check(error)) return false;
  if (start && !(std::isfinite(start->x_m) && std::isfinite(start->y_m) && std::isfinite(start->theta_rad))) {
    return fail("start pose must be finite");
  }
  if (!(gnss_rate_hz > 0) || !(gnss_noise_m >= 0) || !(gnss_bias_m >= 0)) {
    return fail("GNSS rate must be > 0 and its noise >= 0");
  }
  return true;
}

// Simulated GNSS: local metres -> WGS-84 through GeographicLib's LocalCartesian at the
// world's origin, with white noise and a Gauss-Markov bias per axis.
struct SimSession::Gnss {
  GeographicLib::LocalCartesian frame;
  std::mt19937 rng;
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  double next_fix_s = 0.0;
  double last_t_s = 0.0;
};

SimSession::SimSession(Scenario scenario, const SessionOptions& options)
    : scenario_(std::move(scenario)),
      options_(options),
      robot_(options.start.value_or(scenario_.start), options.robot, options.seed) {
  std::string error;
  if (!options.Check(&error)) throw InputError("sim session: " + error);
  // This session's own walkers who answer the robot, as they stand at the start.
  for (auto& actor : scenario_.world.reactive_actors) actor = actor->Fresh();
  if (!options.textures_dir.empty()) {
    if (!std::filesystem::is_directory(options.textures_dir)) {
      throw InputError(options.textures_dir, "--textures: not a folder");
    }
    scenario_.world.photo_textures_dir = options.textures_dir;
  }
  SimCameraSpec spec;
  spec.model = options.camera;
  spec.width_px = options.width_px;
  spec.height_px = options.height_px;
  spec.hfov_deg = scenario_.hfov_deg;
  if (options.stereo) {
    io::CameraMount left = scenario_.mount, right = scenario_.mount;
    const double c = std::cos(scenario_.mount.yaw_rad), s = std::sin(scenario_.mount.yaw_rad);
    const double half = 0.5 * options.stereo_baseline_m;
    // Across the camera's own left direction (robot frame: rotate (0, 1) by the mount yaw).
    left.x_m -= s * half;
    left.y_m += c * half;
    right.x_m += s * half;
    right.y_m -= c * half;
    std::mt19937 rng(options.seed ^ 0x5157u);
    std::uniform_real_distribution<double> tilt(-0.4 * kDegToRad, 0.4 * kDegToRad);
    right.yaw_rad += tilt(rng);
    right.pitch_rad += tilt(rng);
    right.roll_rad += tilt(rng);
    for (const auto& [name, mount] : {std::pair{"left", left}, std::pair{"right", right}}) {
      cameras_.push_back(std::make_unique<SimCamera>(spec, scenario_.world));
      camera_infos_.push_back(cameras_.back()->Info(name, mount));
    }
  } else if (!scenario_.cameras.empty()) {
    for (const ScenarioCamera& c : scenario_.cameras) {
      cameras_.push_back(std::make_unique<SimCamera>(spec, scenario_.world));
      camera_infos_.push_back(cameras_.back()->Info(c.name, c.mount));
    }
  } else {
    cameras_.push_back(std::make_unique<SimCamera>(spec, scenario_.world));
    camera_infos_.push_back(cameras_.back()->Info("front", scenario_.mount));
  }
  const SensorOptions& sensor =
      options.replay && scenario_.replay_sensor ? *scenario_.replay_sensor : scenario_.sensor;
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    sensors_.emplace_back(sensor, options.seed + 7919u * static_cast<std::uint32_t>(i));
  }
  if (scenario_.world.geodetic_origin) {
    const io::GeodeticOrigin& o = *scenario_.world.geodetic_origin;
    gnss_ = std::make_unique<Gnss>();
    gnss_->frame.Reset(o.lat_deg, o.lon_deg, o.alt_m);
    gnss_->rng.seed(options.seed ^ 0x6e55u);
  }
  frame_.truth = robot_.true_pose();
  frame_.odometry = robot_.odometry();
  frame_.body = BodyPoseOnGround(scenario_.world.ground.get(), frame_.truth);
  previous_body_ = frame_.body;
  RenderFrame();
}

SimSession::~SimSession() = default;

Eigen::Isometry3d SimSession::WorldFromCamera(std::size_t i) const {
  return sim::WorldFromCamera(frame_.body, camera_infos_.at(i).mount);
}

std::optional<io::GnssFix> SimSession::GnssAt(double t_s, const PoseRpy& body) {
  if (!gnss_ || t_s + 1e-9 < gnss_->next_fix_s) return std::nullopt;
  const double dt = t_s - gnss_->last_t_s;
  gnss_->last_t_s = t_s;
  gnss_->next_fix_s = t_s + 1.0 / options_.gnss_rate_hz;
  std::normal_distribution<double> n(0.0, 1.0);
  const double tau_s = 60.0, phi = std::exp(-dt / tau_s);
  const Eigen::Vector3d scale(1.0, 1.0, 2.0);
  for (int k = 0; k < 3; ++k) {
    if (dt <= 0) {
      gnss_->bias[k] = options_.gnss_bias_m * scale[k] * n(gnss_->rng);  // the first fix
    } else {
      gnss_->bias[k] = phi * gnss_->bias[k] +
                       std::sqrt(1.0 - phi * phi) * options_.gnss_bias_m * scale[k] * n(gnss_->rng);
    }
  }
  Eigen::Vector3d local(body.x_m, body.y_m, body.z_m);
  for (int k = 0; k < 3; ++k) local[k] += gnss_->bias[k] + options_.gnss_noise_m * scale[k] * n(gnss_->rng);
  io::GnssFix fix;
  gnss_->frame.Reverse(local.x(), local.y(), local.z(), fix.lat_deg, fix.lon_deg, fix.alt_m);
  return fix;
}

void SimSession::RenderFrame() {
  const auto t0 = std::chrono::steady_clock::now();
  frame_.images.resize(cameras_.size());
  std::vector<WorldQuad> dynamic;
  double quads_t_s = -1.0;
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    // The right camera of an unsynchronised pair exposes a little earlier.
    const double lag = (options_.stereo && i == 1) ? options_.stereo_lag_frames : 0.0;
    const double t_s = std::max(0.0, frame_.t_s - lag * dt_s());
    const PoseRpy body = lag > 0 ? Lerp(frame_.body, previous_body_, lag) : frame_.body;
    if (t_s != quads_t_s) {
      dynamic.clear();
      for (const auto& actor : scenario_.world.actors) actor->QuadsAt(t_s, &dynamic);
      for (const auto& actor : scenario_.world.reactive_actors) actor->QuadsAt(t_s, &dynamic);
      quads_t_s = t_s;
    }
    frame_.images[i] = cameras_[i]->Capture(sim::WorldFromCamera(body, camera_infos_[i].mount), dynamic);
  }
  render_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    frame_.images[i] = sensors_[i].Apply(frame_.images[i], frame_.t_s);
  }
  frame_.gnss = GnssAt(frame_.t_s, frame_.body);
}

const SimFrame& SimSession::Step(double v_mps, double omega_radps) {
  const Pose2 before = robot_.true_pose();
  previous_body_ = frame_.body;
  applied_ = robot_.Step(v_mps, omega_radps, dt_s());
  path_length_m_ += std::hypot(robot_.true_pose().x_m - before.x_m, robot_.true_pose().y_m - before.y_m);
  ++frame_.index;
  frame_.t_s = frame_.index * dt_s();
  frame_.truth = robot_.true_pose();
  frame_.odometry = robot_.odometry();
  frame_.body = BodyPoseOnGround(scenario_.world.ground.get(), frame_.truth);
  for (const auto& actor : scenario_.world.reactive_actors) {
    actor->Advance(frame_.t_s, Eigen::Vector2d(frame_.truth.x_m, frame_.truth.y_m));
  }
  RenderFrame();
  return frame_;
}

io::RunInfo SimSession::RunInfo() const {
  io::RunInfo info;
  info.source = "sim";
  info.scenario = scenario_.name;
  info.seed = options_.seed;
  info.rate_hz = scenario_.rate_hz;
  info.cameras = camera_infos_;
  const RobotOptions& r = options_.robot;
  info.robot_json = nlohmann::json{{"model", "differential drive, Pioneer P3-AT limits"},
                                   {"max_speed_mps", r.max_speed_mps},
                                   {"max_turn_radps", r.max_turn_radps},
                                   {"speed_noise_frac", r.speed_noise_frac},
                                   {"turn_noise_frac", r.turn_noise_frac},
                                   {"turn_bias_radps", r.turn_bias_radps},
                                   {"slip_frac", r.slip_frac}}
                        .dump();
  info.geodetic_origin = scenario_.world.geodetic_origin;
  return info;
}

io::FrameRecord SimSession::Record() const {
  io::FrameRecord record;
  record.t_ns = static_cast<std::int64_t>(std::llround(frame_.t_s * 1e9));
  record.odom = frame_.odometry;
  record.gt = frame_.body;
  record.gnss = frame_.gnss;
  return record;
}

}  // namespace otsv::sim
