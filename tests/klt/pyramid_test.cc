#include "otsv/image/pyramid.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

namespace otsv::image {
namespace {

TEST(PyramidTest, LevelSizesHalveRoundingUp) {
  Pyramid pyr(PyramidKernel::kA22);
  pyr.Build(cv::Mat(241, 320, CV_8UC1, cv::Scalar(7)), 3);
  ASSERT_EQ(pyr.num_levels(), 4);
  EXPECT_EQ(pyr.level(0).size(), cv::Size(320, 241));
  EXPECT_EQ(pyr.level(1).size(), cv::Size(160, 121));
  EXPECT_EQ(pyr.level(2).size(), cv::Size(80, 61));
  EXPECT_EQ(pyr.level(3).size(), cv::Size(40, 31));
  EXPECT_EQ(pyr.level(3).type(), CV_32FC1);
  // A constant image stays constant: the weights of Eq. (A.22) sum to one.
  double min_v, max_v;
  cv::minMaxLoc(pyr.level(3), &min_v, &max_v);
  EXPECT_FLOAT_EQ(min_v, 7.0);
  EXPECT_FLOAT_EQ(max_v, 7.0);
}

TEST(PyramidTest, KernelWeightsOfEquationA22) {
  // A single bright pixel at (2, 2) of level 0 contributes 1/4 to (1, 1) of level 1, and a
  // pixel at (3, 2) contributes 1/8 to (1, 1): the centre and 4-neighbour weights.
  cv::Mat img(8, 8, CV_32FC1, cv::Scalar(0));
  img.at<float>(2, 2) = 16.0f;
  cv::Mat down;
  DownsampleA22(img, &down);
  EXPECT_FLOAT_EQ(down.at<float>(1, 1), 4.0f);
  img.setTo(0);
  img.at<float>(2, 3) = 16.0f;  // row 2, column 3: horizontal neighbour of (2, 2)
  DownsampleA22(img, &down);
  EXPECT_FLOAT_EQ(down.at<float>(1, 1), 2.0f);
  img.setTo(0);
  img.at<float>(3, 3) = 16.0f;  // diagonal neighbour
  DownsampleA22(img, &down);
  EXPECT_FLOAT_EQ(down.at<float>(1, 1), 1.0f);
}

TEST(PyramidTest, BothKernelsKeepCoordinatesOfARamp) {
  // Whatever the kernel, level 1 at (x, y) must equal level 0 at (2x, 2y) on a linear ramp,
  // which the tracker relies on when it doubles d (Eq. A.23).
  cv::Mat img(64, 64, CV_32FC1);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) img.at<float>(y, x) = 2.0f * x - 1.5f * y + 100.0f;
  for (PyramidKernel kernel : {PyramidKernel::kGaussian5x5, PyramidKernel::kA22}) {
    Pyramid pyr(kernel);
    pyr.Build(img, 2);
    for (int y = 2; y < 14; ++y)
      for (int x = 2; x < 14; ++x)
        EXPECT_NEAR(pyr.level(2).at<float>(y, x), img.at<float>(4 * y, 4 * x), 1e-3);
  }
}

TEST(PyramidTest, LinearRampHalvesExactlyInTheInterior) {
  // On I(x, y) = 3x + 5y the kernel is symmetric, so level 1 at (x, y) equals
  // I(2x, 2y): coordinates scale by exactly two (Eq. A.23).
  cv::Mat img(32, 32, CV_32FC1);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) img.at<float>(y, x) = 3.0f * x + 5.0f * y;
  cv::Mat down;
  DownsampleA22(img, &down);
  for (int y = 1; y < 15; ++y)
    for (int x = 1; x < 15; ++x) EXPECT_NEAR(down.at<float>(y, x), 6.0f * x + 10.0f * y, 1e-4);
}

}  // namespace
}  // namespace otsv::image
