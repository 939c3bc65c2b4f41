// The floor calibration of a real camera (Sec. 5.2): a sheet's corners seen by a camera of
// known pose give back that camera's floor-to-image homography; the file round-trips, and
// a damaged one is refused with the file and field named.

#include "otsv/doors/floor_calibration.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "otsv/geometry/homography.h"
#include "test_util.h"

namespace otsv::doors {
namespace {

using ::testing::HasSubstr;

// A pinhole camera 0.30 m above the floor looking along floor x, pitched down 10 degrees:
// image_from_floor = K [r1 r2 t] for floor points (x, y, 0).
Eigen::Matrix3d TrueImageFromFloor() {
  const double f = 300, cx = 159.5, cy = 119.5, h = 0.30, pitch = 10.0 * M_PI / 180.0;
  Eigen::Matrix3d K;
  K << f, 0, cx, 0, f, cy, 0, 0, 1;
  // Camera axes (x right, y down, z forward) in floor coordinates (x forward, y left, z up).
  const Eigen::Vector3d z(std::cos(pitch), 0, -std::sin(pitch)), x(0, -1, 0);
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;  // camera from floor
  R.row(0) = x.transpose();
  R.row(1) = y.transpose();
  R.row(2) = z.transpose();
  const Eigen::Vector3d t = -R * Eigen::Vector3d(0, 0, h);
  Eigen::Matrix3d P;
  P.col(0) = R.col(0);
  P.col(1) = R.col(1);
  P.col(2) = t;
  const Eigen::Matrix3d H = K * P;
  return H / H(2, 2);
}

class FloorCalibrationTest : public testing::TempDirTest {};

TEST_F(FloorCalibrationTest, ASheetsCornersGiveTheCamerasFloorHomography) {
  const Eigen::Matrix3d truth = TrueImageFromFloor();
  // Four marks 1.0 x 0.8 m on the floor from 1 m ahead, the first 0.4 m to the right,
  // their image points clicked to 0.3 px.
  std::vector<Eigen::Vector2d> floor = SheetCorners(1.0, 0.8), image;
  for (Eigen::Vector2d& p : floor) p += Eigen::Vector2d(1.0, -0.4);
  const double noise[4][2] = {{0.3, -0.2}, {-0.25, 0.1}, {0.2, 0.3}, {-0.1, -0.3}};
  for (std::size_t i = 0; i < floor.size(); ++i) {
    image.push_back(geometry::Apply(truth, floor[i]) + Eigen::Vector2d(noise[i][0], noise[i][1]));
  }
  // Without noise the four corners give the true homography.
  std::vector<Eigen::Vector2d> exact;
  for (const Eigen::Vector2d& p : floor) exact.push_back(geometry::Apply(truth, p));
  const FloorCalibrationFile clean = CalibrateFloor(floor, exact, 320, 240, 0.30);
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(2.0, 0.5), Eigen::Vector2d(3.0, -0.4)}) {
    EXPECT_LT((geometry::Apply(clean.calibration.image_from_floor, q) - geometry::Apply(truth, q)).norm(), 1e-6);
  }
  // With the corners clicked to 0.3 px, a door's foot 2 m ahead and 0.5 m left is placed on
  // the floor within 5 cm (5 % of a door's width): what run doors reports.
  const FloorCalibrationFile f = CalibrateFloor(floor, image, 320, 240, 0.30);
  EXPECT_LT(f.rms_px, 1e-6);  // four points fit exactly
  const Eigen::Vector2d far(2.0, 0.5);
  const Eigen::Vector2d seen = geometry::Apply(truth, far);
  EXPECT_LT((geometry::Apply(f.calibration.image_from_floor.inverse(), seen) - far).norm(), 0.05);
  // An A4 sheet at 1 m instead extrapolates worse: 2 m ahead it is off by decimetres
  // (README, "otsv calib floor").
  std::vector<Eigen::Vector2d> a4 = SheetCorners(0.297, 0.210), a4_image;
  for (std::size_t i = 0; i < a4.size(); ++i) {
    a4[i] += Eigen::Vector2d(1.0, -0.15);
    a4_image.push_back(geometry::Apply(truth, a4[i]) + Eigen::Vector2d(noise[i][0], noise[i][1]));
  }
  const FloorCalibrationFile small = CalibrateFloor(a4, a4_image, 320, 240, 0.30);
  std::cout << "A4 sheet at 1 m, 0.3 px: a point 2 m ahead placed "
            << (geometry::Apply(small.calibration.image_from_floor.inverse(), seen) - far).norm() << " m off\n";

