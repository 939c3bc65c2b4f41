// The world file (JSON) and the scenario file that wraps it: parsing with every key
// checked. The format is documented in otsv/sim/world.h; the builders it calls (walls with
// doors, ground models, people, vans) are the ones the built-in scenarios use, so a world
// file can say everything a scenario builder can.

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <climits>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "otsv/base/error.h"
#include "otsv/sim/door.h"
#include "otsv/sim/ground.h"
#include "otsv/sim/person.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/world.h"

namespace otsv::sim {
namespace {

using Json = nlohmann::json;
constexpr double kDegToRad = std::numbers::pi / 180.0;

// Parsing context: the source and the JSON path of the value at hand, for error messages.
class Parser {
 public:
  explicit Parser(std::filesystem::path source) : source_(std::move(source)) {}

  const std::filesystem::path& source() const { return source_; }

  [[noreturn]] void Fail(const std::string& path, const std::string& why) const {
    throw InputError(source_, path + ": " + why);
  }

  void CheckKeys(const Json& obj, const std::string& path,
                 const std::set<std::string>& required,
                 const std::set<std::string>& optional) const {
    if (!obj.is_object()) Fail(path, "an object expected");
    for (const auto& [key, value] : obj.items()) {
      if (!required.count(key) && !optional.count(key)) {
        Fail(Join(path, key), "unknown key");
      }
    }
    for (const std::string& key : required) {
      if (!obj.contains(key)) Fail(Join(path, key), "missing");
    }
  }

  double Number(const Json& v, const std::string& path) const {
    if (!v.is_number()) Fail(path, "a number expected");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(path, "not a finite number");
    return x;
  }

  double Positive(const Json& v, const std::string& path) const {
    const double x = Number(v, path);
    if (!(x > 0)) Fail(path, "must be > 0");
    return x;
  }

  std::uint32_t Unsigned(const Json& v, const std::string& path) const {
    if (!v.is_number_unsigned() || v.get<std::uint64_t>() > 0xffffffffu) {
      Fail(path, "a non-negative integer expected");
    }
    return v.get<std::uint32_t>();
  }

  std::string String(const Json& v, const std::string& path) const {
    if (!v.is_string()) Fail(path, "a string expected");
    return v.get<std::string>();
  }

  bool Bool(const Json& v, const std::string& path) const {
    if (!v.is_boolean()) Fail(path, "true or false expected");
    return v.get<bool>();
  }

  Eigen::Vector2d Vec2(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 2) Fail(path, "[x, y] expected");
    return {Number(v[0], path + "[0]"), Number(v[1], path + "[1]")};
  }

  Eigen::Vector3d Vec3(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3) Fail(path, "[x, y, z] expected");
    return {Number(v[0], path + "[0]"), Number(v[1], path + "[1]"), Number(v[2], path + "[2]")};
  }

