// The ROS node's message decoding (otsv/runner/ros.h), which every build has: each
// sensor_msgs/Image encoding against pixels of known colour, the malformed messages a
// publisher can send, the odometry quaternion's yaw; and what a build without the node says.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <numbers>

#include "otsv/base/error.h"
#include "otsv/runner/modes.h"
#include "otsv/runner/ros.h"

namespace otsv::runner {
namespace {

using ::testing::HasSubstr;

// A 4x2 image of (B, G, R) = (10, 20, 30) in the given encoding's byte order, rows padded
// to `step`.
std::vector<std::uint8_t> Pixels(const std::vector<std::uint8_t>& pixel, int width, int height, int step) {
  std::vector<std::uint8_t> data(static_cast<std::size_t>(step) * height, 0xEE);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::copy(pixel.begin(), pixel.end(), data.begin() + y * step + x * pixel.size());
    }
  }
  return data;
}

RosImageView View(const std::string& encoding, int width, int height, int step, const std::vector<std::uint8_t>& d) {
  return RosImageView{encoding, static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height),
                      static_cast<std::uint32_t>(step), d.data(), d.size()};
}

TEST(RosMessagesTest, EveryColourEncodingGivesTheSameBgrPixels) {
  const struct {
    const char* encoding;
    std::vector<std::uint8_t> pixel;
  } cases[] = {{"bgr8", {10, 20, 30}}, {"rgb8", {30, 20, 10}}, {"bgra8", {10, 20, 30, 255}}, {"rgba8", {30, 20, 10, 255}}};
  for (const auto& c : cases) {
    const int step = 4 * static_cast<int>(c.pixel.size()) + 3;  // padded rows
    const auto data = Pixels(c.pixel, 4, 2, step);
    cv::Mat out;
    std::string why;
    ASSERT_TRUE(DecodeRosImage(View(c.encoding, 4, 2, step, data), &out, &why)) << c.encoding << ": " << why;
    ASSERT_EQ(out.type(), CV_8UC3) << c.encoding;
    ASSERT_EQ(out.size(), cv::Size(4, 2));
    for (int y = 0; y < 2; ++y) {
      for (int x = 0; x < 4; ++x) EXPECT_EQ(out.at<cv::Vec3b>(y, x), cv::Vec3b(10, 20, 30)) << c.encoding;
    }
    EXPECT_NE(out.data, data.data()) << "the image must own its pixels (the message goes away)";
  }
}

TEST(RosMessagesTest, MonoStaysGrey) {
  const auto data = Pixels({77}, 5, 3, 5);
  cv::Mat out;
  ASSERT_TRUE(DecodeRosImage(View("mono8", 5, 3, 5, data), &out, nullptr));
  EXPECT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(out != 77), 0);
}

TEST(RosMessagesTest, WebcamYuv422LayoutsDecodeToTheirColour) {
  // Grey (U = V = 128) and a colour, in both byte orders: UYVY (ROS "yuv422") and YUYV
  // ("yuv422_yuy2"). The truth: ITU-R BT.601 with studio swing (Y 16..235), what webcams send.
  for (const std::uint8_t u : {std::uint8_t{128}, std::uint8_t{60}}) {
    const std::uint8_t y = 120, v = 200;
    const double luma = 1.164 * (y - 16);
    const cv::Vec3d want(luma + 2.018 * (u - 128), luma - 0.813 * (v - 128) - 0.391 * (u - 128),
                         luma + 1.596 * (v - 128));
    const auto uyvy = Pixels({u, y, v, y}, 2, 2, 8);  // two pixels per 4 bytes
    const auto yuyv = Pixels({y, u, y, v}, 2, 2, 8);
    cv::Mat a, b;
    ASSERT_TRUE(DecodeRosImage(View("yuv422", 4, 2, 8, uyvy), &a, nullptr));
    ASSERT_TRUE(DecodeRosImage(View("yuv422_yuy2", 4, 2, 8, yuyv), &b, nullptr));
    ASSERT_EQ(a.size(), cv::Size(4, 2));
    for (const cv::Mat* m : {&a, &b}) {
      const cv::Vec3b got = m->at<cv::Vec3b>(1, 3);
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(got[k], std::clamp(want[k], 0.0, 255.0), 2) << "u " << int(u) << " channel " << k;
      }
    }
  }
}

