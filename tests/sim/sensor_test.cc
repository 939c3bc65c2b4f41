#include "otsv/sim/sensor.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "otsv/image/synthetic.h"

namespace otsv::sim {
namespace {

TEST(SensorModelTest, NoiseHasTheAskedSigmaAndIsDeterministic) {
  SensorOptions o;
  o.noise_sigma = 4.0;
  const cv::Mat flat(120, 160, CV_8UC1, cv::Scalar(128));
  SensorModel a(o, 3), b(o, 3), c(o, 4);
  const cv::Mat na = a.Apply(flat, 0), nb = b.Apply(flat, 0), nc = c.Apply(flat, 0);
  EXPECT_EQ(cv::norm(na, nb, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(na, nc, cv::NORM_INF), 0.0);
  cv::Scalar mean, sd;
  cv::meanStdDev(na, mean, sd);
  EXPECT_NEAR(mean[0], 128.0, 0.3);
  EXPECT_NEAR(sd[0], 4.0, 0.2);  // rounding adds 1/12 grey level^2
}

TEST(SensorModelTest, AutoGainFollowsALightingDropWithALag) {
  // The sun goes behind a cloud at t = 1 s (lighting 1.0 -> 0.5 over 0.1 s): the image first
  // darkens, then the auto-gain brings the mean back to its target within a few time
  // constants.
  SensorOptions o;
  o.lighting_keys = {{1.0, 1.0}, {1.1, 0.5}};
  o.auto_gain_time_constant_s = 0.5;
  o.auto_gain_target_mean = 100.0;
  const cv::Mat scene = image::MakeSyntheticTexture({160, 120}, 2);
  const double scene_mean = cv::mean(scene)[0];
  SensorModel s(o, 1);
  double mean_before = 0, mean_just_after = 0, mean_late = 0;
  for (int k = 0; k <= 150; ++k) {
    const double t = k / 30.0;
    const double m = cv::mean(s.Apply(scene, t))[0];
    if (k == 29) mean_before = m;
    if (k == 34) mean_just_after = m;  // t = 1.13 s
    if (k == 150) mean_late = m;       // t = 5 s
  }
  EXPECT_NEAR(mean_before, 100.0, 1.5);
  EXPECT_LT(mean_just_after, 70.0);
  EXPECT_NEAR(mean_late, 100.0, 2.0);
  EXPECT_NEAR(s.gain(), 100.0 / (0.5 * scene_mean), 0.05);
  EXPECT_DOUBLE_EQ(s.LightingAt(1.05), 0.75);
}

TEST(SensorModelTest, JpegChangesTheImageALittle) {
  SensorOptions o;
  o.jpeg_quality = 60;
  const cv::Mat scene = image::MakeSyntheticTexture({160, 120}, 5);
  SensorModel s(o, 1);
  const cv::Mat out = s.Apply(scene, 0);
  ASSERT_EQ(out.size(), scene.size());
  ASSERT_EQ(out.type(), scene.type());
  const double mean_abs = cv::norm(out, scene, cv::NORM_L1) / static_cast<double>(scene.total());
  EXPECT_GT(mean_abs, 0.5);
  EXPECT_LT(mean_abs, 8.0);
}

TEST(SensorModelTest, OptionsCheck) {
  SensorOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  o.lighting_keys = {{1.0, 1.0}, {1.0, 0.5}};
  EXPECT_FALSE(o.Check(&error));
  o.lighting_keys.clear();
  o.jpeg_quality = 101;
  EXPECT_FALSE(o.Check(&error));
}

}  // namespace
}  // namespace otsv::sim