  cv::Scalar Bgr(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3) Fail(path, "[b, g, r] expected");
    cv::Scalar out;
    for (int k = 0; k < 3; ++k) {
      const double c = Number(v[static_cast<std::size_t>(k)], fmt::format("{}[{}]", path, k));
      if (c < 0 || c > 255) Fail(path, "colour values must be 0..255");
      out[k] = c;
    }
    return out;
  }

  // An array at root[key] (absent: empty), each element checked by the caller.
  const Json& Array(const Json& root, const std::string& key) const {
    static const Json kEmpty = Json::array();
    if (!root.contains(key)) return kEmpty;
    if (!root[key].is_array()) Fail(key, "an array expected");
    return root[key];
  }

  // Optional fields: leave *out as it is when obj has no `key`.
  void Opt(const Json& obj, const std::string& path, const char* key, double* out) const {
    if (obj.contains(key)) *out = Number(obj[key], Join(path, key));
  }
  void Opt(const Json& obj, const std::string& path, const char* key, float* out) const {
    if (obj.contains(key)) *out = static_cast<float>(Number(obj[key], Join(path, key)));
  }
  void Opt(const Json& obj, const std::string& path, const char* key, bool* out) const {
    if (obj.contains(key)) *out = Bool(obj[key], Join(path, key));
  }
  void Opt(const Json& obj, const std::string& path, const char* key, int* out) const {
    if (!obj.contains(key)) return;
    const Json& v = obj[key];
    if (!v.is_number_integer()) Fail(Join(path, key), "an integer expected");
    if ((v.is_number_unsigned() && v.get<std::uint64_t>() > INT_MAX) || v.get<std::int64_t>() < INT_MIN ||
        v.get<std::int64_t>() > INT_MAX) {
      Fail(Join(path, key), "integer out of range");
    }
    *out = static_cast<int>(v.get<std::int64_t>());
  }
  void Opt(const Json& obj, const std::string& path, const char* key, std::string* out) const {
    if (obj.contains(key)) *out = String(obj[key], Join(path, key));
  }
  // Degrees in the file, radians in *out.
  void OptDeg(const Json& obj, const std::string& path, const char* key, double* out_rad) const {
    if (obj.contains(key)) *out_rad = Number(obj[key], Join(path, key)) * kDegToRad;
  }

  // Options with a Check(std::string*) method: their error, at `path`.
  template <typename Options>
  void Valid(const Options& options, const std::string& path) const {
    std::string error;
    if (!options.Check(&error)) Fail(path, error);
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::filesystem::path source_;
};

// Refuses repeated or collinear corners and quads that are not planar.
void CheckQuad(const Parser& p, const std::array<Eigen::Vector3d, 4>& c, const std::string& path) {
  for (int k = 0; k < 4; ++k) {
    if ((c[static_cast<std::size_t>(k)] - c[static_cast<std::size_t>((k + 1) % 4)]).norm() < 1e-6) {
      p.Fail(path, "degenerate quad: repeated corners");
    }
  }
  const Eigen::Vector3d normal = (c[1] - c[0]).cross(c[3] - c[0]);
  const double scale = std::max((c[2] - c[0]).norm(), (c[3] - c[1]).norm());
  if (normal.norm() < 1e-9 * scale * scale) p.Fail(path, "degenerate quad: collinear corners");
  const double off_plane = std::abs(normal.normalized().dot(c[2] - c[0]));
  if (off_plane > 1e-3 * scale) p.Fail(path, "quad corners are not in one plane");
}

void CheckTexture(const Parser& p, const World& world, const std::string& name, const std::string& path) {
  if (!world.textures.count(name)) p.Fail(path, "no texture named '" + name + "' in \"textures\"");
}

void ParseSurface(const Parser& p, const Json& j, const std::string& path, const World& world,
                  WorldQuad* q) {
  q->texture = p.String(j["texture"], path + ".texture");
  CheckTexture(p, world, q->texture, path + ".texture");
  if (j.contains("tile_m")) q->tile_m = p.Positive(j["tile_m"], path + ".tile_m");
  if (j.contains("shade")) {
    const double s = p.Number(j["shade"], path + ".shade");
    if (s < 0 || s > 2) p.Fail(path + ".shade", "must be 0..2");
    q->shade = static_cast<float>(s);
  }
}

void ParseTextures(const Parser& p, const Json& textures, std::uint32_t seed, World* world) {
  if (!textures.is_object()) p.Fail("textures", "an object of named textures expected");
  std::uint32_t k = 0;
  for (const auto& [name, spec] : textures.items()) {
    const std::string path = "textures." + name;
    p.CheckKeys(spec, path, {"kind"}, {"size_px", "seed", "tint_bgr"});
    TextureSpec t;
    const std::string kind_name = p.String(spec["kind"], path + ".kind");
    const auto kind = TextureKindFromString(kind_name);
    if (!kind) p.Fail(path + ".kind", "unknown texture kind '" + kind_name + "'");
    t.kind = *kind;
    if (spec.contains("size_px")) {
      const double size = p.Number(spec["size_px"], path + ".size_px");
      // Range first: casting 1e30 to int is undefined behaviour.
      const int s = size >= 64 && size <= 1024 ? static_cast<int>(size) : 0;
      if (s != size || (s & (s - 1)) != 0) {
        p.Fail(path + ".size_px", "a power of two 64..1024 expected");
      }
      t.size_px = s;
    }
    // Without its own seed, a texture varies with the scenario's seed.
    t.seed = spec.contains("seed") ? p.Unsigned(spec["seed"], path + ".seed") : seed * 7919u + ++k;
    if (spec.contains("tint_bgr")) t.tint_bgr = p.Bgr(spec["tint_bgr"], path + ".tint_bgr");
    world->textures[name] = t;
  }
}

