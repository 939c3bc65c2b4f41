// World and scenario files beyond planes and boxes: ground, walls with doors, plants,
// cars, people, vans. The truth is the builders the scenarios use: a file must give the
// quads and actors those builders give for the same parameters.

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>

#include "otsv/sim/door.h"
#include "otsv/sim/ground.h"
#include "otsv/sim/person.h"
#include "otsv/sim/pinhole_camera.h"
#include "otsv/sim/renderer.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"
#include "otsv/sim/world.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

using ::testing::HasSubstr;
using testing::InputErrorOf;

const std::filesystem::path kWorlds = std::filesystem::path(OTSV_SOURCE_DIR) / "datasets/sim/worlds";

constexpr const char* kWallWorld = R"({
  "textures": {"wall": {"kind": "plaster", "seed": 4}, "floor": {"kind": "tiles", "seed": 5}},
  "planes": [{"corners": [[-2, -3, 0], [10, -3, 0], [10, 3, 0], [-2, 3, 0]], "texture": "floor"}],
  "walls": [{"start": [3, 2], "end": [3, -2], "texture": "wall", "thickness_m": 0.2,
             "doors": [{"offset_m": 1.5, "width_m": 0.9, "height_m": 2.0, "recess_m": 0.06,
                        "state": "closed", "kick_plate_height_m": 0.2, "hinges": 2}]}]
})";

bool SameQuads(const std::vector<WorldQuad>& a, const std::vector<WorldQuad>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].texture != b[i].texture || a[i].tile_m != b[i].tile_m || a[i].shade != b[i].shade) return false;
    for (int k = 0; k < 4; ++k) {
      if ((a[i].corners_m[k] - b[i].corners_m[k]).norm() > 1e-12) return false;
    }
  }
  return true;
}

TEST(WorldFileTest, WallWithDoorsIsWhatTheDoorBuilderBuilds) {
  const World w = ParseWorld(kWallWorld, "w.json");
  WallSpec wall;
  wall.start_m = {3, 2};
  wall.end_m = {3, -2};
  wall.texture = "wall";
  wall.thickness_m = 0.2;
  DoorSpec door;
  door.offset_m = 1.5;
  door.width_m = 0.9;
  door.height_m = 2.0;
  door.recess_m = 0.06;
  door.kick_plate_height_m = 0.2;
  door.hinges = 2;
  std::vector<WorldQuad> expected = {w.quads.front()};  // the floor plane
  const std::vector<BuiltDoor> built = AddWallWithDoors(wall, {door}, &expected);
  EXPECT_TRUE(SameQuads(w.quads, expected));
  // A texture without a seed varies with the run's seed; one with a seed keeps it.
  EXPECT_EQ(ParseWorld(kWallWorld, "w.json", 2).textures.at("wall").seed, 4u);
  EXPECT_NE(ParseWorld(kWallWorld, "w.json", 2).textures.at("door").seed, w.textures.at("door").seed);
  // The default door textures came with the wall.
  for (const char* name : {"door", "door_frame", "door_metal", "door_gap_light"}) {
    EXPECT_TRUE(w.textures.count(name)) << name;
  }

  // Rendered from 3 m in front of the wall, each vertical side of the opening is an
  // intensity step where the pinhole model projects one of the door's modelled vertical
  // edges there: the casing's front (15 mm proud of the wall), the wall plane, or the
  // recessed leaf's front (60 mm behind it), which an oblique view separates.
  ASSERT_EQ(built.size(), 1u);
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  Renderer r(320, 240);
  AddWorldToRenderer(w, &r);
  CameraMount mount = DefaultCameraMount();
  mount.z_m = 1.0;
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(Pose2{0, 0.1, 0}, mount);
  cv::Mat grey;
  cv::cvtColor(r.Render(world_from_camera, cam), grey, cv::COLOR_BGR2GRAY);
  for (const Eigen::Vector3d& corner : {built[0].corners_m[0], built[0].corners_m[2]}) {
    std::vector<double> edges_px;
    for (double depth_m : {-0.015, 0.0, 0.06}) {  // behind the wall surface, along +x
      const Eigen::Vector3d mid(corner.x() + depth_m, corner.y(), 1.3);
      edges_px.push_back(cam.Project(world_from_camera.inverse() * mid)->x());
    }
    const Eigen::Vector3d mid(corner.x(), corner.y(), 1.3);
    const Eigen::Vector2d px = *cam.Project(world_from_camera.inverse() * mid);
    const int row = static_cast<int>(std::lround(px.y()));
    // The strongest horizontal gradient within 4 px of the wall-plane edge.
    int best = -1;
    double best_grad = 0;
    for (int x = static_cast<int>(px.x()) - 4; x <= static_cast<int>(px.x()) + 4; ++x) {
      double g = 0;
      for (int y = row - 10; y <= row + 10; ++y) {
        g += std::abs(grey.at<std::uint8_t>(y, x + 1) - grey.at<std::uint8_t>(y, x));
      }
      if (g > best_grad) best_grad = g, best = x;
    }
    // The step lies between columns best and best + 1, at x = best + 0.5 in pixel-centre
    // coordinates.
    double nearest = 1e9;
    for (double e : edges_px) nearest = std::min(nearest, std::abs(best + 0.5 - e));
    EXPECT_LT(nearest, 1.0) << "door side at y = " << corner.y() << ": step at " << best + 0.5
                            << ", modelled edges at " << edges_px[0] << ", " << edges_px[1] << ", "
                            << edges_px[2];
  }
}

