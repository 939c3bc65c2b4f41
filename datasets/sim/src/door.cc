#include "otsv/sim/door.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "otsv/base/error.h"
#include "otsv/sim/robot.h"

namespace otsv::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Clearance between the leaf and the jambs and head (the crack round a closed door).
constexpr double kClearanceM = 0.004;
// Offset of a part laid on a face (kick plate on the leaf), against z-fighting; the depth
// buffer resolves about 0.1 mm at 10 m with the renderer's 5 cm near plane.
constexpr double kLayerM = 0.002;

// Points and boxes in a wall's frame: u along the wall from its start, n along the front
// normal (out of the wall, towards the viewer), z up.
class WallFrame {
 public:
  explicit WallFrame(const WallSpec& wall)
      : origin_(wall.start_m.x(), wall.start_m.y(), 0.0) {
    const Eigen::Vector2d d = (wall.end_m - wall.start_m).normalized();
    along_ = Eigen::Vector3d(d.x(), d.y(), 0.0);
    // Turned 90 degrees clockwise seen from above: with `end` to the viewer's right.
    normal_ = Eigen::Vector3d(d.y(), -d.x(), 0.0);
    yaw_rad_ = std::atan2(d.y(), d.x());
  }
  Eigen::Vector3d P(double u, double n, double z) const {
    return origin_ + u * along_ + n * normal_ + Eigen::Vector3d(0, 0, z);
  }
  // A direction (du, dn) of the wall frame, in the world.
  Eigen::Vector3d Dir(double du, double dn) const { return du * along_ + dn * normal_; }
  const Eigen::Vector3d& along() const { return along_; }
  const Eigen::Vector3d& normal() const { return normal_; }
  double yaw_rad() const { return yaw_rad_; }

 private:
  Eigen::Vector3d origin_, along_, normal_;
  double yaw_rad_ = 0.0;
};

Eigen::Vector3d QuadNormal(const std::array<Eigen::Vector3d, 4>& c) {
  return (c[1] - c[0]).cross(c[3] - c[0]).normalized();
}

void AddFace(const std::array<Eigen::Vector3d, 4>& corners, const std::string& texture, double tile_m,
             float shade, std::vector<WorldQuad>* quads) {
  WorldQuad q;
  q.corners_m = corners;
  q.texture = texture;
  q.tile_m = tile_m;
  q.shade = shade * FaceShade(QuadNormal(corners));
  quads->push_back(q);
}

// A vertical rectangle of the wall frame in the plane n = const, from u0 to u1 and z0 to z1
// (bottom edge first, so textures stand upright as in scenario_util.h's Wall).
void AddWallFace(const WallFrame& f, double u0, double u1, double n, double z0, double z1,
                 const std::string& texture, double tile_m, float shade, std::vector<WorldQuad>* quads) {
  AddFace({f.P(u0, n, z0), f.P(u1, n, z0), f.P(u1, n, z1), f.P(u0, n, z1)}, texture, tile_m, shade, quads);
}

// A box of any orientation, its faces shaded by their normals.
void AddShadedBox(const Eigen::Vector3d& center, const Eigen::Vector3d& size, double yaw_rad,
                  const std::string& texture, double tile_m, float shade, std::vector<WorldQuad>* quads) {
  WorldQuad surface;
  surface.texture = texture;
  surface.tile_m = tile_m;
  surface.shade = shade;
  const std::size_t first = quads->size();
  AddBoxFaces(center, size, yaw_rad, surface, quads);
  for (std::size_t k = first; k < quads->size(); ++k) {
    (*quads)[k].shade = shade * FaceShade(QuadNormal((*quads)[k].corners_m));
  }
}

// The leaf of a door: points at s metres from the hinge edge along the leaf, q metres from
// its back face towards its front, height z; turned about the hinge by the opening angle.
struct LeafFrame {
  Eigen::Vector3d pivot, a, b;  // a along the leaf from the hinge, b out of its front
  double yaw_rad = 0.0;         // of a
  Eigen::Vector3d P(double s, double q, double z) const { return pivot + s * a + q * b + Eigen::Vector3d(0, 0, z); }
};

