#include "otsv/klt/feature_selector.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

#include "otsv/image/synthetic.h"

namespace otsv::klt {
namespace {

TEST(FeatureSelectorTest, RespectsCountSpacingBorderAndThreshold) {
  const cv::Mat img = image::MakeSyntheticTexture({320, 240}, 3);
  SelectorOptions o;
  o.max_features = 80;
  o.min_distance_px = 9.0;
  o.border_px = 12;
  const auto features = SelectFeatures(img, o);
  ASSERT_EQ(features.size(), 80u);  // this texture has far more than 80 corners
  for (std::size_t a = 0; a < features.size(); ++a) {
    const cv::Point2f p = features[a].pt;
    EXPECT_GE(p.x, 12);
    EXPECT_GE(p.y, 12);
    EXPECT_LT(p.x, 320 - 12);
    EXPECT_LT(p.y, 240 - 12);
    EXPECT_GT(features[a].min_eigenvalue, o.min_eigenvalue);
    if (a > 0) {
      EXPECT_LE(features[a].min_eigenvalue, features[a - 1].min_eigenvalue);
    }
    for (std::size_t b = a + 1; b < features.size(); ++b) {
      EXPECT_GE(cv::norm(p - features[b].pt), 9.0) << a << " vs " << b;
    }
  }
}

TEST(FeatureSelectorTest, EigenvalueIsEquationA15OfTheWindowMeanGradientMatrix) {
  // The reported eigenvalue must be min(lambda) of mean(g g^T) over the 7x7 window, with g
  // the slope in grey levels per pixel (Sobel / 8), as documented in SelectorOptions.
  const cv::Mat img = image::MakeSyntheticTexture({160, 120}, 5);
  SelectorOptions o;
  o.max_features = 10;
  const auto features = SelectFeatures(img, o);
  ASSERT_FALSE(features.empty());
  cv::Mat gx, gy;
  cv::Sobel(img, gx, CV_64F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(img, gy, CV_64F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  for (const auto& f : features) {
    double xx = 0, xy = 0, yy = 0;
    for (int dy = -3; dy <= 3; ++dy) {
      for (int dx = -3; dx <= 3; ++dx) {
        const double a = gx.at<double>(static_cast<int>(f.pt.y) + dy, static_cast<int>(f.pt.x) + dx);
        const double b = gy.at<double>(static_cast<int>(f.pt.y) + dy, static_cast<int>(f.pt.x) + dx);
        xx += a * a;
        xy += a * b;
        yy += b * b;
      }
    }
    xx /= 49;
    xy /= 49;
    yy /= 49;
    const double lambda_min = 0.5 * (xx + yy - std::sqrt((xx - yy) * (xx - yy) + 4 * xy * xy));
    EXPECT_NEAR(f.min_eigenvalue, lambda_min, 0.01 * lambda_min);
  }
}

TEST(FeatureSelectorTest, ExistingFeaturesAndMaskAreRespected) {
  const cv::Mat img = image::MakeSyntheticTexture({200, 150}, 8);
  SelectorOptions o;
  o.max_features = 50;
  o.min_distance_px = 10;
  const auto first = SelectFeatures(img, o);
  std::vector<cv::Point2f> existing;
  for (const auto& f : first) existing.push_back(f.pt);
  // Topping up next to an identical set: nothing may come within 10 px of the old ones.
  const auto more = SelectFeatures(img, o, existing);
  for (const auto& f : more)
    for (const auto& e : existing) EXPECT_GE(cv::norm(f.pt - e), 10.0);
  // Only the left half is allowed.
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 100, 150)).setTo(255);
  const auto masked = SelectFeatures(img, o, {}, mask);
  ASSERT_FALSE(masked.empty());
  for (const auto& f : masked) EXPECT_LT(f.pt.x, 100);
}

TEST(FeatureSelectorTest, MaskedSelectionEqualsTheWholeImagesCandidatesInsideTheMask) {
  // With a mask, G is computed only around the mask's bounding box. With no count limit and
  // no spacing every candidate (a 3x3 maximum above the threshold) is returned, so the
  // masked result must be exactly the unmasked one restricted to the mask, with the same
  // eigenvalues: boxes inside the image, touching each edge, and a corner of one pixel.
  const cv::Mat img = image::MakeSyntheticTexture({240, 180}, 11);
  SelectorOptions o;
  o.max_features = 100000;
  o.min_distance_px = 0;
  o.border_px = 3;
  o.min_eigenvalue = 1.0;
  const auto all = SelectFeatures(img, o);
  ASSERT_GT(all.size(), 300u);
  for (const cv::Rect& box : {cv::Rect(60, 40, 70, 90), cv::Rect(0, 0, 50, 40), cv::Rect(190, 130, 50, 50),
                              cv::Rect(100, 0, 30, 180), cv::Rect(0, 70, 240, 25), cv::Rect(117, 88, 1, 1)}) {
    cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
    mask(box).setTo(255);
    std::vector<std::pair<cv::Point2f, float>> expected;
    for (const auto& f : all) {
      if (box.contains(cv::Point(static_cast<int>(f.pt.x), static_cast<int>(f.pt.y)))) {
        expected.emplace_back(f.pt, f.min_eigenvalue);
      }
    }
    const auto masked = SelectFeatures(img, o, {}, mask);
    ASSERT_EQ(masked.size(), expected.size()) << box;
    for (const auto& f : masked) {
      const auto it = std::find_if(expected.begin(), expected.end(), [&](const auto& e) { return e.first == f.pt; });
      ASSERT_NE(it, expected.end()) << box << ": " << f.pt << " is not a whole-image candidate";
      EXPECT_NEAR(f.min_eigenvalue, it->second, 1e-4 * it->second) << box << " at " << f.pt;
    }
    // The rectangle form selects the same features, in the same order, with no mask.
    const auto in_rect = SelectFeaturesInRect(img, o, {}, box);
    ASSERT_EQ(in_rect.size(), masked.size()) << box;
    for (std::size_t i = 0; i < masked.size(); ++i) {
      EXPECT_EQ(in_rect[i].pt, masked[i].pt) << box;
      EXPECT_EQ(in_rect[i].min_eigenvalue, masked[i].min_eigenvalue) << box;
    }
  }
  // A rectangle reaching out of the image is clipped to it; one wholly outside selects none.
  cv::Mat left(img.size(), CV_8UC1, cv::Scalar(0));
  left(cv::Rect(0, 20, 40, 100)).setTo(255);
  const auto clipped = SelectFeaturesInRect(img, o, {}, cv::Rect(-30, 20, 70, 100));
  EXPECT_EQ(clipped.size(), SelectFeatures(img, o, {}, left).size());
  EXPECT_FALSE(clipped.empty());
  EXPECT_TRUE(SelectFeaturesInRect(img, o, {}, cv::Rect(300, 10, 20, 20)).empty());
  // An empty mask selects nothing.
  EXPECT_TRUE(SelectFeatures(img, o, {}, cv::Mat::zeros(img.size(), CV_8UC1)).empty());
}

TEST(FeatureSelectorTest, FlatImageAndStraightEdgeGiveNoFeatures) {
  // Eq. (A.14): a uniform area (two small eigenvalues) and a straight edge (aperture problem,
  // one small eigenvalue) are both rejected.
  cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(90));
  EXPECT_TRUE(SelectFeatures(flat, SelectorOptions{}).empty());
  cv::Mat edge(100, 100, CV_8UC1, cv::Scalar(40));
  edge(cv::Rect(50, 0, 50, 100)).setTo(200);
  EXPECT_TRUE(SelectFeatures(edge, SelectorOptions{}).empty());
}

}  // namespace
}  // namespace otsv::klt
