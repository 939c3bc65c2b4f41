#include "otsv/sim/door_db.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/sim/renderer.h"
#include "otsv/sim/robot.h"
#include "otsv/sim/sensor.h"
#include "otsv/sim/textures.h"

namespace otsv::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kWallHalfLengthM = 15.0;
constexpr int kMaxTries = 200;

// Raw-output helpers (no std::*_distribution: their results differ between libraries).
double Uniform(std::mt19937& rng, double a, double b) {
  return a + (b - a) * (static_cast<double>(rng()) / 4294967296.0);
}
bool Chance(std::mt19937& rng, double p) { return Uniform(rng, 0, 1) < p; }
template <typename T>
const T& Pick(std::mt19937& rng, const std::vector<T>& v) {
  return v[rng() % v.size()];
}
// Approximately normal (sum of four uniforms, Irwin-Hall), mean m, standard deviation s.
double Normalish(std::mt19937& rng, double m, double s) {
  double x = 0;
  for (int k = 0; k < 4; ++k) x += Uniform(rng, -1, 1);
  return m + s * x * std::sqrt(3.0 / 4.0);
}

// The texture palette, generated once per database: walls, doors, frames, floors and the
// parts the door builder names; each image draws its style from it.
struct Palette {
  std::map<std::string, TextureSpec> specs;
  std::vector<std::string> walls, doors, frames, floors, metals, rooms, posters;
};

Palette MakePalette(std::uint32_t seed, int size_px) {
  Palette p;
  std::uint32_t k = 0;
  auto add = [&](std::vector<std::string>* group, const std::string& name, TextureKind kind, cv::Scalar tint) {
    p.specs[name] = TextureSpec{kind, size_px, seed * 7919u + 101u * ++k, tint};
    if (group != nullptr) group->push_back(name);
  };
  const cv::Scalar natural(-1, -1, -1);
  // Walls: painted plaster in office colours, brick, concrete.
  const cv::Scalar wall_tints[] = {{200, 215, 225}, {225, 226, 222}, {205, 195, 172}, {172, 200, 182},
                                   {165, 165, 162}, {150, 200, 225}};
  for (const auto& t : wall_tints) add(&p.walls, fmt::format("wall{}", p.walls.size()), TextureKind::kPlaster, t);
  add(&p.walls, "wall_brick", TextureKind::kBrick, natural);
  add(&p.walls, "wall_concrete", TextureKind::kConcrete, natural);
  // Door leaves: wood, and painted or metal doors.
  add(&p.doors, "door_wood0", TextureKind::kWood, natural);
  add(&p.doors, "door_wood1", TextureKind::kWood, {40, 62, 92});
  add(&p.doors, "door_wood2", TextureKind::kWood, {62, 118, 168});
  const cv::Scalar door_tints[] = {{40, 42, 140}, {120, 72, 40}, {118, 120, 116}, {70, 112, 62}, {222, 226, 226}};
  for (const auto& t : door_tints) add(&p.doors, fmt::format("door_paint{}", p.doors.size()), TextureKind::kPlaster, t);
  add(&p.doors, "door_steel", TextureKind::kConcrete, {150, 142, 132});
  // Frames.
  const cv::Scalar frame_tints[] = {{226, 228, 230}, {42, 52, 70}, {110, 110, 108}, {36, 36, 38}};
  for (const auto& t : frame_tints) add(&p.frames, fmt::format("frame{}", p.frames.size()), TextureKind::kPlaster, t);
  add(&p.frames, "frame_wood", TextureKind::kWood, {50, 90, 135});
  // Floors: tiles, boards, concrete, linoleum.
  add(&p.floors, "floor_tiles0", TextureKind::kTiles, natural);
  add(&p.floors, "floor_tiles1", TextureKind::kTiles, natural);
  add(&p.floors, "floor_wood", TextureKind::kWood, natural);
  add(&p.floors, "floor_concrete", TextureKind::kConcrete, natural);
  add(&p.floors, "floor_lino0", TextureKind::kPlaster, {100, 112, 122});
  add(&p.floors, "floor_lino1", TextureKind::kPlaster, {72, 82, 92});
  add(&p.metals, "metal_steel", TextureKind::kConcrete, {176, 178, 180});
  add(&p.metals, "metal_brass", TextureKind::kConcrete, {60, 150, 190});
  add(&p.rooms, "room0", TextureKind::kPlaster, {185, 205, 215});
  add(&p.rooms, "room1", TextureKind::kPlaster, {200, 200, 200});
  add(&p.rooms, "room2", TextureKind::kBrick, natural);
  add(&p.posters, "poster0", TextureKind::kCloth, natural);
  add(&p.posters, "poster1", TextureKind::kCloth, natural);
  add(&p.posters, "poster2", TextureKind::kFoliage, natural);
  add(nullptr, "gap_light", TextureKind::kPlaster, {225, 240, 250});
  add(nullptr, "gap_dark", TextureKind::kPlaster, {18, 18, 20});
  add(nullptr, "ceiling", TextureKind::kPlaster, natural);
  return p;
}

