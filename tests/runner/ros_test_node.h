#pragma once

// The tests' side of ROS (tests/runner/ros_test.cc): publishers of sensor_msgs/Image and
// nav_msgs/Odometry and subscribers of geometry_msgs/Twist on the process's node, behind
// plain types. ROS 1's message headers build only as C++17 (runner/CMakeLists.txt), the
// runner's headers only as C++20: this header joins the two without either's.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace otsv::runner::testing {

// A sensor_msgs/Image as sent, malformed or not.
struct RawImage {
  std::string encoding = "mono8";
  std::uint32_t width = 0, height = 0, step = 0;
  std::vector<std::uint8_t> data;
  double stamp_s = -1.0;  // < 0: ros::Time::now()
};

class RosTestNode {
 public:
  // Starts the process's node (StartRosNode) if the runner has not.
  RosTestNode();
  ~RosTestNode();

  // Publishers; each returns a handle for Publish* and Subscribers.
  int AdvertiseImage(const std::string& topic);
  int AdvertiseOdometry(const std::string& topic);
  void PublishImage(int handle, const RawImage& image) const;
  // Pose (x, y, yaw) as nav_msgs/Odometry: position and a quaternion about z; stamped now.
  void PublishOdometry(int handle, double x_m, double y_m, double yaw_rad) const;
  int Subscribers(int handle) const;

  // on_twist(linear.x, angular.z) on the node's spinner thread, for each Twist on topic.
  void SubscribeTwist(const std::string& topic, std::function<void(double, double)> on_twist);
  // Publishers of the subscribed Twist topics (0 until the runner's link has connected).
  int TwistPublishers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace otsv::runner::testing
