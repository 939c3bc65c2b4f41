#include "otsv/sim/omni_camera.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "otsv/sim/renderer.h"
#include "otsv/sim/session.h"
#include "otsv/sim/sim_camera.h"

namespace otsv::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A direction in the omni frame (x right, y backward, z down) from the robot's azimuth
// (0 ahead, positive to the left) and elevation (positive up).
Eigen::Vector3d Direction(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * kDeg, e = elevation_deg * kDeg;
  const Eigen::Vector3d forward(0, -1, 0), left(-1, 0, 0), up(0, 0, -1);
  return std::cos(e) * (std::cos(a) * forward + std::sin(a) * left) + std::sin(e) * up;
}

TEST(OmniCameraTest, DonutGeometry) {
  const OmniCamera cam(320, 240);
  // The outer rim one pixel inside the shorter side; the horizon at f / xi.
  EXPECT_NEAR(cam.outer_radius_px(), 119.0, 1e-9);
  EXPECT_GT(cam.inner_radius_px(), 5.0);
  EXPECT_LT(cam.inner_radius_px(), cam.horizon_radius_px());
  const Eigen::Vector2d ahead = *cam.Project(Direction(0, 0));
  EXPECT_NEAR(ahead.x(), cam.cx_px(), 1e-9);
  EXPECT_NEAR(ahead.y(), cam.cy_px() - cam.horizon_radius_px(), 1e-9);  // ahead: at the top
  const Eigen::Vector2d behind = *cam.Project(Direction(180, 10));
  EXPECT_GT(behind.y(), cam.cy_px());  // behind: the bottom half (Sec. 3.4.3)
  const Eigen::Vector2d right = *cam.Project(Direction(-90, 0));
  EXPECT_GT(right.x(), cam.cx_px() + 50);  // the robot's right at the image's right
  // Outside the elevation band, nothing.
  EXPECT_FALSE(cam.Project(Direction(0, 40)));
  EXPECT_FALSE(cam.Project(Direction(0, -70)));
  EXPECT_FALSE(cam.Project(Eigen::Vector3d::Zero()));
  // Unproject inverts Project.
  for (double a = -180; a < 180; a += 37) {
    for (double e = -45; e <= 25; e += 14) {
      const Eigen::Vector3d d = Direction(a, e);
      const auto px = cam.Project(3.0 * d);
      ASSERT_TRUE(px);
      const auto ray = cam.Unproject(*px);
      ASSERT_TRUE(ray);
      EXPECT_LT((*ray - d).norm(), 1e-9) << a << " " << e;
    }
  }
  // The front half: only rows at or above the centre, about half the donut.
  const cv::Mat front = cam.FrontHalfMask();
  EXPECT_EQ(cv::countNonZero(front.rowRange(static_cast<int>(cam.cy_px()) + 1, 240)), 0);
  const double ring = std::numbers::pi * (std::pow(cam.outer_radius_px(), 2) - std::pow(cam.inner_radius_px(), 2));
  EXPECT_NEAR(cv::countNonZero(front), 0.5 * ring, 0.02 * ring);
}

TEST(OmniCameraTest, BadOptionsThrow) {
  OmniCameraOptions o;
  o.elevation_max_deg = 40;  // above what the side faces cover
  EXPECT_THROW(OmniCamera(320, 240, o), std::invalid_argument);
  o = {};
  o.xi = 0.3;  // the rim at 30 degrees would project to infinity
  EXPECT_THROW(OmniCamera(320, 240, o), std::invalid_argument);
  EXPECT_THROW(OmniCamera(8, 240), std::invalid_argument);
}