// A scene drawn from the palette: quads, doors, the camera pose.
struct Scene {
  std::vector<WorldQuad> quads;
  std::vector<BuiltDoor> doors;
  Pose2 camera_pose;
  float reflectivity = 0.0f;  // 0: matt floor
};

DoorSpec SampleDoorStyle(std::mt19937& rng, const Palette& p, const std::string& wall_texture,
                         const DoorDbOptions& o) {
  DoorSpec d;
  // Sec. 5.2: w_hat = 0.96 m, sigma_w = 0.08 m.
  d.width_m = std::clamp(Normalish(rng, 0.96, 0.08), 0.76, 1.16);
  d.height_m = Uniform(rng, 2.0, 2.1);
  // Door colour the same as the wall's in one door of five (Sec. 5.3.3's hard case).
  // Only on painted walls: a brick or concrete door is no door.
  const bool painted_wall = wall_texture.rfind("wall_", 0) != 0;
  d.leaf_texture = painted_wall && Chance(rng, 0.2) ? wall_texture : Pick(rng, p.doors);
  d.leaf_shade = static_cast<float>(Uniform(rng, 0.85, 1.0));
  const double frame_kind = Uniform(rng, 0, 1);
  if (frame_kind < 0.15) {
    d.frame_width_m = 0.0;  // no casing: the wall meets the jamb
    d.frame_texture = painted_wall ? wall_texture : Pick(rng, p.frames);
  } else {
    d.frame_width_m = Uniform(rng, 0.04, 0.11);
    d.frame_depth_m = Uniform(rng, 0.006, 0.015);
    d.frame_texture = frame_kind < 0.3 ? d.leaf_texture
                                       : (frame_kind < 0.4 && painted_wall ? wall_texture : Pick(rng, p.frames));
  }
  d.frame_shade = static_cast<float>(Uniform(rng, 0.9, 1.0));
  // Concavity (Sec. 5.3.6): flush in one door of five, else recessed 2..8 cm.
  d.recess_m = Chance(rng, 0.2) ? 0.0 : Uniform(rng, 0.02, 0.08);
  d.leaf_thickness_m = Uniform(rng, 0.035, 0.045);
  // Gap below the door (Sec. 5.3.7): 1.2..3 cm, the room lit or dark.
  d.gap_m = Uniform(rng, 0.012, 0.03);
  d.light_inside = Chance(rng, 0.5);
  // Kick plate (Sec. 5.3.4) on a third of the doors.
  d.kick_plate_height_m = Chance(rng, 0.33) ? Uniform(rng, 0.18, 0.32) : 0.0;
  d.knob = Chance(rng, 0.9);
  d.hinges = 2 + static_cast<int>(rng() % 2);
  d.hinge_left = Chance(rng, 0.5);
  d.metal_texture = Pick(rng, p.metals);
  d.gap_light_texture = "gap_light";
  d.gap_dark_texture = "gap_dark";
  d.room_wall_texture = Pick(rng, p.rooms);
  d.room_floor_texture = Pick(rng, p.floors);
  const double s = Uniform(rng, 0, 1);
  if (s < o.p_open) {
    d.state = DoorState::kOpen;
    d.open_angle_deg = Uniform(rng, 60, 100);
  } else if (s < o.p_open + o.p_ajar) {
    d.state = DoorState::kAjar;
    d.open_angle_deg = Uniform(rng, 5, 60);
  }
  d.room_width_m = d.width_m + Uniform(rng, 1.0, 2.0);
  d.room_depth_m = Uniform(rng, 2.5, 4.5);
  d.room_height_m = 2.6;
  return d;
}

