#include "otsv/sim/door.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

#include "otsv/sim/robot.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"
#include "otsv/sim/sim_camera.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

// A floor and one wall along x at y = 0 facing +y (start at +x: `end` to the viewer's
// right), with the given doors; plain textures of the given colours.
struct TestScene {
  World world;
  std::vector<BuiltDoor> doors;
};

TestScene MakeScene(std::vector<DoorSpec> doors, cv::Scalar wall_bgr, cv::Scalar door_bgr, cv::Scalar frame_bgr) {
  TestScene s;
  World& w = s.world;
  w.textures["wall"] = TextureSpec{TextureKind::kPlaster, 64, 1, wall_bgr};
  w.textures["door"] = TextureSpec{TextureKind::kPlaster, 64, 2, door_bgr};
  w.textures["door_frame"] = TextureSpec{TextureKind::kPlaster, 64, 3, frame_bgr};
  w.textures["floor"] = TextureSpec{TextureKind::kPlaster, 64, 4, {128, 128, 128}};
  AddDoorTextures(9, &w);
  WorldQuad floor;
  floor.corners_m = {Eigen::Vector3d(-6, 0, 0), Eigen::Vector3d(6, 0, 0), Eigen::Vector3d(6, 6, 0),
                     Eigen::Vector3d(-6, 6, 0)};
  floor.texture = "floor";
  w.quads.push_back(floor);
  WallSpec wall;
  wall.start_m = {6, 0};
  wall.end_m = {-6, 0};
  wall.height_m = 2.6;
  wall.floor_texture = "floor";
  s.doors = AddWallWithDoors(wall, doors, &w.quads, "test");
  return s;
}

cv::Mat Grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

// The column of the strongest horizontal gradient |I(x+1) - I(x-1)| in row v within
// [x - 3, x + 3], the centre of the two pixels it lies between: an edge between pixel
// columns c and c + 1 (at c + 0.5 in the pixel-centre convention) peaks at c and c + 1
// alike, so the peak is taken as the mean of the best pair.
double GradientPeak(const cv::Mat& grey, int v, double x) {
  const int lo = std::max(1, static_cast<int>(std::floor(x)) - 3);
  const int hi = std::min(grey.cols - 2, static_cast<int>(std::ceil(x)) + 3);
  double best = -1, where = -1;
  for (int c = lo; c <= hi; ++c) {
    const double g = std::abs(static_cast<double>(grey.at<uchar>(v, c + 1)) - grey.at<uchar>(v, c - 1));
    if (g > best) {
      best = g;
      where = c;
    }
  }
  // Sub-pixel: a parabola through the peak and its neighbours.
  const int c = static_cast<int>(where);
  if (c - 1 >= 1 && c + 1 <= grey.cols - 2) {
    auto gr = [&](int k) { return std::abs(static_cast<double>(grey.at<uchar>(v, k + 1)) - grey.at<uchar>(v, k - 1)); };
    const double a = gr(c - 1), b = gr(c), d = gr(c + 1);
    const double den = a - 2 * b + d;
    if (std::abs(den) > 1e-9) where = c + 0.5 * (a - d) / den;
  }
  return where;
}

Eigen::Isometry3d CameraLookingAt(double x_m, double y_m, double yaw_rad) {
  return WorldFromCamera(Pose2{x_m, y_m, yaw_rad}, DefaultCameraMount());
}

