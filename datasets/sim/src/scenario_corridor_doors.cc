// `corridor_doors`: the corridor of Sec. 5.9 (Fig. 5.25): 40 m x 15 m with a 90-degree
// turn and 25 closed doors on both sides, driven at 0.2 m/s with two webcams 30 cm above
// the floor looking to the left and to the right.

#include <cmath>
#include <numbers>
#include <random>

#include "otsv/sim/door.h"
#include "scenario_util.h"

namespace otsv::sim {
namespace {

constexpr double kHalfWidthM = 1.2;   // the corridor is 2.4 m wide
constexpr double kLengthM = 40.0;     // first leg, along x
constexpr double kDepthM = 15.0;      // second leg, along y, after the left turn
constexpr double kHeightM = 2.7;

// Uniform in [a, b) from the raw 32-bit output (no std::*_distribution, whose results
// differ between standard libraries).
double Uniform(std::mt19937& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng()) / 4294967296.0);
}

struct CorridorLayout {
  World world;
  std::vector<BuiltDoor> doors;
};

// `count` doors spread evenly along a wall, `margin_m` clear at each end, jittered by up to
// a fifth of their spacing, all in the building's style.
std::vector<DoorSpec> SpreadDoors(std::mt19937& rng, double length_m, int count, double margin_m) {
  std::vector<DoorSpec> doors;
  const double pitch = (length_m - 2 * margin_m) / count;
  for (int k = 0; k < count; ++k) {
    DoorSpec d;
    // Sec. 5.2: w_hat = 0.96 m, sigma_w = 0.08 m (within one building, a narrower spread).
    d.width_m = 0.96 + Uniform(rng, -0.06, 0.06);
    d.height_m = Uniform(rng, 2.0, 2.1);
    d.frame_width_m = 0.06;
    d.frame_depth_m = 0.015;
    d.recess_m = Uniform(rng, 0.03, 0.07);
    d.gap_m = Uniform(rng, 0.012, 0.025);
    d.light_inside = rng() % 2 == 0;
    d.kick_plate_height_m = rng() % 3 == 0 ? 0.25 : 0.0;
    d.hinge_left = rng() % 2 == 0;
    // One door in five painted like the wall: the colour cue fails there (Sec. 5.3.3).
    if (rng() % 5 == 0) d.leaf_texture = "wall";
    const double centre = margin_m + (k + 0.5) * pitch + Uniform(rng, -0.2, 0.2) * pitch;
    d.offset_m = centre - 0.5 * d.width_m;
    doors.push_back(d);
  }
  return doors;
}

void FloorAndCeiling(World* w, double x0, double y0, double x1, double y1) {
  WorldQuad f;
  f.corners_m = {Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x1, y0, 0), Eigen::Vector3d(x1, y1, 0),
                 Eigen::Vector3d(x0, y1, 0)};
  f.texture = "floor";
  f.tile_m = 0.9;
  f.shade = FaceShade({0, 0, 1});
  w->quads.push_back(f);
  WorldQuad c = f;
  for (auto& p : c.corners_m) p.z() = kHeightM;
  c.texture = "ceiling";
  c.tile_m = 2.0;
  c.shade = 0.95f;
  w->quads.push_back(c);
}