// Draws one scene: a corridor along x between the door wall (y = 0, facing +y) and the
// opposite wall (y = width, facing -y), the doors, a few distractors and the camera.
// Returns false when the sampled camera does not see the doors whole (the caller retries).
bool SampleScene(std::mt19937& rng, const Palette& p, const DoorDbOptions& o, const PinholeCamera& cam,
                 const CameraMount& mount, int target_doors, Scene* scene) {
  scene->quads.clear();
  scene->doors.clear();
  const double corridor_w = Uniform(rng, 1.8, 3.4);
  const double wall_h = Uniform(rng, 2.5, 3.0);
  WallSpec a, b;
  a.start_m = {kWallHalfLengthM, 0};
  a.end_m = {-kWallHalfLengthM, 0};
  b.start_m = {-kWallHalfLengthM, corridor_w};
  b.end_m = {kWallHalfLengthM, corridor_w};
  a.height_m = b.height_m = wall_h;
  a.thickness_m = b.thickness_m = Uniform(rng, 0.13, 0.25);
  a.texture = Pick(rng, p.walls);
  b.texture = Chance(rng, 0.7) ? a.texture : Pick(rng, p.walls);
  a.tile_m = b.tile_m = Uniform(rng, 1.2, 2.5);
  a.shade = b.shade = static_cast<float>(Uniform(rng, 0.85, 1.0));
  const std::string floor = Pick(rng, p.floors);
  const double floor_tile = Uniform(rng, 0.6, 1.2);
  a.floor_texture = b.floor_texture = floor;
  a.floor_tile_m = b.floor_tile_m = floor_tile;

  // Doors: the first at the middle of wall a; a second beside it or across the corridor.
  std::vector<DoorSpec> doors_a, doors_b;
  if (target_doors >= 1) {
    DoorSpec d = SampleDoorStyle(rng, p, a.texture, o);
    d.offset_m = kWallHalfLengthM + Uniform(rng, -0.5, 0.5) - 0.5 * d.width_m;
    doors_a.push_back(d);
    if (target_doors >= 2) {
      // A building's doors share a style more often than not.
      DoorSpec e = Chance(rng, 0.6) ? d : SampleDoorStyle(rng, p, a.texture, o);
      if (Chance(rng, 0.75)) {
        const double spacing = Uniform(rng, 0.6, 3.0) + e.frame_width_m + d.frame_width_m;
        e.offset_m = Chance(rng, 0.5) ? d.offset_m + d.width_m + spacing : d.offset_m - spacing - e.width_m;
        e.hinge_left = Chance(rng, 0.5);
        doors_a.push_back(e);
      } else {
        e.offset_m = kWallHalfLengthM + Uniform(rng, -3.0, 3.0) - 0.5 * e.width_m;
        if (e.leaf_texture == a.texture) e.leaf_texture = b.texture;
        if (e.frame_texture == a.texture) e.frame_texture = b.texture;
        doors_b.push_back(e);
      }
    }
  }
  const auto built_a = AddWallWithDoors(a, doors_a, &scene->quads, "door_db");
  const auto built_b = AddWallWithDoors(b, doors_b, &scene->quads, "door_db");
  scene->doors = built_a;
  scene->doors.insert(scene->doors.end(), built_b.begin(), built_b.end());

  // Floor, ceiling and the corridor's end walls.
  WorldQuad f;
  f.corners_m = {Eigen::Vector3d(-kWallHalfLengthM, 0, 0), Eigen::Vector3d(kWallHalfLengthM, 0, 0),
                 Eigen::Vector3d(kWallHalfLengthM, corridor_w, 0), Eigen::Vector3d(-kWallHalfLengthM, corridor_w, 0)};
  f.texture = floor;
  f.tile_m = floor_tile;
  f.shade = FaceShade({0, 0, 1}) * static_cast<float>(Uniform(rng, 0.85, 1.0));
  scene->quads.push_back(f);
  WorldQuad c = f;
  for (auto& q : c.corners_m) q.z() = wall_h;
  c.texture = "ceiling";
  c.tile_m = 2.0;
  c.shade = 0.9f;
  scene->quads.push_back(c);
  for (const double x : {-kWallHalfLengthM, kWallHalfLengthM}) {
    WorldQuad e;
    e.corners_m = {Eigen::Vector3d(x, 0, 0), Eigen::Vector3d(x, corridor_w, 0), Eigen::Vector3d(x, corridor_w, wall_h),
                   Eigen::Vector3d(x, 0, wall_h)};
    e.texture = b.texture;
    e.tile_m = b.tile_m;
    e.shade = FaceShade({1, 0, 0});
    scene->quads.push_back(e);
  }

  // The camera: for doors, looking at the first from a random bearing; else anywhere.
  const double half_fov = 0.5 * o.hfov_deg * kDegToRad;
  Pose2& pose = scene->camera_pose;
  pose.y_m = Uniform(rng, 0.45, corridor_w - 0.25);
  if (target_doors >= 1) {
    // Aim at the first door, or between the two.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    const std::size_t aimed = std::min<std::size_t>(scene->doors.size(), target_doors >= 2 ? 2 : 1);
    for (std::size_t i = 0; i < aimed; ++i) {
      centre += 0.5 * (scene->doors[i].corners_m[1] + scene->doors[i].corners_m[3]) / static_cast<double>(aimed);
    }
    if (doors_b.empty()) {
      const double bearing = Uniform(rng, -62, 62) * kDegToRad;  // from the wall's normal
      pose.x_m = centre.x() + pose.y_m * std::tan(bearing);
    } else {
      // Doors on both walls: seen from along the corridor.
      pose.x_m = centre.x() + (Chance(rng, 0.5) ? 1 : -1) * Uniform(rng, 2.0, 6.0);
    }
    const double look = std::atan2(centre.y() - pose.y_m, centre.x() - pose.x_m);
    pose.theta_rad = look + Uniform(rng, -0.7, 0.7) * half_fov * (aimed == 2 ? 0.3 : 1.0);
  } else {
    pose.x_m = Uniform(rng, -4, 4);
    pose.theta_rad = Uniform(rng, -std::numbers::pi, std::numbers::pi);
  }

  // Every door in view whole and big enough to label, or out of view: never cut by the
  // image border (a truncated door is neither a door nor a negative).
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(pose, mount);
  std::vector<cv::Rect2d> door_boxes;
  for (std::size_t i = 0; i < scene->doors.size(); ++i) {
    const auto label = LabelDoor(scene->doors[i], world_from_camera, cam);
    const bool wanted = i == 0 || target_doors >= 2;
    if (!label) {
      if (wanted) return false;
      continue;
    }
    const double width_px = label->x_r - label->x_l;
    if (label->fully_visible && width_px >= 16 && width_px <= 0.85 * cam.width_px && label->y_lb - label->y_lt >= 24) {
      door_boxes.emplace_back(label->box_x0, label->box_y0, label->box_x1 - label->box_x0, label->box_y1 - label->box_y0);
      continue;
    }
    const bool out_of_view = label->box_x1 - label->box_x0 <= 0 || label->box_y1 - label->box_y0 <= 0;
    if (wanted || !out_of_view) return false;
  }

  // Distractors: a notice board on a wall and a cabinet against one, where they hide no door.
  auto hides_door = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
    double x0 = 1e9, x1 = -1e9;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d p3(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
      const Eigen::Vector3d pc = camera_from_world * p3;
      if (pc.z() <= 0.05) return true;  // around the camera: refuse, to be safe
      const double u = cam.fx_px * pc.x() / pc.z() + cam.cx_px;
      x0 = std::min(x0, u);
      x1 = std::max(x1, u);
    }
    for (const cv::Rect2d& r : door_boxes) {
      if (x1 + 4 > r.x && x0 - 4 < r.x + r.width) return true;
    }
    for (const BuiltDoor& d : scene->doors) {  // not in front of a door out of view either
      const double d0 = std::min(d.corners_m[1].x(), d.corners_m[3].x()) - 0.3;
      const double d1 = std::max(d.corners_m[1].x(), d.corners_m[3].x()) + 0.3;
      const bool same_wall = std::abs(d.corners_m[1].y() - (lo.y() < 0.5 * corridor_w ? 0.0 : corridor_w)) < 1e-6;
      if (same_wall && hi.x() > d0 && lo.x() < d1) return true;
    }
    return false;
  };
  if (Chance(rng, 0.35)) {
    const bool on_a = Chance(rng, 0.5);
    const double x = pose.x_m + Uniform(rng, -3, 3), w = Uniform(rng, 0.4, 1.0), z0 = Uniform(rng, 0.9, 1.3);
    const double h = Uniform(rng, 0.4, 0.8);
    const double y = on_a ? 0.004 : corridor_w - 0.004;
    if (!hides_door({x - w / 2, y, z0}, {x + w / 2, y, z0 + h})) {
      WorldQuad q;
      q.corners_m = {Eigen::Vector3d(x - w / 2, y, z0), Eigen::Vector3d(x + w / 2, y, z0),
                     Eigen::Vector3d(x + w / 2, y, z0 + h), Eigen::Vector3d(x - w / 2, y, z0 + h)};
      q.texture = Pick(rng, p.posters);
      q.tile_m = 0.6;
      q.shade = FaceShade({0, 1, 0});
      scene->quads.push_back(q);
    }
  }
  if (Chance(rng, 0.3)) {
    const bool on_a = Chance(rng, 0.5);
    const double x = pose.x_m + Uniform(rng, -3, 3), w = Uniform(rng, 0.5, 1.2), dpt = Uniform(rng, 0.35, 0.6);
    const double h = Uniform(rng, 0.7, 1.9);
    const double y0 = on_a ? 0.0 : corridor_w - dpt;
    if (!hides_door({x - w / 2, y0, 0}, {x + w / 2, y0 + dpt, h}) &&
        std::abs(pose.y_m - (y0 + 0.5 * dpt)) > 0.5 * dpt + 0.3) {
      WorldQuad surface;
      surface.texture = Chance(rng, 0.5) ? Pick(rng, p.doors) : Pick(rng, p.frames);
      surface.tile_m = 0.5;
      const std::size_t first = scene->quads.size();
      AddBoxFaces({x, y0 + 0.5 * dpt, 0.5 * h}, {w, dpt, h}, 0.0, surface, &scene->quads);
      for (std::size_t k = first; k < scene->quads.size(); ++k) {
        const auto& cq = scene->quads[k].corners_m;
        scene->quads[k].shade = FaceShade((cq[1] - cq[0]).cross(cq[3] - cq[0]));
      }
    }
  }
  // Polished floors mirror the walls (Sec. 5.3.5's distracting lines near the bottom).
  scene->reflectivity = Chance(rng, o.p_reflective_floor) ? static_cast<float>(Uniform(rng, 0.18, 0.4)) : 0.0f;
  // Global light level.
  const float light = static_cast<float>(Uniform(rng, 0.72, 1.0));
  for (WorldQuad& q : scene->quads) q.shade *= light;
  return true;
}

}  // namespace