LeafFrame MakeLeafFrame(const WallFrame& f, const DoorSpec& d) {
  const double theta = d.state == DoorState::kClosed ? 0.0 : d.open_angle_deg * kDegToRad;
  const double c = std::cos(theta), s = std::sin(theta);
  LeafFrame leaf;
  // The pivot is the hinge edge's back corner; the free edge swings into the room (-n).
  const double back_n = -d.recess_m - d.leaf_thickness_m;
  if (d.hinge_left) {
    leaf.pivot = f.P(d.offset_m + kClearanceM, back_n, 0.0);
    leaf.a = f.Dir(c, -s);
    leaf.b = f.Dir(s, c);
  } else {
    leaf.pivot = f.P(d.offset_m + d.width_m - kClearanceM, back_n, 0.0);
    leaf.a = f.Dir(-c, -s);
    leaf.b = f.Dir(-s, c);
  }
  leaf.yaw_rad = std::atan2(leaf.a.y(), leaf.a.x());
  return leaf;
}

// A box on the leaf, centred at leaf coordinates (s, q, z) with sizes along a, b and z.
void AddLeafBox(const LeafFrame& leaf, double s, double q, double z, double ss, double sq, double sz,
                const std::string& texture, float shade, std::vector<WorldQuad>* quads, double tile_m = 0.25) {
  AddShadedBox(leaf.P(s, q, z), Eigen::Vector3d(ss, sq, sz), leaf.yaw_rad, texture, tile_m, shade, quads);
}

