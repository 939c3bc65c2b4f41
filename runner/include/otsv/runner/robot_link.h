#pragma once

// Robot links: where commands go and, for robots that report it, where odometry comes
// from. Send() is called by the control thread and by the watchdog, so links are
// thread-safe.

#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "otsv/base/pose.h"
#include "otsv/runner/types.h"

namespace otsv::runner {

struct OdometryReading {
  Pose2 pose;
  std::int64_t received_ns = 0;  // runner clock
};

class RobotLink {
 public:
  virtual ~RobotLink() = default;
  virtual std::string Name() const = 0;
  virtual void Send(const Command& command) = 0;
  // Links that deliver odometry (UDP): the latest valid reading. The pipeline stops the
  // robot when it is older than its odometry timeout.
  virtual bool ProvidesOdometry() const { return false; }
  virtual std::optional<OdometryReading> LatestOdometry() const { return std::nullopt; }
  // Counters for stats.json (commands sent, datagrams rejected, ...).
  virtual std::map<std::string, std::int64_t> Counters() const = 0;
};

// `--robot none`: commands are only counted (the recorder logs them).
class NullRobotLink : public RobotLink {
 public:
  std::string Name() const override { return "none"; }
  void Send(const Command& command) override;
  std::map<std::string, std::int64_t> Counters() const override;

 private:
  std::atomic<std::int64_t> sent_{0};
};

}  // namespace otsv::runner