bool DoorDbOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (n < 1 || n > 1000000) return fail("--n must be 1..1000000");
  if (width_px < 64 || height_px < 48 || width_px > 4096 || height_px > 4096) {
    return fail("--width must be 64..4096 and --height 48..4096");
  }
  if (!(hfov_deg >= 20 && hfov_deg <= 120)) return fail("field of view must be 20..120 degrees");
  if (!(camera_height_m >= 0.1 && camera_height_m <= 1.5)) return fail("camera height must be 0.1..1.5 m");
  for (double q : {p_no_door, p_two_doors, p_ajar, p_open, p_reflective_floor}) {
    if (!(q >= 0 && q <= 1)) return fail("probabilities must be 0..1");
  }
  if (p_no_door + p_two_doors > 1 || p_ajar + p_open > 1) return fail("probabilities add up to more than 1");
  if (!(noise_sigma >= 0 && noise_sigma <= 50)) return fail("noise sigma must be 0..50");
  if (!(second_view_step_m >= 0 && second_view_step_m <= 1)) return fail("second view step must be 0..1 m");
  if (texture_px < 64 || texture_px > 1024 || (texture_px & (texture_px - 1)) != 0) {
    return fail("texture size must be a power of two 64..1024");
  }
  return true;
}

struct DoorDbGenerator::Impl {
  DoorDbOptions options;
  PinholeCamera camera;
  CameraMount mount;
  Palette palette;
  Renderer renderer;
  TextureIds ids;
  double render_s = 0;
  int passes = 0;

