#include "otsv/image/graph_segmentation.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <random>
#include <stdexcept>

#include "otsv/image/synthetic.h"

namespace otsv::image {
namespace {

// Four flat quadrants of clearly different colours, unsmoothed (smoothing would blend a
// strip along each border into regions of their own): four regions, labelled in raster
// order of their first pixels.
TEST(GraphSegmentationTest, FlatQuadrantsAreFourRegionsInRasterOrder) {
  cv::Mat image(40, 60, CV_8UC3);
  image(cv::Rect(0, 0, 30, 20)).setTo(cv::Scalar(200, 30, 30));
  image(cv::Rect(30, 0, 30, 20)).setTo(cv::Scalar(30, 200, 30));
  image(cv::Rect(0, 20, 30, 20)).setTo(cv::Scalar(30, 30, 200));
  image(cv::Rect(30, 20, 30, 20)).setTo(cv::Scalar(220, 220, 220));
  int regions = 0;
  const cv::Mat labels = SegmentGraph(image, {0.0, 200.0, 20}, &regions);
  ASSERT_EQ(labels.type(), CV_32S);
  ASSERT_EQ(labels.size(), image.size());
  EXPECT_EQ(regions, 4);
  const int expected[2][2] = {{0, 1}, {2, 3}};
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      ASSERT_EQ(labels.at<int>(y, x), expected[y / 20][x / 30]) << "at (" << x << ", " << y << ")";
    }
  }
}

// A 3x3 speck is its own region only when min_size allows it.
TEST(GraphSegmentationTest, RegionsBelowTheMinimumSizeJoinANeighbour) {
  cv::Mat image(30, 30, CV_8UC1, cv::Scalar(50));
  image(cv::Rect(10, 10, 3, 3)).setTo(cv::Scalar(250));
  int regions = 0;
  cv::Mat labels = SegmentGraph(image, {0.0, 50.0, 0}, &regions);
  EXPECT_EQ(regions, 2);
  EXPECT_NE(labels.at<int>(11, 11), labels.at<int>(0, 0));
  labels = SegmentGraph(image, {0.0, 50.0, 20}, &regions);
  EXPECT_EQ(regions, 1);
  EXPECT_EQ(cv::countNonZero(labels), 0);
}

// The same labels as OpenCV's implementation of the algorithm, pixel for pixel, on textured
// and noisy images in colour and grey and for several k (ties between equal weights could
// break differently in principle; on these images there are none that matter).
TEST(GraphSegmentationTest, LabelsEqualOpenCvsGraphSegmentation) {
  std::mt19937 rng(7);
  for (int i = 0; i < 6; ++i) {
    cv::Mat grey = MakeSyntheticTexture(cv::Size(97, 71), 100u + static_cast<std::uint32_t>(i));
    cv::Mat noise(grey.size(), CV_8UC1);
    cv::randu(noise, 0, 16);
    grey = grey + noise;
    cv::Mat colour;
    cv::merge(std::vector<cv::Mat>{grey, 255 - grey, grey / 2 + 60}, colour);
    for (const cv::Mat& image : {colour, grey}) {
      for (const float k : {50.0f, 200.0f, 800.0f}) {
        auto reference = cv::ximgproc::segmentation::createGraphSegmentation(0.5, k, 20);
        cv::Mat expected;
        reference->processImage(image, expected);
        double max_label = 0;
        cv::minMaxLoc(expected, nullptr, &max_label);
        int regions = 0;
        const cv::Mat labels = SegmentGraph(image, {0.5, k, 20}, &regions);
        EXPECT_EQ(regions, static_cast<int>(max_label) + 1) << "image " << i << ", k " << k;
        EXPECT_EQ(cv::countNonZero(labels != expected), 0)
            << "image " << i << ", " << image.channels() << " channels, k " << k;
        EXPECT_GT(regions, 1);
      }
    }
  }
}

TEST(GraphSegmentationTest, BadInputIsRejected) {
  EXPECT_THROW(SegmentGraph(cv::Mat(), {}), std::invalid_argument);
  EXPECT_THROW(SegmentGraph(cv::Mat(8, 8, CV_16UC1, cv::Scalar(0)), {}), std::invalid_argument);
  EXPECT_THROW(SegmentGraph(cv::Mat(8, 8, CV_8UC2, cv::Scalar(0)), {}), std::invalid_argument);
  const cv::Mat ok(8, 8, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(SegmentGraph(ok, {-1.0, 200.0, 20}), std::invalid_argument);
  EXPECT_THROW(SegmentGraph(ok, {0.5, 0.0, 20}), std::invalid_argument);
  EXPECT_THROW(SegmentGraph(ok, {0.5, 200.0, -1}), std::invalid_argument);
  std::string error;
  EXPECT_FALSE((GraphSegmentationOptions{0.5, 0.0, 20}.Check(&error)));
  EXPECT_NE(error.find("k must be positive"), std::string::npos);
}

}  // namespace
}  // namespace otsv::image
