// C++17, with ROS 1's headers: see ros_test_node.h.

#include "ros_test_node.h"

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <cmath>

#include "otsv/runner/ros.h"

namespace otsv::runner::testing {

struct RosTestNode::Impl {
  std::vector<ros::Publisher> publishers;
  std::vector<ros::Subscriber> subscribers;
};

RosTestNode::RosTestNode() : impl_(std::make_unique<Impl>()) { StartRosNode("otsv_test"); }

RosTestNode::~RosTestNode() {
  for (ros::Subscriber& s : impl_->subscribers) s.shutdown();
  for (ros::Publisher& p : impl_->publishers) p.shutdown();
}

int RosTestNode::AdvertiseImage(const std::string& topic) {
  ros::NodeHandle nh;
  impl_->publishers.push_back(nh.advertise<sensor_msgs::Image>(topic, 10));
  return static_cast<int>(impl_->publishers.size()) - 1;
}

int RosTestNode::AdvertiseOdometry(const std::string& topic) {
  ros::NodeHandle nh;
  impl_->publishers.push_back(nh.advertise<nav_msgs::Odometry>(topic, 10));
  return static_cast<int>(impl_->publishers.size()) - 1;
}

void RosTestNode::PublishImage(int handle, const RawImage& image) const {
  sensor_msgs::Image m;
  m.header.stamp = image.stamp_s < 0 ? ros::Time::now() : ros::Time(image.stamp_s);
  m.encoding = image.encoding;
  m.width = image.width;
  m.height = image.height;
  m.step = image.step;
  m.data = image.data;
  impl_->publishers.at(handle).publish(m);
}

void RosTestNode::PublishOdometry(int handle, double x_m, double y_m, double yaw_rad) const {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time::now();
  m.pose.pose.position.x = x_m;
  m.pose.pose.position.y = y_m;
  m.pose.pose.orientation.z = std::sin(0.5 * yaw_rad);
  m.pose.pose.orientation.w = std::cos(0.5 * yaw_rad);
  impl_->publishers.at(handle).publish(m);
}

int RosTestNode::Subscribers(int handle) const {
  return static_cast<int>(impl_->publishers.at(handle).getNumSubscribers());
}

void RosTestNode::SubscribeTwist(const std::string& topic, std::function<void(double, double)> on_twist) {
  ros::NodeHandle nh;
  impl_->subscribers.push_back(nh.subscribe<geometry_msgs::Twist>(
      topic, 100, [on_twist](const geometry_msgs::TwistConstPtr& m) { on_twist(m->linear.x, m->angular.z); }));
}

int RosTestNode::TwistPublishers() const {
  int n = 0;
  for (const ros::Subscriber& s : impl_->subscribers) n += static_cast<int>(s.getNumPublishers());
  return n;
}

}  // namespace otsv::runner::testing