  explicit Impl(const DoorDbOptions& o)
      : options(o),
        camera(PinholeCamera::FromHorizontalFov(o.width_px, o.height_px, o.hfov_deg)),
        palette(MakePalette(o.seed, o.texture_px)),
        renderer(o.width_px, o.height_px) {
    // Sec. 5.1: the image plane perpendicular to the floor (no pitch, no roll).
    mount.z_m = o.camera_height_m;
    for (const auto& [name, spec] : palette.specs) {
      ids[name] = renderer.AddTexture(MakeTexture(spec.kind, spec.size_px, spec.seed, spec.tint_bgr));
    }
    renderer.set_background(cv::Scalar(190, 190, 190));
  }

  cv::Mat Draw(const std::vector<TexturedQuad>& quads, const Eigen::Isometry3d& world_from_camera) {
    // Every image is a new scene: drawn as the renderer's dynamic quads (the static scene
    // stays empty), which skips compiling a display list that would be used once.
    renderer.SetDynamicQuads(quads);
    const auto t0 = std::chrono::steady_clock::now();
    cv::Mat image = renderer.Render(world_from_camera, camera);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++passes;
    return image;
  }
};

DoorDbGenerator::DoorDbGenerator(const DoorDbOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument(error);
  impl_ = std::make_unique<Impl>(options);
}

