#include "fakes.h"

#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace otsv::runner::testing {

FakeSource::FakeSource(double rate_hz, bool with_odometry) : rate_hz_(rate_hz), with_odometry_(with_odometry) {}

ReadStatus FakeSource::Read(Frame* frame, std::string* error) {
  const Clock& clock = DefaultClock();
  if (start_ns_ < 0) start_ns_ = clock.NowNs();
  const int k = frames.load();
  if (end_after > 0 && k >= end_after) return ReadStatus::kEnd;
  clock.SleepUntilNs(start_ns_ + SecondsToNs(k / rate_hz_));
  while (frames_stop) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  if (disconnected) {
    *error = "/dev/fake0: no frame (camera disconnected?)";
    return ReadStatus::kError;
  }
  frame->images = {cv::Mat(48, 64, CV_8UC1, cv::Scalar(k % 256))};
  frame->t_s = k / rate_hz_;
  if (with_odometry_) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    frame->odometry = nan_odometry ? Pose2{nan, 0.0, 0.0} : Pose2{0.01 * k, 0.0, 0.0};
  }
  frames = k + 1;
  return ReadStatus::kFrame;
}

io::RunInfo FakeSource::Info() const {
  io::RunInfo info;
  info.source = "fake";
  info.rate_hz = rate_hz_;
  info.cameras = {NominalCamera("front", 64, 48, 60.0)};
  return info;
}

Decision FakeCapability::Process(const Frame& frame) {
  if (delay_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms.load()));
  if (throw_now) throw std::runtime_error("injected fault");
  last_seq = frame.seq;
  Decision d;
  d.v_mps = v_mps;
  d.omega_radps = omega_radps;
  d.state = "driving";
  return d;
}

void RecordingLink::Send(const Command& command) {
  std::lock_guard<std::mutex> lock(mutex_);
  sent_.push_back({DefaultClock().NowNs(), command});
}

std::map<std::string, std::int64_t> RecordingLink::Counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {{"commands_sent", static_cast<std::int64_t>(sent_.size())}};
}

std::vector<SentCommand> RecordingLink::sent() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_;
}

namespace {
bool Moving(const Command& c) { return c.stop_reason.empty() && (c.v_mps != 0.0 || c.omega_radps != 0.0); }
}  // namespace

std::optional<std::int64_t> RecordingLink::FirstStopAfter(std::int64_t t_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const SentCommand& s : sent_) {
    if (s.t_ns >= t_ns && !Moving(s.command)) return s.t_ns;
  }
  return std::nullopt;
}

bool RecordingLink::MovedBetween(std::int64_t from_ns, std::int64_t to_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const SentCommand& s : sent_) {
    if (s.t_ns >= from_ns && s.t_ns < to_ns && Moving(s.command)) return true;
  }
  return false;
}

}  // namespace otsv::runner::testing