void ParsePlanes(const Parser& p, const Json& planes, World* world) {
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const std::string path = fmt::format("planes[{}]", i);
    const Json& j = planes[i];
    p.CheckKeys(j, path, {"corners", "texture"}, {"tile_m", "shade"});
    if (!j["corners"].is_array() || j["corners"].size() != 4) p.Fail(path + ".corners", "4 corners expected");
    WorldQuad q;
    for (std::size_t k = 0; k < 4; ++k) {
      q.corners_m[k] = p.Vec3(j["corners"][k], fmt::format("{}.corners[{}]", path, k));
    }
    CheckQuad(p, q.corners_m, path + ".corners");
    ParseSurface(p, j, path, *world, &q);
    world->quads.push_back(q);
  }
}

void ParseBoxes(const Parser& p, const Json& boxes, World* world) {
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const std::string path = fmt::format("boxes[{}]", i);
    const Json& j = boxes[i];
    p.CheckKeys(j, path, {"center", "size", "texture"}, {"yaw_deg", "tile_m", "shade"});
    const Eigen::Vector3d center = p.Vec3(j["center"], path + ".center");
    const Eigen::Vector3d size = p.Vec3(j["size"], path + ".size");
    if (!(size.minCoeff() > 1e-6)) p.Fail(path + ".size", "degenerate box: sizes must be > 0");
    double yaw_rad = 0.0;
    p.OptDeg(j, path, "yaw_deg", &yaw_rad);
    WorldQuad surface;
    ParseSurface(p, j, path, *world, &surface);
    AddBoxFaces(center, size, yaw_rad, surface, &world->quads);
  }
}

