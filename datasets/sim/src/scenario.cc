#include "otsv/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "otsv/base/error.h"
#include "scenario_util.h"

namespace otsv::sim {
namespace {

using detail::AddBox;
using detail::Wall;

// `lab`: a 12 m x 10 m room; the robot drives an L-shaped 15 m path past furniture.
Scenario MakeLab(std::uint32_t seed) {
  Scenario s;
  s.name = "lab";
  s.description = "a 15 m indoor path in a furnished room, rich texture";
  std::mt19937 rng(seed);
  auto tex = [&](TextureKind kind) { return TextureSpec{kind, 256, static_cast<std::uint32_t>(rng()), {-1, -1, -1}}; };
  World& w = s.world;
  w.background_bgr = cv::Scalar(180, 180, 180);
  w.textures = {{"floor", tex(TextureKind::kTiles)},   {"brick", tex(TextureKind::kBrick)},
                {"plaster", tex(TextureKind::kPlaster)}, {"wood", tex(TextureKind::kWood)},
                {"cloth", tex(TextureKind::kCloth)},   {"concrete", tex(TextureKind::kConcrete)}};
  WorldQuad floor;
  floor.corners_m = {Eigen::Vector3d(-2, -3, 0), Eigen::Vector3d(10, -3, 0),
                     Eigen::Vector3d(10, 7, 0), Eigen::Vector3d(-2, 7, 0)};
  floor.texture = "floor";
  floor.tile_m = 1.0;
  w.quads.push_back(floor);
  WorldQuad ceiling = floor;
  for (auto& c : ceiling.corners_m) c.z() = 2.8;
  ceiling.texture = "plaster";
  ceiling.tile_m = 3.0;
  ceiling.shade = 1.1f;
  w.quads.push_back(ceiling);
  w.quads.push_back(Wall(-2, -3, 10, -3, 2.8, "brick", 1.0));
  w.quads.push_back(Wall(10, -3, 10, 7, 2.8, "concrete", 1.5));
  w.quads.push_back(Wall(10, 7, -2, 7, 2.8, "brick", 1.0));
  w.quads.push_back(Wall(-2, 7, -2, -3, 2.8, "plaster", 2.0));
  // Furniture along the path, jittered by the seed.
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  const double boxes[][6] = {{2, -1.6, 1.2, 0.6, 0.8, 0}, {4.5, -1.8, 0.8, 0.8, 1.4, 0.3},
                             {7.5, -1.5, 1.6, 0.7, 0.9, 0}, {8.6, 2.0, 0.6, 1.2, 1.1, 0.1},
                             {8.5, 4.5, 0.8, 0.8, 1.8, -0.2}, {3.0, 1.8, 1.0, 1.0, 0.75, 0.5},
                             {5.5, 2.5, 0.5, 0.5, 1.0, 0}};
  const char* textures[] = {"wood", "cloth", "wood", "concrete", "wood", "cloth", "brick"};
  for (std::size_t k = 0; k < std::size(boxes); ++k) {
    const auto* b = boxes[k];
    AddBox(&w, b[0] + jitter(rng), b[1] + jitter(rng), b[2], b[3], b[4], b[5], textures[k]);
  }
  // A webcam indoors: a little noise, auto-gain with a half-second lag.
  s.sensor.noise_sigma = 1.5;
  s.sensor.auto_gain_time_constant_s = 0.5;
  s.start = {0.0, 0.0, 0.0};
  // 7 m east, a quarter turn left, 5 m north, then on towards the far corner: about 15 m.
  s.teleop = {{3.5, 0.0, 0.6}, {7.0, 0.0, 0.6}, {7.0, 2.5, 0.4}, {7.0, 5.0, 0.6}, {4.0, 5.0, 0.6}};
  return s;
}

// `hallway`: an untextured corridor, 2 m wide, 14 m long, then a right-angle corner and 6 m
// more: plaster walls, floor and ceiling, and a few door-like dark panels. The
// hard case for feature tracking (Sec. 3.4.1). The floor is plain grey too.
Scenario MakeHallway(std::uint32_t seed) {
  Scenario s;
  s.name = "hallway";
  s.description = "an untextured corridor with a corner, little to track";
  std::mt19937 rng(seed);
  auto tex = [&](TextureKind kind, cv::Scalar tint) {
    return TextureSpec{kind, 256, static_cast<std::uint32_t>(rng()), tint};
  };
  World& w = s.world;
  w.background_bgr = cv::Scalar(200, 200, 200);
  w.textures = {{"plaster", tex(TextureKind::kPlaster, {-1, -1, -1})},
                {"floor", tex(TextureKind::kPlaster, {120, 125, 130})},
                {"panel", tex(TextureKind::kWood, {60, 70, 90})}};
  const double h = 2.6;
  auto floor_and_ceiling = [&](double x0, double y0, double x1, double y1) {
    WorldQuad f;
    f.corners_m = {Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x1, y0, 0),
                   Eigen::Vector3d(x1, y1, 0), Eigen::Vector3d(x0, y1, 0)};
    f.texture = "floor";
    f.tile_m = 2.0;
    w.quads.push_back(f);
    WorldQuad c = f;
    for (auto& p : c.corners_m) p.z() = h;
    c.texture = "plaster";
    c.tile_m = 3.0;
    c.shade = 1.05f;
    w.quads.push_back(c);
  };
  // The corridor runs east along y in [-1, 1] to x = 15, then north along x in [13, 15].
  floor_and_ceiling(-1, -1, 15, 1);
  floor_and_ceiling(13, 1, 15, 8);
  w.quads.push_back(Wall(-1, -1, 15, -1, h, "plaster", 3.0));  // south wall, to the corner
  w.quads.push_back(Wall(15, -1, 15, 8, h, "plaster", 3.0));   // east wall, round the corner
  w.quads.push_back(Wall(13, 1, -1, 1, h, "plaster", 3.0));    // north wall of the first leg
  w.quads.push_back(Wall(13, 8, 13, 1, h, "plaster", 3.0));    // west wall of the second leg
  w.quads.push_back(Wall(15, 8, 13, 8, h, "plaster", 3.0));    // the far end
  w.quads.push_back(Wall(-1, 1, -1, -1, h, "plaster", 3.0));   // behind the start
  // Dark panels (doors) a little proud of the walls, spaced by the seed.
  std::uniform_real_distribution<double> gap(2.5, 4.0);
  for (double x = 2.0; x < 12.0; x += gap(rng)) {
    w.quads.push_back(Wall(x, -0.99, x + 0.9, -0.99, 2.0, "panel", 1.0));
  }
  s.sensor.noise_sigma = 1.5;
  s.sensor.auto_gain_time_constant_s = 0.5;
  s.start = {0.0, 0.0, 0.0};
  s.teleop = {{7.0, 0.0, 0.6}, {14.0, 0.0, 0.5}, {14.0, 3.5, 0.4}, {14.0, 7.0, 0.6}};
  return s;
}

// Every scenario, in the order `otsv sim list` prints them. Builders of other files are
// declared in scenario_util.h.
struct ScenarioEntry {
  const char* name;
  Scenario (*make)(std::uint32_t seed);
};
constexpr ScenarioEntry kScenarios[] = {
    {"lab", MakeLab},
    {"hallway", MakeHallway},
    {"corridor_doors", detail::MakeCorridorDoors},
    {"occluders", detail::MakeOccluders},
    {"person_follow", detail::MakePersonFollow},
    {"parking", detail::MakeParking},
    {"rough", detail::MakeRough},
    {"ramp", detail::MakeRamp},
    {"lighting", detail::MakeLighting},
};

}  // namespace

