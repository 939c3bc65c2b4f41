#include "otsv/sim/ground.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

#include "otsv/sim/renderer.h"
#include "otsv/sim/robot.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(RampGroundTest, BodyPoseOnTheSlopeHasTheRampsSlope) {
  const RampGround ramp{RampOptions{}};  // down 1 m over s = 8..16, up over s = 24..32
  const double slope = std::atan(1.0 / 8.0);
  // Heading along the ramp in the middle of the way down: nose down (pitch > 0), level.
  PoseRpy down = BodyPoseOnGround(&ramp, Pose2{12.0, 3.0, 0.0});
  EXPECT_NEAR(down.pitch_rad, slope, 1e-9);
  EXPECT_NEAR(down.roll_rad, 0.0, 1e-12);
  EXPECT_NEAR(down.z_m, -0.5, 1e-9);
  // On the way up: nose up.
  PoseRpy up = BodyPoseOnGround(&ramp, Pose2{28.0, -2.0, 0.0});
  EXPECT_NEAR(up.pitch_rad, -slope, 1e-9);
  // Across the slope facing north: the left side (west, uphill) is up, roll > 0.
  PoseRpy across = BodyPoseOnGround(&ramp, Pose2{12.0, 0.0, 0.5 * std::numbers::pi});
  EXPECT_NEAR(across.roll_rad, slope, 1e-9);
  EXPECT_NEAR(across.pitch_rad, 0.0, 1e-9);
  // Flat at the top and the bottom.
  EXPECT_EQ(ramp.HeightAt(2.0, 5.0), 0.0);
  EXPECT_NEAR(ramp.HeightAt(20.0, -5.0), -1.0, 1e-12);
  EXPECT_EQ(ramp.HeightAt(50.0, 0.0), 0.0);
}

TEST(RampGroundTest, BreaksAreRoundedSmoothly) {
  const RampGround ramp{RampOptions{}};
  double previous_slope = ramp.SlopeAlong(-1.0);
  for (double s = -1.0; s < 41.0; s += 0.01) {
    const double slope = ramp.SlopeAlong(s);
    // C1: the slope changes by at most (1/8) / round_m per metre.
    EXPECT_LE(std::abs(slope - previous_slope), 0.125 / 2.0 * 0.01 + 1e-9) << s;
    // The slope is the height's derivative.
    const double numeric = (ramp.HeightAlong(s + 1e-5) - ramp.HeightAlong(s - 1e-5)) / 2e-5;
    EXPECT_NEAR(slope, numeric, 1e-6) << s;
    previous_slope = slope;
  }
  // A heading turns the ramp: s runs north.
  RampOptions north;
  north.heading_rad = 0.5 * std::numbers::pi;
  const RampGround turned(north);
  EXPECT_NEAR(turned.HeightAt(-7.0, 12.0), -0.5, 1e-9);
}

TEST(RampGroundTest, BadOptionsAreRefusedClearly) {
  RampOptions o;
  o.keys = {{0, 0}, {1, 1}};  // a segment shorter than round_m = 2
  EXPECT_THAT(testing::InputErrorOf([&] { RampGround g(o); }), HasSubstr("ramp: keys must increase"));
  o.keys = {{0, 0}};
  EXPECT_THAT(testing::InputErrorOf([&] { RampGround g(o); }), HasSubstr("at least two keys"));
}

RoughOptions Rough() {
  RoughOptions o;
  o.seed = 11;
  o.x0_m = -6;
  o.y0_m = -7;
  o.x1_m = 30;
  o.y1_m = 22;
  return o;
}

TEST(RoughGroundTest, RollAndTiltStayWithinFiveDegrees) {
  const RoughGround rough(Rough());
  // Everywhere in the rectangle, at every heading: roll and pitch below 5 degrees.
  double max_tilt = 0.0, max_slope = 0.0;
  for (double x = -6; x <= 30; x += 0.2) {
    for (double y = -7; y <= 22; y += 0.2) {
      max_slope = std::max(max_slope, rough.GradientAt(x, y).norm());
      for (double heading : {0.0, 0.7, 1.6, 2.5}) {
        const PoseRpy b = BodyPoseOnGround(&rough, Pose2{x, y, heading});
        max_tilt = std::max({max_tilt, std::abs(b.roll_rad), std::abs(b.pitch_rad)});
      }
    }
  }
  EXPECT_LE(max_tilt, 5.0 * kDeg);
  EXPECT_GE(max_tilt, 3.0 * kDeg);  // and rough: close to the limit somewhere
  EXPECT_LE(std::atan(max_slope), 4.8 * kDeg + 1e-6);
  // Flat outside the rectangle, deterministic for a seed.
  EXPECT_EQ(rough.HeightAt(-6.5, 0), 0.0);
  EXPECT_EQ(rough.HeightAt(10, 40), 0.0);
  const RoughGround again(Rough());
  EXPECT_EQ(rough.HeightAt(3.3, 4.4), again.HeightAt(3.3, 4.4));
  RoughOptions other = Rough();
  other.seed = 12;
  EXPECT_NE(rough.HeightAt(3.3, 4.4), RoughGround(other).HeightAt(3.3, 4.4));
}

