#include "otsv/person/stereo_disparity.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "otsv/image/synthetic.h"
#include "otsv/klt/feature_selector.h"

namespace otsv::person {
namespace {

std::vector<cv::Point2f> Select(const cv::Mat& gray) {
  klt::SelectorOptions s;
  s.max_features = 80;
  std::vector<cv::Point2f> pts;
  for (const auto& f : klt::SelectFeatures(gray, s)) pts.push_back(f.pt);
  return pts;
}

cv::Mat Shift(const cv::Mat& src, double dx) {
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, 0);
  cv::warpAffine(src, out, m, src.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(StereoDisparityTest, RecoversAKnownHorizontalShift) {
  const cv::Mat left = image::MakeSyntheticTexture({320, 240}, 3);
  // The right camera sees every point 6.5 px further left: disparity x_l - x_r = 6.5.
  const cv::Mat right = Shift(left, -6.5);
  image::Pyramid pl, pr;
  pl.Build(left, 3);
  pr.Build(right, 3);
  StereoMatcher matcher(StereoOptions{});
  const std::vector<cv::Point2f> pts = Select(left);
  ASSERT_GE(pts.size(), 40u);
  std::vector<StereoMatch> m;
  matcher.Match(pl, pr, pts, &m);
  int ok = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (!m[i].ok) continue;
    ++ok;
    EXPECT_NEAR(m[i].disparity_px, 6.5, 0.25) << i;
    EXPECT_NEAR(m[i].right.y, pts[i].y, 0.25);
  }
  EXPECT_GE(ok, static_cast<int>(0.8 * pts.size()));
}

TEST(StereoDisparityTest, BackMatchRejectsFeaturesWithoutAConsistentMatch) {
  const cv::Mat left = image::MakeSyntheticTexture({320, 240}, 5);
  // The right half of the right image is unrelated texture: features there have no true
  // match, and the left-right check (epsilon_t = 2 px) must reject most of them.
  cv::Mat right = Shift(left, -4.0);
  image::MakeSyntheticTexture({160, 240}, 99).copyTo(right(cv::Rect(160, 0, 160, 240)));
  image::Pyramid pl, pr;
  pl.Build(left, 3);
  pr.Build(right, 3);
  StereoMatcher matcher(StereoOptions{});
  const std::vector<cv::Point2f> pts = Select(left);
  std::vector<StereoMatch> m;
  matcher.Match(pl, pr, pts, &m);
  int left_ok = 0, left_n = 0, right_ok = 0, right_n = 0, right_wrong = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (pts[i].x < 140) {
      ++left_n;
      left_ok += m[i].ok;
    } else if (pts[i].x > 180) {
      ++right_n;
      right_ok += m[i].ok;
      right_wrong += m[i].ok && std::abs(m[i].disparity_px - 4.0) > 1.0;
    }
  }
  ASSERT_GT(left_n, 10);
  ASSERT_GT(right_n, 10);
  EXPECT_GE(left_ok, 0.8 * left_n);
  EXPECT_LE(right_ok, 0.3 * right_n);
  EXPECT_LE(right_wrong, 0.2 * right_n);
}

}  // namespace
}  // namespace otsv::person
