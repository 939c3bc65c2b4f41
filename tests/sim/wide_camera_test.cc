#include "otsv/sim/wide_camera.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

#include "otsv/sim/renderer.h"

namespace otsv::sim {
namespace {

TEST(WideCameraTest, BordersAreAtHalfTheFieldOfView) {
  const WideCamera cam(320, 240, 110.0);
  // A ray 55 degrees to the right lands on the right border (pixel centre 319 + 0.5).
  const double a = 55.0 * std::numbers::pi / 180.0;
  const auto p = cam.Project({std::sin(a), 0.0, std::cos(a)});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 319.5, 1e-6);
  EXPECT_NEAR(p->y(), cam.cy_px(), 1e-9);
  // The render camera covers the corners, wider than 110 degrees.
  EXPECT_GT(cam.render_camera().width_px, 320);
  EXPECT_FALSE(cam.Project({0, 0, -1}));
}

TEST(WideCameraTest, RenderedPointsLandWhereTheModelProjects) {
  // Small white squares at several field angles, up to 50 degrees off axis: each rendered
  // blob's centroid must be within 1 px of the model's projection of its centre.
  const WideCamera cam(320, 240, 110.0);
  const PinholeCamera& src = cam.render_camera();
  Renderer r(src.width_px, src.height_px);
  const int white = r.AddTexture(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(255)));
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 3}, {2.5, 0.2, 3}, {-2.0, -1.2, 2.5}, {1.5, 1.5, 2.0}};
  for (const auto& p : points) {
    // A square facing the camera, 4 cm across.
    const Eigen::Vector3d n = p.normalized();
    const Eigen::Vector3d a = n.cross(Eigen::Vector3d::UnitY()).normalized() * 0.02;
    const Eigen::Vector3d b = n.cross(a).normalized() * 0.02;
    TexturedQuad q;
    q.corners = {p - a - b, p + a - b, p + a + b, p - a + b};
    q.texture = white;
    r.AddQuad(q);
  }
  const cv::Mat wide = cam.Distort(r.Render(Eigen::Isometry3d::Identity(), src));
  ASSERT_EQ(wide.size(), cv::Size(320, 240));
  cv::Mat grey, mask;
  cv::cvtColor(wide, grey, cv::COLOR_BGR2GRAY);
  for (const auto& p : points) {
    const Eigen::Vector2d expected = *cam.Project(p);
    const cv::Rect box(static_cast<int>(expected.x()) - 8, static_cast<int>(expected.y()) - 8, 17, 17);
    const cv::Moments m = cv::moments(grey(box & cv::Rect(0, 0, 320, 240)), false);
    ASSERT_GT(m.m00, 0) << p.transpose();
    const double u = m.m10 / m.m00 + std::max(box.x, 0), v = m.m01 / m.m00 + std::max(box.y, 0);
    EXPECT_NEAR(u, expected.x(), 1.0) << p.transpose();
    EXPECT_NEAR(v, expected.y(), 1.0) << p.transpose();
  }
}

TEST(WideCameraTest, StraightEdgesBendTowardsTheBorder) {
  // The image of a vertical 3D line off the axis is not straight: its column at the top of
  // the image differs from its column at the centre row by several pixels.
  const WideCamera cam(320, 240, 110.0);
  const auto mid = cam.Project({2.0, 0.0, 2.0});
  const auto high = cam.Project({2.0, -1.5, 2.0});
  ASSERT_TRUE(mid && high);
  EXPECT_LT(high->x(), mid->x() - 5.0);
}

}  // namespace
}  // namespace otsv::sim