TEST(GroundTessellationTest, RoughCellsLieOnTheGroundAndAreNearlyPlanar) {
  const RoughGround rough(Rough());
  GroundTessellation t;
  t.x0_m = -20;
  t.y0_m = -20;
  t.x1_m = 40;
  t.y1_m = 30;
  t.cell_m = 0.5;
  t.texture = "grass";
  const std::vector<WorldQuad> quads = TessellateGround(rough, t);
  double area = 0.0, worst = 0.0;
  for (const WorldQuad& q : quads) {
    for (const auto& c : q.corners_m) EXPECT_NEAR(c.z(), rough.HeightAt(c.x(), c.y()), 1e-12);
    worst = std::max(worst, QuadNonPlanarity(q));
    area += (q.corners_m[2].x() - q.corners_m[0].x()) * (q.corners_m[2].y() - q.corners_m[0].y());
  }
  EXPECT_NEAR(area, 60.0 * 50.0, 1e-6);  // the rectangle, once
  // Drawn within 5 mm of the model: two triangles of a cell whose fourth corner is d off
  // the plane of the others stray from the best plane by d / 4.
  EXPECT_LE(worst / 4, 0.005);
  // The flat surroundings merge into a few large quads: far fewer than the 12000 cells.
  EXPECT_LT(quads.size(), 72u * 58u + 200u);
}

TEST(GroundTessellationTest, RampIsFewPlanarQuadsWithTexturesPerCell) {
  const RampGround ramp{RampOptions{}};
  GroundTessellation t;
  t.x0_m = -10;
  t.y0_m = -10;
  t.x1_m = 50;
  t.y1_m = 10;
  t.cell_m = 0.5;
  t.texture_at = [](double, double y) -> std::string { return std::abs(y) < 1.5 ? "walk" : "grass"; };
  const std::vector<WorldQuad> quads = TessellateGround(ramp, t);
  EXPECT_LT(quads.size(), 150u);
  for (const WorldQuad& q : quads) {
    EXPECT_LE(QuadNonPlanarity(q), 1e-9);
    const double y = 0.5 * (q.corners_m[0].y() + q.corners_m[2].y());
    EXPECT_EQ(q.texture, std::abs(y) < 1.5 ? "walk" : "grass");
    // A whole number of tiles along the first edge: textures continue across cells.
    const double repeats = (q.corners_m[1] - q.corners_m[0]).norm() / q.tile_m;
    EXPECT_NEAR(repeats, std::round(repeats), 1e-9);
  }
  GroundTessellation bad = t;
  bad.cell_m = 0;
  EXPECT_THAT(testing::InputErrorOf([&] { TessellateGround(ramp, bad); }), HasSubstr("cell_m"));
}

// The camera of a robot on the slope sees a landmark where the camera model, at the body
// pose BodyPoseOnGround gives, projects it: a white square standing ahead and one lying
// on the slope itself, on the drawn ramp.
TEST(GroundRenderTest, LandmarksOnTheRampLandWhereTheBodyPoseProjects) {
  const RampGround ramp{RampOptions{}};
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  Renderer r(320, 240);
  const int grey = r.AddTexture(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(60)));
  const int white = r.AddTexture(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(255)));
  GroundTessellation t;
  t.x0_m = -5;
  t.y0_m = -10;
  t.x1_m = 45;
  t.y1_m = 10;
  t.texture = "grey";
  for (const WorldQuad& q : TessellateGround(ramp, t)) r.AddQuad(ToTexturedQuad(q, {{"grey", grey}}));
  const Pose2 robot{10.0, 0.0, 0.0};  // on the way down
  const PoseRpy body = BodyPoseOnGround(&ramp, robot);
  ASSERT_GT(body.pitch_rad, 5 * kDeg);
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(body, DefaultCameraMount());
  // Upright, facing the robot, 10 cm square, 0.3 m above the slope at s = 14.
  const Eigen::Vector3d standing(14.0, 0.6, ramp.HeightAt(14.0, 0.6) + 0.3);
  TexturedQuad up;
  up.corners = {standing + Eigen::Vector3d(0, 0.05, -0.05), standing + Eigen::Vector3d(0, -0.05, -0.05),
                standing + Eigen::Vector3d(0, -0.05, 0.05), standing + Eigen::Vector3d(0, 0.05, 0.05)};
  up.texture = white;
  r.AddQuad(up);
  // Lying on the slope (2 mm above it), 30 cm square, at s = 12.5.
  TexturedQuad flat;
  const double s = 12.5, half = 0.15;
  auto on_slope = [&](double ds, double dy) {
    return Eigen::Vector3d(s + ds, -0.5 + dy, ramp.HeightAt(s + ds, 0) + 0.002);
  };
  flat.corners = {on_slope(-half, -half), on_slope(half, -half), on_slope(half, half), on_slope(-half, half)};
  flat.texture = white;
  r.AddQuad(flat);
  const cv::Mat img = r.Render(world_from_camera, cam);
  cv::Mat grey_img;
  cv::cvtColor(img, grey_img, cv::COLOR_BGR2GRAY);
  const Eigen::Vector3d flat_centre = on_slope(0, 0);
  for (const Eigen::Vector3d& p : {standing, flat_centre}) {
    const auto expected = cam.Project(world_from_camera.inverse() * p);
    ASSERT_TRUE(expected);
    const cv::Rect box(static_cast<int>(expected->x()) - 15, static_cast<int>(expected->y()) - 15, 31, 31);
    cv::Mat blob = grey_img(box & cv::Rect(0, 0, 320, 240)) > 160;
    const cv::Moments m = cv::moments(blob, true);
    ASSERT_GT(m.m00, 4) << p.transpose();
    // The centroid of a projected square is not exactly the projection of its centre
    // (perspective), but well within a pixel at these sizes.
    EXPECT_NEAR(m.m10 / m.m00 + std::max(box.x, 0), expected->x(), 1.0) << p.transpose();
    EXPECT_NEAR(m.m01 / m.m00 + std::max(box.y, 0), expected->y(), 1.0) << p.transpose();
  }
}

}  // namespace
}  // namespace otsv::sim
