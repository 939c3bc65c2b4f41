#include "otsv/runner/udp.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "otsv/base/error.h"
#include "otsv/base/number.h"

namespace otsv::runner {
namespace {

std::vector<std::string_view> SplitSpaces(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (pos <= s.size()) {
    const std::size_t next = s.find(' ', pos);
    const std::size_t end = next == std::string_view::npos ? s.size() : next;
    out.push_back(s.substr(pos, end - pos));
    if (next == std::string_view::npos) break;
    pos = next + 1;
  }
  return out;
}

// otsv/base/number.h's grammar, into an out-parameter.
bool ParseDouble(std::string_view s, double* out) {
  const std::optional<double> v = ParseFiniteNumber(s);
  if (v) *out = *v;
  return v.has_value();
}

bool ParseU64(std::string_view s, std::uint64_t* out) {
  const std::optional<std::uint64_t> v = ParseInteger<std::uint64_t>(s);
  if (v) *out = *v;
  return v.has_value();
}

sockaddr_in Address(const std::string& host, int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, host.c_str(), &a.sin_addr);
  return a;
}

}  // namespace

ParseResult ParseOdometryMessage(std::string_view d, OdometryMessage* out, std::string* why) {
  auto malformed = [&](const std::string& what) {
    if (why != nullptr) *why = what;
    return ParseResult::kMalformed;
  };
  if (d.size() > kMaxDatagramBytes) return malformed(fmt::format("{} bytes, more than {}", d.size(), kMaxDatagramBytes));
  if (!d.empty() && d.back() == '\n') d.remove_suffix(1);
  for (const char c : d) {
    if (c < 0x20 || c > 0x7e) return malformed("a byte that is not printable ASCII");
  }
  const std::vector<std::string_view> f = SplitSpaces(d);
  if (f[0] != "ODOM") {
    if (why != nullptr) *why = fmt::format("unknown message type '{}'", std::string(f[0].substr(0, 16)));
    return f[0].empty() ? malformed("empty message") : ParseResult::kUnknown;
  }
  if (f.size() != 6) return malformed(fmt::format("ODOM has {} fields, expected 6", f.size()));
  OdometryMessage m;
  if (!ParseU64(f[1], &m.seq)) return malformed("seq: not an unsigned integer");
  if (!ParseDouble(f[2], &m.t_ms)) return malformed("t_ms: not a finite number");
  if (!ParseDouble(f[3], &m.pose.x_m)) return malformed("x_m: not a finite number");
  if (!ParseDouble(f[4], &m.pose.y_m)) return malformed("y_m: not a finite number");
  if (!ParseDouble(f[5], &m.pose.theta_rad)) return malformed("theta_rad: not a finite number");
  *out = m;
  return ParseResult::kOk;
}

std::string FormatCommandMessage(std::uint64_t seq, std::int64_t t_ms, int deadline_ms, double v_mps, double omega_radps) {
  return fmt::format("CMD {} {} {} {:.6f} {:.6f}\n", seq, t_ms, deadline_ms, v_mps, omega_radps);
}

std::string FormatOdometryMessage(std::uint64_t seq, std::int64_t t_ms, const Pose2& p) {
  return fmt::format("ODOM {} {} {:.6f} {:.6f} {:.6f}\n", seq, t_ms, p.x_m, p.y_m, p.theta_rad);
}

std::pair<std::string, int> ParseHostPort(const std::string& text, const std::string& option) {
  const std::size_t colon = text.rfind(':');
  in_addr probe{};
  int port = -1;
  if (colon != std::string::npos) {
    port = ParseInteger<int>(std::string_view(text).substr(colon + 1)).value_or(-1);
  }
  if (colon == std::string::npos || port < 0 || port > 65535 ||
      inet_pton(AF_INET, text.substr(0, colon).c_str(), &probe) != 1) {
    throw InputError(fmt::format("{}: '{}' is not IPV4:PORT (e.g. 127.0.0.1:9901)", option, text));
  }
  return {text.substr(0, colon), port};
}

UdpRobotLink::UdpRobotLink(const UdpLinkOptions& options, const Clock* clock) : options_(options), clock_(clock) {
  const auto [listen_host, listen_port] = ParseHostPort(options.listen, "--udp-listen");
  std::tie(robot_host_, robot_port_) = ParseHostPort(options.robot, "--udp-robot");
  if (options.deadline_ms < 1 || options.deadline_ms > 10000) throw InputError("--udp-deadline: must be 1..10000 ms");
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw InputError(fmt::format("UDP socket: {}", std::strerror(errno)));
  sockaddr_in a = Address(listen_host, listen_port);
  if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    const std::string why = std::strerror(errno);
    close(fd_);
    throw InputError(fmt::format("--udp-listen {}: cannot bind: {}", options.listen, why));
  }
  socklen_t len = sizeof(a);
  getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  listen_port_ = ntohs(a.sin_port);
  receiver_ = std::thread([this] { Receive(); });
}

UdpRobotLink::~UdpRobotLink() {
  stop_ = true;
  if (receiver_.joinable()) receiver_.join();
  if (fd_ >= 0) close(fd_);
}

void UdpRobotLink::Send(const Command& c) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool stop = !c.stop_reason.empty();
  const std::string msg = FormatCommandMessage(++command_seq_, clock_->NowNs() / 1'000'000, options_.deadline_ms,
                                               stop ? 0.0 : c.v_mps, stop ? 0.0 : c.omega_radps);
  const sockaddr_in to = Address(robot_host_, robot_port_);
  const ssize_t n = sendto(fd_, msg.data(), msg.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  // A robot not listening (ECONNREFUSED from an earlier datagram) is counted, not fatal:
  // the robot stops by its deadline.
  if (n == static_cast<ssize_t>(msg.size())) {
    ++sent_;
  } else {
    ++send_failures_;
  }
}

void UdpRobotLink::Receive() {
  char buf[2048];
  while (!stop_) {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 20) <= 0) continue;
    const ssize_t n = recv(fd_, buf, sizeof(buf), MSG_DONTWAIT);
    if (n < 0) continue;
    OdometryMessage m;
    std::string why;
    const ParseResult r = ParseOdometryMessage(std::string_view(buf, static_cast<std::size_t>(n)), &m, &why);
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    if (r == ParseResult::kOk && last_odom_seq_ && m.seq <= *last_odom_seq_) {
      ++stale_seq_;
      last_reject_ = fmt::format("seq {} not after {}", m.seq, *last_odom_seq_);
      continue;
    }
    if (r == ParseResult::kOk) {
      ++accepted_;
      last_odom_seq_ = m.seq;
      odometry_ = OdometryReading{m.pose, clock_->NowNs()};
    } else {
      ++(r == ParseResult::kUnknown ? unknown_ : malformed_);
      last_reject_ = why;
    }
  }
}

std::optional<OdometryReading> UdpRobotLink::LatestOdometry() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return odometry_;
}

std::map<std::string, std::int64_t> UdpRobotLink::Counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {{"commands_sent", sent_},         {"command_send_failures", send_failures_},
          {"datagrams_received", received_}, {"odometry_accepted", accepted_},
          {"rejected_malformed", malformed_}, {"rejected_unknown", unknown_},
          {"rejected_stale_seq", stale_seq_}};
}

}  // namespace otsv::runner