// "ground": a ramp or rough terrain the robot drives on, drawn as a tessellated rectangle.
void ParseGround(const Parser& p, const Json& j, World* world) {
  const std::string path = "ground";
  p.CheckKeys(j, path, {"kind", "draw"},
              {"origin", "heading_deg", "keys", "round_m", "seed", "extent", "margin_m",
               "max_slope_deg", "min_wavelength_m", "max_wavelength_m", "components"});
  const std::string kind = p.String(j["kind"], path + ".kind");
  auto extent = [&](const Json& v, const std::string& at, double* x0, double* y0, double* x1, double* y1) {
    if (!v.is_array() || v.size() != 4) p.Fail(at, "[x0, y0, x1, y1] expected");
    *x0 = p.Number(v[0], at + "[0]");
    *y0 = p.Number(v[1], at + "[1]");
    *x1 = p.Number(v[2], at + "[2]");
    *y1 = p.Number(v[3], at + "[3]");
    if (!(*x1 > *x0 && *y1 > *y0)) p.Fail(at, "degenerate rectangle: x1 > x0 and y1 > y0 expected");
  };
  if (kind == "ramp") {
    for (const char* key : {"seed", "extent", "margin_m", "max_slope_deg", "min_wavelength_m",
                            "max_wavelength_m", "components"}) {
      if (j.contains(key)) p.Fail(Parser::Join(path, key), "not a key of a ramp");
    }
    RampOptions o;
    if (j.contains("origin")) {
      const Eigen::Vector2d origin = p.Vec2(j["origin"], path + ".origin");
      o.origin_x_m = origin.x();
      o.origin_y_m = origin.y();
    }
    p.OptDeg(j, path, "heading_deg", &o.heading_rad);
    p.Opt(j, path, "round_m", &o.round_m);
    if (j.contains("keys")) {
      const Json& keys = j["keys"];
      if (!keys.is_array() || keys.empty()) p.Fail(path + ".keys", "an array of [s_m, height_m] expected");
      o.keys.clear();
      for (std::size_t k = 0; k < keys.size(); ++k) {
        const Eigen::Vector2d key = p.Vec2(keys[k], fmt::format("{}.keys[{}]", path, k));
        o.keys.push_back({key.x(), key.y()});
      }
    }
    p.Valid(o, path);
    world->ground = std::make_shared<RampGround>(o);
  } else if (kind == "rough") {
    for (const char* key : {"origin", "heading_deg", "keys", "round_m"}) {
      if (j.contains(key)) p.Fail(Parser::Join(path, key), "not a key of rough ground");
    }
    RoughOptions o;
    if (j.contains("seed")) o.seed = p.Unsigned(j["seed"], path + ".seed");
    if (!j.contains("extent")) p.Fail(path + ".extent", "missing");
    extent(j["extent"], path + ".extent", &o.x0_m, &o.y0_m, &o.x1_m, &o.y1_m);
    p.Opt(j, path, "margin_m", &o.margin_m);
    p.Opt(j, path, "max_slope_deg", &o.max_slope_deg);
    p.Opt(j, path, "min_wavelength_m", &o.min_wavelength_m);
    p.Opt(j, path, "max_wavelength_m", &o.max_wavelength_m);
    p.Opt(j, path, "components", &o.components);
    p.Valid(o, path);
    world->ground = std::make_shared<RoughGround>(o);
  } else {
    p.Fail(path + ".kind", "unknown ground kind '" + kind + "' (ramp, rough)");
  }

  const std::string draw_path = path + ".draw";
  const Json& d = j["draw"];
  p.CheckKeys(d, draw_path, {"extent", "texture"}, {"cell_m", "tile_m", "shade"});
  GroundTessellation t;
  extent(d["extent"], draw_path + ".extent", &t.x0_m, &t.y0_m, &t.x1_m, &t.y1_m);
  t.texture = p.String(d["texture"], draw_path + ".texture");
  CheckTexture(p, *world, t.texture, draw_path + ".texture");
  p.Opt(d, draw_path, "cell_m", &t.cell_m);
  p.Opt(d, draw_path, "tile_m", &t.tile_m);
  p.Opt(d, draw_path, "shade", &t.shade);
  p.Valid(t, draw_path);
  for (WorldQuad& q : TessellateGround(*world->ground, t)) world->quads.push_back(std::move(q));
}

DoorState ParseDoorState(const Parser& p, const Json& v, const std::string& path) {
  const std::string name = p.String(v, path);
  for (DoorState s : {DoorState::kClosed, DoorState::kAjar, DoorState::kOpen}) {
    if (name == ToString(s)) return s;
  }
  p.Fail(path, "unknown door state '" + name + "' (closed, ajar, open)");
}

DoorSpec ParseDoor(const Parser& p, const Json& j, const std::string& path, const World& world) {
  p.CheckKeys(j, path, {"offset_m"},
              {"width_m", "height_m", "frame_width_m", "frame_depth_m", "recess_m",
               "leaf_thickness_m", "gap_m", "light_inside", "kick_plate_height_m", "knob", "hinges",
               "hinge_left", "state", "open_angle_deg", "leaf_texture", "frame_texture",
               "metal_texture", "leaf_shade", "frame_shade", "room_depth_m", "room_width_m",
               "room_height_m", "room_dark_shade"});
  DoorSpec d;
  p.Opt(j, path, "offset_m", &d.offset_m);
  p.Opt(j, path, "width_m", &d.width_m);
  p.Opt(j, path, "height_m", &d.height_m);
  p.Opt(j, path, "frame_width_m", &d.frame_width_m);
  p.Opt(j, path, "frame_depth_m", &d.frame_depth_m);
  p.Opt(j, path, "recess_m", &d.recess_m);
  p.Opt(j, path, "leaf_thickness_m", &d.leaf_thickness_m);
  p.Opt(j, path, "gap_m", &d.gap_m);
  p.Opt(j, path, "light_inside", &d.light_inside);
  p.Opt(j, path, "kick_plate_height_m", &d.kick_plate_height_m);
  p.Opt(j, path, "knob", &d.knob);
  p.Opt(j, path, "hinges", &d.hinges);
  p.Opt(j, path, "hinge_left", &d.hinge_left);
  if (j.contains("state")) d.state = ParseDoorState(p, j["state"], path + ".state");
  p.Opt(j, path, "open_angle_deg", &d.open_angle_deg);
  p.Opt(j, path, "leaf_texture", &d.leaf_texture);
  p.Opt(j, path, "frame_texture", &d.frame_texture);
  p.Opt(j, path, "metal_texture", &d.metal_texture);
  p.Opt(j, path, "leaf_shade", &d.leaf_shade);
  p.Opt(j, path, "frame_shade", &d.frame_shade);
  p.Opt(j, path, "room_depth_m", &d.room_depth_m);
  p.Opt(j, path, "room_width_m", &d.room_width_m);
  p.Opt(j, path, "room_height_m", &d.room_height_m);
  p.Opt(j, path, "room_dark_shade", &d.room_dark_shade);
  for (const auto& [key, name] : {std::pair{"leaf_texture", &d.leaf_texture},
                                  {"frame_texture", &d.frame_texture},
                                  {"metal_texture", &d.metal_texture}}) {
    CheckTexture(p, world, *name, Parser::Join(path, key));
  }
  return d;
}