DoorDbGenerator::~DoorDbGenerator() = default;

const PinholeCamera& DoorDbGenerator::camera() const { return impl_->camera; }
double DoorDbGenerator::render_seconds() const { return impl_->render_s; }
int DoorDbGenerator::render_passes() const { return impl_->passes; }

DoorDbSample DoorDbGenerator::Generate(int index) {
  Impl& m = *impl_;
  const DoorDbOptions& o = m.options;
  std::mt19937 rng(o.seed * 2654435761u + static_cast<std::uint32_t>(index) * 40503u + 17u);
  const double kind = Uniform(rng, 0, 1);
  int target_doors = kind < o.p_no_door ? 0 : (kind < o.p_no_door + o.p_two_doors ? 2 : 1);
  Scene scene;
  bool ok = false;
  for (int attempt = 0; attempt < kMaxTries && !ok; ++attempt) {
    // Two doors that cannot be framed together within a while become one.
    if (attempt == kMaxTries / 2 && target_doors == 2) target_doors = 1;
    ok = SampleScene(rng, m.palette, o, m.camera, m.mount, target_doors, &scene);
  }
  if (!ok) throw std::logic_error(fmt::format("door db: no camera pose framed image {}", index));

  DoorDbSample s;
  s.world_from_camera = WorldFromCamera(scene.camera_pose, m.mount);
  s.world_from_floor = Eigen::Isometry3d::Identity();
  s.world_from_floor.linear() = Eigen::AngleAxisd(scene.camera_pose.theta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.world_from_floor.translation() = Eigen::Vector3d(scene.camera_pose.x_m, scene.camera_pose.y_m, 0);
  s.image_from_floor = ImageFromFloorHomography(s.world_from_camera, s.world_from_floor, m.camera);

  // A polished floor is the renderer's (Renderer::set_floor_reflectivity): the floor
  // quads mirror the rest of the scene.
  std::vector<TexturedQuad> quads;
  quads.reserve(scene.quads.size());
  for (const WorldQuad& q : scene.quads) {
    TexturedQuad t = ToTexturedQuad(q, m.ids);
    t.reflective = scene.reflectivity > 0 && IsFloorQuad(q);
    quads.push_back(t);
  }
  m.renderer.set_floor_reflectivity(scene.reflectivity);
  cv::Mat image = m.Draw(quads, s.world_from_camera);
  s.reflective_floor = scene.reflectivity > 0;
  SensorOptions sensor;
  sensor.noise_sigma = o.noise_sigma;
  SensorModel model(sensor, o.seed ^ (0x51ed27u + static_cast<std::uint32_t>(index)));
  s.image = model.Apply(image, 0.0);
  if (o.second_view_step_m > 0) {
    s.world_from_second_camera = s.world_from_camera * Eigen::Translation3d(o.second_view_step_m, 0, 0);
    SensorModel second(sensor, o.seed ^ (0x2b0e11u + static_cast<std::uint32_t>(index)));
    s.second_view = second.Apply(m.Draw(quads, s.world_from_second_camera), 0.0);
  }

  // Labels, left to right.
  std::vector<std::size_t> order;
  std::vector<DoorImageLabel> labels;
  for (std::size_t i = 0; i < scene.doors.size(); ++i) {
    const auto l = LabelDoor(scene.doors[i], s.world_from_camera, m.camera);
    if (l && l->fully_visible) {
      order.push_back(i);
      labels.push_back(*l);
    }
  }
  std::vector<std::size_t> by_x(order.size());
  for (std::size_t k = 0; k < by_x.size(); ++k) by_x[k] = k;
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t a, std::size_t b) { return labels[a].x_l < labels[b].x_l; });
  const Eigen::Isometry3d floor_from_world = s.world_from_floor.inverse();
  for (std::size_t k : by_x) {
    const BuiltDoor& d = scene.doors[order[k]];
    s.doors.push_back(labels[k]);
    s.doors_3d.push_back(d);
    const Eigen::Vector3d lb = floor_from_world * d.corners_m[1], rb = floor_from_world * d.corners_m[3];
    s.bottoms_floor_m.push_back({lb.head<2>(), rb.head<2>()});
  }
  return s;
}

