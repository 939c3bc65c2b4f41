// The ROS 1 node (otsv/runner/ros.h), built with -DOTSV_WITH_ROS=ON: roscpp subscribers
// and a publisher, their callbacks run on the node's spinner thread and hand over under a
// mutex to the pipeline's threads.

#include <fmt/format.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

#include "otsv/base/error.h"
#include "otsv/runner/ros.h"

namespace otsv::runner {
namespace {

// The process's node: ros::init runs once; the master is asked for at every start, so a
// master started later is found.
struct Node {
  std::mutex mutex;
  bool initialised = false;
  std::unique_ptr<ros::NodeHandle> handle;
  std::unique_ptr<ros::AsyncSpinner> spinner;

  ~Node() {
    if (spinner) spinner->stop();
    handle.reset();
    if (initialised && ros::isStarted()) ros::shutdown();
  }
};

Node& TheNode() {
  static Node node;
  return node;
}

ros::NodeHandle& StartNode(const std::string& name) {
  Node& node = TheNode();
  std::lock_guard<std::mutex> lock(node.mutex);
  if (!node.initialised) {
    ros::M_string remappings;
    // The runner's own SIGINT/SIGTERM handling stops the robot (InstallStopSignals).
    ros::init(remappings, name, ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
    node.initialised = true;
  }
  if (!ros::master::check()) {
    throw InputError("ROS", fmt::format("no ROS master answers at {} (start roscore, or set ROS_MASTER_URI)",
                                        ros::master::getURI()));
  }
  if (!node.handle) {
    node.handle = std::make_unique<ros::NodeHandle>();
    node.spinner = std::make_unique<ros::AsyncSpinner>(1);
    node.spinner->start();
  }
  return *node.handle;
}

double StampSeconds(const ros::Time& t) { return t.toSec(); }

class RosImageSource : public Source {
 public:
  RosImageSource(const RosOptions& o, const Clock* clock) : options_(o), clock_(clock) {
    std::string error;
    if (!o.Check(&error)) throw InputError("ROS source: " + error);
    if (o.image_topics.empty()) throw InputError("ROS source: no image topic (--ros-image)");
    ros::NodeHandle& nh = StartNode(o.node_name);
    const std::int64_t start_ns = clock_->NowNs();
    for (std::size_t i = 0; i < o.image_topics.size(); ++i) {
      // A queue of 2: the spinner hands the newest image over at once; older ones are
      // replaced (the pipeline takes only the newest frame in any case).
      subscribers_.push_back(nh.subscribe<sensor_msgs::Image>(
          o.image_topics[i], 2, [this, i](const sensor_msgs::ImageConstPtr& m) { OnImage(i, *m); }));
    }
    std::unique_lock<std::mutex> lock(mutex_);
    const bool got = ready_.wait_for(lock, std::chrono::nanoseconds(SecondsToNs(o.first_image_timeout_s)),
                                     [&] { return pending_.has_value(); });
    if (!got) {
      const std::string topics = fmt::format("{}", fmt::join(o.image_topics, ", "));
      throw InputError(topics, fmt::format("no {} within {:.1f} s{}", o.image_topics.size() == 2 ? "stereo pair" : "image",
                                           o.first_image_timeout_s,
                                           error_.empty() ? " (is the camera driver publishing?)" : ": " + error_));
    }
    error_.clear();
    const std::vector<std::string> names =
        o.image_topics.size() == 2 ? std::vector<std::string>{"left", "right"} : std::vector<std::string>{"front"};
    for (std::size_t i = 0; i < names.size(); ++i) {
      const cv::Mat& m = pending_->images[i];
      cameras_.push_back(NominalCamera(names[i], m.cols, m.rows, o.hfov_deg));
    }
    first_stamp_s_ = pending_->stamp_s;
    start_ns_ = start_ns;
  }

  ~RosImageSource() override {
    for (ros::Subscriber& s : subscribers_) s.shutdown();  // no callback runs after this
  }

  ReadStatus Read(Frame* frame, std::string* error) override {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool woke = ready_.wait_for(lock, std::chrono::nanoseconds(SecondsToNs(options_.read_wait_s)),
                                      [&] { return pending_.has_value() || !error_.empty() || !ros::ok(); });
    if (!ros::ok()) return ReadStatus::kEnd;  // the node was shut down
    if (!woke) {
      *error = fmt::format("{}: no image for {:.0f} ms", fmt::join(options_.image_topics, ", "),
                           options_.read_wait_s * 1e3);
      return ReadStatus::kError;
    }
    if (!error_.empty()) {
      *error = std::move(error_);
      error_.clear();
      return ReadStatus::kError;
    }
    Pending p = std::move(*pending_);
    pending_.reset();
    lock.unlock();
    frame->images = std::move(p.images);
    // Publishers that leave stamps zero: the receipt times.
    frame->t_s = first_stamp_s_ > 0 ? p.stamp_s - first_stamp_s_ : NsToSeconds(p.received_ns - start_ns_);
    return ReadStatus::kFrame;
  }

  io::RunInfo Info() const override {
    io::RunInfo info;
    info.source = "ros";
    info.scenario = fmt::format("{}", fmt::join(options_.image_topics, ","));
    info.rate_hz = options_.rate_hz;
    info.cameras = cameras_;
    return info;
  }

 private:
  struct Image {
    cv::Mat image;
    double stamp_s = 0.0;
    std::int64_t received_ns = 0;
  };
  struct Pending {
    std::vector<cv::Mat> images;
    double stamp_s = 0.0;
    std::int64_t received_ns = 0;
  };

  // On the spinner thread.
  void OnImage(std::size_t i, const sensor_msgs::Image& m) {
    const std::int64_t received_ns = clock_->NowNs();
    const std::string& topic = options_.image_topics[i];
    RosImageView view{m.encoding, m.width, m.height, m.step, m.data.data(), m.data.size()};
    Image image{cv::Mat(), StampSeconds(m.header.stamp), received_ns};
    std::string why;
    const bool decoded = DecodeRosImage(view, &image.image, &why);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!decoded) {
      error_ = fmt::format("{}: {}", topic, why);
    } else if (!cameras_.empty() &&
               (image.image.cols != cameras_[i].width_px || image.image.rows != cameras_[i].height_px)) {
      error_ = fmt::format("{}: image of {}x{} instead of {}x{}", topic, image.image.cols, image.image.rows,
                           cameras_[i].width_px, cameras_[i].height_px);
    } else if (options_.image_topics.size() == 1) {
      pending_ = Pending{{std::move(image.image)}, image.stamp_s, received_ns};
    } else {
      Pair(i, std::move(image));
    }
    ready_.notify_one();
  }

  // Stereo: the newest left image that has a right one within stereo_max_dt_s makes the
  // frame with the closest such right image; images up to the pair's are then dropped. A few
  // of each side are kept, since one side's image may arrive before the other's.
  void Pair(std::size_t side, Image image) {
    std::deque<Image>& mine = waiting_[side];
    mine.push_back(std::move(image));
    if (mine.size() > 4) mine.pop_front();
    std::deque<Image>& left = waiting_[0];
    std::deque<Image>& right = waiting_[1];
    for (auto l = left.rbegin(); l != left.rend(); ++l) {
      auto best = right.end();
      for (auto r = right.begin(); r != right.end(); ++r) {
        const double dt = std::abs(l->stamp_s - r->stamp_s);
        if (dt <= options_.stereo_max_dt_s && (best == right.end() || dt < std::abs(l->stamp_s - best->stamp_s))) best = r;
      }
      if (best == right.end()) continue;
      pending_ = Pending{{l->image, best->image}, l->stamp_s, std::max(l->received_ns, best->received_ns)};
      left.erase(left.begin(), l.base());
      right.erase(right.begin(), best + 1);
      return;
    }
  }

  RosOptions options_;
  const Clock* clock_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::optional<Pending> pending_;  // the newest frame not read yet
  std::string error_;               // the newest fault not reported yet
  std::deque<Image> waiting_[2];    // stereo images not paired yet
  std::vector<io::CameraInfo> cameras_;
  double first_stamp_s_ = 0.0;
  std::int64_t start_ns_ = 0;
  // Last, so that it goes first when the constructor throws: no callback runs once the
  // subscribers are gone, and none may find the members above destroyed.
  std::vector<ros::Subscriber> subscribers_;
};

class RosRobotLink : public RobotLink {
 public:
  RosRobotLink(const RosOptions& o, const Clock* clock) : clock_(clock) {
    std::string error;
    if (!o.Check(&error)) throw InputError("ROS robot: " + error);
    ros::NodeHandle& nh = StartNode(o.node_name);
    publisher_ = nh.advertise<geometry_msgs::Twist>(o.cmd_vel_topic, 1);
    subscriber_ = nh.subscribe<nav_msgs::Odometry>(o.odom_topic, 10,
                                                   [this](const nav_msgs::OdometryConstPtr& m) { OnOdometry(*m); });
  }