// "walls": walls with doors in them (otsv/sim/door.h). The default door textures are added
// unless the file names its own under the same names.
void ParseWalls(const Parser& p, const Json& walls, std::uint32_t seed, World* world) {
  if (!walls.empty()) AddDoorTextures(seed, world);
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const std::string path = fmt::format("walls[{}]", i);
    const Json& j = walls[i];
    p.CheckKeys(j, path, {"start", "end", "texture"},
                {"height_m", "thickness_m", "tile_m", "shade", "floor_texture", "floor_tile_m", "doors"});
    WallSpec w;
    w.start_m = p.Vec2(j["start"], path + ".start");
    w.end_m = p.Vec2(j["end"], path + ".end");
    if ((w.end_m - w.start_m).norm() < 1e-3) p.Fail(path + ".end", "degenerate wall: start and end coincide");
    w.texture = p.String(j["texture"], path + ".texture");
    CheckTexture(p, *world, w.texture, path + ".texture");
    if (j.contains("height_m")) w.height_m = p.Positive(j["height_m"], path + ".height_m");
    if (j.contains("thickness_m")) w.thickness_m = p.Positive(j["thickness_m"], path + ".thickness_m");
    if (j.contains("tile_m")) w.tile_m = p.Positive(j["tile_m"], path + ".tile_m");
    p.Opt(j, path, "shade", &w.shade);
    if (j.contains("floor_texture")) {
      w.floor_texture = p.String(j["floor_texture"], path + ".floor_texture");
      CheckTexture(p, *world, w.floor_texture, path + ".floor_texture");
    }
    p.Opt(j, path, "floor_tile_m", &w.floor_tile_m);
    std::vector<DoorSpec> doors;
    if (j.contains("doors")) {
      if (!j["doors"].is_array()) p.Fail(path + ".doors", "an array expected");
      for (std::size_t k = 0; k < j["doors"].size(); ++k) {
        doors.push_back(ParseDoor(p, j["doors"][k], fmt::format("{}.doors[{}]", path, k), *world));
      }
    }
    // AddWallWithDoors names the door and its field after `source`.
    AddWallWithDoors(w, doors, &world->quads, p.source().string() + ": " + path);
  }
}

// "plants": trees and bushes as two crossed cut-out billboards (the texture's alpha).
void ParsePlants(const Parser& p, const Json& plants, World* world) {
  for (std::size_t i = 0; i < plants.size(); ++i) {
    const std::string path = fmt::format("plants[{}]", i);
    const Json& j = plants[i];
    p.CheckKeys(j, path, {"position", "size_m", "texture"}, {"yaw_deg", "shade"});
    const Eigen::Vector2d at = p.Vec2(j["position"], path + ".position");
    const double size = p.Positive(j["size_m"], path + ".size_m");
    WorldQuad surface;
    ParseSurface(p, j, path, *world, &surface);
    double yaw = 0.0;
    p.OptDeg(j, path, "yaw_deg", &yaw);
    const double ground = world->ground ? world->ground->HeightAt(at.x(), at.y()) : 0.0;
    AddCrossedBillboards(at, ground - 0.03 * size, size, yaw, surface, &world->quads);
  }
}

