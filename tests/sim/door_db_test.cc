#include "otsv/sim/door_db.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <tuple>

#include "otsv/datasets/yolo_folder.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

DoorDbOptions SmallDb(int n) {
  DoorDbOptions o;
  o.n = n;
  o.seed = 11;
  o.texture_px = 64;  // the palette in a tenth of the time; the layouts are the same
  return o;
}

TEST(DoorDbTest, LabelsAgreeWithTheCameraTheYoloBoxesAndTheHomography) {
  const DoorDbOptions o = SmallDb(5);
  DoorDbGenerator gen(o);
  const PinholeCamera& cam = gen.camera();
  int doors = 0;
  for (int i = 0; i < o.n; ++i) {
    const DoorDbSample s = gen.Generate(i);
    ASSERT_EQ(s.image.cols, 320);
    ASSERT_EQ(s.image.rows, 240);
    ASSERT_EQ(s.doors.size(), s.doors_3d.size());
    std::istringstream yolo(YoloLabelsText(s, 320, 240));
    for (std::size_t k = 0; k < s.doors.size(); ++k) {
      const DoorImageLabel& l = s.doors[k];
      ++doors;
      // The model of Sec. 5.1 from the projected corners; the door is whole in the image.
      EXPECT_TRUE(l.fully_visible);
      EXPECT_LT(l.x_l, l.x_r);
      EXPECT_GE(l.x_l, -0.5);
      EXPECT_LE(l.x_r, 319.5);
      EXPECT_GT(l.y_lb, l.y_lt);
      EXPECT_EQ(l.lintel_visible, l.y_lt >= -0.5 && l.y_rt >= -0.5);
      // The YOLO line is the labelled box, normalised.
      int cls = -1;
      double cx, cy, w, h;
      ASSERT_TRUE(yolo >> cls >> cx >> cy >> w >> h);
      EXPECT_EQ(cls, 0);
      EXPECT_NEAR(cx * 320, 0.5 * (l.box_x0 + l.box_x1), 1e-3);
      EXPECT_NEAR(cy * 240, 0.5 * (l.box_y0 + l.box_y1), 1e-3);
      EXPECT_NEAR(w * 320, l.box_x1 - l.box_x0, 1e-3);
      EXPECT_NEAR(h * 240, l.box_y1 - l.box_y0, 1e-3);
      EXPECT_NEAR(l.box_x0, std::min(l.corners_px[0].x(), l.corners_px[1].x()) + 0.5, 1e-9);
      // The floor homography maps the labelled bottom corners to their floor positions and back.
      const Eigen::Matrix3d inv = s.image_from_floor.inverse();
      const Eigen::Vector2d px[2] = {{l.x_l, l.y_lb}, {l.x_r, l.y_rb}};
      for (int c = 0; c < 2; ++c) {
        const Eigen::Vector3d f = inv * Eigen::Vector3d(px[c].x(), px[c].y(), 1);
        EXPECT_NEAR(f.x() / f.z(), s.bottoms_floor_m[k][c].x(), 0.01);  // cm accuracy
        EXPECT_NEAR(f.y() / f.z(), s.bottoms_floor_m[k][c].y(), 0.01);
      }
      // The labelled width on the floor is the door's (Eq. 5.5's w).
      EXPECT_NEAR((s.bottoms_floor_m[k][1] - s.bottoms_floor_m[k][0]).norm(), s.doors_3d[k].width_m, 1e-6);
    }
    int extra = -1;
    EXPECT_FALSE(yolo >> extra) << "a YOLO line without a door";
    // The camera 30 cm up, its image plane vertical: the horizon row is the principal point's.
    const Eigen::Vector3d far = s.image_from_floor * Eigen::Vector3d(1e6, 0, 1);
    EXPECT_NEAR(far.y() / far.z(), cam.cy_px, 1e-3);
  }
  EXPECT_GE(doors, 3);
}

