// The outdoor scenarios of issue 3: `parking`, `rough`, `ramp` and `lighting`, after the
// dissertation's outdoor experiments (Sec. 3.4.2 and 3.4.3): sidewalks and parking lots of
// a campus, driven at the robot's 0.75 m/s, with the background tens of metres away.
//
// Outdoor scenery is built from a few kinds of pieces: ground (flat quads, or a ground
// model tessellated by TessellateGround), building blocks with facade bays, trees and
// bushes as crossed billboards (two cut-out quads at right angles), parked cars as boxes
// (body, cabin, wheels), painted lines as thin quads just above the asphalt.

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>

#include "otsv/sim/ground.h"
#include "otsv/sim/scenario.h"
#include "scenario_util.h"

namespace otsv::sim::detail {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;

// The dissertation's outdoor speed: "750 mm/s (the maximum driving speed of the robot)"
// (Sec. 3.4.2); operators slow down in turns.
constexpr double kOutdoorSpeedMps = 0.75;
constexpr double kTurnSpeedMps = 0.4;

// Where the outdoor worlds sit on the globe (nominal): a campus near Clemson, SC, whose
// university hosts the dissertation's robot pages (Sec. 3.4); each scenario a little apart.
io::GeodeticOrigin CampusOrigin(double north_m, double east_m) {
  io::GeodeticOrigin o;
  o.lat_deg = 34.6760 + north_m / 111000.0;
  o.lon_deg = -82.8370 + east_m / (111000.0 * std::cos(34.676 * kDegToRad));
  o.alt_m = 220.0;
  return o;
}

// A light blue sky, as BGR.
const cv::Scalar kSky(232, 204, 172);

class Builder {
 public:
  Builder(World* world, std::uint32_t seed) : w_(world), rng_(seed) {}

  std::mt19937& rng() { return rng_; }
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

  void Texture(const std::string& name, TextureKind kind, int size_px = 256,
               cv::Scalar tint = {-1, -1, -1}) {
    w_->textures[name] = TextureSpec{kind, size_px, static_cast<std::uint32_t>(rng_()), tint};
  }

  double Height(double x, double y) const { return w_->ground ? w_->ground->HeightAt(x, y) : 0.0; }

  // A horizontal quad at height z (corners counter-clockwise from above).
  void Flat(double x0, double y0, double x1, double y1, double z, const std::string& texture,
            double tile_m, float shade = 1.0f) {
    WorldQuad q;
    q.corners_m = {Eigen::Vector3d(x0, y0, z), Eigen::Vector3d(x1, y0, z), Eigen::Vector3d(x1, y1, z),
                   Eigen::Vector3d(x0, y1, z)};
    q.texture = texture;
    q.tile_m = tile_m;
    q.shade = shade;
    w_->quads.push_back(q);
  }

  // A painted line on flat ground from (x0, y0) to (x1, y1), 1 cm above it (clear of the
  // depth buffer's resolution out to about 80 m).
  void Line(double x0, double y0, double x1, double y1, double width_m, const std::string& texture) {
    const Eigen::Vector2d a(x0, y0), b(x1, y1);
    const Eigen::Vector2d side = (b - a).normalized();
    const Eigen::Vector2d n(-side.y() * 0.5 * width_m, side.x() * 0.5 * width_m);
    WorldQuad q;
    auto p = [](const Eigen::Vector2d& v) { return Eigen::Vector3d(v.x(), v.y(), 0.01); };
    q.corners_m = {p(a - n), p(b - n), p(b + n), p(a + n)};
    q.texture = texture;
    q.tile_m = 1.0;
    w_->quads.push_back(q);
  }

  // A vertical quad from (x0, y0) to (x1, y1), base z0, top z1, texture upright (its top
  // row at the top edge).
  void Upright(double x0, double y0, double x1, double y1, double z0, double z1,
               const std::string& texture, double tile_m, float shade) {
    WorldQuad q;
    q.corners_m = {Eigen::Vector3d(x0, y0, z1), Eigen::Vector3d(x1, y1, z1), Eigen::Vector3d(x1, y1, z0),
                   Eigen::Vector3d(x0, y0, z0)};
    q.texture = texture;
    q.tile_m = tile_m;
    q.shade = shade;
    w_->quads.push_back(q);
  }

