#include "otsv/geometry/homography.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <random>
#include <stdexcept>

namespace otsv::geometry {
namespace {

// The floor homography of the simulator's camera (30 cm up, f = 277 px) with a little
// rotation, so that every entry is non-trivial.
Eigen::Matrix3d KnownH() {
  Eigen::Matrix3d H;
  H << 159.5, -277.1, 12.0, 119.5, 4.0, 83.1, 1.0, 0.02, 0.1;
  return H / H(2, 2);
}

// A sheet of A4 paper on the floor in front of the camera (Sec. 5.2 / 5.6 Method 1).
std::vector<Eigen::Vector2d> SheetCorners() {
  return {{0.8, -0.105}, {0.8, 0.105}, {1.097, 0.105}, {1.097, -0.105}};
}

double MaxRelativeError(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return ((a / a(2, 2)) - (b / b(2, 2))).cwiseAbs().maxCoeff() / (b / b(2, 2)).cwiseAbs().maxCoeff();
}

TEST(HomographyDlt, RecoversAKnownHomographyFromFourPoints) {
  const Eigen::Matrix3d H = KnownH();
  const auto src = SheetCorners();
  std::vector<Eigen::Vector2d> dst;
  for (const auto& p : src) dst.push_back(Apply(H, p));
  const Eigen::Matrix3d est = HomographyDlt(src, dst);
  EXPECT_LT(MaxRelativeError(est, H), 1e-8);
  // And maps a point off the sheet (a door's bottom corner 2 m ahead) where H does.
  const Eigen::Vector2d far(2.0, -0.7);
  EXPECT_LT((Apply(est, far) - Apply(H, far)).norm(), 1e-6);
}

TEST(HomographyDlt, RefinementLowersTheReprojectionErrorOfNoisyPoints) {
  const Eigen::Matrix3d H = KnownH();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<Eigen::Vector2d> src, dst;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d p(0.7 + 0.1 * (i % 5), -0.3 + 0.15 * (i / 5));
    src.push_back(p);
    dst.push_back(Apply(H, p) + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  const Eigen::Matrix3d dlt = HomographyDlt(src, dst);
  double dlt_rms = 0;
  for (std::size_t i = 0; i < src.size(); ++i) dlt_rms += (Apply(dlt, src[i]) - dst[i]).squaredNorm();
  dlt_rms = std::sqrt(dlt_rms / src.size());
  double refined_rms = 0;
  const Eigen::Matrix3d refined = RefineHomography(dlt, src, dst, &refined_rms);
  EXPECT_LE(refined_rms, dlt_rms + 1e-12);
  EXPECT_LT(refined_rms, 0.8);  // about the noise level, not more
  EXPECT_LT((Apply(refined, {1.5, 0.2}) - Apply(H, {1.5, 0.2})).norm(), 1.0);
}

TEST(HomographyDlt, RefusesDegenerateInput) {
  std::vector<Eigen::Vector2d> collinear = {{0, 0}, {1, 0}, {2, 0}, {0, 1}};
  EXPECT_THROW(HomographyDlt(collinear, collinear), std::invalid_argument);
  std::vector<Eigen::Vector2d> three = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_THROW(HomographyDlt(three, three), std::invalid_argument);
  std::vector<Eigen::Vector2d> nan = {{0, 0}, {1, 0}, {0, 1}, {std::nan(""), 1}};
  EXPECT_THROW(HomographyDlt(nan, nan), std::invalid_argument);
}

TEST(HomographyFromPointsAndLines, RecoversHFromMixedCorrespondences) {
  const Eigen::Matrix3d H = KnownH();
  const Eigen::Matrix3d H_inv_t = H.inverse().transpose();
  const auto corners = SheetCorners();
  std::vector<Eigen::Vector2d> src_p = {corners[0], corners[2]}, dst_p;
  for (const auto& p : src_p) dst_p.push_back(Apply(H, p));
  // Two lines on the floor: l' ~ H^-T l.
  const std::vector<Line2> src_l = {Line2(1, 0.3, -1.2), Line2(0.2, 1, 0.4), Line2(1, -0.5, -0.6)};
  std::vector<Line2> dst_l;
  for (const auto& l : src_l) dst_l.push_back(H_inv_t * l);
  const Eigen::Matrix3d est = HomographyFromPointsAndLines(src_p, dst_p, src_l, dst_l);
  EXPECT_LT(MaxRelativeError(est, H), 1e-6);
  // Points only gives the plain DLT's answer.
  std::vector<Eigen::Vector2d> all_dst;
  for (const auto& p : corners) all_dst.push_back(Apply(H, p));
  EXPECT_LT(MaxRelativeError(HomographyFromPointsAndLines(corners, all_dst, {}, {}), H), 1e-8);
  EXPECT_THROW(HomographyFromPointsAndLines(src_p, dst_p, {src_l[0]}, {dst_l[0]}), std::invalid_argument);
}

// A line through the centroid of the points: after normalisation its c is zero, where the
// text's two rows (which divide by c) give one constraint, not two. Three points and one
// such line are 6 + 2 constraints for H's 8, none to spare.
TEST(HomographyFromPointsAndLines, LinesThroughTheNormalisedOriginStillConstrain) {
  const Eigen::Matrix3d H = KnownH();
  const std::vector<Eigen::Vector2d> src_p = {{0, 0}, {2, 0}, {1, 3}};  // centroid (1, 1)
  std::vector<Eigen::Vector2d> dst_p;
  for (const auto& p : src_p) dst_p.push_back(Apply(H, p));
  const std::vector<Line2> src_l = {Line2(0, 1, -1)};  // y = 1, through no point
  std::vector<Line2> dst_l;
  for (const auto& l : src_l) dst_l.push_back(H.inverse().transpose() * l);
  EXPECT_LT(MaxRelativeError(HomographyFromPointsAndLines(src_p, dst_p, src_l, dst_l), H), 1e-6);
}

TEST(DoorWidth, RelativeWidthsAlongAWallAreProportionalToTheWorld) {
  // A 1D perspective map x = a X / (c X + d) with x(0) = 0 and vanishing point v = a / c.
  const double a = 300, c = 0.9, d = 2.0;
  auto image = [&](double X) { return a * X / (c * X + d); };
  const double v = a / c;
  // Two doors 0.9 m wide at A = 0 and at C = 2.5 m: their widths along the line compare 1:1.
  const double B = WorldCoordinateAlongLine(image(0.9), v);
  const double C = WorldCoordinateAlongLine(image(2.5), v);
  const double D = WorldCoordinateAlongLine(image(3.4), v);
  EXPECT_NEAR(B / (D - C), 1.0, 1e-9);
  EXPECT_NEAR(WorldCoordinateAlongLine(image(1.8), v) / B, 2.0, 1e-9);
}

}  // namespace
}  // namespace otsv::geometry