  const auto path = dir_ / "floor.json";
  WriteFloorCalibration(path, f);
  const FloorCalibrationFile back = ReadFloorCalibration(path);
  EXPECT_TRUE(back.calibration.image_from_floor.isApprox(f.calibration.image_from_floor, 1e-12));
  EXPECT_EQ(back.calibration.camera_height_m, 0.30);
  EXPECT_EQ(back.image_width_px, 320);
  EXPECT_EQ(back.image_height_px, 240);
  ASSERT_EQ(back.image_points_px.size(), 4u);
  EXPECT_EQ(back.image_points_px[2], image[2]);
}

TEST_F(FloorCalibrationTest, BadPointsAndDamagedFilesAreClearErrors) {
  const std::vector<Eigen::Vector2d> sheet = SheetCorners(0.297, 0.210);
  const std::vector<Eigen::Vector2d> image = {{100, 200}, {200, 200}, {190, 150}, {110, 150}};
  EXPECT_THAT(testing::InputErrorOf([&] { CalibrateFloor({sheet.begin(), sheet.begin() + 3}, {image.begin(), image.begin() + 3}, 320, 240, 0.3); }),
              HasSubstr("at least 4 points"));
  EXPECT_THAT(testing::InputErrorOf([&] { CalibrateFloor(sheet, {{100, 200}, {200, 200}, {300, 200}, {110, 150}}, 320, 240, 0.3); }),
              HasSubstr("floor calibration"));  // three image points on a line
  EXPECT_THAT(testing::InputErrorOf([&] { CalibrateFloor(sheet, {{100, 200}, {200, 250}, {190, 150}, {110, 150}}, 320, 240, 0.3); }),
              HasSubstr("image point 2 (200, 250) is outside the 320x240 image"));
  EXPECT_THAT(testing::InputErrorOf([&] { CalibrateFloor(sheet, image, 320, 240, 0.0); }), HasSubstr("camera height"));

  const auto path = dir_ / "floor.json";
  WriteFloorCalibration(path, CalibrateFloor(sheet, image, 320, 240, 0.3));
  const std::string good = testing::ReadAll(path);
  auto damaged = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    Write("floor.json", text);
    return testing::InputErrorOf([&] { ReadFloorCalibration(path); });
  };
  EXPECT_THAT(damaged("\"version\": 1", "\"version\": 2"), HasSubstr("floor.json: version: only version 1"));
  EXPECT_THAT(damaged("\"image_width_px\": 320", "\"image_width_px\": -3"), HasSubstr("floor.json: image_width_px"));
  EXPECT_THAT(damaged("\"camera_height_m\": 0.3", "\"camera_height_m\": \"high\""), HasSubstr("camera_height_m: missing or not a number"));
  EXPECT_THAT(damaged("\"image_from_floor\": [", "\"image_from_floor\": [1, "), HasSubstr("image_from_floor: needs 9 numbers"));
  EXPECT_THAT(damaged("\"format\": \"otsv-floor-calibration\"", "\"format\": \"x\""), HasSubstr("format: not an otsv-floor-calibration"));
  Write("floor.json", good.substr(0, good.size() / 2));
  EXPECT_THAT(testing::InputErrorOf([&] { ReadFloorCalibration(path); }), HasSubstr("not valid JSON"));
  EXPECT_THAT(testing::InputErrorOf([&] { ReadFloorCalibration(dir_ / "none.json"); }), HasSubstr("cannot open"));
}

}  // namespace
}  // namespace otsv::doors
