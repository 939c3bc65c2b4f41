#include "otsv/klt/tracker.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <vector>

#include "otsv/image/synthetic.h"
#include "otsv/klt/feature_selector.h"

namespace otsv::klt {
namespace {

constexpr int kLevels = 3;

// Image J = I moved by a known similarity; features and their true positions.
struct WarpCase {
  cv::Mat I, J;
  std::vector<cv::Point2f> pts, truth;
};

WarpCase MakeCase(cv::Point2f shift, double rotation_deg = 0, double scale = 1, double gain = 1,
                  double bias = 0, std::uint32_t seed = 11) {
  WarpCase c;
  c.I = image::MakeSyntheticTexture({320, 240}, seed);
  cv::Mat m = cv::getRotationMatrix2D({159.5f, 119.5f}, rotation_deg, scale);
  m.at<double>(0, 2) += shift.x;
  m.at<double>(1, 2) += shift.y;
  cv::Mat warped;
  cv::warpAffine(c.I, warped, m, c.I.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT101);
  warped.convertTo(c.J, CV_8U, gain, bias);
  SelectorOptions sel;
  sel.max_features = 60;
  sel.border_px = 30;
  for (const auto& f : SelectFeatures(c.I, sel)) {
    c.pts.push_back(f.pt);
    const cv::Matx23d a(m);
    c.truth.emplace_back(static_cast<float>(a(0, 0) * f.pt.x + a(0, 1) * f.pt.y + a(0, 2)),
                         static_cast<float>(a(1, 0) * f.pt.x + a(1, 1) * f.pt.y + a(1, 2)));
  }
  return c;
}

std::vector<TrackResult> RunTracker(const WarpCase& c, const TrackerOptions& o) {
  image::Pyramid pi, pj;
  pi.Build(c.I, o.pyramid_levels);
  pj.Build(c.J, o.pyramid_levels);
  std::vector<TrackResult> r(c.pts.size());
  Tracker(o).Track(pi, pj, c.pts, r);
  return r;
}

// Fraction of features tracked and within `tol` px of the truth.
double Survival(const WarpCase& c, const std::vector<TrackResult>& r, double tol = 1.0) {
  int ok = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (r[k].status == TrackStatus::kTracked && cv::norm(r[k].pt - c.truth[k]) <= tol) ++ok;
  }
  return static_cast<double>(ok) / static_cast<double>(r.size());
}

TEST(TrackerTest, RecoversSubpixelTranslation) {
  const WarpCase c = MakeCase({3.3f, -2.7f});
  ASSERT_EQ(c.pts.size(), 60u);
  TrackerOptions o;
  const auto r = RunTracker(c, o);
  std::vector<double> err;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (r[k].status == TrackStatus::kTracked) err.push_back(cv::norm(r[k].pt - c.truth[k]));
  }
  EXPECT_GE(err.size(), 57u);
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.1);
  EXPECT_GE(Survival(c, r, 0.5), 0.95);
}

TEST(TrackerTest, LargeMotionNeedsThePyramid) {
  // 18 px is far beyond a 7x7 window: coarse to fine (Eq. A.23) must carry it.
  const WarpCase c = MakeCase({18.0f, 11.0f}, 4.0, 1.04);
  TrackerOptions o;
  // Rotation and scale add up to 8 px at the border, so a few features lie beyond the
  // coarse level's basin; OpenCV's tracker keeps 0.95 on this case.
  EXPECT_GE(Survival(c, RunTracker(c, o)), 0.85);
  o.pyramid_levels = 4;
  EXPECT_GE(Survival(c, RunTracker(c, o)), 0.95);
  o.pyramid_levels = 0;
  EXPECT_LT(Survival(c, RunTracker(c, o)), 0.3);
}