  // A building block: four facades of 3 m window bays (height in whole storeys) standing
  // on the ground's lowest point under it, and a flat roof. `shade` per side: south, east,
  // north, west (the sun is in the south).
  void Building(double x0, double y0, double x1, double y1, int storeys, const std::string& facade,
                std::array<float, 4> shade = {1.0f, 0.85f, 0.7f, 0.8f}) {
    const double base = std::min({Height(x0, y0), Height(x1, y0), Height(x1, y1), Height(x0, y1)}) - 0.3;
    const double top = base + 0.3 + 3.0 * storeys;
    // Counter-clockwise seen from above: each wall's first corner is on the left of a
    // viewer outside it.
    Upright(x0, y0, x1, y0, base, top, facade, 3.0, shade[0]);
    Upright(x1, y0, x1, y1, base, top, facade, 3.0, shade[1]);
    Upright(x1, y1, x0, y1, base, top, facade, 3.0, shade[2]);
    Upright(x0, y1, x0, y0, base, top, facade, 3.0, shade[3]);
    Flat(x0, y0, x1, y1, top, "roof", 4.0, 0.8f);
  }

  // A plant as crossed billboards: two square cut-out quads of side size_m through (x, y),
  // at a random yaw, standing on the ground (sunk by `sink_m` so that no gap shows).
  void Billboard(double x, double y, double size_m, const std::string& texture, float shade,
                 double sink_m) {
    const double yaw = Uniform(0, kPi);
    WorldQuad surface;
    surface.texture = texture;
    surface.shade = shade;
    AddCrossedBillboards({x, y}, Height(x, y) - sink_m, size_m, yaw, surface, &w_->quads);
  }
  void Tree(double x, double y, double height_m, const std::string& texture, float shade = 1.0f) {
    Billboard(x, y, height_m, texture, shade, 0.02 * height_m);
  }
  void Bush(double x, double y, double size_m, const std::string& texture, float shade = 1.0f) {
    Billboard(x, y, size_m, texture, shade, 0.05 * size_m);
  }

  // A parked car (a mid-size saloon, 4.5 m x 1.8 m): body, cabin with windows, wheels.
  void Car(double x, double y, double yaw, const std::string& paint) {
    AddParkedCar({x, y}, 0.0, yaw, paint, "glass", "tyre", &w_->quads);
  }

 private:
  World* w_;
  std::mt19937 rng_;
};

// The textures every outdoor world has.
void OutdoorTextures(Builder* b) {
  b->Texture("grass", TextureKind::kGrass);
  b->Texture("roof", TextureKind::kConcrete, 128, {70, 72, 76});
  for (int k = 0; k < 3; ++k) b->Texture("facade" + std::to_string(k), TextureKind::kFacade);
  for (int k = 0; k < 2; ++k) b->Texture("tree" + std::to_string(k), TextureKind::kTree);
  for (int k = 0; k < 2; ++k) b->Texture("bush" + std::to_string(k), TextureKind::kBush);
}

std::string Pick(Builder* b, const char* stem, int n) {
  return stem + std::to_string(std::uniform_int_distribution<int>(0, n - 1)(b->rng()));
}

// A ring of trees and bushes at distances [r0, r1] from (cx, cy), the far background.
void TreeBelt(Builder* b, double cx, double cy, double r0, double r1, int trees, int bushes) {
  for (int k = 0; k < trees; ++k) {
    const double a = b->Uniform(0, 2 * kPi), r = b->Uniform(r0, r1);
    b->Tree(cx + r * std::cos(a), cy + r * std::sin(a), b->Uniform(6.0, 11.0), Pick(b, "tree", 2));
  }
  for (int k = 0; k < bushes; ++k) {
    const double a = b->Uniform(0, 2 * kPi), r = b->Uniform(r0, r1);
    b->Bush(cx + r * std::cos(a), cy + r * std::sin(a), b->Uniform(1.2, 2.5), Pick(b, "bush", 2));
  }
}

// A webcam outdoors (Sec. 3.4.2): a little noise and auto-gain with a one-second lag.
SensorOptions OutdoorWebcam() {
  SensorOptions s;
  s.noise_sigma = 1.5;
  s.auto_gain_time_constant_s = 1.0;
  return s;
}

}  // namespace