CorridorLayout BuildCorridor(std::uint32_t seed) {
  CorridorLayout out;
  World& w = out.world;
  std::mt19937 rng(seed ^ 0xd0025u);
  auto tex = [&](TextureKind kind, cv::Scalar tint) {
    return TextureSpec{kind, 256, static_cast<std::uint32_t>(rng()), tint};
  };
  w.background_bgr = cv::Scalar(200, 200, 200);
  w.textures = {{"wall", tex(TextureKind::kPlaster, {170, 200, 215})},
                {"floor", tex(TextureKind::kTiles, {-1, -1, -1})},
                {"ceiling", tex(TextureKind::kPlaster, {-1, -1, -1})},
                {"door", tex(TextureKind::kWood, {45, 85, 130})},
                {"door_frame", tex(TextureKind::kPlaster, {60, 70, 80})},
                {"cabinet", tex(TextureKind::kWood, {60, 90, 120})}};
  AddDoorTextures(seed, &w);
  const double x_in = kLengthM - 2 * kHalfWidthM;  // inner corner, x
  FloorAndCeiling(&w, 0, -kHalfWidthM, kLengthM, kHalfWidthM);
  FloorAndCeiling(&w, x_in, kHalfWidthM, kLengthM, kDepthM);

  // Walls, each with its front face into the corridor (door.h: `end` to the right).
  struct WallDoors {
    WallSpec wall;
    std::vector<DoorSpec> doors;
  };
  auto make_wall = [&](double x0, double y0, double x1, double y1) {
    WallSpec s;
    s.start_m = {x0, y0};
    s.end_m = {x1, y1};
    s.height_m = kHeightM;
    s.thickness_m = 0.15;
    s.texture = "wall";
    s.tile_m = 2.0;
    s.floor_texture = "floor";
    s.floor_tile_m = 0.9;
    return s;
  };
  std::vector<WallDoors> walls;
  // South wall of the first leg and the outer wall of the second: 9 + 4 doors; north wall
  // of the first leg and the inner wall of the second: 8 + 4 doors; 25 in all.
  walls.push_back({make_wall(kLengthM, -kHalfWidthM, 0, -kHalfWidthM), {}});
  walls.back().doors = SpreadDoors(rng, kLengthM, 9, 1.0);
  walls.push_back({make_wall(0, kHalfWidthM, x_in, kHalfWidthM), {}});
  walls.back().doors = SpreadDoors(rng, x_in, 8, 1.0);
  walls.push_back({make_wall(kLengthM, kDepthM, kLengthM, -kHalfWidthM), {}});
  walls.back().doors = SpreadDoors(rng, kDepthM + kHalfWidthM, 4, 1.0);
  walls.push_back({make_wall(x_in, kHalfWidthM, x_in, kDepthM), {}});
  walls.back().doors = SpreadDoors(rng, kDepthM - kHalfWidthM, 4, 1.0);
  for (const WallDoors& wd : walls) {
    const auto built = AddWallWithDoors(wd.wall, wd.doors, &w.quads, "corridor_doors");
    out.doors.insert(out.doors.end(), built.begin(), built.end());
  }
  // Plain end walls.
  w.quads.push_back(detail::Wall(0, -kHalfWidthM, 0, kHalfWidthM, kHeightM, "wall", 2.0));
  w.quads.push_back(detail::Wall(x_in, kDepthM, kLengthM, kDepthM, kHeightM, "wall", 2.0));
  for (std::size_t k = w.quads.size() - 2; k < w.quads.size(); ++k) {
    w.quads[k].shade = FaceShade((w.quads[k].corners_m[1] - w.quads[k].corners_m[0]).cross(Eigen::Vector3d::UnitZ()));
  }
  // Distractors of Sec. 5.9: a water fountain (a low box just past a door on the north
  // wall, in front of its frame) and, between two doors of the south wall, a tall cabinet
  // that looks like a double door.
  const DoorSpec& by_fountain = walls[1].doors[3];
  detail::AddBox(&w, by_fountain.offset_m + by_fountain.width_m + 0.3, kHalfWidthM - 0.18, 0.45, 0.35, 0.9,
                 0.0, "door_metal");
  const DoorSpec& a = walls[0].doors[2];
  const DoorSpec& b = walls[0].doors[3];
  const double cabinet_u = 0.5 * (a.offset_m + a.width_m + b.offset_m);
  detail::AddBox(&w, kLengthM - cabinet_u, -kHalfWidthM + 0.23, 1.0, 0.45, 1.9, 0.0, "cabinet");
  return out;
}

}  // namespace

std::vector<BuiltDoor> CorridorDoors(std::uint32_t seed) { return BuildCorridor(seed).doors; }

namespace detail {

Scenario MakeCorridorDoors(std::uint32_t seed) {
  Scenario s;
  s.name = "corridor_doors";
  s.description = "a 40 m x 15 m corridor with a 90-degree turn, 25 doors, two side webcams";
  CorridorLayout layout = BuildCorridor(seed);
  s.world = std::move(layout.world);
  // Two webcams with diverging optical axes (Sec. 5.9), 30 cm above the floor.
  CameraMount left = DefaultCameraMount(), right = DefaultCameraMount();
  left.yaw_rad = 0.5 * std::numbers::pi;
  right.yaw_rad = -0.5 * std::numbers::pi;
  s.cameras = {{"left", left}, {"right", right}};
  s.mount = left;
  s.sensor.noise_sigma = 2.0;
  s.sensor.auto_gain_time_constant_s = 0.5;
  // Webcams on a laptop: 10 frames/s keeps the 0.2 m/s drive to a few thousand frames.
  s.rate_hz = 10.0;
  s.start = {1.0, 0.0, 0.0};
  const double x_turn = kLengthM - kHalfWidthM;
  s.teleop = {{x_turn * 0.5, 0.0, 0.2}, {x_turn, 0.0, 0.2}, {x_turn, 0.5 * kDepthM, 0.2},
              {x_turn, kDepthM - 1.0, 0.2}};
  return s;
}

}  // namespace detail
}  // namespace otsv::sim