TEST(WorldFileTest, GroundPeopleVansCarsAndPlants) {
  const World w = ParseWorld(R"({
    "textures": {"grass": {"kind": "grass"}, "red": {"kind": "car_paint"},
                 "glass": {"kind": "concrete"}, "tyre": {"kind": "asphalt"},
                 "tree": {"kind": "tree"}},
    "ground": {"kind": "rough", "seed": 9, "extent": [-10, -10, 10, 10], "max_slope_deg": 4,
               "draw": {"extent": [-12, -12, 12, 12], "texture": "grass", "cell_m": 0.5}},
    "cars": [{"position": [4, 4], "yaw_deg": 90, "paint": "red"}],
    "plants": [{"position": [-3, 5], "size_m": 6, "texture": "tree", "yaw_deg": 20}],
    "people": [{"shirt": "white", "speed_mps": 0.5, "path": [[0, 0], [10, 0]]}],
    "vans": [{"from": [20, -5], "to": [-20, -5], "speed_mps": 4, "start_s": 1}],
    "geodetic_origin": {"lat_deg": 34.676, "lon_deg": -82.836, "alt_m": 220}
  })", "g.json", 3);
  ASSERT_TRUE(w.ground);
  RoughOptions rough;
  rough.seed = 9;
  rough.x0_m = rough.y0_m = -10;
  rough.x1_m = rough.y1_m = 10;
  rough.max_slope_deg = 4;
  const RoughGround truth(rough);
  EXPECT_DOUBLE_EQ(w.ground->HeightAt(1.3, -2.7), truth.HeightAt(1.3, -2.7));
  EXPECT_NE(truth.HeightAt(1.3, -2.7), 0.0);
  // The plant stands on the ground where it is, sunk a little.
  bool plant_found = false;
  for (const WorldQuad& q : w.quads) {
    if (q.texture != "tree") continue;
    plant_found = true;
    const double base = std::min(q.corners_m[2].z(), q.corners_m[3].z());
    EXPECT_NEAR(base, truth.HeightAt(-3, 5) - 0.18, 1e-9);
  }
  EXPECT_TRUE(plant_found);
  ASSERT_EQ(w.actors.size(), 2u);
  const auto* person = dynamic_cast<const Person*>(w.actors[0].get());
  ASSERT_NE(person, nullptr);
  EXPECT_NEAR(person->StateAt(4.0).x_m, 2.0, 1e-6);  // 0.5 m/s along +x
  EXPECT_TRUE(w.textures.count("person0_shirt"));
  const auto* van = dynamic_cast<const Van*>(w.actors[1].get());
  ASSERT_NE(van, nullptr);
  EXPECT_NEAR(van->PositionAt(3.0).x(), 20 - 4 * 2.0, 1e-9);
  ASSERT_TRUE(w.geodetic_origin);
  EXPECT_DOUBLE_EQ(w.geodetic_origin->alt_m, 220);
}