// "cars": parked saloons, 4.5 m x 1.8 m: body, cabin, wheels.
void ParseCars(const Parser& p, const Json& cars, World* world) {
  for (std::size_t i = 0; i < cars.size(); ++i) {
    const std::string path = fmt::format("cars[{}]", i);
    const Json& j = cars[i];
    p.CheckKeys(j, path, {"position", "paint"}, {"yaw_deg", "glass", "tyre"});
    const Eigen::Vector2d at = p.Vec2(j["position"], path + ".position");
    double yaw = 0.0;
    p.OptDeg(j, path, "yaw_deg", &yaw);
    const std::string paint = p.String(j["paint"], path + ".paint");
    std::string glass = "glass", tyre = "tyre";
    p.Opt(j, path, "glass", &glass);
    p.Opt(j, path, "tyre", &tyre);
    CheckTexture(p, *world, paint, path + ".paint");
    CheckTexture(p, *world, glass, path + ".glass");
    CheckTexture(p, *world, tyre, path + ".tyre");
    const double ground = world->ground ? world->ground->HeightAt(at.x(), at.y()) : 0.0;
    AddParkedCar(at, ground, yaw, paint, glass, tyre, &world->quads);
  }
}

Shirt ParseShirt(const Parser& p, const Json& v, const std::string& path) {
  const std::string name = p.String(v, path);
  const auto shirt = ShirtFromString(name);
  if (!shirt) p.Fail(path, "unknown shirt '" + name + "' (white, yellow, blue, textured, background)");
  return *shirt;
}

// "people": walkers on scripted paths (otsv/sim/person.h), each with its own textures.
void ParsePeople(const Parser& p, const Json& people, std::uint32_t seed, World* world) {
  for (std::size_t i = 0; i < people.size(); ++i) {
    const std::string path = fmt::format("people[{}]", i);
    const Json& j = people[i];
    p.CheckKeys(j, path, {"path"},
                {"shirt", "seed", "speed_mps", "start_s", "loop", "height_m", "shoulder_width_m"});
    PersonOptions o;
    const Shirt shirt = j.contains("shirt") ? ParseShirt(p, j["shirt"], path + ".shirt") : Shirt::kBlue;
    const std::uint32_t person_seed =
        j.contains("seed") ? p.Unsigned(j["seed"], path + ".seed") : seed * 104729u + static_cast<std::uint32_t>(i);
    o.textures = AddPersonTextures(world, fmt::format("person{}_", i), shirt, person_seed, world->background_bgr);
    const Json& waypoints = j["path"];
    if (!waypoints.is_array()) p.Fail(path + ".path", "an array of waypoints expected");
    for (std::size_t k = 0; k < waypoints.size(); ++k) {
      const std::string at = fmt::format("{}.path[{}]", path, k);
      PathWaypoint w;
      if (waypoints[k].is_array()) {
        const Eigen::Vector2d xy = p.Vec2(waypoints[k], at);
        w.x_m = xy.x();
        w.y_m = xy.y();
      } else {
        p.CheckKeys(waypoints[k], at, {"at"}, {"stop_s", "turn_round"});
        const Eigen::Vector2d xy = p.Vec2(waypoints[k]["at"], at + ".at");
        w.x_m = xy.x();
        w.y_m = xy.y();
        p.Opt(waypoints[k], at, "stop_s", &w.stop_s);
        p.Opt(waypoints[k], at, "turn_round", &w.turn_round);
      }
      o.path.push_back(w);
    }
    p.Opt(j, path, "speed_mps", &o.speed_mps);
    p.Opt(j, path, "start_s", &o.start_s);
    p.Opt(j, path, "loop", &o.loop);
    p.Opt(j, path, "height_m", &o.height_m);
    p.Opt(j, path, "shoulder_width_m", &o.shoulder_width_m);
    p.Valid(o, path);
    world->actors.push_back(std::make_shared<Person>(o));
  }
}