// Sec. 5.3.1's premise on the database: a labelled vertical edge is an image edge. Over the
// doors of a dozen images, most labelled edges have an intensity step within 1 px (between
// columns c and c + 1, at c + 0.5, |c + 0.5 - x| <= 1). The rest are faint by design: doors
// the colour of the wall or a casing the colour of the leaf, or edges that the casing's
// thickness (1-2.5 cm proud of the labelled wall plane) moves by more than a pixel when
// seen from the side.
TEST(DoorDbTest, MostLabelledEdgesAreImageEdges) {
  DoorDbOptions o = SmallDb(12);
  o.noise_sigma = 0.0;
  o.p_reflective_floor = 0.0;
  DoorDbGenerator gen(o);
  int edges = 0, sharp = 0;
  for (int i = 0; i < o.n; ++i) {
    const DoorDbSample s = gen.Generate(i);
    cv::Mat grey;
    cv::cvtColor(s.image, grey, cv::COLOR_BGR2GRAY);
    for (const DoorImageLabel& l : s.doors) {
      for (const auto& [x, yt, yb] : {std::tuple{l.x_l, l.y_lt, l.y_lb}, std::tuple{l.x_r, l.y_rt, l.y_rb}}) {
        const int v = static_cast<int>(std::lround(yb + 0.4 * (std::max(yt, 0.0) - yb)));
        double step = 0;
        for (int c = static_cast<int>(std::floor(x - 1.5)); c <= static_cast<int>(std::ceil(x + 0.5)); ++c) {
          if (c < 0 || c + 1 >= grey.cols || std::abs(c + 0.5 - x) > 1.0) continue;
          step = std::max(step, std::abs(double(grey.at<uchar>(v, c + 1)) - grey.at<uchar>(v, c)));
        }
        ++edges;
        sharp += step >= 5;
      }
    }
  }
  ASSERT_GE(edges, 10);
  std::cout << "labelled edges with an image edge within 1 px: " << sharp << " of " << edges << "\n";
  // Measured: 13 of 24 (seed 11, 64 px textures); the others are faint or moved as described
  // above.
  EXPECT_GE(static_cast<double>(sharp) / edges, 0.45) << sharp << " of " << edges;
}

// The image edges beside a labelled vertical edge are the door's modelled ones: near each
// labelled side of a closed door, the strongest intensity step lies within 1 px of where the
// camera model projects one of the vertical edges the builder made there (the opening in the
// wall plane, the casing's inner and outer edges at its front and where it meets the wall,
// the leaf's recessed front). This checks the labels and the rendering against each other
// where a label's own edge is faint by design.
TEST(DoorDbTest, StrongEdgesBesideLabelsAreModelledEdges) {
  DoorDbOptions o = SmallDb(12);
  o.noise_sigma = 0.0;
  o.p_reflective_floor = 0.0;
  DoorDbGenerator gen(o);
  const PinholeCamera& cam = gen.camera();
  int strong = 0, modelled = 0;
  for (int i = 0; i < o.n; ++i) {
    const DoorDbSample s = gen.Generate(i);
    ASSERT_EQ(s.doors.size(), s.doors_3d.size());
    cv::Mat grey;
    cv::cvtColor(s.image, grey, cv::COLOR_BGR2GRAY);
    const Eigen::Isometry3d camera_from_world = s.world_from_camera.inverse();
    for (std::size_t k = 0; k < s.doors.size(); ++k) {
      const BuiltDoor& d = s.doors_3d[k];
      if (d.state != DoorState::kClosed) continue;
      const DoorImageLabel& l = s.doors[k];
      // Left side: corners lt (0), lb (1); right side: rt (2), rb (3).
      for (int side = 0; side < 2; ++side) {
        const Eigen::Vector3d top = d.corners_m[2 * side], bottom = d.corners_m[2 * side + 1];
        const Eigen::Vector3d other = d.corners_m[2 * (1 - side) + 1];
        const Eigen::Vector3d out = (bottom - other).normalized();  // along the wall, away from the door
        const Eigen::Vector3d p = bottom + 0.4 * (top - bottom);
        const Eigen::Vector3d n = d.front_normal;
        std::vector<double> candidates;
        for (const Eigen::Vector3d& q :
             {p, Eigen::Vector3d(p + d.frame_depth_m * n), Eigen::Vector3d(p + d.frame_width_m * out),
              Eigen::Vector3d(p + d.frame_width_m * out + d.frame_depth_m * n), Eigen::Vector3d(p - d.recess_m * n)}) {
          if (const auto px = cam.Project(camera_from_world * q)) candidates.push_back(px->x());
        }
        // The probe row must lie in the image: a door cut by the image's top or bottom edge
        // puts it outside (AddressSanitizer: heap-buffer-overflow reading grey below).
        const auto probe = cam.Project(camera_from_world * p);
        if (!probe) continue;
        const int v = static_cast<int>(std::lround(probe->y()));
        if (v < 0 || v >= grey.rows) continue;
        const double x = side == 0 ? l.x_l : l.x_r;
        double best = 0, at = 0;
        for (int c = static_cast<int>(std::floor(x - 6)); c <= static_cast<int>(std::ceil(x + 6)); ++c) {
          if (c < 0 || c + 1 >= grey.cols || std::abs(c + 0.5 - x) > 5.0) continue;
          const double step = std::abs(double(grey.at<uchar>(v, c + 1)) - grey.at<uchar>(v, c));
          if (step > best) best = step, at = c + 0.5;
        }
        if (best < 8) continue;  // no edge worth the name near this side
        ++strong;
        double nearest = 1e9;
        for (double e : candidates) nearest = std::min(nearest, std::abs(at - e));
        modelled += nearest <= 1.0;
        if (nearest > 1.0) {
          std::cout << "image " << i << " door " << k << " side " << side << ": step " << best << " at " << at
                    << ", label " << x << ", modelled";
          for (double e : candidates) std::cout << " " << e;
          std::cout << "\n";
        }
      }
    }
  }
  ASSERT_GE(strong, 10);
  std::cout << "strong edges beside closed doors' labelled sides at a modelled edge (1 px): " << modelled
            << " of " << strong << "\n";
  // Measured: 12 of 14 (seed 11, 64 px textures). The two others are steps 2 and 4 px
  // inside the opening, on the leaf's face, whose wood grain runs up the door in stripes
  // that the coarse test textures make strong.
  EXPECT_GE(static_cast<double>(modelled) / strong, 0.8) << modelled << " of " << strong;
}