void AddDoor(const WallFrame& f, const WallSpec& wall, const DoorSpec& d, std::vector<WorldQuad>* quads) {
  const double u0 = d.offset_m, u1 = d.offset_m + d.width_m, h = d.height_m, t = wall.thickness_m;
  const std::string& floor_texture = wall.floor_texture.empty() ? d.frame_texture : wall.floor_texture;

  // Casing on the wall face, proud of it by frame_depth_m: two sides to the floor and the
  // head across (Fig. 5.1's frame).
  if (d.frame_width_m > 0) {
    const double fw = d.frame_width_m, fd = d.frame_depth_m;
    const Eigen::Vector3d side_size(fw, fd, h + fw);
    AddShadedBox(f.P(u0 - 0.5 * fw, 0.5 * fd, 0.5 * (h + fw)), side_size, f.yaw_rad(), d.frame_texture,
                 0.5, d.frame_shade, quads);
    AddShadedBox(f.P(u1 + 0.5 * fw, 0.5 * fd, 0.5 * (h + fw)), side_size, f.yaw_rad(), d.frame_texture,
                 0.5, d.frame_shade, quads);
    AddShadedBox(f.P(0.5 * (u0 + u1), 0.5 * fd, h + 0.5 * fw), Eigen::Vector3d(d.width_m, fd, fw),
                 f.yaw_rad(), d.frame_texture, 0.5, d.frame_shade, quads);
  }
  // Jambs and head jamb through the wall's thickness: with the leaf recessed, the jamb on
  // the far side shows as the slim "U" of Sec. 5.3.6.
  AddFace({f.P(u0, 0, 0), f.P(u0, -t, 0), f.P(u0, -t, h), f.P(u0, 0, h)}, d.frame_texture, 0.5,
          d.frame_shade, quads);
  AddFace({f.P(u1, -t, 0), f.P(u1, 0, 0), f.P(u1, 0, h), f.P(u1, -t, h)}, d.frame_texture, 0.5,
          d.frame_shade, quads);
  AddFace({f.P(u0, 0, h), f.P(u1, 0, h), f.P(u1, -t, h), f.P(u0, -t, h)}, d.frame_texture, 0.5,
          d.frame_shade, quads);
  // Threshold: the floor inside the opening, in front of the leaf and under it.
  AddFace({f.P(u0, 0, 0), f.P(u1, 0, 0), f.P(u1, -t, 0), f.P(u0, -t, 0)}, floor_texture, wall.floor_tile_m,
          wall.shade, quads);

  // The leaf: a box hinged at its back edge, its bottom gap_m above the floor.
  const LeafFrame leaf = MakeLeafFrame(f, d);
  const double leaf_w = d.width_m - 2 * kClearanceM;
  const double leaf_h = h - d.gap_m - kClearanceM;
  const double lt = d.leaf_thickness_m;
  // The two broad faces with their texture turned a quarter (u up the leaf): wood grain
  // runs along a door's height, not across it as on floor boards.
  const std::size_t leaf_first = quads->size();
  AddLeafBox(leaf, 0.5 * leaf_w, 0.5 * lt, d.gap_m + 0.5 * leaf_h, leaf_w, lt, leaf_h, d.leaf_texture,
             d.leaf_shade, quads, 0.6);
  for (const std::size_t k : {leaf_first, leaf_first + 2}) {  // AddBoxFaces' sides 0 and 2
    auto& c = (*quads)[k].corners_m;
    c = {c[1], c[2], c[3], c[0]};
  }
  // Kick plate on the front face (Sec. 5.3.4), a thin plate across the leaf's bottom.
  if (d.kick_plate_height_m > 0) {
    const double kh = d.kick_plate_height_m;
    AddLeafBox(leaf, 0.5 * leaf_w, lt + 0.5 * kLayerM, d.gap_m + 0.5 * kh, leaf_w - 0.04, kLayerM, kh,
               d.metal_texture, 1.0f, quads);
  }
  // Knob on both faces, with a round plate (a square rose here), 7 cm from the free edge.
  if (d.knob) {
    const double s = leaf_w - 0.07, z = 0.95;
    for (const double side : {1.0, -1.0}) {
      const double face_q = side > 0 ? lt : 0.0;
      AddLeafBox(leaf, s, face_q + side * 0.004, z, 0.06, 0.008, 0.06, d.metal_texture, 0.9f, quads);
      AddLeafBox(leaf, s, face_q + side * 0.033, z, 0.045, 0.05, 0.045, d.metal_texture, 1.0f, quads);
    }
  }
  // Hinge knuckles on the hinge edge, standing a little proud of the front face.
  for (int k = 0; k < d.hinges; ++k) {
    const double z = k == 0 ? 0.25 : (d.hinges == 1 ? h - 0.3 : 0.25 + (h - 0.55) * k / (d.hinges - 1));
    AddLeafBox(leaf, 0.0, lt + 0.002, z, 0.014, 0.014, 0.10, d.metal_texture, 0.8f, quads);
  }

  const double back_n = -d.recess_m - lt;
  if (d.state == DoorState::kClosed) {
    // Behind a closed leaf: the dark crack round it, and the light under it (Sec. 5.3.7):
    // a strip brighter than the floor when the room's light is on, darker when it is off.
    AddWallFace(f, u0, u1, back_n - 2 * kLayerM, 0.0, h, d.gap_dark_texture, 0.5, 1.0f, quads);
    if (d.light_inside && d.gap_m > 0) {
      WorldQuad q;
      q.corners_m = {f.P(u0, back_n - kLayerM, 0), f.P(u1, back_n - kLayerM, 0),
                     f.P(u1, back_n - kLayerM, d.gap_m + kLayerM), f.P(u0, back_n - kLayerM, d.gap_m + kLayerM)};
      q.texture = d.gap_light_texture;
      q.tile_m = 0.5;
      q.shade = 1.0f;  // the room's light, not the corridor's
      quads->push_back(q);
    }
    return;
  }
  // An open or ajar door shows the room: floor, ceiling, back and side walls, a desk.
  const float room = d.light_inside ? 1.0f : d.room_dark_shade;
  const double uc = 0.5 * (u0 + u1), ra = uc - 0.5 * d.room_width_m, rb = uc + 0.5 * d.room_width_m;
  const double n0 = -t, n1 = -t - d.room_depth_m, rh = d.room_height_m;
  AddFace({f.P(ra, n0, 0), f.P(rb, n0, 0), f.P(rb, n1, 0), f.P(ra, n1, 0)}, d.room_floor_texture, 1.0, room, quads);
  AddFace({f.P(ra, n0, rh), f.P(rb, n0, rh), f.P(rb, n1, rh), f.P(ra, n1, rh)}, d.room_wall_texture, 2.0,
          room, quads);
  AddWallFace(f, ra, rb, n1, 0.0, rh, d.room_wall_texture, 1.5, room, quads);
  AddFace({f.P(ra, n1, 0), f.P(ra, n0, 0), f.P(ra, n0, rh), f.P(ra, n1, rh)}, d.room_wall_texture, 1.5, room, quads);
  AddFace({f.P(rb, n0, 0), f.P(rb, n1, 0), f.P(rb, n1, rh), f.P(rb, n0, rh)}, d.room_wall_texture, 1.5, room, quads);
  const double desk_u = d.hinge_left ? rb - 0.7 : ra + 0.7;
  AddShadedBox(f.P(desk_u, n1 + 0.35, 0.375), Eigen::Vector3d(1.2, 0.6, 0.75), f.yaw_rad(), d.frame_texture,
               0.5, room, quads);
}

}  // namespace

