#include "otsv/sim/renderer.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <memory>
#include <thread>
#include <vector>

namespace otsv::sim {
namespace {

cv::Mat Solid(const cv::Scalar& bgr) { return cv::Mat(4, 4, CV_8UC3, bgr); }

// A quad in the plane z = depth (camera at the origin looking down +z), axis-aligned.
TexturedQuad Rect(double x0, double y0, double x1, double y1, double depth, int texture) {
  TexturedQuad q;
  q.corners = {Eigen::Vector3d(x0, y0, depth), Eigen::Vector3d(x1, y0, depth),
               Eigen::Vector3d(x1, y1, depth), Eigen::Vector3d(x0, y1, depth)};
  q.texture = texture;
  return q;
}

TEST(RendererTest, EdgesLandWherePinholeProjects) {
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  Renderer r(320, 240);
  const int white = r.AddTexture(Solid({255, 255, 255}));
  const double x0 = -0.3137, y0 = -0.2519, x1 = 0.2211, y1 = 0.1573, z = 2.0;
  r.AddQuad(Rect(x0, y0, x1, y1, z, white));
  const cv::Mat img = r.Render(Eigen::Isometry3d::Identity(), cam);
  ASSERT_EQ(img.type(), CV_8UC3);
  const Eigen::Vector2d tl = *cam.Project({x0, y0, z});
  const Eigen::Vector2d br = *cam.Project({x1, y1, z});
  // A pixel is drawn when its centre is inside the quad, so the first white column b of
  // a row satisfies b - 1 < u_left <= b: the edge is where the camera model puts it, to
  // the pixel-centre convention.
  const int row = static_cast<int>(std::round(0.5 * (tl.y() + br.y())));
  const int col = static_cast<int>(std::round(0.5 * (tl.x() + br.x())));
  int first = -1, last = -1;
  for (int u = 0; u < img.cols; ++u) {
    if (img.at<cv::Vec3b>(row, u)[1] > 128) {
      if (first < 0) first = u;
      last = u;
    }
  }
  EXPECT_GT(first, tl.x() - 1e-9);
  EXPECT_LE(first - 1, tl.x());
  EXPECT_GT(last + 1, br.x() - 1e-9);
  EXPECT_LE(last, br.x());
  int top = -1, bottom = -1;
  for (int v = 0; v < img.rows; ++v) {
    if (img.at<cv::Vec3b>(v, col)[1] > 128) {
      if (top < 0) top = v;
      bottom = v;
    }
  }
  EXPECT_GT(top, tl.y() - 1e-9);
  EXPECT_LE(top - 1, tl.y());
  EXPECT_GT(bottom + 1, br.y() - 1e-9);
  EXPECT_LE(bottom, br.y());
}

TEST(RendererTest, MovedCameraSeesTheSamePointProjected) {
  // A small square around a world point, seen from a camera that is moved and turned: the
  // square's centre must be rendered at the projection of that point.
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 70.0);
  Renderer r(320, 240);
  const int white = r.AddTexture(Solid({255, 255, 255}));
  const Eigen::Vector3d p_world(1.2, -0.4, 5.0);
  const double s = 0.05;
  TexturedQuad q;
  q.corners = {p_world + Eigen::Vector3d(-s, -s, 0), p_world + Eigen::Vector3d(s, -s, 0),
               p_world + Eigen::Vector3d(s, s, 0), p_world + Eigen::Vector3d(-s, s, 0)};
  q.texture = white;
  r.AddQuad(q);
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.translate(Eigen::Vector3d(0.3, 0.1, -0.5));
  world_from_camera.rotate(Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY()));
  world_from_camera.rotate(Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX()));
  const cv::Mat img = r.Render(world_from_camera, cam);
  const Eigen::Vector2d expected = *cam.Project(world_from_camera.inverse() * p_world);
  cv::Mat grey;
  cv::extractChannel(img, grey, 1);
  const cv::Moments m = cv::moments(grey > 128, true);
  ASSERT_GT(m.m00, 10);
  EXPECT_NEAR(m.m10 / m.m00, expected.x(), 0.5);
  EXPECT_NEAR(m.m01 / m.m00, expected.y(), 0.5);
}

TEST(RendererTest, DepthTestKeepsTheNearerQuadWhateverTheOrder) {
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(160, 120, 60.0);
  for (int order = 0; order < 2; ++order) {
    Renderer r(160, 120);
    const int red = r.AddTexture(Solid({0, 0, 255}));
    const int blue = r.AddTexture(Solid({255, 0, 0}));
    const TexturedQuad near = Rect(-0.2, -0.2, 0.2, 0.2, 1.0, red);
    const TexturedQuad far = Rect(-2.0, -2.0, 2.0, 2.0, 3.0, blue);
    if (order == 0) {
      r.AddQuad(near);
      r.AddQuad(far);
    } else {
      r.AddQuad(far);
      r.AddQuad(near);
    }
    const cv::Mat img = r.Render(Eigen::Isometry3d::Identity(), cam);
    EXPECT_EQ(img.at<cv::Vec3b>(60, 80), cv::Vec3b(0, 0, 255)) << "order " << order;
    EXPECT_EQ(img.at<cv::Vec3b>(5, 5), cv::Vec3b(255, 0, 0)) << "order " << order;
  }
}

