// The UDP robot protocol: message parsing, and a flood of malformed datagrams that drowns
// the robot's odometry, which must stop the robot within 250 ms, be counted and not crash.

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "fakes.h"
#include "otsv/base/error.h"
#include "otsv/runner/pipeline.h"
#include "otsv/runner/udp.h"

namespace otsv::runner {
namespace {

using ::testing::HasSubstr;

TEST(UdpProtocolTest, ParsesOdometry) {
  OdometryMessage m;
  std::string why;
  ASSERT_EQ(ParseOdometryMessage("ODOM 7 1234.5 1.5 -2.25 0.5\n", &m, &why), ParseResult::kOk) << why;
  EXPECT_EQ(m.seq, 7u);
  EXPECT_DOUBLE_EQ(m.t_ms, 1234.5);
  EXPECT_DOUBLE_EQ(m.pose.x_m, 1.5);
  EXPECT_DOUBLE_EQ(m.pose.y_m, -2.25);
  EXPECT_DOUBLE_EQ(m.pose.theta_rad, 0.5);
  // What FormatOdometryMessage writes reads back.
  ASSERT_EQ(ParseOdometryMessage(FormatOdometryMessage(9, 10, {1, 2, 3}), &m, &why), ParseResult::kOk);
  EXPECT_EQ(m.seq, 9u);
  EXPECT_DOUBLE_EQ(m.pose.theta_rad, 3.0);
}

TEST(UdpProtocolTest, RejectsMalformedAndUnknownMessages) {
  OdometryMessage m;
  std::string why;
  EXPECT_EQ(ParseOdometryMessage("CMD 1 2 250 0 0", &m, &why), ParseResult::kUnknown);
  EXPECT_THAT(why, HasSubstr("unknown message type 'CMD'"));
  EXPECT_EQ(ParseOdometryMessage("ODOM 1 2 3 4", &m, &why), ParseResult::kMalformed);
  EXPECT_THAT(why, HasSubstr("5 fields, expected 6"));
  EXPECT_EQ(ParseOdometryMessage("ODOM 1 2 nan 4 5", &m, &why), ParseResult::kMalformed);
  EXPECT_THAT(why, HasSubstr("x_m"));
  EXPECT_EQ(ParseOdometryMessage("ODOM 1 2 3 inf 5", &m, &why), ParseResult::kMalformed);
  EXPECT_EQ(ParseOdometryMessage("ODOM -1 2 3 4 5", &m, &why), ParseResult::kMalformed);
  EXPECT_THAT(why, HasSubstr("seq"));
  EXPECT_EQ(ParseOdometryMessage("ODOM 1 2 3 4 5x", &m, &why), ParseResult::kMalformed);
  EXPECT_EQ(ParseOdometryMessage("ODOM  1 2 3 4 5", &m, &why), ParseResult::kMalformed);
  EXPECT_EQ(ParseOdometryMessage("", &m, &why), ParseResult::kMalformed);
  EXPECT_EQ(ParseOdometryMessage(std::string("ODOM 1 2 3 4\0 5", 15), &m, &why), ParseResult::kMalformed);
  EXPECT_EQ(ParseOdometryMessage("ODOM 1 2 3 4 5" + std::string(300, ' '), &m, &why), ParseResult::kMalformed);
  EXPECT_THAT(why, HasSubstr("more than 255"));
}

TEST(UdpProtocolTest, FormatsCommands) {
  EXPECT_EQ(FormatCommandMessage(12, 3456, 250, 0.3, -0.1), "CMD 12 3456 250 0.300000 -0.100000\n");
}

TEST(UdpProtocolTest, BadAddressesAreInputErrors) {
  EXPECT_THROW(ParseHostPort("localhost:99", "--udp-listen"), InputError);
  EXPECT_THROW(ParseHostPort("127.0.0.1", "--udp-listen"), InputError);
  EXPECT_THROW(ParseHostPort("127.0.0.1:70000", "--udp-listen"), InputError);
  EXPECT_EQ(ParseHostPort("127.0.0.1:9901", "x"), (std::pair<std::string, int>("127.0.0.1", 9901)));
}

// A robot on a UDP socket: sends odometry (or garbage) to the runner, receives commands.
class FakeUdpRobot {
 public:
  FakeUdpRobot() {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = 0;
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a));
    socklen_t len = sizeof(a);
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~FakeUdpRobot() { close(fd_); }
  int port() const { return port_; }
  void SendTo(int runner_port, const std::string& text) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(runner_port));
    inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
    sendto(fd_, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof(to));
  }
  // Drains received commands: (receive time, parsed fields).
  struct Received {
    std::int64_t t_ns;
    unsigned long long seq;
    int deadline_ms;
    double v, w;
  };
  void Drain(std::vector<Received>* out) {
    char buf[512];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof(buf) - 1, MSG_DONTWAIT);
      if (n <= 0) return;
      buf[n] = 0;
      Received r{DefaultClock().NowNs(), 0, 0, 0, 0};
      long long t_ms = 0;
      if (std::sscanf(buf, "CMD %llu %lld %d %lf %lf", &r.seq, &t_ms, &r.deadline_ms, &r.v, &r.w) == 5) out->push_back(r);
    }
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

