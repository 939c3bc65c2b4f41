#include "otsv/sim/textures.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace otsv::sim {
namespace {

std::string Name(TextureKind kind) { return std::string(ToString(kind)); }

cv::Mat Grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Shi-Tomasi corners (as the KLT tracker picks them) whose minimum eigenvalue is above an
// absolute threshold, so that a flat texture cannot pass by having a relative maximum.
int StrongCorners(const cv::Mat& bgr) {
  const cv::Mat grey = Grey(bgr);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(grey, corners, 500, 0.01, 5);
  cv::Mat eig;
  cv::cornerMinEigenVal(grey, eig, 3, 3);
  constexpr float kMinEigen = 1e-3f;
  int strong = 0;
  for (const cv::Point2f& p : corners) {
    if (eig.at<float>(cvRound(p.y), cvRound(p.x)) > kMinEigen) ++strong;
  }
  return strong;
}

TEST(TexturesTest, NamesRoundTrip) {
  for (TextureKind kind : kAllTextureKinds) {
    EXPECT_EQ(TextureKindFromString(ToString(kind)), kind) << Name(kind);
  }
  EXPECT_EQ(ToString(TextureKind::kBrick), "brick");
  EXPECT_EQ(ToString(TextureKind::kTiles), "tiles");
  EXPECT_EQ(TextureKindFromString("plaster"), TextureKind::kPlaster);
  EXPECT_FALSE(TextureKindFromString("Brick").has_value());
  EXPECT_FALSE(TextureKindFromString("marble").has_value());
  EXPECT_FALSE(TextureKindFromString("").has_value());
}

TEST(TexturesTest, SizeTypeAndDeterminism) {
  for (TextureKind kind : kAllTextureKinds) {
    const cv::Mat a = MakeTexture(kind, 128, 7);
    ASSERT_EQ(a.type(), CV_8UC3) << Name(kind);
    ASSERT_EQ(a.rows, 128) << Name(kind);
    ASSERT_EQ(a.cols, 128) << Name(kind);
    EXPECT_TRUE(a.isContinuous());
    EXPECT_TRUE(SameBytes(a, MakeTexture(kind, 128, 7))) << Name(kind);
    EXPECT_FALSE(SameBytes(a, MakeTexture(kind, 128, 8))) << Name(kind);
  }
  for (int size : {64, 256, 1024}) {
    const cv::Mat t = MakeTexture(TextureKind::kGrass, size, 1);
    EXPECT_EQ(t.size(), cv::Size(size, size));
    EXPECT_EQ(t.type(), CV_8UC3);
  }
}

TEST(TexturesTest, InvalidSizeThrows) {
  for (int size : {0, -64, 32, 63, 100, 96, 2048}) {
    EXPECT_THROW(MakeTexture(TextureKind::kBrick, size, 1), std::invalid_argument) << size;
  }
}

// Across the wrap seam (last column next to the first, last row next to the first) the
// texture changes no more than between neighbouring columns or rows inside it.
TEST(TexturesTest, TilesSeamlessly) {
  for (TextureKind kind : kAllTextureKinds) {
    for (std::uint32_t seed : {1u, 2u, 3u}) {
      const int n = 256;
      cv::Mat g;
      Grey(MakeTexture(kind, n, seed)).convertTo(g, CV_32F);
      const double seam_cols = cv::mean(cv::abs(g.col(n - 1) - g.col(0)))[0];
      const double seam_rows = cv::mean(cv::abs(g.row(n - 1) - g.row(0)))[0];
      const double inner_cols =
          cv::mean(cv::abs(g.colRange(1, n) - g.colRange(0, n - 1)))[0];
      const double inner_rows =
          cv::mean(cv::abs(g.rowRange(1, n) - g.rowRange(0, n - 1)))[0];
      EXPECT_LE(seam_cols, 1.5 * inner_cols + 0.05) << Name(kind) << " seed " << seed;
      EXPECT_LE(seam_rows, 1.5 * inner_rows + 0.05) << Name(kind) << " seed " << seed;
    }
  }
}

TEST(TexturesTest, RichTextureExceptPlaster) {
  const int n = 256;
  const int plaster = StrongCorners(MakeTexture(TextureKind::kPlaster, n, 3));
  const int brick = StrongCorners(MakeTexture(TextureKind::kBrick, n, 3));
  EXPECT_LT(plaster * 5, brick) << "plaster " << plaster << " brick " << brick;
  for (TextureKind kind : {TextureKind::kBrick, TextureKind::kAsphalt, TextureKind::kGrass,
                           TextureKind::kFoliage, TextureKind::kTiles, TextureKind::kWood,
                           TextureKind::kConcrete, TextureKind::kCloth}) {
    EXPECT_GE(StrongCorners(MakeTexture(kind, n, 3)), 150) << Name(kind);
  }
  EXPECT_LE(plaster, 20);
}

TEST(TexturesTest, PlausibleColours) {
  const int n = 256;
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const cv::Scalar grass = cv::mean(MakeTexture(TextureKind::kGrass, n, seed));
    EXPECT_GT(grass[1], grass[2]) << seed;  // green > red
    EXPECT_GT(grass[1], grass[0]) << seed;  // green > blue
    const cv::Scalar foliage = cv::mean(MakeTexture(TextureKind::kFoliage, n, seed));
    EXPECT_GT(foliage[1], foliage[2]) << seed;
    EXPECT_GT(foliage[1], foliage[0]) << seed;
    const cv::Scalar asphalt = cv::mean(MakeTexture(TextureKind::kAsphalt, n, seed));
    EXPECT_LT(asphalt[0], 110) << seed;
    EXPECT_LT(asphalt[1], 110) << seed;
    EXPECT_LT(asphalt[2], 110) << seed;
    const cv::Scalar brick = cv::mean(MakeTexture(TextureKind::kBrick, n, seed));
    EXPECT_GT(brick[2], brick[0] + 20) << seed;  // red > blue
    const cv::Scalar plaster = cv::mean(MakeTexture(TextureKind::kPlaster, n, seed));
    EXPECT_GT(plaster[0], 180) << seed;  // light
    const cv::Scalar wood = cv::mean(MakeTexture(TextureKind::kWood, n, seed));
    EXPECT_GT(wood[2], wood[1]) << seed;  // brown: red > green > blue
    EXPECT_GT(wood[1], wood[0]) << seed;
    const cv::Scalar concrete = cv::mean(MakeTexture(TextureKind::kConcrete, n, seed));
    EXPECT_NEAR(concrete[0], concrete[2], 10) << seed;  // grey
  }
}

TEST(TexturesTest, TintSetsTheMeanColourAndKeepsThePattern) {
  const cv::Scalar tint(40, 60, 200);
  const cv::Mat natural = MakeTexture(TextureKind::kCloth, 256, 5);
  const cv::Mat tinted = MakeTexture(TextureKind::kCloth, 256, 5, tint);
  const cv::Scalar mean = cv::mean(tinted);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], tint[c], 6) << c;
  EXPECT_TRUE(SameBytes(tinted, MakeTexture(TextureKind::kCloth, 256, 5, tint)));
  EXPECT_GE(StrongCorners(tinted), 50);
  // A negative component means natural colours.
  EXPECT_TRUE(SameBytes(natural, MakeTexture(TextureKind::kCloth, 256, 5, {-1, 0, 0})));
}

}  // namespace
}  // namespace otsv::sim