// "vans": vans driving straight from one point to another.
void ParseVans(const Parser& p, const Json& vans, std::uint32_t seed, World* world) {
  for (std::size_t i = 0; i < vans.size(); ++i) {
    const std::string path = fmt::format("vans[{}]", i);
    const Json& j = vans[i];
    p.CheckKeys(j, path, {"from", "to"}, {"speed_mps", "start_s", "length_m", "width_m", "height_m"});
    VanOptions o;
    o.from_m = p.Vec2(j["from"], path + ".from");
    o.to_m = p.Vec2(j["to"], path + ".to");
    p.Opt(j, path, "speed_mps", &o.speed_mps);
    p.Opt(j, path, "start_s", &o.start_s);
    p.Opt(j, path, "length_m", &o.length_m);
    p.Opt(j, path, "width_m", &o.width_m);
    p.Opt(j, path, "height_m", &o.height_m);
    p.Valid(o, path);
    if (i == 0) AddVanTextures(world, seed * 31u + 7u, o);
    world->actors.push_back(std::make_shared<Van>(o));
  }
}

void ParseGeodeticOrigin(const Parser& p, const Json& j, World* world) {
  const std::string path = "geodetic_origin";
  p.CheckKeys(j, path, {"lat_deg", "lon_deg"}, {"alt_m"});
  io::GeodeticOrigin o;
  o.lat_deg = p.Number(j["lat_deg"], path + ".lat_deg");
  o.lon_deg = p.Number(j["lon_deg"], path + ".lon_deg");
  p.Opt(j, path, "alt_m", &o.alt_m);
  if (std::abs(o.lat_deg) > 90) p.Fail(path + ".lat_deg", "must be -90..90");
  if (std::abs(o.lon_deg) > 180) p.Fail(path + ".lon_deg", "must be -180..180");
  world->geodetic_origin = o;
}

Json ParseJson(const std::string& text, const std::filesystem::path& source) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    // parse_error, or out_of_range for a number too large for a double ("1e999").
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
}

World ParseWorldJson(const Parser& p, const Json& root, std::uint32_t seed, bool allow_scenario) {
  std::set<std::string> optional = {"background_bgr", "floor_reflectivity", "planes", "boxes", "ground",
                                    "walls", "plants", "cars", "people", "vans", "geodetic_origin"};
  if (allow_scenario) optional.insert("scenario");
  p.CheckKeys(root, "", {"textures"}, optional);

  World world;
  if (root.contains("background_bgr")) world.background_bgr = p.Bgr(root["background_bgr"], "background_bgr");
  ParseTextures(p, root["textures"], seed, &world);
  // The ground first: the plants and cars stand on it.
  if (root.contains("ground")) ParseGround(p, root["ground"], &world);
  ParsePlanes(p, p.Array(root, "planes"), &world);
  ParseBoxes(p, p.Array(root, "boxes"), &world);
  ParseWalls(p, p.Array(root, "walls"), seed, &world);
  ParsePlants(p, p.Array(root, "plants"), &world);
  ParseCars(p, p.Array(root, "cars"), &world);
  ParsePeople(p, p.Array(root, "people"), seed, &world);
  ParseVans(p, p.Array(root, "vans"), seed, &world);
  if (root.contains("geodetic_origin")) ParseGeodeticOrigin(p, root["geodetic_origin"], &world);
  if (root.contains("floor_reflectivity")) {
    const double r = p.Number(root["floor_reflectivity"], "floor_reflectivity");
    if (r < 0 || r > 0.9) p.Fail("floor_reflectivity", "must be in [0, 0.9]");
    // The mirror is the plane z = 0: a ramp or rough ground has no one plane to mirror in.
    if (r > 0 && world.ground != nullptr) p.Fail("floor_reflectivity", "needs the flat floor (no \"ground\")");
    world.floor_reflectivity = static_cast<float>(r);
  }
  return world;
}