  ~RosRobotLink() override {
    subscriber_.shutdown();
    Publish(0.0, 0.0);
  }

  std::string Name() const override { return "ros"; }

  void Send(const Command& c) override {
    const bool stop = !c.stop_reason.empty();
    Publish(stop ? 0.0 : c.v_mps, stop ? 0.0 : c.omega_radps);
  }

  bool ProvidesOdometry() const override { return true; }

  std::optional<OdometryReading> LatestOdometry() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_;
  }

  std::map<std::string, std::int64_t> Counters() const override {
    return {{"commands_sent", sent_}, {"odometry_received", received_}, {"odometry_rejected", rejected_}};
  }

 private:
  void Publish(double v_mps, double omega_radps) {
    geometry_msgs::Twist t;
    t.linear.x = v_mps;
    t.angular.z = omega_radps;
    publisher_.publish(t);  // thread-safe in roscpp
    ++sent_;
  }

  // On the spinner thread.
  void OnOdometry(const nav_msgs::Odometry& m) {
    const auto& p = m.pose.pose.position;
    const auto& q = m.pose.pose.orientation;
    double yaw = 0.0;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !YawFromQuaternion(q.x, q.y, q.z, q.w, &yaw, nullptr)) {
      ++rejected_;
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = OdometryReading{Pose2{p.x, p.y, yaw}, clock_->NowNs()};
    ++received_;
  }

  const Clock* clock_;
  ros::Publisher publisher_;
  mutable std::mutex mutex_;
  std::optional<OdometryReading> latest_;
  std::atomic<std::int64_t> sent_{0}, received_{0}, rejected_{0};
  ros::Subscriber subscriber_;  // last: see RosImageSource::subscribers_
};

}  // namespace

bool RosAvailable() { return true; }

void StartRosNode(const std::string& node_name) { StartNode(node_name); }

std::unique_ptr<Source> MakeRosImageSource(const RosOptions& options, const Clock* clock) {
  return std::make_unique<RosImageSource>(options, clock);
}

std::unique_ptr<RobotLink> MakeRosRobotLink(const RosOptions& options, const Clock* clock) {
  return std::make_unique<RosRobotLink>(options, clock);
}

}  // namespace otsv::runner
