#pragma once

// The optional ROS 1 node (issue 7): a source that subscribes sensor_msgs/Image (one topic,
// or two for a stereo pair) and a robot link that subscribes nav_msgs/Odometry and publishes
// geometry_msgs/Twist, through Debian's roscpp. Built only with -DOTSV_WITH_ROS=ON; in a
// build without it, RosAvailable() is false and the Make functions throw InputError saying
// so. The message decoding below is plain C++ and always built (and tested).
//
// The node is one per process (ros::init may run once): the first Make call starts it with
// its own spinner thread and no SIGINT handler of its own (the runner's stop signals
// apply). It needs a ROS master at ROS_MASTER_URI; without one the Make calls throw
// InputError naming the URI instead of waiting for one.
//
// geometry_msgs/Twist has no deadline: the runner publishes at its control rate (and zero
// at once on any fault), so a base driver with a command timeout (most have one, e.g.
// 0.25 s) stops the robot if the runner dies.

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "otsv/runner/clock.h"
#include "otsv/runner/robot_link.h"
#include "otsv/runner/source.h"

namespace otsv::runner {

struct RosOptions {
  std::string node_name = "otsv";
  // The source: one image topic, or two (left, right) for a stereo pair.
  std::vector<std::string> image_topics;
  std::string odom_topic = "/odom";
  std::string cmd_vel_topic = "/cmd_vel";
  // The source waits this long for its first image (its size is the run's camera size).
  double first_image_timeout_s = 10.0;
  // Read() waits this long for a new image, then reports the topic silent (kError: the
  // pipeline's frame timeout has stopped the robot by then) and waits again.
  double read_wait_s = 0.5;
  // A stereo pair is a left and a right image whose stamps differ by at most this much.
  double stereo_max_dt_s = 0.020;
  double hfov_deg = 60.0;  // nominal intrinsics for run.json (uncalibrated webcams)
  double rate_hz = 30.0;   // the nominal frame rate for run.json (frames keep their stamps)

  bool Check(std::string* error) const;
};

// Whether this build has the ROS node (-DOTSV_WITH_ROS=ON).
bool RosAvailable();

// Starts the process's node under node_name (the Make functions call this; a later call's
// name is ignored) and checks the master. For programs that then add their own publishers
// and subscribers with ros::NodeHandle (the tests' robot). Throws InputError without a
// master, or in a build without ROS.
void StartRosNode(const std::string& node_name);

// The images of options.image_topics. t_s is the image stamp relative to the first image's
// (receipt times when the publisher leaves stamps zero). A stereo frame is the newest pair
// within stereo_max_dt_s. An image that cannot be decoded, or of another size than the
// first, is a kError naming the topic and the field. Throws InputError without a master or
// when no first image comes within first_image_timeout_s.
std::unique_ptr<Source> MakeRosImageSource(const RosOptions& options, const Clock* clock);

// Publishes each command as a Twist (linear.x, angular.z) on cmd_vel_topic and keeps the
// newest valid Odometry of odom_topic (x, y, and the yaw of its quaternion); an odometry
// message with a non-finite value or a quaternion far from unit length is rejected and
// counted. Publishes zero on destruction.
std::unique_ptr<RobotLink> MakeRosRobotLink(const RosOptions& options, const Clock* clock);

// ---- Message decoding (no ROS headers; what the node does with each message) ----

// The fields of a sensor_msgs/Image.
struct RosImageView {
  std::string encoding;
  std::uint32_t width = 0, height = 0, step = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

// Into an 8-bit BGR (colour encodings) or grey (mono8) image owning its pixels. Encodings:
// bgr8, rgb8, bgra8, rgba8, mono8, and the two 4:2:2 webcam formats yuv422 (UYVY) and
// yuv422_yuy2 (YUYV). false with *why naming the field on anything else: another encoding,
// a size of 0 or over 8192, a step shorter than a row, data of another length than
// step * height.
bool DecodeRosImage(const RosImageView& image, cv::Mat* out, std::string* why);

// The yaw (rotation about z, radians) of the quaternion (x, y, z, w). false, with *why, when a
// component is not finite or the quaternion's norm is not within 1 +/- 0.01 (odometry
// publishers send unit quaternions; anything else is a fault, not a heading).
bool YawFromQuaternion(double x, double y, double z, double w, double* yaw_rad, std::string* why);

}  // namespace otsv::runner
