// Fault injection on the threaded pipeline (issue 7): each fault must end in a zero command
// within 250 ms (the monotonic clock, which the pipeline stamps commands with), a logged
// reason, and no crash; after recoverable faults the robot moves again only once
// conditions are good.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>
#include <functional>
#include <limits>
#include <memory>
#include <thread>

#include "fakes.h"
#include "otsv/base/error.h"
#include "otsv/runner/pipeline.h"
#include "sanitizer_slowdown.h"

namespace otsv::runner {
namespace {

using ::testing::HasSubstr;
using testing::FakeCapability;
using testing::FakeSource;
using testing::RecordingLink;

constexpr std::int64_t kStopDeadlineNs = 250'000'000;

std::int64_t Now() { return DefaultClock().NowNs(); }
void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

struct Harness {
  FakeSource source;
  FakeCapability capability;
  RecordingLink link;
  PipelineOptions options;
  std::unique_ptr<Pipeline> pipeline;
  std::thread thread;
  RunStats stats;
  std::int64_t start_ns = 0;

  void Start() {
    pipeline = std::make_unique<Pipeline>(&source, &capability, &link, nullptr, &DefaultClock(), options);
    start_ns = Now();
    thread = std::thread([this] { stats = pipeline->Run(); });
  }
  RunStats Stop() {
    pipeline->RequestStop("test done");
    thread.join();
    return stats;
  }
};

// Resuming has no deadline (only stopping has): on a loaded machine the threads may wait
// their turn, so this polls for a moving command for up to 5 s.
bool MovesAgainAfter(const RecordingLink& link, std::int64_t from_ns) {
  const std::int64_t give_up_ns = Now() + 5'000'000'000LL;
  while (Now() < give_up_ns) {
    if (link.MovedBetween(from_ns, Now())) return true;
    Sleep(0.02);
  }
  return false;
}

bool HasStop(const RunStats& stats, const std::string& reason_part) {
  for (const StopEvent& e : stats.stops) {
    if (e.reason.find(reason_part) != std::string::npos) return true;
  }
  return false;
}

// Drives for 0.5 s, injects the fault, and checks that the robot is stopped within 250 ms
// and stays stopped while the fault lasts (0.6 s). Returns the time the fault was cleared.
std::int64_t InjectAndExpectStop(Harness* h, const std::function<void()>& inject, const std::function<void()>& clear) {
  h->Start();
  Sleep(0.5);
  EXPECT_TRUE(MovesAgainAfter(h->link, h->start_ns)) << "the robot never drove before the fault";
  const std::int64_t fault_ns = Now();
  inject();
  Sleep(0.6);
  const std::int64_t checked_ns = Now();
  clear();
  const auto stop_ns = h->link.FirstStopAfter(fault_ns);
  EXPECT_TRUE(stop_ns.has_value()) << "no zero command after the fault";
  if (stop_ns) {
    EXPECT_LE(*stop_ns - fault_ns, kStopDeadlineNs) << "stopped " << (*stop_ns - fault_ns) / 1e6 << " ms after the fault";
    EXPECT_FALSE(h->link.MovedBetween(*stop_ns, checked_ns)) << "moved again while the fault lasted";
  }
  return checked_ns;
}

TEST(PipelineFaultTest, FramesStopArriving) {
  Harness h;
  InjectAndExpectStop(&h, [&] { h.source.frames_stop = true; }, [&] { h.source.frames_stop = false; });
  const RunStats stats = h.Stop();
  EXPECT_TRUE(HasStop(stats, "no frame for 200 ms")) << stats.ToJson().dump();
}

TEST(PipelineFaultTest, CameraDisappearsAndComesBack) {
  Harness h;
  const std::int64_t back_ns =
      InjectAndExpectStop(&h, [&] { h.source.disconnected = true; }, [&] { h.source.disconnected = false; });
  // Conditions are good again: the robot resumes.
  EXPECT_TRUE(MovesAgainAfter(h.link, back_ns));
  const RunStats stats = h.Stop();
  EXPECT_TRUE(HasStop(stats, "source: /dev/fake0: no frame (camera disconnected?)")) << stats.ToJson().dump();
  EXPECT_GT(stats.source_errors, 0);
}

// While the camera is gone the control thread waits its period between ticks (10 ms) instead
// of spinning with the pipeline's mutex held. It spun before (its wake-up condition stayed
// true for the whole fault), and on an idle machine the capture thread then never got the
// mutex to report the camera back: the robot stayed stopped.
TEST(PipelineFaultTest, ControlWaitsInsteadOfSpinningWhileTheCameraIsGone) {
  Harness h;
  std::atomic<std::int64_t> ticks{0};
  h.options.control_tick_hook = [&](std::int64_t) { ++ticks; };
  h.Start();
  Sleep(0.3);
  h.source.disconnected = true;
  Sleep(0.1);
  const std::int64_t before = ticks.load();
  Sleep(0.5);
  const std::int64_t during = ticks.load() - before;
  h.source.disconnected = false;
  EXPECT_TRUE(MovesAgainAfter(h.link, Now()));
  h.Stop();
  // 0.5 s at one tick per 10 ms, plus a wake-up per failed read (50 ms apart, the source
  // retry wait): about 60; spinning made millions.
  EXPECT_LT(during, 400) << "control ticks in 0.5 s of a camera fault";
}

TEST(PipelineFaultTest, ProcessingException) {
  Harness h;
  const std::int64_t cleared_ns =
      InjectAndExpectStop(&h, [&] { h.capability.throw_now = true; }, [&] { h.capability.throw_now = false; });
  EXPECT_TRUE(MovesAgainAfter(h.link, cleared_ns));
  const RunStats stats = h.Stop();
  EXPECT_TRUE(HasStop(stats, "processing exception: injected fault")) << stats.ToJson().dump();
  EXPECT_GT(stats.processing_errors, 0);
}

TEST(PipelineFaultTest, NanOdometry) {
  Harness h;
  InjectAndExpectStop(&h, [&] { h.source.nan_odometry = true; }, [&] { h.source.nan_odometry = false; });
  const RunStats stats = h.Stop();
  EXPECT_TRUE(HasStop(stats, "non-finite odometry")) << stats.ToJson().dump();
}

TEST(PipelineFaultTest, SlowConsumerDropsStaleFramesAndStops) {
  Harness h;
  InjectAndExpectStop(&h, [&] { h.capability.delay_ms = 400; }, [&] { h.capability.delay_ms = 0; });
  Sleep(0.5);
  const RunStats stats = h.Stop();
  EXPECT_TRUE(HasStop(stats, "no processed frame for 200 ms")) << stats.ToJson().dump();
  // Frames that waited behind the slow step were replaced by newer ones, not queued.
  EXPECT_GT(stats.frames_dropped, 5);
  // Every frame was processed or dropped, but for at most one still waiting at the end.
  EXPECT_GE(stats.frames_captured - stats.frames_processed - stats.frames_dropped, 0);
  EXPECT_LE(stats.frames_captured - stats.frames_processed - stats.frames_dropped, 1);
}

TEST(PipelineFaultTest, WatchdogZeroesAStalledControlThread) {
  Harness h;
  std::atomic<bool> stall{false};
  h.options.control_tick_hook = [&](std::int64_t) {
    if (stall.exchange(false)) Sleep(0.5);
  };
  h.Start();
  Sleep(0.5);
  ASSERT_TRUE(h.link.MovedBetween(h.start_ns, Now()));
  const std::int64_t fault_ns = Now();
  stall = true;
  Sleep(0.3);  // the stall lasts 0.5 s
  const auto stop_ns = h.link.FirstStopAfter(fault_ns);
  ASSERT_TRUE(stop_ns.has_value());
  EXPECT_LE(*stop_ns - fault_ns, kStopDeadlineNs);
  Sleep(0.6);
  const RunStats stats = h.Stop();
  EXPECT_GE(stats.watchdog_trips, 1);
  EXPECT_TRUE(HasStop(stats, "watchdog: control thread stalled")) << stats.ToJson().dump();
}

TEST(PipelineSafetyTest, CommandsAreClampedToTheLimits) {
  Harness h;
  h.capability.v_mps = 1.0;         // above 0.75, below twice it
  h.capability.omega_radps = -0.9;  // above 0.5236
  h.Start();
  Sleep(0.4);
  const RunStats stats = h.Stop();
  int moving = 0;
  for (const auto& s : h.link.sent()) {
    if (!s.command.stop_reason.empty()) continue;
    ++moving;
    EXPECT_DOUBLE_EQ(s.command.v_mps, 0.75);
    EXPECT_DOUBLE_EQ(s.command.omega_radps, -0.5236);
  }
  EXPECT_GT(moving, 3);
  EXPECT_GT(stats.commands_clamped, 0);
}

TEST(PipelineSafetyTest, OutOfRangeAndNanCommandsStop) {
  for (const double v : {5.0, std::numeric_limits<double>::quiet_NaN()}) {
    Harness h;
    InjectAndExpectStop(&h, [&] { h.capability.v_mps = v; }, [&] { h.capability.v_mps = 0.3; });
    const RunStats stats = h.Stop();
    EXPECT_TRUE(HasStop(stats, std::isnan(v) ? "non-finite command" : "command out of range")) << stats.ToJson().dump();
  }
}

TEST(PipelineSafetyTest, StopSignalEndsTheRunWithZeroVelocity) {
  Harness h;
  std::atomic<int> signal_flag{0};
  h.options.stop_signal = &signal_flag;
  h.Start();
  Sleep(0.4);
  const std::int64_t signal_ns = Now();
  signal_flag = SIGTERM;
  h.thread.join();  // the run ends by itself
  const auto stop_ns = h.link.FirstStopAfter(signal_ns);
  ASSERT_TRUE(stop_ns.has_value());
  EXPECT_LE(*stop_ns - signal_ns, kStopDeadlineNs);
  EXPECT_EQ(h.stats.end_reason, "signal SIGTERM");
  EXPECT_FALSE(h.link.MovedBetween(*stop_ns, Now()));
  ASSERT_FALSE(h.link.sent().empty());
  EXPECT_FALSE(h.link.sent().back().command.stop_reason.empty());
}

TEST(PipelineSafetyTest, InstalledHandlerCatchesSigterm) {
  // In a child, so that the flag stays clear in this process.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::atomic<int>* flag = InstallStopSignals();
    std::raise(SIGTERM);
    _exit(flag->load() == SIGTERM ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

TEST(PipelineTest, SourceEndEndsTheRunAndEveryFrameIsProcessedAtItsRate) {
  Harness h;
  h.source.end_after = 30;
  h.Start();
  h.thread.join();
  EXPECT_EQ(h.stats.end_reason, "source ended");
  EXPECT_EQ(h.stats.frames_captured, 30);
  EXPECT_EQ(h.stats.frames_processed + h.stats.frames_dropped, 30);
  // Every frame is processed and each decision goes out as its own command. In a sanitizer
  // build, slowed down several times, processing may skip a frame for a newer one and the
  // control thread may wake once for two decisions (the newest counts, as designed), so
  // there only most of them must.
  if (otsv::testing::kSanitizerSlowdown == 1.0) {
    EXPECT_EQ(h.stats.frames_dropped, 0);
    EXPECT_EQ(h.stats.latency_ms.size(), 30u);
  } else {
    EXPECT_LE(h.stats.frames_dropped, 15);
    EXPECT_GE(h.stats.latency_ms.size(), 15u);
  }
  // The command reflects the newest processed frame.
  EXPECT_EQ(h.capability.last_seq.load(), 29);
  EXPECT_LT(Quantile(h.stats.latency_ms, 0.5), 50.0 * otsv::testing::kSanitizerSlowdown);
}

TEST(PipelineTest, QuantileInterpolates) {
  EXPECT_DOUBLE_EQ(Quantile({3, 1, 2, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({3, 1, 2, 4}, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile({5}, 0.99), 5.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

// run teach with an omnidirectional camera selects features in the front half of the donut
// only, as eval pathfollow teaches (pathfollow::TeachOptionsForCamera): a first image
// textured only below cy offers nothing to teach from, where a pinhole camera takes it.
TEST(TeachCapabilityTest, OmniCameraTeachesFromTheFrontHalfOnly) {
  cv::Mat noise(120, 320, CV_8UC1);
  cv::randu(noise, 0, 255);
  cv::Mat image(240, 320, CV_8UC1, cv::Scalar(128));
  noise.copyTo(image.rowRange(120, 240));
  Frame frame;
  frame.images = {image};
  frame.odometry = Pose2{0, 0, 0};
  io::CameraInfo camera;
  camera.name = "front";
  camera.width_px = 320;
  camera.height_px = 240;
  camera.cx_px = 159.5;
  camera.cy_px = 119.5;
  TeachCapability pinhole(pathfollow::TeachOptions{}, camera, 30.0);
  EXPECT_NO_THROW(pinhole.Process(frame));
  camera.model = io::CameraModel::kOmni;
  TeachCapability omni(pathfollow::TeachOptions{}, camera, 30.0);
  EXPECT_THROW(omni.Process(frame), InputError);
}

}  // namespace
}  // namespace otsv::runner