std::string_view ToString(DoorState state) {
  switch (state) {
    case DoorState::kClosed: return "closed";
    case DoorState::kAjar: return "ajar";
    case DoorState::kOpen: return "open";
  }
  return "unknown";
}

float FaceShade(const Eigen::Vector3d& normal) {
  // Ceiling lights in front, above and to one side: Lambert on |n . L| (faces are
  // two-sided), with ambient so that no face goes black. Downward faces get ambient only.
  static const Eigen::Vector3d kLight = Eigen::Vector3d(0.3, 0.55, 0.78).normalized();
  const Eigen::Vector3d n = normal.normalized();
  if (n.z() < -0.5) return 0.6f;
  return static_cast<float>(0.62 + 0.38 * std::abs(n.dot(kLight)));
}

std::string DoorSpec::Check(double wall_thickness_m) const {
  auto finite = [](double x) { return std::isfinite(x); };
  for (double x : {offset_m, width_m, height_m, frame_width_m, frame_depth_m, recess_m, leaf_thickness_m, gap_m,
                   kick_plate_height_m, open_angle_deg, room_depth_m, room_width_m, room_height_m}) {
    if (!finite(x)) return "a value is not a finite number";
  }
  // Sec. 5.2: 0.96 +- 0.08 m; allow anything a building might have.
  if (width_m < 0.5 || width_m > 2.5) return fmt::format("width_m: {} outside 0.5..2.5", width_m);
  if (height_m < 1.5 || height_m > 3.0) return fmt::format("height_m: {} outside 1.5..3.0", height_m);
  if (frame_width_m < 0 || frame_width_m > 0.3) return "frame_width_m: must be 0..0.3";
  if (frame_width_m > 0 && (frame_depth_m < 0.002 || frame_depth_m > 0.1)) {
    return "frame_depth_m: must be 0.002..0.1 with a casing";
  }
  if (leaf_thickness_m < 0.01 || leaf_thickness_m > 0.1) return "leaf_thickness_m: must be 0.01..0.1";
  if (recess_m < 0) return "recess_m: must be >= 0";
  if (recess_m + leaf_thickness_m + 3 * kLayerM > wall_thickness_m) {
    return fmt::format("recess_m: {} plus the leaf ({} m) does not fit in the wall ({} m thick)", recess_m,
                       leaf_thickness_m, wall_thickness_m);
  }
  if (gap_m < 0 || gap_m > 0.05) return "gap_m: must be 0..0.05";
  if (kick_plate_height_m < 0 || kick_plate_height_m > 0.5 * height_m) {
    return "kick_plate_height_m: must be 0..half the height";
  }
  if (hinges < 0 || hinges > 4) return "hinges: must be 0..4";
  if (state == DoorState::kAjar && !(open_angle_deg >= 1 && open_angle_deg <= 60)) {
    return "open_angle_deg: an ajar door opens 1..60 degrees";
  }
  if (state == DoorState::kOpen && !(open_angle_deg >= 60 && open_angle_deg <= 110)) {
    return "open_angle_deg: an open door opens 60..110 degrees";
  }
  if (state != DoorState::kClosed) {
    if (room_depth_m < width_m + 0.1) return "room_depth_m: the leaf must fit (width + 0.1 m)";
    if (room_width_m < width_m + 0.1) return "room_width_m: must be >= width + 0.1 m";
    if (room_height_m < height_m) return "room_height_m: must be >= the door's height";
  }
  for (const std::string* name : {&leaf_texture, &frame_texture, &metal_texture, &gap_light_texture,
                                  &gap_dark_texture, &room_wall_texture, &room_floor_texture}) {
    if (name->empty()) return "a texture name is empty";
  }
  return "";
}