class DoorDbFilesTest : public testing::TempDirTest {};

TEST_F(DoorDbFilesTest, SameSeedSameFilesAndTheYoloFolderReadsBack) {
  const DoorDbOptions o = SmallDb(3);
  const DoorDbResult a = WriteDoorDb(o, dir_ / "a");
  WriteDoorDb(o, dir_ / "b");
  EXPECT_EQ(a.images, 3);
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "a")) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), dir_ / "a");
    const std::string ta = testing::ReadAll(entry.path());
    EXPECT_FALSE(ta.empty() && rel.parent_path() != "labels") << rel;
    EXPECT_EQ(ta, testing::ReadAll(dir_ / "b" / rel)) << rel << " differs between two runs";
    ++files;
  }
  EXPECT_EQ(files, 3 * 4 + 1);  // images, labels, doors, floor; db.json
  const datasets::YoloFolder yolo = datasets::ReadYoloFolder(dir_ / "a");
  ASSERT_EQ(yolo.items.size(), 3u);
  EXPECT_EQ(yolo.NumDoorBoxes(), static_cast<std::size_t>(a.doors));
  EXPECT_EQ(yolo.items[0].image_size, cv::Size(320, 240));
  // The YOLO boxes are the labelled boxes (doors/ has them in pixels).
  DoorDbGenerator gen(o);
  for (std::size_t i = 0; i < yolo.items.size(); ++i) {
    const DoorDbSample s = gen.Generate(static_cast<int>(i));
    const auto rects = yolo.items[i].DoorRectsPx();
    ASSERT_EQ(rects.size(), s.doors.size());
    for (std::size_t k = 0; k < rects.size(); ++k) {
      EXPECT_NEAR(rects[k].x, s.doors[k].box_x0, 1e-3);
      EXPECT_NEAR(rects[k].y, s.doors[k].box_y0, 1e-3);
      EXPECT_NEAR(rects[k].x + rects[k].width, s.doors[k].box_x1, 1e-3);
      EXPECT_NEAR(rects[k].y + rects[k].height, s.doors[k].box_y1, 1e-3);
    }
  }
  // A prefix of a longer database is the shorter one.
  DoorDbOptions longer = o;
  longer.n = 4;
  WriteDoorDb(longer, dir_ / "c");
  EXPECT_EQ(testing::ReadAll(dir_ / "a" / "images" / "000002.png"), testing::ReadAll(dir_ / "c" / "images" / "000002.png"));
}

TEST_F(DoorDbFilesTest, AnExistingDatabaseIsKeptUnlessOverwritten) {
  DoorDbOptions o = SmallDb(2);
  WriteDoorDb(o, dir_);
  EXPECT_THAT(testing::InputErrorOf([&] { WriteDoorDb(o, dir_); }), HasSubstr("--overwrite"));
  o.overwrite = true;
  o.n = 1;
  WriteDoorDb(o, dir_);
  EXPECT_FALSE(fs::exists(dir_ / "images" / "000001.png")) << "stale images of the old database";
  EXPECT_TRUE(fs::exists(dir_ / "db.json"));
}

TEST(DoorDbOptionsTest, BadOptionsAreRefused) {
  std::string why;
  DoorDbOptions o;
  o.n = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, HasSubstr("--n"));
  o = DoorDbOptions();
  o.width_px = 10;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THAT(why, HasSubstr("--width"));
  o = DoorDbOptions();
  o.p_no_door = 0.7;
  o.p_two_doors = 0.6;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_THROW(DoorDbGenerator{o}, std::invalid_argument);
}

}  // namespace
}  // namespace otsv::sim