std::string ReadText(const std::filesystem::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open ") + what);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

World ParseWorld(const std::string& json_text, const std::filesystem::path& source, std::uint32_t seed) {
  const Parser p(source);
  return ParseWorldJson(p, ParseJson(json_text, source), seed, /*allow_scenario=*/false);
}

World ReadWorldFile(const std::filesystem::path& path, std::uint32_t seed) {
  return ParseWorld(ReadText(path, "world file"), path, seed);
}

Scenario ParseScenarioFile(const std::string& json_text, const std::filesystem::path& source,
                           std::uint32_t seed) {
  const Parser p(source);
  const Json root = ParseJson(json_text, source);
  Scenario s;
  s.world = ParseWorldJson(p, root, seed, /*allow_scenario=*/true);
  if (!root.contains("scenario")) p.Fail("scenario", "missing (a world file needs it to be driven)");
  const Json& j = root["scenario"];
  const std::string path = "scenario";
  p.CheckKeys(j, path, {"start", "teleop"},
              {"name", "description", "hfov_deg", "rate_hz", "camera", "noise_sigma",
               "auto_gain_time_constant_s", "jpeg_quality"});
  s.name = source.stem().string();
  p.Opt(j, path, "name", &s.name);
  s.description = "world file " + source.filename().string();
  p.Opt(j, path, "description", &s.description);

  const Json& start = j["start"];
  if (!start.is_array() || start.size() != 3) p.Fail(path + ".start", "[x_m, y_m, theta_deg] expected");
  s.start = {p.Number(start[0], path + ".start[0]"), p.Number(start[1], path + ".start[1]"),
             p.Number(start[2], path + ".start[2]") * kDegToRad};

  const Json& teleop = j["teleop"];
  if (!teleop.is_array() || teleop.empty()) p.Fail(path + ".teleop", "an array of [x_m, y_m, speed_mps] expected");
  for (std::size_t k = 0; k < teleop.size(); ++k) {
    const std::string at = fmt::format("{}.teleop[{}]", path, k);
    if (!teleop[k].is_array() || teleop[k].size() != 3) p.Fail(at, "[x_m, y_m, speed_mps] expected");
    s.teleop.push_back({p.Number(teleop[k][0], at + "[0]"), p.Number(teleop[k][1], at + "[1]"),
                        p.Positive(teleop[k][2], at + "[2]")});
  }
  if (j.contains("hfov_deg")) {
    s.hfov_deg = p.Positive(j["hfov_deg"], path + ".hfov_deg");
    if (s.hfov_deg >= 170) p.Fail(path + ".hfov_deg", "must be < 170");
  }
  if (j.contains("rate_hz")) s.rate_hz = p.Positive(j["rate_hz"], path + ".rate_hz");
  if (j.contains("camera")) {
    const std::string cam = path + ".camera";
    p.CheckKeys(j["camera"], cam, {}, {"x_m", "y_m", "height_m", "roll_deg", "pitch_deg", "yaw_deg"});
    p.Opt(j["camera"], cam, "x_m", &s.mount.x_m);
    p.Opt(j["camera"], cam, "y_m", &s.mount.y_m);
    if (j["camera"].contains("height_m")) s.mount.z_m = p.Positive(j["camera"]["height_m"], cam + ".height_m");
    p.OptDeg(j["camera"], cam, "roll_deg", &s.mount.roll_rad);
    p.OptDeg(j["camera"], cam, "pitch_deg", &s.mount.pitch_rad);
    p.OptDeg(j["camera"], cam, "yaw_deg", &s.mount.yaw_rad);
  }
  p.Opt(j, path, "noise_sigma", &s.sensor.noise_sigma);
  p.Opt(j, path, "auto_gain_time_constant_s", &s.sensor.auto_gain_time_constant_s);
  p.Opt(j, path, "jpeg_quality", &s.sensor.jpeg_quality);
  p.Valid(s.sensor, path);
  return s;
}

Scenario ReadScenarioFile(const std::filesystem::path& path, std::uint32_t seed) {
  return ParseScenarioFile(ReadText(path, "scenario file"), path, seed);
}

}  // namespace otsv::sim