TEST(RosMessagesTest, MalformedImagesAreRefusedNamingTheField) {
  const auto data = Pixels({1, 2, 3}, 4, 2, 12);
  const struct {
    RosImageView view;
    const char* field;
  } cases[] = {
      {View("bayer_rggb8", 4, 2, 12, data), "encoding 'bayer_rggb8'"},
      {View("bgr8", 0, 2, 12, data), "width x height 0x2"},
      {View("bgr8", 9000, 2, 27000, data), "width x height 9000x2"},
      {View("bgr8", 4, 2, 11, data), "step 11 is shorter"},
      {View("bgr8", 4, 3, 12, data), "data holds 24 bytes, step x height is 36"},
      {View("bgr8", 4, 1, 12, data), "data holds 24 bytes, step x height is 12"},
  };
  for (const auto& c : cases) {
    cv::Mat out;
    std::string why;
    EXPECT_FALSE(DecodeRosImage(c.view, &out, &why)) << c.field;
    EXPECT_THAT(why, HasSubstr(c.field));
  }
}

TEST(RosMessagesTest, YawOfTheOdometryQuaternion) {
  for (const double yaw : {0.0, 0.3, -1.2, 3.0, -3.1}) {
    double got = 99;
    // A rotation about z by yaw: (0, 0, sin(yaw / 2), cos(yaw / 2)).
    ASSERT_TRUE(YawFromQuaternion(0, 0, std::sin(yaw / 2), std::cos(yaw / 2), &got, nullptr));
    EXPECT_NEAR(got, yaw, 1e-12);
  }
  // A robot pitched on a ramp still has its heading: yaw 0.5 after pitch 0.1 (z-y-x order).
  const double cy = std::cos(0.25), sy = std::sin(0.25), cp = std::cos(0.05), sp = std::sin(0.05);
  double got = 0;
  ASSERT_TRUE(YawFromQuaternion(-sy * sp, cy * sp, sy * cp, cy * cp, &got, nullptr));
  EXPECT_NEAR(got, 0.5, 1e-12);

  std::string why;
  EXPECT_FALSE(YawFromQuaternion(0, 0, std::numeric_limits<double>::quiet_NaN(), 1, &got, &why));
  EXPECT_THAT(why, HasSubstr("non-finite"));
  EXPECT_FALSE(YawFromQuaternion(0, 0, 0, 0, &got, &why));  // an unset orientation
  EXPECT_THAT(why, HasSubstr("not a unit quaternion"));
}

TEST(RosMessagesTest, OptionsAreChecked) {
  RosOptions o;
  o.image_topics = {"/left", "/left"};
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("the same"));
  o.image_topics = {"/a", "/b", "/c"};
  EXPECT_FALSE(o.Check(&error));
  o.image_topics = {"/left", "/right"};
  o.cmd_vel_topic.clear();
  EXPECT_FALSE(o.Check(&error));
  o.cmd_vel_topic = "/cmd_vel";
  EXPECT_TRUE(o.Check(&error)) << error;
}

TEST(RosMessagesTest, RunOptionsAskForTheRosBuildOnlyWhereItIsMissing) {
  RunOptions o;
  o.ros.image_topics = {"/camera/image_raw"};
  o.robot = "ros";
  o.out = "unused";
  std::string error;
  if (RosAvailable()) {
    EXPECT_TRUE(o.Check(&error)) << error;
  } else {
    EXPECT_FALSE(o.Check(&error));
    EXPECT_THAT(error, HasSubstr("-DOTSV_WITH_ROS=ON"));
    EXPECT_THROW(MakeRosRobotLink(o.ros, &DefaultClock()), InputError);
  }
  // One source only, ROS or another.
  o.logged = "some_run";
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THAT(error, HasSubstr("exactly one source"));
}

}  // namespace
}  // namespace otsv::runner
