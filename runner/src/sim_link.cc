#include "otsv/runner/sim_link.h"

#include <chrono>

namespace otsv::runner {

SimSource::SimSource(sim::Scenario scenario, const sim::SessionOptions& session, const SimSourceOptions& options,
                     const Clock* clock)
    : scenario_(scenario), session_options_(session), options_(options), robot_(session.robot), clock_(clock) {
  if (options.teleop) teleop_ = std::make_unique<sim::TeleopDriver>(scenario.teleop);
  session_ = std::make_unique<sim::SimSession>(std::move(scenario), session);
}

void SimSource::RestartLap() { restart_requested_ = true; }

SimSource::~SimSource() = default;

void SimSource::SetCommand(const Command& command) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    command_ = command;
  }
  changed_.notify_all();
}

ReadStatus SimSource::Read(Frame* frame, std::string* /*error*/) {
  if (teleop_done_ || (options_.max_frames > 0 && frames_ >= options_.max_frames)) return ReadStatus::kEnd;
  if (frames_ == 0) {
    start_ns_ = clock_->NowNs();
  } else {
    Command command;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (options_.lockstep) {
        // The command that reflects the frame just handed out (seq frames_ - 1).
        if (!changed_.wait_for(lock, std::chrono::nanoseconds(SecondsToNs(options_.lockstep_wait_s)),
                               [&] { return command_.frame_seq >= frames_ - 1; })) {
          ++lockstep_timeouts_;
        }
      }
      command = command_;
    }
    if (!options_.lockstep) clock_->SleepUntilNs(start_ns_ + SecondsToNs(frames_ * session_->dt_s()));
    if (!command.stop_reason.empty()) command.v_mps = command.omega_radps = 0.0;
    if (restart_requested_.exchange(false)) {
      sim::SessionOptions so = session_options_;
      so.seed += static_cast<std::uint32_t>(lap_.load() + 1);
      session_.reset();  // one rendering context at a time
      session_ = std::make_unique<sim::SimSession>(scenario_, so);
      t_offset_s_ = last_t_s_ + session_->dt_s() - session_->frame().t_s;
      lap_start_t_s_ = session_->frame().t_s + t_offset_s_;
      ++lap_;
    } else {
      session_->Step(command.v_mps, command.omega_radps);
    }
  }
  ++frames_;
  if (options_.on_frame) options_.on_frame(*session_);
  const sim::SimFrame& f = session_->frame();
  const io::FrameRecord record = session_->Record();
  frame->t_s = f.t_s + t_offset_s_;
  last_t_s_ = frame->t_s;
  frame->images.clear();
  for (const cv::Mat& m : f.images) frame->images.push_back(m.clone());
  frame->odometry = f.odometry;
  frame->gt = record.gt;
  frame->gnss = record.gnss;
  frame->operator_command.reset();
  if (teleop_) {
    const Eigen::Vector2d cmd = teleop_->Command(f.truth, robot_);
    // As sim::RenderTeachRun: the frame at which the script is done is the teach run's last.
    teleop_done_ = teleop_->done();
    frame->operator_command = OperatorCommand{cmd.x(), cmd.y()};
  }
  return ReadStatus::kFrame;
}

io::RunInfo SimSource::Info() const { return session_->RunInfo(); }

void SimRobotLink::Send(const Command& command) {
  ++sent_;
  source_->SetCommand(command);
}

std::map<std::string, std::int64_t> SimRobotLink::Counters() const {
  return {{"commands_sent", sent_.load()}, {"lockstep_timeouts", source_->lockstep_timeouts()}};
}

}  // namespace otsv::runner