TEST(TrackerTest, GainBiasModelKeepsFeaturesUnderBrightnessChange) {
  // J' = 0.6 J + 20: the gain/bias model of Sec. 3.2 keeps the features, the unmodified
  // tracker declares most of them lost (Fig. 3.13).
  const WarpCase c = MakeCase({5.5f, 2.25f}, 2.0, 0.98, 0.6, 20.0);
  TrackerOptions o;
  EXPECT_GE(Survival(c, RunTracker(c, o)), 0.9);
  o.gain_model = GainModel::kNone;
  const auto plain = RunTracker(c, o);
  EXPECT_LT(Survival(c, plain), 0.5);
  const auto high_residue = std::count_if(plain.begin(), plain.end(), [](const TrackResult& r) {
    return r.status == TrackStatus::kHighResidue;
  });
  EXPECT_GT(high_residue, static_cast<long>(plain.size() / 2));
}

TEST(TrackerTest, GainEstimates) {
  // Pure gain: E(I^2) = alpha^2 E(J^2) gives alpha = 1 / 0.6 (up to rounding).
  const WarpCase pure = MakeCase({2.0f, -3.0f}, 0.0, 1.0, 0.6, 0.0);
  TrackerOptions o;
  int n = 0;
  for (const auto& r : RunTracker(pure, o)) {
    if (r.status != TrackStatus::kTracked) continue;
    EXPECT_NEAR(r.gain, 1.0 / 0.6, 0.05);
    EXPECT_NEAR(r.bias, 0.0, 3.0);
    ++n;
  }
  EXPECT_GE(n, 54);
  // With a bias the literal equations of Sec. 3.2 no longer recover the gain; the mean/std
  // variant does: alpha = 1 / 0.6, beta = -20 / 0.6.
  // Integer shift: interpolation at a half pixel would smooth J and bias std(I)/std(J).
  const WarpCase biased = MakeCase({2.0f, -3.0f}, 0.0, 1.0, 0.6, 20.0);
  o.gain_model = GainModel::kMeanStd;
  std::vector<float> gains, biases;
  for (const auto& r : RunTracker(biased, o)) {
    if (r.status != TrackStatus::kTracked) continue;
    gains.push_back(r.gain);
    biases.push_back(r.bias);
  }
  ASSERT_GE(gains.size(), 54u);
  // Per window the estimate is noisy (quantisation of the darker image); the median is not.
  std::sort(gains.begin(), gains.end());
  std::sort(biases.begin(), biases.end());
  EXPECT_NEAR(gains[gains.size() / 2], 1.0 / 0.6, 0.03);
  EXPECT_NEAR(biases[biases.size() / 2], -20.0 / 0.6, 3.0);
}

TEST(TrackerTest, MeanStdVariantIsExactForAffineBrightness) {
  const WarpCase c = MakeCase({-4.0f, 6.5f}, 0.0, 1.0, 1.6, -40.0);
  TrackerOptions o;
  o.gain_model = GainModel::kMeanStd;
  EXPECT_GE(Survival(c, RunTracker(c, o)), 0.85);  // saturation at 255 costs bright windows
}

TEST(TrackerTest, ForwardBackwardIsConsistent) {
  const WarpCase c = MakeCase({2.6f, 1.4f}, 1.5);
  TrackerOptions o;
  image::Pyramid pi, pj;
  pi.Build(c.I, kLevels);
  pj.Build(c.J, kLevels);
  Tracker t(o);
  std::vector<TrackResult> fwd(c.pts.size()), bwd(c.pts.size());
  t.Track(pi, pj, c.pts, fwd);
  std::vector<cv::Point2f> moved;
  for (const auto& r : fwd) moved.push_back(r.pt);
  t.Track(pj, pi, moved, bwd);
  int checked = 0;
  for (std::size_t k = 0; k < c.pts.size(); ++k) {
    if (fwd[k].status != TrackStatus::kTracked || bwd[k].status != TrackStatus::kTracked) continue;
    EXPECT_LT(cv::norm(bwd[k].pt - c.pts[k]), 0.1);
    ++checked;
  }
  EXPECT_GE(checked, 55);
}