TEST(RendererTest, SameSceneGivesByteIdenticalFrames) {
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  auto render = [&] {
    Renderer r(320, 240);
    cv::Mat tex(64, 64, CV_8UC3);
    cv::randu(tex, cv::Scalar::all(0), cv::Scalar::all(255));  // cv::theRNG: reseeded below
    const int t = r.AddTexture(tex);
    TexturedQuad floor = Rect(-3, -3, 3, 3, 0, t);
    for (auto& c : floor.corners) c = Eigen::Vector3d(c.x(), 0.3, 4.0 + c.y());  // a floor
    floor.u_repeat = floor.v_repeat = 4;
    r.AddQuad(floor);
    return r.Render(Eigen::Isometry3d::Identity(), cam);
  };
  cv::theRNG().state = 42;
  const cv::Mat a = render();
  cv::theRNG().state = 42;
  const cv::Mat b = render();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, cv::NORM_L1), 0.0);  // something was drawn
}

// A renderer made on one thread, rendered and destroyed on another that then makes and uses
// a second one, which the first thread destroys at the end (what `run replay --laps` does
// with its simulator sessions): no thread may be left holding a destroyed context current.
// Before the renderer released its context after each call, the last step crashed inside
// OSMesaMakeCurrent.
TEST(RendererTest, RenderersHandedBetweenThreadsAreDestroyedSafely) {
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(64, 48, 60.0);
  auto make = [] {
    auto r = std::make_unique<Renderer>(64, 48);
    const int t = r->AddTexture(Solid(cv::Scalar(40, 160, 220)));
    r->AddQuad(Rect(-1, -1, 1, 1, 2.0, t));
    return r;
  };
  std::unique_ptr<Renderer> first = make();  // made current on this thread
  std::unique_ptr<Renderer> second;
  double drawn_first = 0, drawn_second = 0;
  std::thread worker([&] {
    drawn_first = cv::norm(first->Render(Eigen::Isometry3d::Identity(), cam), cv::NORM_L1);
    first.reset();
    second = make();
    drawn_second = cv::norm(second->Render(Eigen::Isometry3d::Identity(), cam), cv::NORM_L1);
  });
  worker.join();
  EXPECT_GT(drawn_first, 0.0);
  EXPECT_EQ(drawn_second, drawn_first);
  second.reset();  // on this thread, whose last current context was the first's
  std::unique_ptr<Renderer> third = make();
  EXPECT_EQ(cv::norm(third->Render(Eigen::Isometry3d::Identity(), cam), cv::NORM_L1), drawn_first);
}

TEST(RendererTest, MipmapsAverageAFineTextureFarAway) {
  // A 1-px checkerboard far away covers many texels per pixel: with mipmaps it renders as
  // an even grey; point sampling would alias into a noisy pattern.
  cv::Mat checks(256, 256, CV_8UC3);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) checks.at<cv::Vec3b>(y, x) = cv::Vec3b::all(((x + y) & 1) ? 255 : 0);
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(160, 120, 60.0);
  Renderer r(160, 120);
  const int t = r.AddTexture(checks);
  TexturedQuad q = Rect(-1, -1, 1, 1, 8.0, t);
  q.u_repeat = q.v_repeat = 4;
  r.AddQuad(q);
  const cv::Mat img = r.Render(Eigen::Isometry3d::Identity(), cam);
  cv::Scalar mean, sd;
  cv::meanStdDev(img(cv::Rect(70, 50, 20, 20)), mean, sd);
  EXPECT_NEAR(mean[0], 127.5, 10.0);
  EXPECT_LT(sd[0], 8.0);
}