std::vector<BuiltDoor> AddWallWithDoors(const WallSpec& wall, const std::vector<DoorSpec>& doors,
                                        std::vector<WorldQuad>* quads, const std::string& source) {
  const double length = (wall.end_m - wall.start_m).norm();
  if (!(length > 1e-3) || !std::isfinite(length)) throw InputError(source, "wall: start and end coincide");
  if (!(wall.height_m > 0.1) || !(wall.thickness_m > 0.02)) {
    throw InputError(source, "wall: height must be > 0.1 m and thickness > 0.02 m");
  }
  // Openings in order along the wall, each checked against the wall and its neighbours.
  std::vector<std::size_t> order(doors.size());
  for (std::size_t i = 0; i < doors.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return doors[a].offset_m < doors[b].offset_m; });
  for (std::size_t i = 0; i < doors.size(); ++i) {
    const DoorSpec& d = doors[i];
    const std::string key = fmt::format("doors[{}]", i);
    const std::string why = d.Check(wall.thickness_m);
    if (!why.empty()) throw InputError(source, key + "." + why);
    if (d.offset_m - d.frame_width_m < 0 || d.offset_m + d.width_m + d.frame_width_m > length) {
      throw InputError(source, fmt::format("{}.offset_m: the door and its frame ({} .. {} m) reach past the "
                                           "wall (0 .. {} m)", key, d.offset_m - d.frame_width_m,
                                           d.offset_m + d.width_m + d.frame_width_m, length));
    }
    if (d.height_m + d.frame_width_m > wall.height_m) {
      throw InputError(source, key + ".height_m: the door and its frame are higher than the wall");
    }
  }
  for (std::size_t k = 1; k < order.size(); ++k) {
    const DoorSpec& a = doors[order[k - 1]];
    const DoorSpec& b = doors[order[k]];
    if (a.offset_m + a.width_m + a.frame_width_m + 0.01 > b.offset_m - b.frame_width_m) {
      throw InputError(source, fmt::format("doors[{}].offset_m: overlaps doors[{}]", order[k], order[k - 1]));
    }
  }

  const WallFrame f(wall);
  // The wall face in pieces: full-height columns between the openings, a lintel piece
  // above each; no piece covers an opening.
  double u = 0.0;
  for (std::size_t i : order) {
    const DoorSpec& d = doors[i];
    if (d.offset_m > u) AddWallFace(f, u, d.offset_m, 0.0, 0.0, wall.height_m, wall.texture, wall.tile_m, wall.shade, quads);
    AddWallFace(f, d.offset_m, d.offset_m + d.width_m, 0.0, d.height_m, wall.height_m, wall.texture, wall.tile_m,
                wall.shade, quads);
    u = d.offset_m + d.width_m;
  }
  if (length > u) AddWallFace(f, u, length, 0.0, 0.0, wall.height_m, wall.texture, wall.tile_m, wall.shade, quads);

  std::vector<BuiltDoor> built;
  for (const DoorSpec& d : doors) {
    AddDoor(f, wall, d, quads);
    BuiltDoor b;
    const double u0 = d.offset_m, u1 = d.offset_m + d.width_m;
    b.corners_m = {f.P(u0, 0, d.height_m), f.P(u0, 0, 0), f.P(u1, 0, d.height_m), f.P(u1, 0, 0)};
    b.front_normal = f.normal();
    b.state = d.state;
    b.open_angle_deg = d.state == DoorState::kClosed ? 0.0 : d.open_angle_deg;
    b.width_m = d.width_m;
    b.height_m = d.height_m;
    b.frame_width_m = d.frame_width_m;
    b.frame_depth_m = d.frame_width_m > 0 ? d.frame_depth_m : 0.0;
    b.recess_m = d.recess_m;
    built.push_back(b);
  }
  return built;
}