TEST(TrackerTest, InitialGuessIsUsed) {
  // 40 px is too far for 1 level; with a guess within a few px it tracks.
  const WarpCase c = MakeCase({40.0f, 0.0f});
  TrackerOptions o;
  o.pyramid_levels = 1;
  image::Pyramid pi, pj;
  pi.Build(c.I, 1);
  pj.Build(c.J, 1);
  std::vector<cv::Point2f> guess;
  for (const auto& t : c.truth) guess.push_back(t + cv::Point2f(1.5f, -1.0f));
  std::vector<TrackResult> r(c.pts.size());
  Tracker(o).Track(pi, pj, c.pts, r, guess);
  int ok = 0, inside = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (c.truth[k].x > 300) continue;  // moved out of the image
    ++inside;
    if (r[k].status == TrackStatus::kTracked && cv::norm(r[k].pt - c.truth[k]) < 0.5) ++ok;
  }
  EXPECT_GE(ok, inside * 9 / 10);
}

TEST(TrackerTest, LostFeatureStatuses) {
  const cv::Mat I = image::MakeSyntheticTexture({320, 240}, 21);
  TrackerOptions o;
  image::Pyramid pi, pj;
  pi.Build(I, kLevels);

  // Out of image: J is I moved left so that a feature's true position is 2 px from the
  // left edge (its window crosses the border); a feature further right stays as a control.
  std::vector<cv::Point2f> pts(2, cv::Point2f(-1, -1));
  SelectorOptions sel;
  sel.max_features = 400;
  for (const auto& f : SelectFeatures(I, sel)) {
    if (f.pt.x < 60 && pts[0].x < 0) pts[0] = f.pt;
    if (f.pt.x > 150 && f.pt.x < 300 && pts[1].x < 0) pts[1] = f.pt;
  }
  ASSERT_GE(pts[0].x, 0);
  ASSERT_GE(pts[1].x, 0);
  const float shift = pts[0].x - 2.0f;
  cv::Mat J;
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -shift, 0, 1, 0);
  cv::warpAffine(I, J, m, I.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  pj.Build(J, kLevels);
  Tracker tracker(o);
  std::vector<TrackResult> r(2);
  const std::vector<cv::Point2f> guess = {pts[0] - cv::Point2f(shift, 0), pts[1] - cv::Point2f(shift, 0)};
  tracker.Track(pi, pj, pts, r, guess);
  EXPECT_EQ(r[0].status, TrackStatus::kOutOfImage);
  EXPECT_EQ(r[1].status, TrackStatus::kTracked);
  EXPECT_LT(cv::norm(r[1].pt - guess[1]), 0.2);
  r.resize(1);

  // Small eigenvalue: a window in a flat area.
  cv::Mat flat = I.clone();
  flat(cv::Rect(100, 80, 60, 60)).setTo(77);
  image::Pyramid pf;
  pf.Build(flat, 0);
  TrackerOptions o0 = o;
  o0.pyramid_levels = 0;
  Tracker t0(o0);
  pts = {{130, 110}};
  t0.Track(pf, pf, pts, r);
  EXPECT_EQ(r[0].status, TrackStatus::kSmallEigenvalue);

  // No convergence: one iteration is not enough for a 2.5 px sub-pixel motion at level 0.
  const WarpCase c = MakeCase({2.5f, 1.5f});
  o0.max_iterations = 1;
  const auto nc = RunTracker(c, o0);
  EXPECT_GT(std::count_if(nc.begin(), nc.end(),
                          [](const TrackResult& x) { return x.status == TrackStatus::kNoConvergence; }),
            static_cast<long>(nc.size() / 2));

  // High residue: J is an unrelated image; whatever the tracker converges to, the affine
  // dissimilarity check of A.3 rejects it.
  WarpCase other = MakeCase({0, 0});
  other.J = image::MakeSyntheticTexture({320, 240}, 999);
  const auto hr = RunTracker(other, o);
  EXPECT_LT(Survival(other, hr), 0.05);
  EXPECT_GE(std::count_if(hr.begin(), hr.end(),
                          [](const TrackResult& x) { return x.status == TrackStatus::kHighResidue; }),
            static_cast<long>(hr.size() / 4));
}

TEST(TrackerTest, OptionsCheck) {
  TrackerOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  o.window_size = 8;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("window_size"), std::string::npos);
  EXPECT_EQ(ToString(TrackStatus::kHighResidue), "high_residue");
}

}  // namespace
}  // namespace otsv::klt