// A polished floor (set_floor_reflectivity): a white wall 1 m high stands 4 m ahead on a
// grey floor, seen from 0.3 m above the floor, against a black background. Below the
// wall's base the floor shows the wall mirrored in z = 0, down to where the camera model
// projects the mirrored top edge (4, 0, -1); below that, the mirrored background. Each
// pixel is floor * (1 - r) + mirror * r.
struct MirrorScene {
  static constexpr double kWallX = 4.0, kWallTop = 1.0, kEye = 0.3;
  PinholeCamera cam = PinholeCamera::FromHorizontalFov(160, 120, 60.0);
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  MirrorScene() {
    // Camera z (forward) along world x, camera x (right) along -y, camera y (down) along -z.
    world_from_camera.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    world_from_camera.translation() = Eigen::Vector3d(0, 0, kEye);
  }
  double Row(const Eigen::Vector3d& world) const { return cam.Project(world_from_camera.inverse() * world)->y(); }
  std::vector<TexturedQuad> Quads(Renderer* r, bool reflective) const {
    const int grey = r->AddTexture(Solid({100, 100, 100}));
    const int white = r->AddTexture(Solid({255, 255, 255}));
    TexturedQuad floor;
    floor.corners = {Eigen::Vector3d(0, 5, 0), Eigen::Vector3d(20, 5, 0), Eigen::Vector3d(20, -5, 0),
                     Eigen::Vector3d(0, -5, 0)};
    floor.texture = grey;
    floor.reflective = reflective;
    TexturedQuad wall;
    wall.corners = {Eigen::Vector3d(kWallX, 1, kWallTop), Eigen::Vector3d(kWallX, -1, kWallTop),
                    Eigen::Vector3d(kWallX, -1, 0), Eigen::Vector3d(kWallX, 1, 0)};
    wall.texture = white;
    return {floor, wall};
  }
  cv::Mat Render(float reflectivity, bool reflective, bool dynamic) const {
    Renderer r(cam.width_px, cam.height_px);
    r.set_background({0, 0, 0});
    r.set_floor_reflectivity(reflectivity);
    std::vector<TexturedQuad> quads = Quads(&r, reflective);
    if (dynamic) {
      r.SetDynamicQuads(quads);
    } else {
      for (const TexturedQuad& q : quads) r.AddQuad(q);
    }
    return r.Render(world_from_camera, cam);
  }
};

TEST(RendererTest, ReflectiveFloorMirrorsTheSceneInTheFloorPlane) {
  const MirrorScene scene;
  const cv::Mat matt = scene.Render(0.0f, false, false);
  const float r = 0.4f;
  const cv::Mat polished = scene.Render(r, true, false);
  const double top = scene.Row({MirrorScene::kWallX, 0, MirrorScene::kWallTop});
  const double base = scene.Row({MirrorScene::kWallX, 0, 0});
  const double mirrored_top = scene.Row({MirrorScene::kWallX, 0, -MirrorScene::kWallTop});
  ASSERT_LT(top + 3, base);
  ASSERT_LT(base + 3, mirrored_top);
  ASSERT_LT(mirrored_top + 3, scene.cam.height_px);
  const int col = scene.cam.width_px / 2;
  auto at = [&](const cv::Mat& img, int v) { return static_cast<double>(img.at<cv::Vec3b>(v, col)[1]); };
  const double floor_under_wall = 100 * (1 - r) + 255 * r;  // 162
  const double floor_under_sky = 100 * (1 - r);              // 60
  for (int v = 0; v < scene.cam.height_px; ++v) {
    if (v + 1.5 < top) {
      EXPECT_EQ(at(polished, v), 0.0) << "row " << v << ": the background above the wall";
    } else if (v > top + 1.5 && v + 1.5 < base) {
      EXPECT_EQ(at(polished, v), 255.0) << "row " << v << ": the wall itself";
      EXPECT_EQ(at(matt, v), 255.0) << "row " << v;
    } else if (v > base + 1.5 && v + 1.5 < mirrored_top) {
      EXPECT_NEAR(at(polished, v), floor_under_wall, 2.0) << "row " << v << ": the mirrored wall";
      EXPECT_EQ(at(matt, v), 100.0) << "row " << v;
    } else if (v > mirrored_top + 1.5) {
      EXPECT_NEAR(at(polished, v), floor_under_sky, 2.0) << "row " << v << ": the mirrored background";
    }
  }
  // The mirrored top edge lies where the camera model puts (4, 0, -1), to the pixel.
  int last_bright = -1;
  for (int v = static_cast<int>(base) + 2; v < scene.cam.height_px; ++v) {
    if (at(polished, v) > 0.5 * (floor_under_wall + floor_under_sky)) last_bright = v;
  }
  EXPECT_NEAR(last_bright + 0.5, mirrored_top, 1.0);
}

TEST(RendererTest, ReflectiveFloorIsTheSameStaticOrDynamicAndMattWithoutReflectivity) {
  const MirrorScene scene;
  const cv::Mat matt = scene.Render(0.0f, false, false);
  // Marked reflective with reflectivity 0: drawn as a matt floor, pixel for pixel.
  EXPECT_EQ(cv::norm(scene.Render(0.0f, true, false), matt, cv::NORM_INF), 0.0);
  // Unmarked quads with a reflectivity: nothing to mirror in.
  EXPECT_EQ(cv::norm(scene.Render(0.4f, false, false), matt, cv::NORM_INF), 0.0);
  // The door database draws every image as dynamic quads: the same mirror.
  EXPECT_EQ(cv::norm(scene.Render(0.4f, true, true), scene.Render(0.4f, true, false), cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace otsv::sim