// `parking`: a paved campus parking lot, 60 x 58 m of asphalt with two rows of stalls along
// each leg of the path (white lines, about two thirds of the stalls taken by parked cars),
// trees and bushes round the lot, and building blocks 30 to 60 m away. The path: 35 m east
// along the driving lane, a left turn, 25 m north (Table 3.1's "60 m trajectory in an
// outdoor paved parking lot").
Scenario MakeParking(std::uint32_t seed) {
  Scenario s;
  s.name = "parking";
  s.description = "a 60 m outdoor path through a paved parking lot, buildings 30-60 m away";
  World& w = s.world;
  Builder b(&w, seed);
  w.background_bgr = kSky;
  w.geodetic_origin = CampusOrigin(0, 0);
  OutdoorTextures(&b);
  b.Texture("asphalt", TextureKind::kAsphalt);
  b.Texture("paint", TextureKind::kPlaster, 64, {228, 232, 234});
  b.Texture("glass", TextureKind::kCarPaint, 128, {58, 52, 46});
  b.Texture("tyre", TextureKind::kConcrete, 64, {30, 30, 32});
  b.Texture("brick", TextureKind::kBrick);
  for (int k = 0; k < 5; ++k) b.Texture("car" + std::to_string(k), TextureKind::kCarPaint, 128);

  // Asphalt, and grass round it out to 150 m.
  const double ax0 = -12, ay0 = -18, ax1 = 48, ay1 = 40;
  b.Flat(ax0, ay0, ax1, ay1, 0.0, "asphalt", 1.0);
  b.Flat(-150, -150, 150, ay0, 0.0, "grass", 1.0);
  b.Flat(-150, ay1, 150, 150, 0.0, "grass", 1.0);
  b.Flat(-150, ay0, ax0, ay1, 0.0, "grass", 1.0);
  b.Flat(ax1, ay0, 150, ay1, 0.0, "grass", 1.0);

  // Stalls 2.6 m wide, 5 m deep: lines across each row, cars in most of them.
  std::uniform_real_distribution<double> unit(0, 1);
  auto stall_row = [&](Eigen::Vector2d start, Eigen::Vector2d along, Eigen::Vector2d depth, int stalls) {
    for (int k = 0; k <= stalls; ++k) {
      const Eigen::Vector2d p = start + along * (2.6 * k);
      const Eigen::Vector2d q = p + depth * 5.0;
      b.Line(p.x(), p.y(), q.x(), q.y(), 0.12, "paint");
      if (k < stalls && unit(b.rng()) < 0.68) {
        const Eigen::Vector2d c = p + along * 1.3 + depth * b.Uniform(2.4, 2.8);
        const double yaw = std::atan2(depth.y(), depth.x()) + (unit(b.rng()) < 0.5 ? 0.0 : kPi) +
                           b.Uniform(-3, 3) * kDegToRad;
        b.Car(c.x(), c.y(), yaw, Pick(&b, "car", 5));
      }
    }
  };
  // The east leg's lane is y in [-3.5, 3.5]; the north leg's x in [31.5, 38.5].
  stall_row({-4, -3.5}, {1, 0}, {0, -1}, 13);
  stall_row({-4, 3.5}, {1, 0}, {0, 1}, 12);
  stall_row({38.5, 6}, {0, 1}, {1, 0}, 11);
  stall_row({31.5, 12}, {0, 1}, {-1, 0}, 9);
  // The lane's centre line, dashed, along the east leg.
  for (double x = -4; x < 30; x += 6) b.Line(x, 0.0, x + 3, 0.0, 0.1, "paint");

  // Trees and bushes round the lot, a low brick wall along its south edge.
  for (double x = ax0 + 3; x < ax1; x += b.Uniform(6, 9)) {
    b.Tree(x, ay0 - 2.5 + b.Uniform(-0.5, 0.5), b.Uniform(6.5, 9.5), Pick(&b, "tree", 2));
    b.Bush(x + 3, ay0 - 1.2, b.Uniform(1.0, 1.6), Pick(&b, "bush", 2));
  }
  for (double y = ay0 + 4; y < ay1; y += b.Uniform(7, 10)) {
    b.Tree(ax0 - 3, y, b.Uniform(6.5, 9.5), Pick(&b, "tree", 2));
    b.Tree(ax1 + 3, y + 2, b.Uniform(6.5, 9.5), Pick(&b, "tree", 2));
  }
  for (double x = ax0 + 2; x < ax1 - 2; x += b.Uniform(7, 11)) {
    b.Bush(x, ay1 + 1.5, b.Uniform(1.2, 2.0), Pick(&b, "bush", 2));
  }
  w.quads.push_back(Wall(ax0, ay0 - 0.3, ax1, ay0 - 0.3, 0.8, "brick", 0.9));
  // A few islands with a tree between the stall rows of the north leg.
  b.Tree(44.5, 20, 8.0, "tree0");
  b.Tree(25.5, 28, 7.5, "tree1");

  // Buildings 30 to 60 m from the path (the dissertation's outdoor background is "approx.
  // 50 m" away, Sec. 3.4.4).
  b.Building(-15, 58, 45, 72, 4, "facade0");
  b.Building(68, -12, 84, 36, 5, "facade1");
  b.Building(-5, -52, 40, -40, 3, "facade2");
  b.Building(-45, -20, -32, 25, 4, "facade1");
  b.Building(60, 48, 78, 66, 6, "facade2");
  TreeBelt(&b, 18, 10, 85, 120, 40, 0);

  s.sensor = OutdoorWebcam();
  s.start = {0.0, 0.0, 0.0};
  s.teleop = {{12.0, 0.0, kOutdoorSpeedMps}, {31.0, 0.0, kOutdoorSpeedMps},
              {34.0, 1.2, kTurnSpeedMps},  {35.0, 4.0, kTurnSpeedMps},
              {35.0, 14.0, kOutdoorSpeedMps}, {35.0, 25.0, kOutdoorSpeedMps}};
  return s;
}