std::vector<std::string> ScenarioNames() {
  std::vector<std::string> names;
  for (const ScenarioEntry& e : kScenarios) names.emplace_back(e.name);
  return names;
}

namespace {
bool IsScenarioFileName(const std::string& name) { return name.size() > 5 && name.ends_with(".json"); }
}  // namespace

bool IsScenarioName(const std::string& name) {
  const auto names = ScenarioNames();
  return IsScenarioFileName(name) || std::find(names.begin(), names.end(), name) != names.end();
}

Scenario MakeScenario(const std::string& name, std::uint32_t seed) {
  if (IsScenarioFileName(name)) return ReadScenarioFile(name, seed);
  for (const ScenarioEntry& e : kScenarios) {
    if (name == e.name) return e.make(seed);
  }
  std::string known;
  for (const auto& n : ScenarioNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown scenario '" + name + "' (built: " + known + "; or a scenario file NAME.json)");
}

TeleopDriver::TeleopDriver(std::vector<TeleopWaypoint> script, double reach_m)
    : script_(std::move(script)), reach_m_(reach_m) {}

Eigen::Vector2d TeleopDriver::Command(const Pose2& pose, const RobotOptions& limits) {
  while (next_ < script_.size() &&
         std::hypot(script_[next_].x_m - pose.x_m, script_[next_].y_m - pose.y_m) < reach_m_) {
    ++next_;
  }
  if (done()) return Eigen::Vector2d::Zero();
  const TeleopWaypoint& wp = script_[next_];
  const double bearing = std::atan2(wp.y_m - pose.y_m, wp.x_m - pose.x_m);
  const double error = std::remainder(bearing - pose.theta_rad, 2.0 * std::numbers::pi);
  const double omega = std::clamp(2.0 * error, -limits.max_turn_radps, limits.max_turn_radps);
  // Slow down in turns, as an operator does, and stop to turn on the spot when far off.
  const double v = wp.speed_mps * std::max(0.0, std::cos(std::min(std::abs(error) * 2.0, std::numbers::pi / 2)));
  return {v, omega};
}

}  // namespace otsv::sim