void AddDoorTextures(std::uint32_t seed, World* world) {
  auto add = [&](const char* name, TextureKind kind, cv::Scalar tint, std::uint32_t k) {
    if (!world->textures.count(name)) world->textures[name] = TextureSpec{kind, 256, seed * 31u + k, tint};
  };
  add("door", TextureKind::kWood, {40, 80, 125}, 1);
  add("door_frame", TextureKind::kPlaster, {215, 220, 225}, 2);
  add("door_metal", TextureKind::kConcrete, {175, 178, 180}, 3);
  add("door_gap_light", TextureKind::kPlaster, {225, 240, 250}, 4);
  add("door_gap_dark", TextureKind::kPlaster, {18, 18, 20}, 5);
  add("door_room_wall", TextureKind::kPlaster, {175, 200, 210}, 6);
  add("door_room_floor", TextureKind::kWood, {-1, -1, -1}, 7);
}

std::optional<DoorImageLabel> LabelDoor(const BuiltDoor& door, const Eigen::Isometry3d& world_from_camera,
                                        const PinholeCamera& camera) {
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  DoorImageLabel l;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto p = camera.Project(camera_from_world * door.corners_m[k]);
    if (!p) return std::nullopt;
    l.corners_px[k] = *p;
  }
  const auto& c = l.corners_px;  // lt, lb, rt, rb
  l.x_l = 0.5 * (c[0].x() + c[1].x());
  l.x_r = 0.5 * (c[2].x() + c[3].x());
  l.y_lt = c[0].y();
  l.y_lb = c[1].y();
  l.y_rt = c[2].y();
  l.y_rb = c[3].y();
  double x0 = c[0].x(), x1 = x0, y0 = c[0].y(), y1 = y0;
  for (const auto& p : c) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  // Pixel centres -> pixel corners: + 0.5; clipped to the image [0, W] x [0, H].
  const double w = camera.width_px, h = camera.height_px;
  l.box_x0 = std::clamp(x0 + 0.5, 0.0, w);
  l.box_x1 = std::clamp(x1 + 0.5, 0.0, w);
  l.box_y0 = std::clamp(y0 + 0.5, 0.0, h);
  l.box_y1 = std::clamp(y1 + 0.5, 0.0, h);
  auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() >= -0.5 && p.x() <= w - 0.5 && p.y() >= -0.5 && p.y() <= h - 0.5;
  };
  l.lintel_visible = inside(c[0]) && inside(c[2]);
  l.fully_visible = inside(c[1]) && inside(c[3]) && x0 >= -0.5 && x1 <= w - 0.5;
  l.state = door.state;
  l.open_angle_deg = door.open_angle_deg;
  return l;
}

PinholeCamera PinholeFromCameraInfo(const io::CameraInfo& c) {
  if (c.model != io::CameraModel::kPinhole || !c.distortion.empty()) {
    throw InputError(fmt::format("camera '{}': not an undistorted pinhole camera", c.name));
  }
  PinholeCamera pinhole;
  pinhole.width_px = c.width_px;
  pinhole.height_px = c.height_px;
  pinhole.fx_px = c.fx_px;
  pinhole.fy_px = c.fy_px;
  pinhole.cx_px = c.cx_px;
  pinhole.cy_px = c.cy_px;
  return pinhole;
}

Eigen::Matrix3d ImageFromRobotFloor(const io::CameraInfo& c) {
  return ImageFromFloorHomography(WorldFromCamera(Pose2{}, c.mount), Eigen::Isometry3d::Identity(),
                                  PinholeFromCameraInfo(c));
}

Eigen::Matrix3d ImageFromFloorHomography(const Eigen::Isometry3d& world_from_camera,
                                         const Eigen::Isometry3d& world_from_floor, const PinholeCamera& camera) {
  // A floor point (x, y, 0) is at camera R (x, y, 0) + t = [r1 r2 t] (x, y, 1): H = K [r1 r2 t].
  const Eigen::Isometry3d camera_from_floor = world_from_camera.inverse() * world_from_floor;
  Eigen::Matrix3d k;
  k << camera.fx_px, 0, camera.cx_px, 0, camera.fy_px, camera.cy_px, 0, 0, 1;
  Eigen::Matrix3d rt;
  rt.col(0) = camera_from_floor.linear().col(0);
  rt.col(1) = camera_from_floor.linear().col(1);
  rt.col(2) = camera_from_floor.translation();
  Eigen::Matrix3d h = k * rt;
  if (std::abs(h(2, 2)) > 1e-12) h /= h(2, 2);
  return h;
}

}  // namespace otsv::sim