// `rough`: a gravel track through a meadow on rough terrain (RoughGround: slopes up to 4.8
// degrees, so the robot rolls and tilts by up to 5, Sec. 3.4.3 and Fig. 3.16), 24 m east,
// a left turn, 16 m north (Table 3.1's "40 m path along unpaved terrain"); trees and
// bushes near the track, a tree line and farm buildings far off.
Scenario MakeRough(std::uint32_t seed) {
  Scenario s;
  s.name = "rough";
  s.description = "a 40 m unpaved track on rough terrain, roll and tilt up to 5 degrees";
  World& w = s.world;
  Builder b(&w, seed);
  w.background_bgr = kSky;
  w.geodetic_origin = CampusOrigin(1500, -800);
  OutdoorTextures(&b);
  b.Texture("gravel", TextureKind::kGravel);

  RoughOptions rough;
  rough.seed = seed * 2654435761u + 17u;
  rough.x0_m = -6;
  rough.y0_m = -7;
  rough.x1_m = 30;
  rough.y1_m = 22;
  w.ground = std::make_shared<RoughGround>(rough);

  // The track: 2 m of gravel along both legs; grass elsewhere.
  GroundTessellation t;
  t.x0_m = -60;
  t.y0_m = -60;
  t.x1_m = 90;
  t.y1_m = 80;
  t.cell_m = 0.5;
  t.texture_at = [](double x, double y) -> std::string {
    const bool east_leg = x > -3 && x < 25 && std::abs(y) < 1.0;
    const bool north_leg = std::abs(x - 24) < 1.0 && y > -1 && y < 19;
    return east_leg || north_leg ? "gravel" : "grass";
  };
  for (WorldQuad& q : TessellateGround(*w.ground, t)) w.quads.push_back(std::move(q));

  // Bushes and a few trees near the track, off it by 3 to 9 m.
  for (int k = 0; k < 26; ++k) {
    double x = 0, y = 0;
    do {
      x = b.Uniform(-5, 32);
      y = b.Uniform(-9, 23);
    } while ((std::abs(y) < 3.0 && x < 27) || (std::abs(x - 24) < 3.0 && y > -3));
    if (k % 3 == 0) {
      b.Tree(x, y, b.Uniform(5, 8), Pick(&b, "tree", 2));
    } else {
      b.Bush(x, y, b.Uniform(0.8, 1.8), Pick(&b, "bush", 2));
    }
  }
  TreeBelt(&b, 12, 8, 30, 55, 70, 30);
  b.Building(50, 40, 62, 52, 2, "facade2");
  b.Building(-40, 30, -28, 38, 1, "facade0");

  s.sensor = OutdoorWebcam();
  s.start = {0.0, 0.0, 0.0};
  s.teleop = {{12.0, 0.0, kOutdoorSpeedMps}, {21.5, 0.0, kOutdoorSpeedMps},
              {23.5, 1.2, kTurnSpeedMps},  {24.0, 3.5, kTurnSpeedMps},
              {24.0, 10.0, kOutdoorSpeedMps}, {24.0, 16.0, kOutdoorSpeedMps}};
  return s;
}

