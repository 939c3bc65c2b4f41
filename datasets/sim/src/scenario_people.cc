// Scenarios with people and vehicles: `occluders` (Sec. 3.4.2: "the robot navigated a
// narrow road for 80 m while a pedestrian walked by the robot and later a van drove by it")
// and `person_follow` (Sec. 4.5: a person walking a serpentine path for about five minutes
// among other walkers, the robot behind them).

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "otsv/base/error.h"
#include "otsv/sim/person.h"
#include "scenario_util.h"

namespace otsv::sim {
namespace {

using detail::AddBox;
using detail::Wall;

constexpr double kPi = std::numbers::pi;

WorldQuad Floor(double x0, double y0, double x1, double y1, double z, const char* texture, double tile_m) {
  WorldQuad q;
  q.corners_m = {Eigen::Vector3d(x0, y0, z), Eigen::Vector3d(x1, y0, z), Eigen::Vector3d(x1, y1, z),
                 Eigen::Vector3d(x0, y1, z)};
  q.texture = texture;
  q.tile_m = tile_m;
  return q;
}

// A tree: a trunk and two crossed billboards of foliage.
void AddTree(World* w, double x, double y, double height_m, double crown_m) {
  AddBox(w, x, y, 0.3, 0.3, 0.45 * height_m, 0.0, "bark");
  const double z0 = 0.35 * height_m;
  for (double a : {0.25 * kPi, 0.75 * kPi}) {
    const double dx = 0.5 * crown_m * std::cos(a), dy = 0.5 * crown_m * std::sin(a);
    WorldQuad q;
    q.corners_m = {Eigen::Vector3d(x - dx, y - dy, z0), Eigen::Vector3d(x + dx, y + dy, z0),
                   Eigen::Vector3d(x + dx, y + dy, height_m), Eigen::Vector3d(x - dx, y - dy, height_m)};
    q.texture = "foliage";
    q.tile_m = 1.5;
    w->quads.push_back(q);
  }
}

PathWaypoint Wp(double x, double y, double stop_s = 0, bool turn_round = false) {
  return PathWaypoint{x, y, stop_s, turn_round};
}

}  // namespace

namespace detail {

// `occluders`: an 80 m drive down a narrow road between a row of brick buildings and a
// hedge with trees. A pedestrian comes up the far side of the road and walks by the robot
// in the first quarter minute, a second one crosses the road ahead half a minute in, and a
// van comes the other way and drives by the robot about a minute in.
Scenario MakeOccluders(std::uint32_t seed) {
  Scenario s;
  s.name = "occluders";
  s.description = "an 80 m narrow road; a pedestrian walks by and a van drives by";
  std::mt19937 rng(seed);
  auto tex = [&](TextureKind kind, cv::Scalar tint = {-1, -1, -1}) {
    return TextureSpec{kind, 256, static_cast<std::uint32_t>(rng()), tint};
  };
  World& w = s.world;
  w.background_bgr = cv::Scalar(225, 200, 170);  // a pale blue sky
  w.textures = {{"asphalt", tex(TextureKind::kAsphalt)}, {"grass", tex(TextureKind::kGrass)},
                {"brick", tex(TextureKind::kBrick)},     {"plaster", tex(TextureKind::kPlaster)},
                {"foliage", tex(TextureKind::kFoliage)}, {"bark", tex(TextureKind::kWood, {40, 60, 80})},
                {"concrete", tex(TextureKind::kConcrete)}};
  // The road (5 m wide, along x), grass verges, a kerb of concrete on the building side.
  w.quads.push_back(Floor(-15, -2.5, 125, 2.5, 0, "asphalt", 2.0));
  w.quads.push_back(Floor(-15, 2.5, 125, 7.0, 0, "grass", 1.5));
  w.quads.push_back(Floor(-15, -9.0, 125, -2.5, 0, "grass", 1.5));
  w.quads.push_back(Floor(-15, 2.5, 125, 3.5, 0.005, "concrete", 1.0));
  // Buildings along the north side with gaps between them, heights by the seed.
  std::uniform_real_distribution<double> length(10, 18), gap(3, 7), height(5, 9);
  for (double x = -12; x < 120;) {
    const double l = length(rng), h = height(rng);
    w.quads.push_back(Wall(x + l, 7.0, x, 7.0, h, (static_cast<int>(x) / 7) % 3 == 0 ? "plaster" : "brick", 1.0));
    x += l + gap(rng);
  }
  // A hedge along the south side, trees in front of it.
  AddBox(&w, 55, -7.0, 140, 1.2, 1.6, 0.0, "foliage");
  std::uniform_real_distribution<double> tree_gap(8, 14), tree_h(5, 8);
  for (double x = -8; x < 120; x += tree_gap(rng)) AddTree(&w, x, -5.0, tree_h(rng), 3.5);
  // Outdoors: light noise, quick auto-gain.
  s.sensor.noise_sigma = 1.0;
  s.sensor.auto_gain_time_constant_s = 0.3;
  // Sec. 3.4.2 drove outdoors "on a university campus".
  w.geodetic_origin = io::GeodeticOrigin{34.6760, -82.8360, 220.0};

  // The people and the van.
  const PersonTextures walker = AddPersonTextures(&w, "ped1_", Shirt::kBlue, static_cast<std::uint32_t>(rng()));
  const PersonTextures crosser = AddPersonTextures(&w, "ped2_", Shirt::kTextured, static_cast<std::uint32_t>(rng()));
  PersonOptions p1;
  p1.path = {Wp(24, 1.4), Wp(-12, 1.4)};
  p1.speed_mps = 1.2;
  p1.start_s = 1.0;
  p1.textures = walker;
  w.actors.push_back(std::make_shared<Person>(p1));
  PersonOptions p2;
  p2.path = {Wp(32, 6.0), Wp(32, -6.0)};
  p2.speed_mps = 1.1;
  p2.start_s = 30.0;
  p2.height_m = 1.65;
  p2.shoulder_width_m = 0.37;
  p2.textures = crosser;
  w.actors.push_back(std::make_shared<Person>(p2));
  VanOptions van;
  van.from_m = {120, 1.25};
  van.to_m = {-20, 1.25};
  van.speed_mps = 6.0;
  van.start_s = 50.0;
  AddVanTextures(&w, static_cast<std::uint32_t>(rng()), van);
  w.actors.push_back(std::make_shared<Van>(van));

  s.start = {0.0, -1.0, 0.0};
  // 80 m down the right-hand lane at about the outdoor speed of Sec. 3.4.2.
  s.teleop = {{20.0, -1.0, 0.7}, {40.0, -1.0, 0.7}, {60.0, -1.0, 0.7}, {80.0, -1.0, 0.7}};
  return s;
}

Scenario MakePersonFollow(std::uint32_t seed) {
  return MakePersonFollowScenario(PersonFollowOptions{}, seed).scenario;
}

}  // namespace detail

bool PersonFollowOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (person < 0 || person >= kPersonFollowPeople) return fail("person must be 0..5 (Sec. 4.5's six shirts)");
  if (!(speed_mps >= 0.2 && speed_mps <= 2.0)) return fail("person speed must be 0.2..2 m/s");
  if (!(duration_s > 0 && duration_s <= 3600)) return fail("duration must be 0..3600 s");
  if (other_walkers < 0 || other_walkers > 12) return fail("other walkers must be 0..12");
  if (!(start_behind_m >= 0.5 && start_behind_m <= 5)) return fail("start distance must be 0.5..5 m");
  return true;
}