// Bright landmarks in many directions, across face seams, below and above the horizon and
// behind: each rendered blob's centroid within 1 px of where Project puts its centre.
TEST(OmniCameraTest, RenderedLandmarksLandWhereProjectSays) {
  const OmniCamera cam(320, 240);
  Renderer r(cam.face_camera().width_px, cam.face_camera().height_px);
  const int white = r.AddTexture(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(255)));
  const double pairs[][2] = {{0, 0},    {45, 10},  {-45, -20}, {90, 20},  {135, -5},
                             {180, 15}, {-120, 5}, {20, -40},  {-70, -30}, {160, -38}};
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : pairs) {
    const Eigen::Vector3d d = Direction(p[0], p[1]);
    const Eigen::Vector3d centre = 4.0 * d;
    // A square facing the camera, 12 cm across.
    const Eigen::Vector3d a = d.cross(Eigen::Vector3d::UnitZ()).normalized() * 0.06;
    const Eigen::Vector3d b = d.cross(a).normalized() * 0.06;
    TexturedQuad q;
    q.corners = {centre - a - b, centre + a - b, centre + a + b, centre - a + b};
    q.texture = white;
    r.AddQuad(q);
    points.push_back(centre);
  }
  const cv::Mat img = cam.Render(&r, Eigen::Isometry3d::Identity());
  ASSERT_EQ(img.size(), cv::Size(320, 240));
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  for (const auto& p : points) {
    const Eigen::Vector2d expected = *cam.Project(p);
    const cv::Rect box(static_cast<int>(expected.x()) - 7, static_cast<int>(expected.y()) - 7, 15, 15);
    const cv::Rect clipped = box & cv::Rect(0, 0, 320, 240);
    cv::Mat patch;
    grey(clipped).convertTo(patch, CV_64F);
    const cv::Moments m = cv::moments(patch, false);
    ASSERT_GT(m.m00, 255.0) << p.transpose();
    EXPECT_NEAR(m.m10 / m.m00 + clipped.x, expected.x(), 1.0) << p.transpose();
    EXPECT_NEAR(m.m01 / m.m00 + clipped.y, expected.y(), 1.0) << p.transpose();
  }
  // Outside the donut: black.
  EXPECT_EQ(grey.at<unsigned char>(0, 0), 0);
  EXPECT_EQ(grey.at<unsigned char>(static_cast<int>(cam.cy_px()), static_cast<int>(cam.cx_px())), 0);
}

// Through SimSession with --camera omni: run.json's camera is Mei's model with its xi,
// the mount turned to the mirror frame, and a landmark ahead shows where the session's
// own camera pose and Project put it, in the top half.
TEST(OmniCameraTest, SessionWithTheOmniCameraModel) {
  Scenario s;
  s.name = "omni_test";
  s.world.background_bgr = cv::Scalar(0, 0, 0);
  s.world.textures["white"] = TextureSpec{TextureKind::kPlaster, 64, 1, {255, 255, 255}};
  WorldQuad q;
  const double x = 5.0, y = 1.0, z = 0.6;  // ahead, a little left, above the camera
  q.corners_m = {Eigen::Vector3d(x, y + 0.08, z - 0.08), Eigen::Vector3d(x, y - 0.08, z - 0.08),
                 Eigen::Vector3d(x, y - 0.08, z + 0.08), Eigen::Vector3d(x, y + 0.08, z + 0.08)};
  q.texture = "white";
  s.world.quads.push_back(q);
  s.start = {0.0, 0.0, 0.3};
  SessionOptions o;
  o.camera = "omni";
  SimSession session(s, o);
  const io::CameraInfo& info = session.cameras().at(0);
  EXPECT_EQ(info.model, io::CameraModel::kOmni);
  ASSERT_EQ(info.distortion.size(), 5u);
  EXPECT_EQ(info.distortion[0], 1.0);
  EXPECT_NEAR(info.mount.pitch_rad, 0.5 * std::numbers::pi, 1e-9);
  std::string error;
  EXPECT_TRUE(info.Check(&error)) << error;
  // The mirror frame: z down, y backward in the world, for the robot's pose.
  const Eigen::Isometry3d world_from_camera = session.WorldFromCamera(0);
  EXPECT_LT((world_from_camera.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-9);
  EXPECT_LT((world_from_camera.linear().col(1) + Eigen::Vector3d(std::cos(0.3), std::sin(0.3), 0)).norm(), 1e-9);
  const Eigen::Vector3d centre(x, y, z);
  const auto expected = session.camera(0).Project(world_from_camera.inverse() * centre);
  ASSERT_TRUE(expected);
  EXPECT_LT(expected->y(), info.cy_px);  // ahead: the top half
  cv::Mat grey;
  cv::cvtColor(session.frame().images[0], grey, cv::COLOR_BGR2GRAY);
  const cv::Rect box(static_cast<int>(expected->x()) - 7, static_cast<int>(expected->y()) - 7, 15, 15);
  cv::Mat patch;
  grey(box).convertTo(patch, CV_64F);
  const cv::Moments m = cv::moments(patch, false);
  ASSERT_GT(m.m00, 255.0);
  EXPECT_NEAR(m.m10 / m.m00 + box.x, expected->x(), 1.0);
  EXPECT_NEAR(m.m01 / m.m00 + box.y, expected->y(), 1.0);

  SimCameraSpec spec;
  spec.model = "fisheye";
  EXPECT_FALSE(spec.Check(&error));
  EXPECT_NE(error.find("omni"), std::string::npos);
}

}  // namespace
}  // namespace otsv::sim
