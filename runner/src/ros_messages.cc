// The ROS node's message decoding and options (otsv/runner/ros.h), built with or without
// ROS. The image conversion is written here rather than taken from cv_bridge: six
// encodings and a size check are a few lines over cv::cvtColor, and cv_bridge would add a
// second library (and its Boost) for them.

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "otsv/runner/ros.h"

namespace otsv::runner {
namespace {

struct Encoding {
  const char* name;
  int channels;    // 8-bit channels of the message's pixels
  int conversion;  // cv::COLOR_* into BGR, or -1: copied as is
};

constexpr Encoding kEncodings[] = {
    {"bgr8", 3, -1},
    {"rgb8", 3, cv::COLOR_RGB2BGR},
    {"bgra8", 4, cv::COLOR_BGRA2BGR},
    {"rgba8", 4, cv::COLOR_RGBA2BGR},
    {"mono8", 1, -1},
    {"yuv422", 2, cv::COLOR_YUV2BGR_UYVY},       // ROS's name for UYVY
    {"yuv422_yuy2", 2, cv::COLOR_YUV2BGR_YUY2},  // YUYV, what most UVC webcams send
};

constexpr std::uint32_t kMaxSidePx = 8192;

}  // namespace

bool DecodeRosImage(const RosImageView& image, cv::Mat* out, std::string* why) {
  auto fail = [&](const std::string& what) {
    if (why != nullptr) *why = what;
    return false;
  };
  const Encoding* encoding = nullptr;
  for (const Encoding& e : kEncodings) {
    if (image.encoding == e.name) encoding = &e;
  }
  if (encoding == nullptr) {
    return fail(fmt::format("encoding '{}' is not one of bgr8, rgb8, bgra8, rgba8, mono8, yuv422, yuv422_yuy2",
                            image.encoding));
  }
  if (image.width == 0 || image.height == 0 || image.width > kMaxSidePx || image.height > kMaxSidePx) {
    return fail(fmt::format("width x height {}x{} is not in 1..{}", image.width, image.height, kMaxSidePx));
  }
  const std::uint64_t row_bytes = std::uint64_t{image.width} * encoding->channels;
  if (image.step < row_bytes) {
    return fail(fmt::format("step {} is shorter than a row of {} {} pixels ({} bytes)", image.step, image.width,
                            image.encoding, row_bytes));
  }
  const std::uint64_t expected = std::uint64_t{image.step} * image.height;
  if (image.data == nullptr || image.size != expected) {
    return fail(fmt::format("data holds {} bytes, step x height is {}", image.size, expected));
  }
  const int type = CV_8UC(encoding->channels);
  // A view of the message's bytes; the conversion or the clone makes the owned copy.
  const cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width), type,
                     const_cast<std::uint8_t*>(image.data), image.step);
  if (encoding->conversion < 0) {
    *out = view.clone();
  } else {
    cv::cvtColor(view, *out, encoding->conversion);
  }
  return true;
}

bool YawFromQuaternion(double x, double y, double z, double w, double* yaw_rad, std::string* why) {
  auto fail = [&](const std::string& what) {
    if (why != nullptr) *why = what;
    return false;
  };
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(w)) {
    return fail("orientation has a non-finite component");
  }
  const double norm = std::sqrt(x * x + y * y + z * z + w * w);
  if (std::abs(norm - 1.0) > 0.01) return fail(fmt::format("orientation is not a unit quaternion (norm {:.4f})", norm));
  // The z-y-x (yaw-pitch-roll) yaw of the rotation.
  *yaw_rad = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return true;
}

bool RosOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (image_topics.size() > 2) return fail("--ros-image: one topic, or two for a stereo pair");
  for (const std::string& topic : image_topics) {
    if (topic.empty()) return fail("--ros-image: an empty topic name");
  }
  if (image_topics.size() == 2 && image_topics[0] == image_topics[1]) {
    return fail("--ros-image: the stereo pair's two topics are the same");
  }
  if (odom_topic.empty() || cmd_vel_topic.empty()) return fail("--ros-odom and --ros-cmd-vel must name topics");
  if (node_name.empty()) return fail("--ros-node must name the node");
  if (!(first_image_timeout_s > 0 && first_image_timeout_s <= 600)) return fail("the first-image timeout must be in (0, 600] s");
  if (!(read_wait_s > 0 && read_wait_s <= 60)) return fail("the read wait must be in (0, 60] s");
  if (!(stereo_max_dt_s >= 0 && stereo_max_dt_s <= 1)) return fail("the stereo pairing tolerance must be in [0, 1] s");
  if (!(hfov_deg > 1 && hfov_deg < 179)) return fail("--hfov must be in (1, 179) degrees");
  if (!(rate_hz > 0 && rate_hz <= 1000)) return fail("--rate must be in (0, 1000] Hz");
  return true;
}

}  // namespace otsv::runner