std::string DoorLabelsText(const DoorDbSample& s) {
  std::string out =
      "# x_l x_r y_lt y_lb y_rt y_rb box_x0 box_y0 box_x1 box_y1 lintel_visible state open_angle_deg "
      "width_m height_m lb_x_m lb_y_m rb_x_m rb_y_m\n";
  for (std::size_t k = 0; k < s.doors.size(); ++k) {
    const DoorImageLabel& l = s.doors[k];
    const auto& f = s.bottoms_floor_m[k];
    out += fmt::format("{:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {:.3f} {} {} {:.1f} {:.3f} {:.3f} "
                       "{:.4f} {:.4f} {:.4f} {:.4f}\n",
                       l.x_l, l.x_r, l.y_lt, l.y_lb, l.y_rt, l.y_rb, l.box_x0, l.box_y0, l.box_x1, l.box_y1,
                       l.lintel_visible ? 1 : 0, ToString(l.state), l.open_angle_deg, s.doors_3d[k].width_m,
                       s.doors_3d[k].height_m, f[0].x(), f[0].y(), f[1].x(), f[1].y());
  }
  return out;
}

std::string FloorHomographyText(const DoorDbSample& s) {
  std::string out =
      "# image_from_floor: pixel (u, v, 1) ~ H (x_m, y_m, 1); floor frame: origin below the camera, x along "
      "the optical axis, y left\n";
  // Rounding residue of the rotation (1e-14 for an exact 0) is written as 0.
  const double scale = s.image_from_floor.cwiseAbs().maxCoeff();
  auto clean = [&](double v) { return std::abs(v) < 1e-12 * scale ? 0.0 : v; };
  for (int r = 0; r < 3; ++r) {
    out += fmt::format("{:.9g} {:.9g} {:.9g}\n", clean(s.image_from_floor(r, 0)), clean(s.image_from_floor(r, 1)),
                       clean(s.image_from_floor(r, 2)));
  }
  return out;
}

