#pragma once

// The line-based UDP robot protocol (README, "The runner"): one ASCII message per datagram,
// fields separated by single spaces, optionally ended by '\n', at most 255 bytes.
//
//   runner -> robot:  CMD <seq> <t_ms> <deadline_ms> <v_mps> <omega_radps>
//   robot -> runner:  ODOM <seq> <t_ms> <x_m> <y_m> <theta_rad>
//
// seq: an unsigned integer that grows by at least one per message of its sender.
// t_ms: the sender's monotonic clock in milliseconds (for logs; clocks are not shared).
// deadline_ms: the robot must stop unless a newer command arrives within this many
// milliseconds of receiving this one (so a runner that dies stops the robot).
// Numbers are decimal; a non-finite value, a missing or extra field, a seq that does not
// grow, or another message type is rejected and counted.

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "otsv/runner/clock.h"
#include "otsv/runner/robot_link.h"

namespace otsv::runner {

inline constexpr std::size_t kMaxDatagramBytes = 255;

struct OdometryMessage {
  std::uint64_t seq = 0;
  double t_ms = 0.0;
  Pose2 pose;
};

enum class ParseResult { kOk, kMalformed, kUnknown };

// Parses a robot -> runner datagram. kUnknown: a message type other than ODOM; kMalformed:
// anything else wrong (`why` says what).
ParseResult ParseOdometryMessage(std::string_view datagram, OdometryMessage* out, std::string* why);

// "CMD 12 3456 250 0.300000 -0.100000\n".
std::string FormatCommandMessage(std::uint64_t seq, std::int64_t t_ms, int deadline_ms, double v_mps,
                                 double omega_radps);
// "ODOM ..." (for robots written in C++, and the tests' robot).
std::string FormatOdometryMessage(std::uint64_t seq, std::int64_t t_ms, const Pose2& pose);

struct UdpLinkOptions {
  std::string listen = "127.0.0.1:9901";  // where odometry arrives; 127.0.0.1 by default
  std::string robot = "127.0.0.1:9900";   // where commands go
  int deadline_ms = 250;
};

// "host:port" -> (IPv4 address, port); throws InputError naming the option on a bad one.
std::pair<std::string, int> ParseHostPort(const std::string& text, const std::string& option);

class UdpRobotLink : public RobotLink {
 public:
  // Binds the listening socket (port 0: any free port, see listen_port()) and starts the
  // receiving thread. Throws InputError when the address is bad or cannot be bound.
  UdpRobotLink(const UdpLinkOptions& options, const Clock* clock);
  ~UdpRobotLink() override;

  std::string Name() const override { return "udp"; }
  void Send(const Command& command) override;
  bool ProvidesOdometry() const override { return true; }
  std::optional<OdometryReading> LatestOdometry() const override;
  std::map<std::string, std::int64_t> Counters() const override;
  int listen_port() const { return listen_port_; }

 private:
  void Receive();

  UdpLinkOptions options_;
  const Clock* clock_;
  int fd_ = -1;
  int listen_port_ = 0;
  std::string robot_host_;
  int robot_port_ = 0;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::optional<OdometryReading> odometry_;
  std::optional<std::uint64_t> last_odom_seq_;
  std::uint64_t command_seq_ = 0;
  std::int64_t sent_ = 0, send_failures_ = 0, received_ = 0, accepted_ = 0, malformed_ = 0, unknown_ = 0,
               stale_seq_ = 0;
  std::string last_reject_;
  std::thread receiver_;
};

}  // namespace otsv::runner