TEST(WorldFileTest, ShippedScenarioFilesDriveAndRender) {
  for (const char* name : {"office.json", "yard.json"}) {
    const std::filesystem::path path = kWorlds / name;
    const Scenario s = MakeScenario(path.string(), 2);
    EXPECT_FALSE(s.teleop.empty()) << name;
    SessionOptions o;
    o.seed = 2;
    o.width_px = 160;
    o.height_px = 120;
    SimSession session(s, o);
    SimFrame frame = session.Step(0.3, 0.0);
    for (int k = 0; k < 5; ++k) frame = session.Step(0.3, 0.0);
    ASSERT_EQ(frame.images.size(), 1u);
    cv::Scalar mean, sd;
    cv::meanStdDev(frame.images[0], mean, sd);
    EXPECT_GT(sd[0], 8.0) << name << ": a textured view, not a blank one";
    EXPECT_GT(frame.truth.x_m, s.start.x_m + 0.03) << name;
  }
}

// "floor_reflectivity": the floor planes (z = 0) mirror the wall; above the wall's base
// nothing changes.
TEST(WorldFileTest, PolishedFloorMirrorsTheWallBelowItsBase) {
  std::string text = kWallWorld;
  text.insert(1, R"("floor_reflectivity": 0.35,)");
  const World polished = ParseWorld(text, "w.json", 1);
  const World matt = ParseWorld(kWallWorld, "w.json", 1);
  EXPECT_FLOAT_EQ(polished.floor_reflectivity, 0.35f);
  EXPECT_EQ(matt.floor_reflectivity, 0.0f);
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(160, 120, 60.0);
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(Pose2{0, 0.1, 0}, DefaultCameraMount());
  auto render = [&](const World& w) {
    Renderer r(160, 120);
    AddWorldToRenderer(w, &r);
    EXPECT_FLOAT_EQ(r.floor_reflectivity(), w.floor_reflectivity);
    cv::Mat grey;
    cv::cvtColor(r.Render(world_from_camera, cam), grey, cv::COLOR_BGR2GRAY);
    return grey;
  };
  const cv::Mat a = render(polished), b = render(matt);
  // The wall's face is x = 2.9 (3 m, 0.2 m thick); its base row in the middle column.
  const double base = cam.Project(world_from_camera.inverse() * Eigen::Vector3d(2.9, 0.1, 0))->y();
  const int above = static_cast<int>(std::floor(base)) - 1;
  EXPECT_EQ(cv::norm(a.rowRange(0, above), b.rowRange(0, above), cv::NORM_INF), 0.0);
  const cv::Range below(static_cast<int>(std::ceil(base)) + 1, a.rows);
  EXPECT_GT(cv::norm(a.rowRange(below), b.rowRange(below), cv::NORM_L1) / (below.size() * a.cols), 3.0);
}