// `ramp`: a straight 40 m concrete walk across a dip in a campus lawn: 8 m flat, down 1 m
// over 8 m (1:8, 7.1 degrees), 8 m along the bottom, up 1 m over 8 m, 8 m flat (Fig.
// 3.12's "down and up a ramp"); the dip spans the whole lawn, buildings and trees stand on
// it at their own heights.
Scenario MakeRamp(std::uint32_t seed) {
  Scenario s;
  s.name = "ramp";
  s.description = "a 40 m path down a 1:8 ramp, along the bottom and up again";
  World& w = s.world;
  Builder b(&w, seed);
  w.background_bgr = kSky;
  w.geodetic_origin = CampusOrigin(-600, 900);
  OutdoorTextures(&b);
  b.Texture("concrete", TextureKind::kConcrete);

  RampOptions ramp;  // the default profile is this scenario's
  w.ground = std::make_shared<RampGround>(ramp);
  GroundTessellation t;
  t.x0_m = -60;
  t.y0_m = -60;
  t.x1_m = 100;
  t.y1_m = 60;
  t.cell_m = 0.5;
  t.texture_at = [](double, double y) -> std::string { return std::abs(y) < 1.5 ? "concrete" : "grass"; };
  for (WorldQuad& q : TessellateGround(*w.ground, t)) w.quads.push_back(std::move(q));

  // Trees along both sides of the walk, bushes, buildings 25 to 50 m off.
  for (double x = -6; x < 48; x += b.Uniform(5, 8)) {
    b.Tree(x, 4.5 + b.Uniform(-0.5, 0.5), b.Uniform(6, 9), Pick(&b, "tree", 2));
    b.Tree(x + 3, -5.0 + b.Uniform(-0.5, 0.5), b.Uniform(6, 9), Pick(&b, "tree", 2));
    b.Bush(x + 1.5, 2.8, b.Uniform(0.8, 1.4), Pick(&b, "bush", 2));
  }
  b.Building(-5, 25, 20, 38, 4, "facade0");
  b.Building(26, 28, 52, 42, 3, "facade1");
  b.Building(0, -45, 36, -30, 5, "facade2");
  b.Building(62, -15, 75, 15, 4, "facade0");
  TreeBelt(&b, 20, 0, 70, 100, 40, 0);

  s.sensor = OutdoorWebcam();
  s.start = {0.0, 0.0, 0.0};
  s.teleop = {{10.0, 0.0, kOutdoorSpeedMps}, {20.0, 0.0, kOutdoorSpeedMps},
              {30.0, 0.0, kOutdoorSpeedMps}, {40.0, 0.0, kOutdoorSpeedMps}};
  return s;
}