TEST(DoorTest, RenderedVerticalEdgesAreWithinOnePixelOfTheLabels) {
  // A flush door in a contrasting casing, and a flush door without casing, seen straight on
  // and from the side: the gradient peak along a row lies within 1 px of x_l and x_r.
  DoorSpec cased;
  cased.offset_m = 4.0;
  cased.recess_m = 0.0;
  cased.kick_plate_height_m = 0.25;
  // The casing's front edge stands frame_depth_m proud of the labelled wall-plane edge: seen
  // at bearing b from d metres it shifts by f fd sin(b) / d px (0.6 px here at 35 degrees).
  cased.frame_depth_m = 0.01;
  DoorSpec bare = cased;
  bare.offset_m = 7.0;
  bare.frame_width_m = 0.0;
  const TestScene s = MakeScene({cased, bare}, {150, 150, 150}, {40, 50, 60}, {235, 235, 235});
  SimCameraSpec spec;
  SimCamera camera(spec, s.world);
  const PinholeCamera pinhole = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  int checked = 0;
  for (const BuiltDoor& door : s.doors) {
    const double cx = 0.5 * (door.corners_m[1].x() + door.corners_m[3].x());
    for (const double bearing_deg : {0.0, 25.0, -35.0}) {
      const double dist = 2.6;
      const double x = cx + dist * std::sin(bearing_deg * kDeg);
      const double y = dist * std::cos(bearing_deg * kDeg);
      const Eigen::Isometry3d wc = CameraLookingAt(x, y, std::atan2(-y, cx - x));
      const cv::Mat grey = Grey(camera.Capture(wc, {}));
      const auto label = LabelDoor(door, wc, pinhole);
      ASSERT_TRUE(label.has_value());
      ASSERT_TRUE(label->fully_visible) << bearing_deg;
      // No pitch or roll: the edges are exactly vertical (Sec. 5.1's model).
      EXPECT_NEAR(label->corners_px[0].x(), label->corners_px[1].x(), 1e-9);
      // Rows clear of the kick plate, the knob and the hinges (at 0.25, 0.99, 1.73 m).
      for (const double f : {0.3, 0.65}) {
        const int v = static_cast<int>(std::lround(label->y_lb + f * (label->y_lt - label->y_lb)));
        if (v < 1 || v > grey.rows - 2) continue;
        // A pixel centre at x lies on the door when x > x_l, so the step is at x_l - 0.5 ...
        // x_l + 0.5 in the pixel-centre convention; the peak must be within 1 px of x_l.
        EXPECT_NEAR(GradientPeak(grey, v, label->x_l), label->x_l, 1.0) << "x_l, bearing " << bearing_deg;
        EXPECT_NEAR(GradientPeak(grey, v, label->x_r), label->x_r, 1.0) << "x_r, bearing " << bearing_deg;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 12);
}

TEST(DoorTest, RecessShowsTheFarJambAsASlimU) {
  // Sec. 5.3.6: seen from the left, a recessed leaf's right edge lies left of the opening's
  // edge x_r, with the jamb between them; the leaf edge is where the camera model puts it.
  DoorSpec d;
  d.offset_m = 5.0;
  d.recess_m = 0.08;
  d.frame_width_m = 0.0;
  const TestScene s = MakeScene({d}, {200, 200, 200}, {40, 40, 40}, {200, 200, 200});
  SimCamera camera(SimCameraSpec{}, s.world);
  const PinholeCamera pinhole = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  const BuiltDoor& door = s.doors[0];
  const Eigen::Isometry3d wc = CameraLookingAt(door.corners_m[1].x() + 2.0, 1.6, std::atan2(-1.6, -1.6));
  const cv::Mat grey = Grey(camera.Capture(wc, {}));
  const auto label = LabelDoor(door, wc, pinhole);
  ASSERT_TRUE(label && label->fully_visible);
  // The leaf's edge on the far (right) jamb: the opening's right edge pushed back by the recess.
  // The leaf's front corner stands 4 mm clear of the jamb.
  const Eigen::Vector3d towards_left = (door.corners_m[1] - door.corners_m[3]).normalized();
  const Eigen::Vector3d leaf_edge =
      door.corners_m[3] - 0.08 * door.front_normal + 0.004 * towards_left + Eigen::Vector3d(0, 0, 1.0);
  const Eigen::Vector2d e = *pinhole.Project(wc.inverse() * leaf_edge);
  const auto top = *pinhole.Project(wc.inverse() * (door.corners_m[3] + Eigen::Vector3d(0, 0, 1.0)));
  const int v = static_cast<int>(std::lround(e.y()));
  EXPECT_GT(top.x() - e.x(), 3.0) << "the jamb should be a few pixels wide";
  EXPECT_NEAR(GradientPeak(grey, v, e.x()), e.x(), 1.0);
  // Between the two: the jamb, light like the wall's frame, not the dark leaf.
  const int mid = static_cast<int>(std::lround(0.5 * (e.x() + top.x())));
  EXPECT_GT(grey.at<uchar>(v, mid), 120);
  EXPECT_LT(grey.at<uchar>(v, static_cast<int>(std::lround(e.x())) - 3), 80);
}

TEST(DoorTest, GapBelowTheDoorIsBrighterOrDarkerThanTheFloor) {
  // Sec. 5.3.7: just above the bottom edge of a closed door, a strip a few pixels high,
  // brighter than the floor with the light on inside, darker with it off.
  for (const bool light : {true, false}) {
    DoorSpec d;
    d.offset_m = 5.0;
    d.recess_m = 0.03;
    d.gap_m = 0.025;
    d.light_inside = light;
    const TestScene s = MakeScene({d}, {150, 150, 150}, {150, 160, 170}, {220, 220, 220});
    SimCamera camera(SimCameraSpec{}, s.world);
    const PinholeCamera pinhole = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
    const BuiltDoor& door = s.doors[0];
    const double cx = 0.5 * (door.corners_m[1].x() + door.corners_m[3].x());
    const Eigen::Isometry3d wc = CameraLookingAt(cx, 1.5, -0.5 * std::numbers::pi);
    const cv::Mat grey = Grey(camera.Capture(wc, {}));
    const auto label = LabelDoor(door, wc, pinhole);
    ASSERT_TRUE(label && label->fully_visible);
    const int u = static_cast<int>(std::lround(0.5 * (label->x_l + label->x_r)));
    const int yb = static_cast<int>(std::lround(label->y_lb));
    const double floor_level = grey.at<uchar>(yb + 12, u);
    int strip = 0;
    for (int v = yb - 10; v <= yb; ++v) {
      const double g = grey.at<uchar>(v, u);
      strip += light ? g > floor_level + 40 : g < floor_level - 40;
    }
    EXPECT_GE(strip, 2) << (light ? "light" : "dark") << " gap, floor " << floor_level;
    EXPECT_LE(strip, 6) << "a few pixels, not a band";
  }
}

TEST(DoorTest, WallPiecesNeverCoverAnOpening) {
  DoorSpec a, b;
  a.offset_m = 1.0;
  b.offset_m = 3.0;
  b.width_m = 1.1;
  std::vector<WorldQuad> quads;
  WallSpec wall;
  wall.start_m = {0, 0};
  wall.end_m = {6, 0};
  const auto doors = AddWallWithDoors(wall, {a, b}, &quads);
  ASSERT_EQ(doors.size(), 2u);
  int wall_pieces = 0;
  for (const WorldQuad& q : quads) {
    if (q.texture != "wall") continue;
    ++wall_pieces;
    double u0 = 1e9, u1 = -1e9, z0 = 1e9, z1 = -1e9;
    for (const auto& c : q.corners_m) {
      EXPECT_NEAR(c.y(), 0.0, 1e-12);  // in the wall plane
      u0 = std::min(u0, c.x());
      u1 = std::max(u1, c.x());
      z0 = std::min(z0, c.z());
      z1 = std::max(z1, c.z());
    }
    for (const BuiltDoor& d : doors) {
      const double du0 = std::min(d.corners_m[0].x(), d.corners_m[2].x());
      const double du1 = std::max(d.corners_m[0].x(), d.corners_m[2].x());
      const bool overlap = u0 < du1 - 1e-9 && u1 > du0 + 1e-9 && z0 < d.height_m - 1e-9;
      EXPECT_FALSE(overlap) << "a wall piece covers a door";
    }
  }
  EXPECT_EQ(wall_pieces, 5);  // three columns and two lintels
  // Corners: lt, lb, rt, rb; left as seen from the front (normal -y here: end is at +x).
  EXPECT_NEAR(doors[0].front_normal.y(), -1.0, 1e-12);
  EXPECT_NEAR(doors[0].corners_m[1].x(), 1.0, 1e-12);
  EXPECT_NEAR(doors[0].corners_m[3].x(), 1.96, 1e-12);
  EXPECT_NEAR(doors[0].corners_m[0].z(), 2.03, 1e-12);
  EXPECT_NEAR(doors[0].corners_m[1].z(), 0.0, 1e-12);
}

TEST(DoorTest, BadDoorsNameTheDoorAndField) {
  WallSpec wall;
  std::vector<WorldQuad> quads;
  DoorSpec a, b;
  a.offset_m = 1.0;
  b.offset_m = 1.5;
  EXPECT_THAT(testing::InputErrorOf([&] { AddWallWithDoors(wall, {a, b}, &quads, "w.json"); }),
              HasSubstr("w.json: doors[1].offset_m: overlaps doors[0]"));
  DoorSpec far = a;
  far.offset_m = 4.5;
  EXPECT_THAT(testing::InputErrorOf([&] { AddWallWithDoors(wall, {far}, &quads, "w.json"); }),
              HasSubstr("doors[0].offset_m: the door and its frame"));
  DoorSpec deep = a;
  deep.recess_m = 0.2;
  EXPECT_THAT(testing::InputErrorOf([&] { AddWallWithDoors(wall, {deep}, &quads, "w.json"); }),
              HasSubstr("doors[0].recess_m"));
  DoorSpec ajar = a;
  ajar.state = DoorState::kAjar;
  ajar.open_angle_deg = 80;
  EXPECT_THAT(testing::InputErrorOf([&] { AddWallWithDoors(wall, {ajar}, &quads, "w.json"); }),
              HasSubstr("doors[0].open_angle_deg"));
}

TEST(DoorTest, FloorHomographyMapsFloorPointsToTheirPixels) {
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  const Pose2 pose{1.3, -0.7, 0.4};
  const Eigen::Isometry3d wc = WorldFromCamera(pose, DefaultCameraMount());
  Eigen::Isometry3d wf = Eigen::Isometry3d::Identity();
  wf.linear() = Eigen::AngleAxisd(pose.theta_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  wf.translation() = Eigen::Vector3d(pose.x_m, pose.y_m, 0);
  const Eigen::Matrix3d h = ImageFromFloorHomography(wc, wf, cam);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(1.5, 0.2), Eigen::Vector2d(3.0, -1.0), Eigen::Vector2d(6, 2)}) {
    const Eigen::Vector3d world = wf * Eigen::Vector3d(p.x(), p.y(), 0);
    const Eigen::Vector2d px = *cam.Project(wc.inverse() * world);
    const Eigen::Vector3d hp = h * Eigen::Vector3d(p.x(), p.y(), 1);
    EXPECT_NEAR(hp.x() / hp.z(), px.x(), 1e-9);
    EXPECT_NEAR(hp.y() / hp.z(), px.y(), 1e-9);
    const Eigen::Vector3d back = h.inverse() * Eigen::Vector3d(px.x(), px.y(), 1);
    EXPECT_NEAR(back.x() / back.z(), p.x(), 1e-9);
    EXPECT_NEAR(back.y() / back.z(), p.y(), 1e-9);
  }
}

TEST(CorridorDoorsTest, TwentyFiveDoorsTwoSideCamerasAndDoorsInView) {
  const Scenario s = MakeScenario("corridor_doors", 3);
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].name, "left");
  EXPECT_EQ(s.cameras[1].name, "right");
  EXPECT_NEAR(s.cameras[0].mount.yaw_rad, 0.5 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(s.cameras[1].mount.yaw_rad, -0.5 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(s.cameras[0].mount.z_m, 0.30, 1e-12);
  const std::vector<BuiltDoor> doors = CorridorDoors(3);
  ASSERT_EQ(doors.size(), 25u);
  double x_max = -1e9, y_max = -1e9;
  for (const BuiltDoor& d : doors) {
    EXPECT_NEAR(d.width_m, 0.96, 0.08);
    x_max = std::max(x_max, d.corners_m[1].x());
    y_max = std::max(y_max, d.corners_m[1].y());
  }
  EXPECT_GT(x_max, 35.0);  // along the 40 m leg ...
  EXPECT_GT(y_max, 10.0);  // ... and round the turn
  // Standing on the path beside the first door of the south wall, the right camera sees
  // it whole, its lintel out of view (a camera 30 cm up, 1.2 m from the wall).
  const BuiltDoor& d = doors[0];
  const double cx = 0.5 * (d.corners_m[1].x() + d.corners_m[3].x());
  SessionOptions o;
  o.start = Pose2{cx, 0.0, 0.0};
  SimSession session(MakeScenario("corridor_doors", 3), o);
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, s.hfov_deg);
  const auto label = LabelDoor(d, session.WorldFromCamera(1), cam);
  ASSERT_TRUE(label.has_value());
  EXPECT_TRUE(label->fully_visible);
  EXPECT_FALSE(label->lintel_visible);
  EXPECT_EQ(session.frame().images.size(), 2u);
  // The teleop script covers both legs: about 37.8 m + 14 m.
  ASSERT_GE(s.teleop.size(), 2u);
  EXPECT_NEAR(s.teleop.back().y_m, 14.0, 0.5);
}

}  // namespace
}  // namespace otsv::sim