TEST(UdpLinkTest, FloodOfMalformedDatagramsStopsTheRobotAndIsCounted) {
  FakeUdpRobot robot;
  UdpLinkOptions uo;
  uo.listen = "127.0.0.1:0";
  uo.robot = "127.0.0.1:" + std::to_string(robot.port());
  UdpRobotLink link(uo, &DefaultClock());
  testing::FakeSource source(30.0, /*with_odometry=*/false);  // odometry comes over UDP
  testing::FakeCapability capability;
  Pipeline pipeline(&source, &capability, &link, nullptr, &DefaultClock(), PipelineOptions());
  RunStats stats;
  std::thread run([&] { stats = pipeline.Run(); });

  std::vector<FakeUdpRobot::Received> commands;
  std::uint64_t seq = 0;
  const std::int64_t start_ns = DefaultClock().NowNs();
  while (DefaultClock().NowNs() - start_ns < 600'000'000) {  // 0.6 s of good odometry at 100 Hz
    robot.SendTo(link.listen_port(), FormatOdometryMessage(++seq, 0, {0.001 * seq, 0, 0}));
    robot.Drain(&commands);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  robot.Drain(&commands);
  ASSERT_FALSE(commands.empty());
  EXPECT_GT(commands.back().v, 0.0) << "the robot should be driving on good odometry";
  const std::int64_t flood_ns = DefaultClock().NowNs();
  const char* garbage[] = {"ODOM 1 2 3", "ODOM x y z w v", "HELLO", "ODOM 5 1 nan 0 0", "\xff\xfe", "", "ODOM 1 1 1 1 1"};
  int sent_garbage = 0;
  while (DefaultClock().NowNs() - flood_ns < 500'000'000) {
    for (int k = 0; k < 50; ++k) robot.SendTo(link.listen_port(), garbage[sent_garbage++ % 7]);
    robot.Drain(&commands);
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  robot.Drain(&commands);
  pipeline.RequestStop("test done");
  run.join();
  robot.Drain(&commands);

  std::optional<std::int64_t> stop_ns;
  for (const auto& c : commands) {
    if (c.t_ns >= flood_ns && c.v == 0.0 && c.w == 0.0) {
      stop_ns = c.t_ns;
      break;
    }
  }
  ASSERT_TRUE(stop_ns.has_value()) << "no zero command reached the robot after the flood began";
  EXPECT_LE(*stop_ns - flood_ns, 250'000'000);
  for (const auto& c : commands) {
    if (c.t_ns > *stop_ns) {
      EXPECT_EQ(c.v, 0.0);
    }
  }
  // Sequence numbers grow and every command carries the deadline.
  for (std::size_t k = 1; k < commands.size(); ++k) EXPECT_GT(commands[k].seq, commands[k - 1].seq);
  EXPECT_EQ(commands.front().deadline_ms, 250);
  bool logged = false;
  for (const StopEvent& e : stats.stops) logged |= e.reason.find("no valid odometry") != std::string::npos;
  EXPECT_TRUE(logged) << stats.ToJson().dump();
  const auto counters = link.Counters();
  EXPECT_GT(counters.at("rejected_malformed"), 1000) << sent_garbage << " sent";
  EXPECT_GT(counters.at("rejected_unknown"), 100);
  // "ODOM 1 1 1 1 1" is well formed but repeats an old seq.
  EXPECT_GT(counters.at("rejected_stale_seq"), 100);
  EXPECT_GE(counters.at("odometry_accepted"), 30);
}

}  // namespace
}  // namespace otsv::runner