// `lighting`: a 40 m campus walk east past a tall building whose shadow lies across the
// middle of it (sun to shade: the webcam's lagging auto-gain brightens the image in the
// shadow, Fig. 3.13 right), and a replay under passing clouds (the light falls from 1.0 to
// 0.5 and comes back to 0.9 over tens of seconds, Fig. 3.13 left). The teach run is sunny.
// The shadow is painted in: ground, plants and the building's own north face inside it
// are drawn darker; the renderer has no shadows of its own.
Scenario MakeLighting(std::uint32_t seed) {
  Scenario s;
  s.name = "lighting";
  s.description = "a 40 m outdoor walk from sun into a building's shade; clouds in the replay";
  World& w = s.world;
  Builder b(&w, seed);
  w.background_bgr = kSky;
  w.geodetic_origin = CampusOrigin(400, 300);
  OutdoorTextures(&b);
  b.Texture("concrete", TextureKind::kConcrete);
  b.Texture("brick", TextureKind::kBrick);

  // The shadow of the building (x in [14, 30], y in [-22, -9], 18 m high) falls north over
  // x in [13, 31], y in [-9, 7].
  constexpr float kShade = 0.42f;
  const double sx0 = 13, sx1 = 31, sy1 = 7;
  auto in_shadow = [&](double x, double y) { return x > sx0 && x < sx1 && y > -9 && y < sy1; };
  // Ground: a 3 m concrete walk along y = 0, lawn elsewhere; each split where the shadow
  // begins and ends.
  const double xs[] = {-150, sx0, sx1, 150};
  const double ys[] = {-150, -9, -1.5, 1.5, sy1, 150};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 5; ++j) {
      const bool walk = j == 2;
      const bool shadow = i == 1 && j >= 1 && j <= 3;
      b.Flat(xs[i], ys[j], xs[i + 1], ys[j + 1], 0.0, walk ? "concrete" : "grass", 1.0,
             shadow ? kShade : 1.0f);
    }
  }
  // The tall building, its north face (towards the walk) in its own shade.
  b.Building(14, -22, 30, -9, 6, "facade0", {1.0f, 0.8f, 0.5f, 0.8f});
  b.Building(-20, 22, 10, 34, 3, "facade1");
  b.Building(40, 20, 66, 32, 4, "facade2");
  b.Building(75, -20, 88, 20, 5, "facade1");
  b.Building(-40, -30, -25, -8, 3, "facade2");
  // Trees and bushes along the walk (darker in the shadow), a low brick wall to the north.
  for (double x = -4; x < 48; x += b.Uniform(5, 8)) {
    const double ty = 4.0 + b.Uniform(-0.5, 0.5);
    b.Tree(x, ty, b.Uniform(5.5, 8.5), Pick(&b, "tree", 2), in_shadow(x, ty) ? kShade : 1.0f);
    const double bx = x + 2.5, by = -3.0;
    b.Bush(bx, by, b.Uniform(0.9, 1.5), Pick(&b, "bush", 2), in_shadow(bx, by) ? kShade : 1.0f);
  }
  w.quads.push_back(Wall(-8, 9, 50, 9, 0.9, "brick", 0.9));
  TreeBelt(&b, 20, 0, 70, 100, 40, 0);

  // Teach in the sun; the webcam's auto-gain lags by 2 s and has a limited range, so a
  // change of light first shows and is then partly corrected (Sec. 3.2's lighting problem).
  s.sensor = OutdoorWebcam();
  s.sensor.auto_gain_time_constant_s = 2.0;
  s.sensor.max_gain = 1.6;
  SensorOptions replay = s.sensor;
  replay.lighting_keys = {{0.0, 1.0}, {10.0, 1.0}, {20.0, 0.5}, {35.0, 0.5}, {50.0, 0.9}};
  s.replay_sensor = replay;
  s.start = {0.0, 0.0, 0.0};
  s.teleop = {{10.0, 0.0, kOutdoorSpeedMps}, {20.0, 0.0, kOutdoorSpeedMps},
              {30.0, 0.0, kOutdoorSpeedMps}, {40.0, 0.0, kOutdoorSpeedMps}};
  return s;
}

}  // namespace otsv::sim::detail
