#include "otsv/sim/world.h"

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <opencv2/core.hpp>

#include <filesystem>

#include "otsv/image/image_io.h"
#include "otsv/sim/pinhole_camera.h"
#include "otsv/sim/renderer.h"
#include "otsv/sim/robot.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

using ::testing::HasSubstr;
using testing::InputErrorOf;

constexpr const char* kWorld = R"({
  "background_bgr": [250, 200, 150],
  "textures": {"wall": {"kind": "brick", "size_px": 128, "seed": 2},
               "floor": {"kind": "asphalt"}},
  "planes": [{"corners": [[0, -5, 0], [20, -5, 0], [20, 5, 0], [0, 5, 0]],
              "texture": "floor", "tile_m": 2.0}],
  "boxes": [{"center": [6, 0, 1], "size": [1, 2, 2], "texture": "wall", "yaw_deg": 0}]
})";

TEST(WorldTest, ParsesPlanesAndBoxFaces) {
  const World w = ParseWorld(kWorld, "w.json");
  EXPECT_EQ(w.textures.size(), 2u);
  EXPECT_EQ(w.textures.at("wall").size_px, 128);
  EXPECT_EQ(w.textures.at("floor").size_px, 256);  // default
  ASSERT_EQ(w.quads.size(), 1u + 6u);
  EXPECT_DOUBLE_EQ(w.quads[0].tile_m, 2.0);
  // The box spans x 5.5..6.5, y -1..1, z 0..2.
  double min_x = 1e9, max_z = -1e9;
  for (std::size_t k = 1; k < w.quads.size(); ++k) {
    for (const auto& c : w.quads[k].corners_m) {
      min_x = std::min(min_x, c.x());
      max_z = std::max(max_z, c.z());
    }
  }
  EXPECT_DOUBLE_EQ(min_x, 5.5);
  EXPECT_DOUBLE_EQ(max_z, 2.0);
}

TEST(WorldTest, RenderedBoxEdgeIsWhereTheCameraModelPutsIt) {
  // The robot at the origin looks down +x at the box's front face (x = 5.5), whose left
  // edge (y = +1) must appear where the pinhole model projects it.
  const World w = ParseWorld(kWorld, "w.json");
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  Renderer r(320, 240);
  AddWorldToRenderer(w, &r);
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(Pose2{0, 0, 0}, DefaultCameraMount());
  const cv::Mat img = r.Render(world_from_camera, cam);
  const Eigen::Vector2d edge =
      *cam.Project(world_from_camera.inverse() * Eigen::Vector3d(5.5, 1.0, 1.0));
  // Along the row through the edge point, the background (sky colour, above the horizon
  // for z = 1 > 0.3 m) gives way to brick at the edge: find the first non-sky pixel.
  const int row = static_cast<int>(std::round(edge.y()));
  int first = -1;
  for (int u = 0; u < img.cols; ++u) {
    if (img.at<cv::Vec3b>(row, u) != cv::Vec3b(250, 200, 150)) {
      first = u;
      break;
    }
  }
  EXPECT_GT(first, edge.x() - 1e-9);
  EXPECT_LE(first - 1, edge.x());
}

// --textures DIR: a texture with a photo of its name there is drawn from the photo (here a
// plain green one, so the box face shows green), the others stay procedural.
TEST(WorldTest, PhotoTexturesReplaceProceduralOnesByName) {
  const std::filesystem::path dir = testing::MakeTempDir("photo_textures");
  cv::Mat green(64, 64, CV_8UC3, cv::Scalar(40, 200, 60));
  image::WriteImage(dir / "wall.png", green);
  World w = ParseWorld(kWorld, "w.json");
  w.photo_textures_dir = dir;
  const cv::Mat wall = WorldTexture(w, "wall", w.textures.at("wall"));
  EXPECT_EQ(wall.size(), cv::Size(128, 128));
  EXPECT_EQ(wall.at<cv::Vec3b>(10, 10), cv::Vec3b(40, 200, 60));
  const cv::Mat floor = WorldTexture(w, "floor", w.textures.at("floor"));
  EXPECT_EQ(cv::norm(floor, MakeTexture(TextureKind::kAsphalt, 256, w.textures.at("floor").seed),
                    cv::NORM_INF), 0.0);
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  Renderer r(320, 240);
  AddWorldToRenderer(w, &r);
  const cv::Mat img = r.Render(WorldFromCamera(Pose2{0, 0, 0}, DefaultCameraMount()), cam);
  const cv::Vec3b centre = img.at<cv::Vec3b>(120, 160);  // the box's front face
  EXPECT_GT(centre[1], centre[0] + 60) << centre;
  EXPECT_GT(centre[1], centre[2] + 60) << centre;
  std::filesystem::remove_all(dir);
}

TEST(WorldTest, BadWorldFilesNameTheKey) {
  auto err = [](const std::string& text) {
    return InputErrorOf([&] { ParseWorld(text, "bad.json"); });
  };
  EXPECT_THAT(err(R"({"textures": {}, "planes": [], "colour": 1})"),
              HasSubstr("bad.json: colour: unknown key"));
  EXPECT_THAT(err(R"({"planes": []})"), HasSubstr("textures: missing"));
  EXPECT_THAT(err(R"({"textures": {"a": {"kind": "marble"}}})"),
              HasSubstr("textures.a.kind: unknown texture kind 'marble'"));
  EXPECT_THAT(err(R"({"textures": {"a": {"kind": "brick", "size_px": 100}}})"),
              HasSubstr("textures.a.size_px"));
  EXPECT_THAT(err(R"({"textures": {}, "planes": [{"corners": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]],
                  "texture": "nope"}]})"),
              HasSubstr("planes[0].texture: no texture named 'nope'"));
  EXPECT_THAT(err(R"({"textures": {"a": {"kind": "brick"}}, "planes": [{"corners":
                  [[0,0,0],[1,0,0],[2,0,0],[3,0,0]], "texture": "a"}]})"),
              HasSubstr("planes[0].corners: degenerate quad"));
  EXPECT_THAT(err(R"({"textures": {"a": {"kind": "brick"}}, "planes": [{"corners":
                  [[0,0,0],[1,0,0],[1,1,0.5],[0,1,0]], "texture": "a"}]})"),
              HasSubstr("not in one plane"));
  EXPECT_THAT(err(R"({"textures": {"a": {"kind": "brick"}}, "boxes": [{"center": [0,0,0],
                  "size": [1, 0, 1], "texture": "a"}]})"),
              HasSubstr("boxes[0].size: degenerate box"));
  EXPECT_THAT(err(R"({"textures": {"a": {"kind": "brick"}}, "boxes": [{"center": [0,0],
                  "size": [1, 1, 1], "texture": "a"}]})"),
              HasSubstr("boxes[0].center: [x, y, z] expected"));
  EXPECT_THAT(err("{not json"), HasSubstr("bad.json: not valid JSON"));
  EXPECT_THAT(InputErrorOf([] { ReadWorldFile("/nonexistent/w.json"); }),
              HasSubstr("/nonexistent/w.json: cannot open world file"));
}

}  // namespace
}  // namespace otsv::sim