Shirt PersonFollowShirt(int person) {
  constexpr Shirt kShirts[kPersonFollowPeople] = {Shirt::kWhite, Shirt::kWhite,    Shirt::kYellow,
                                                  Shirt::kBlue,  Shirt::kTextured, Shirt::kBackground};
  if (person < 0 || person >= kPersonFollowPeople) throw InputError("person must be 0..5");
  return kShirts[person];
}

// The hall is 36 m x 26 m (x -3..33, y -3..23), 5 m high. The person's serpentine runs in
// five lanes 24 m long and 4 m apart (y = 2, 6, ..., 18), then round the hall's edge to
// the start and again: 193 m a round. Stops: at the start the person stands facing the robot (Sec. 4.5: "to
// initialize, the person faced the robot"), then, by person, turns round to face it at
// lane middles (often), at every other lane end (occasionally) or only at the far end
// (rarely), and stands still (not turned) at some corners, where BSFS must wait (Fig. 4.5).
PersonFollowScenario MakePersonFollowScenario(const PersonFollowOptions& o, std::uint32_t seed) {
  std::string error;
  if (!o.Check(&error)) throw InputError("person_follow: " + error);
  PersonFollowScenario out;
  Scenario& s = out.scenario;
  s.name = "person_follow";
  s.description = "a person walks a serpentine path for minutes among other walkers";
  std::mt19937 rng(seed);
  auto tex = [&](TextureKind kind, cv::Scalar tint = {-1, -1, -1}) {
    return TextureSpec{kind, 256, static_cast<std::uint32_t>(rng()), tint};
  };
  World& w = s.world;
  // The wall colour a background-coloured shirt copies (Fig. 4.7).
  const cv::Scalar wall_bgr(168, 186, 200);
  w.background_bgr = cv::Scalar(190, 190, 190);
  w.textures = {{"floor", tex(TextureKind::kTiles)},    {"brick", tex(TextureKind::kBrick)},
                {"wall", tex(TextureKind::kPlaster, wall_bgr)}, {"ceiling", tex(TextureKind::kPlaster)},
                {"concrete", tex(TextureKind::kConcrete)}, {"wood", tex(TextureKind::kWood)},
                {"cloth", tex(TextureKind::kCloth)}};
  const double h = 5.0;
  w.quads.push_back(Floor(-3, -3, 33, 23, 0, "floor", 1.0));
  WorldQuad ceiling = Floor(-3, -3, 33, 23, h, "ceiling", 3.0);
  ceiling.shade = 1.1f;
  w.quads.push_back(ceiling);
  // A textured background on two sides (Sec. 4.5: "a textured background"), plain walls in
  // the shirt's colour on the other two.
  w.quads.push_back(Wall(-3, -3, 33, -3, h, "brick", 1.0));
  w.quads.push_back(Wall(33, -3, 33, 23, h, "wall", 2.0));
  w.quads.push_back(Wall(33, 23, -3, 23, h, "concrete", 1.5));
  w.quads.push_back(Wall(-3, 23, -3, -3, h, "wall", 2.0));
  // Pillars between the lanes, furniture along the walls, placed by the seed.
  for (const auto& [x, y] : {std::pair{9.0, 4.0}, {21.0, 8.0}, {9.0, 12.0}, {21.0, 16.0}}) {
    AddBox(&w, x, y, 0.5, 0.5, h, 0.0, "concrete");
  }
  std::uniform_real_distribution<double> along(0, 1), size(0.6, 1.6), tall(0.7, 2.0);
  const char* furniture[] = {"wood", "cloth", "wood", "concrete"};
  for (int k = 0; k < 14; ++k) {
    const double a = along(rng), sx = size(rng), sy = size(rng), sz = tall(rng);
    const char* t = furniture[k % 4];
    switch (k % 4) {
      case 0: AddBox(&w, -3 + 0.5 * sy + 0.05, -2 + 24 * a, sy, sx, sz, 0.0, t); break;
      case 1: AddBox(&w, 33 - 0.5 * sy - 0.05, -2 + 24 * a, sy, sx, sz, 0.0, t); break;
      case 2: AddBox(&w, -2 + 34 * a, 23 - 0.5 * sy - 0.05, sx, sy, sz, 0.0, t); break;
      default: AddBox(&w, -2 + 34 * a, -3 + 0.5 * sy + 0.05, sx, sy, sz, 0.0, t); break;
    }
  }
  s.sensor.noise_sigma = 1.5;
  s.sensor.auto_gain_time_constant_s = 0.5;
  // Sec. 4.5: two webcams on a tripod on the robot. Here 1.2 m up, tilted up 4 degrees so
  // that torso and head are in view at 1.5-2 m; 45 degrees of view (narrower than the
  // default, nearer the 8 mm lenses of Sec. 4.5) so that a face at 2 m is 30+ pixels.
  s.mount.z_m = 1.2;
  s.mount.pitch_rad = -4.0 * kPi / 180.0;
  s.hfov_deg = 45.0;

  // The person to follow.
  struct Build { double height_m, shoulder_m; int facing; };  // facing: 2 often, 1 occasionally, 0 rarely
  constexpr Build kPeople[kPersonFollowPeople] = {{1.80, 0.42, 2}, {1.68, 0.38, 0}, {1.62, 0.36, 1},
                                                  {1.75, 0.40, 2}, {1.85, 0.44, 1}, {1.70, 0.39, 0}};
  const Build& b = kPeople[o.person];
  const PersonTextures textures = AddPersonTextures(&w, "person_", PersonFollowShirt(o.person),
                                                    static_cast<std::uint32_t>(rng()) + 1000u * o.person, wall_bgr);
  std::vector<PathWaypoint> forth;
  constexpr int kLanes = 5;
  for (int lane = 0; lane < kLanes; ++lane) {
    const double y = 2.0 + 4.0 * lane;
    const bool east = lane % 2 == 0;
    const double x0 = east ? 3.0 : 27.0, x1 = east ? 27.0 : 3.0;
    if (lane == 0) forth.push_back(Wp(x0, y, 3.0, true));  // waiting, facing the robot
    const bool mid_turn = b.facing == 2;
    forth.push_back(Wp(15.0, y, mid_turn ? 2.5 : 0.0, mid_turn));
    const bool end_turn = (b.facing == 1 && lane % 2 == 1) || (b.facing == 0 && lane == kLanes - 1);
    // Corners where the person just stands still a moment (Fig. 4.5).
    const double end_stop = end_turn ? 2.5 : (lane % 2 == 0 ? 1.5 : 0.0);
    forth.push_back(Wp(x1, y, end_stop, end_turn));
    if (lane + 1 < kLanes) forth.push_back(Wp(x1, y + 4.0, 0.0));
  }
  PersonOptions p;
  p.path = forth;
  // Then round the hall's edge back to the start (east side, south side, west side) and
  // the serpentine again. Not back along the lanes: that path would turn the person round
  // and walk them straight at (and through) the robot following them, which no one does.
  const double x_end = forth.back().x_m;  // the last lane's end (x = 27: five lanes)
  p.path.push_back(Wp(x_end + 3.5, forth.back().y_m, 0.0));
  p.path.push_back(Wp(x_end + 3.5, -0.5, 0.0));
  p.path.push_back(Wp(0.5, -0.5, 0.0));
  p.path.push_back(Wp(0.5, forth.front().y_m, 0.0));
  p.path.push_back(Wp(forth.front().x_m, forth.front().y_m, 0.0));
  // The last waypoint repeats the first; the loop goes on from there.
  p.speed_mps = o.speed_mps;
  p.loop = true;
  p.height_m = b.height_m;
  p.shoulder_width_m = b.shoulder_m;
  p.textures = textures;
  out.person = std::make_shared<Person>(p);
  w.actors.push_back(out.person);

  // Other walkers: loops across the hall at their own pace, some crossing the lanes; they
  // step round the robot (YieldingWalker) rather than walk through it.
  std::uniform_real_distribution<double> ux(0.0, 30.0), uy(0.0, 20.0), speed(0.6, 1.3), start(0.0, 20.0);
  const Shirt others[] = {Shirt::kTextured, Shirt::kBlue, Shirt::kWhite, Shirt::kYellow, Shirt::kTextured};
  for (int k = 0; k < o.other_walkers; ++k) {
    PersonOptions q;
    for (int i = 0; i < 4; ++i) q.path.push_back(Wp(ux(rng), uy(rng), i == 2 ? 2.0 : 0.0));
    q.speed_mps = speed(rng);
    q.start_s = start(rng);
    q.loop = true;
    q.height_m = 1.6 + 0.25 * along(rng);
    q.shoulder_width_m = 0.36 + 0.08 * along(rng);
    q.textures = AddPersonTextures(&w, "walker" + std::to_string(k) + "_", others[k % 5],
                                   static_cast<std::uint32_t>(rng()));
    auto walker = std::make_shared<Person>(q);
    if (o.walkers_yield) {
      w.reactive_actors.push_back(std::make_shared<YieldingWalker>(std::move(walker)));
    } else {
      w.actors.push_back(std::move(walker));
    }
  }

  // The robot starts behind the person, looking along the first lane.
  s.start = {3.0 - o.start_behind_m, 2.0, 0.0};
  // The teach script for `otsv sim render`: drive the person's path at the person's speed,
  // long enough for the duration. (The follower of issue 6 drives itself from the images.)
  double walked_s = 0;
  const double v = std::min(o.speed_mps, 0.75);
  std::size_t i = 1;
  Eigen::Vector2d at(s.start.x_m, s.start.y_m);
  while (walked_s < o.duration_s) {
    const PathWaypoint& wp = p.path[i % p.path.size()];
    const Eigen::Vector2d next(wp.x_m, wp.y_m);
    walked_s += (next - at).norm() / v;
    at = next;
    s.teleop.push_back(TeleopWaypoint{wp.x_m, wp.y_m, v});
    ++i;
  }
  return out;
}

}  // namespace otsv::sim