TEST(WorldFileTest, BadFilesNameTheKey) {
  auto err = [](const std::string& text) {
    return InputErrorOf([&] { ParseWorld(text, "bad.json"); });
  };
  const std::string tex = R"("textures": {"w": {"kind": "brick"}, "g": {"kind": "grass"}})";
  EXPECT_THAT(err("{" + tex + R"(, "ground": {"kind": "lava", "draw": {"extent": [0,0,1,1], "texture": "g"}}})"),
              HasSubstr("bad.json: ground.kind: unknown ground kind 'lava'"));
  EXPECT_THAT(err("{" + tex + R"(, "ground": {"kind": "ramp", "extent": [0,0,1,1], "draw": {"extent": [0,0,1,1], "texture": "g"}}})"),
              HasSubstr("ground.extent: not a key of a ramp"));
  EXPECT_THAT(err("{" + tex + R"(, "ground": {"kind": "rough", "extent": [0,0,1,1]}})"),
              HasSubstr("ground.draw: missing"));
  EXPECT_THAT(err("{" + tex + R"(, "ground": {"kind": "rough", "extent": [5,0,1,1], "draw": {"extent": [0,0,1,1], "texture": "g"}}})"),
              HasSubstr("ground.extent: degenerate rectangle"));
  EXPECT_THAT(err("{" + tex + R"(, "walls": [{"start": [0,0], "end": [0,0], "texture": "w"}]})"),
              HasSubstr("walls[0].end: degenerate wall"));
  EXPECT_THAT(err("{" + tex + R"(, "walls": [{"start": [0,0], "end": [5,0], "texture": "w",
                  "doors": [{"offset_m": 1}, {"offset_m": 1.5}]}]})"),
              HasSubstr("bad.json: walls[0]: doors[1]"));
  EXPECT_THAT(err("{" + tex + R"(, "walls": [{"start": [0,0], "end": [5,0], "texture": "w",
                  "doors": [{"offset_m": 1, "state": "half"}]}]})"),
              HasSubstr("walls[0].doors[0].state: unknown door state 'half'"));
  EXPECT_THAT(err("{" + tex + R"(, "walls": [{"start": [0,0], "end": [5,0], "texture": "w",
                  "doors": [{"offset_m": 1, "colour": 3}]}]})"),
              HasSubstr("walls[0].doors[0].colour: unknown key"));
  EXPECT_THAT(err("{" + tex + R"(, "people": [{"shirt": "purple", "path": [[0,0],[1,0]]}]})"),
              HasSubstr("people[0].shirt: unknown shirt 'purple'"));
  EXPECT_THAT(err("{" + tex + R"(, "people": [{"path": [[0,0]]}]})"), HasSubstr("people[0]:"));
  EXPECT_THAT(err("{" + tex + R"(, "cars": [{"position": [0,0], "paint": "w"}]})"),
              HasSubstr("cars[0].glass: no texture named 'glass'"));
  EXPECT_THAT(err("{" + tex + R"(, "plants": [{"position": [0,0], "size_m": -1, "texture": "w"}]})"),
              HasSubstr("plants[0].size_m: must be > 0"));
  EXPECT_THAT(err("{" + tex + R"(, "vans": [{"from": [0,0], "to": [0,0]}]})"), HasSubstr("vans[0]:"));
  EXPECT_THAT(err("{" + tex + R"(, "geodetic_origin": {"lat_deg": 100, "lon_deg": 0}})"),
              HasSubstr("geodetic_origin.lat_deg: must be -90..90"));
  // A world file is not a scenario file, and the other way round.
  EXPECT_THAT(err("{" + tex + R"(, "floor_reflectivity": 1.5})"),
              HasSubstr("bad.json: floor_reflectivity: must be in [0, 0.9]"));
  EXPECT_THAT(err("{" + tex + R"(, "floor_reflectivity": 0.3, "ground": {"kind": "rough", "extent": [0,0,20,20], "draw": {"extent": [0,0,20,20], "texture": "g"}}})"),
              HasSubstr("bad.json: floor_reflectivity: needs the flat floor (no \"ground\")"));
  EXPECT_THAT(err("{" + tex + R"(, "scenario": {}})"), HasSubstr("scenario: unknown key"));
  auto scenario_err = [](const std::string& text) {
    return InputErrorOf([&] { ParseScenarioFile(text, "s.json"); });
  };
  EXPECT_THAT(scenario_err("{" + tex + "}"), HasSubstr("s.json: scenario: missing"));
  EXPECT_THAT(scenario_err("{" + tex + R"(, "scenario": {"start": [0, 0, 0], "teleop": []}})"),
              HasSubstr("scenario.teleop: an array"));
  EXPECT_THAT(scenario_err("{" + tex + R"(, "scenario": {"start": [0, 0], "teleop": [[1, 0, 0.5]]}})"),
              HasSubstr("scenario.start: [x_m, y_m, theta_deg] expected"));
  EXPECT_THAT(scenario_err("{" + tex + R"(, "scenario": {"start": [0, 0, 0], "teleop": [[1, 0, -1]]}})"),
              HasSubstr("scenario.teleop[0][2]: must be > 0"));
  EXPECT_THAT(InputErrorOf([] { MakeScenario("/nonexistent/s.json", 1); }),
              HasSubstr("/nonexistent/s.json: cannot open scenario file"));
}

}  // namespace
}  // namespace otsv::sim