std::string YoloLabelsText(const DoorDbSample& s, int width_px, int height_px) {
  std::string out;
  for (const DoorImageLabel& l : s.doors) {
    const double cx = 0.5 * (l.box_x0 + l.box_x1) / width_px, cy = 0.5 * (l.box_y0 + l.box_y1) / height_px;
    const double w = (l.box_x1 - l.box_x0) / width_px, h = (l.box_y1 - l.box_y0) / height_px;
    out += fmt::format("0 {:.6f} {:.6f} {:.6f} {:.6f}\n", cx, cy, w, h);
  }
  return out;
}

DoorDbResult WriteDoorDb(const DoorDbOptions& options, const std::filesystem::path& out_dir) {
  namespace fs = std::filesystem;
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument(error);
  const auto start = std::chrono::steady_clock::now();
  const char* kFolders[] = {"images", "labels", "doors", "floor"};
  std::error_code ec;
  const bool exists = fs::exists(out_dir / "db.json") || fs::exists(out_dir / "images");
  if (exists && !options.overwrite) {
    throw InputError(out_dir, "holds a door database already (db.json or images/); --overwrite replaces it");
  }
  // db.json goes first and comes back last: a folder without it is an unfinished database.
  fs::remove(out_dir / "db.json", ec);
  for (const char* f : kFolders) {
    fs::remove_all(out_dir / f, ec);
    fs::create_directories(out_dir / f, ec);
    if (ec) throw InputError(out_dir / f, "cannot create the folder: " + ec.message());
  }

  DoorDbGenerator generator(options);
  Progress progress("sim doors-db", static_cast<std::size_t>(options.n), options.progress);
  DoorDbResult r;
  for (int i = 0; i < options.n; ++i) {
    const DoorDbSample s = generator.Generate(i);
    const std::string stem = fmt::format("{:06d}", i);
    std::vector<uchar> png;
    if (!cv::imencode(".png", s.image, png)) throw InputError(out_dir / "images" / (stem + ".png"), "cannot encode");
    WriteFileAtomic(out_dir / "images" / (stem + ".png"),
                    std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    WriteFileAtomic(out_dir / "labels" / (stem + ".txt"), YoloLabelsText(s, options.width_px, options.height_px));
    WriteFileAtomic(out_dir / "doors" / (stem + ".txt"), DoorLabelsText(s));
    WriteFileAtomic(out_dir / "floor" / (stem + ".txt"), FloorHomographyText(s));
    ++r.images;
    r.doors += static_cast<int>(s.doors.size());
    for (const DoorImageLabel& l : s.doors) {
      r.closed += l.state == DoorState::kClosed;
      r.ajar += l.state == DoorState::kAjar;
      r.open += l.state == DoorState::kOpen;
      r.lintel_visible += l.lintel_visible;
    }
    r.images_without_doors += s.doors.empty();
    r.images_with_two_doors += s.doors.size() == 2;
    r.reflective_floors += s.reflective_floor;
    progress.Tick();
  }
  const PinholeCamera& cam = generator.camera();
  nlohmann::json db = {{"format", "otsv-door-db"},
                       {"version", 1},
                       {"seed", options.seed},
                       {"images", r.images},
                       {"doors", r.doors},
                       {"width_px", cam.width_px},
                       {"height_px", cam.height_px},
                       {"fx_px", cam.fx_px},
                       {"fy_px", cam.fy_px},
                       {"cx_px", cam.cx_px},
                       {"cy_px", cam.cy_px},
                       {"hfov_deg", options.hfov_deg},
                       {"camera_height_m", options.camera_height_m},
                       {"texture_px", options.texture_px},
                       {"pixel_convention", "labels in doors/ and floor/: pixel centres at integers; "
                                            "labels/ (YOLO): pixel corners, normalised"}};
  WriteFileAtomic(out_dir / "db.json", db.dump(2) + "\n");
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.render_fps = generator.render_seconds() > 0 ? r.images / generator.render_seconds() : 0;
  r.images_per_s = r.wall_s > 0 ? r.images / r.wall_s : 0;
  return r;
}

}  // namespace otsv::sim
