#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

#include "otsv/base/error.h"
#include "otsv/pathfollow/replay.h"
#include "otsv/pathfollow/teach.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"

namespace otsv::pathfollow {
namespace {

// The first 8 s of the simulator's `lab` teach run (a straight 4.5 m, rich texture), taught
// once for all tests of this file.
struct Taught {
  io::TeachDatabase db;
  std::vector<Pose2> truth;  // the true teach path, one pose per frame
};

const Taught& LabTaught() {
  static const Taught taught = [] {
    Taught t;
    sim::SessionOptions so;
    so.seed = 4;
    sim::SimSession session(sim::MakeScenario("lab", 4), so);
    sim::TeleopDriver driver(session.scenario().teleop);
    TeachBuilder builder(TeachOptions{}, 320, 240, 30.0);
    cv::Mat gray;
    for (int k = 0; k < 240; ++k) {
      cv::cvtColor(session.frame().images[0], gray, cv::COLOR_BGR2GRAY);
      builder.AddFrame(gray, session.frame().t_s, session.frame().odometry);
      t.truth.push_back(session.frame().truth);
      const Eigen::Vector2d cmd = driver.Command(session.frame().truth, so.robot);
      session.Step(cmd.x(), cmd.y());
    }
    t.db = builder.Finish("front", "sim:lab");
    return t;
  }();
  return taught;
}

TEST(TeachTest, SegmentsTileThePathWithSurvivingFeatures) {
  const io::TeachDatabase& db = LabTaught().db;
  // 240 frames at 30 Hz, 1 s segments sharing their boundary frames.
  ASSERT_EQ(db.segments.size(), 8u);
  double length = 0;
  for (std::size_t s = 0; s < db.segments.size(); ++s) {
    const io::TeachSegment& g = db.segments[s];
    if (s > 0) {
      EXPECT_EQ(g.first_frame, db.segments[s - 1].last_frame);
    }
    EXPECT_EQ(g.profile.size(), static_cast<std::size_t>(g.last_frame - g.first_frame + 1));
    EXPECT_GE(g.features.size(), 20u) << "segment " << s;
    EXPECT_LE(g.features.size(), 60u);
    length += g.length_m;
  }
  // Odometry length against the true path (odometry noise is 2 %).
  const auto& truth = LabTaught().truth;
  const double true_length = std::hypot(truth[239].x_m - truth[0].x_m, truth[239].y_m - truth[0].y_m);
  EXPECT_NEAR(length, true_length, 0.05 * true_length);
}

TEST(TeachTest, BlankFirstImageAndBadFramesAreRefused) {
  TeachBuilder blank(TeachOptions{}, 320, 240, 30.0);
  try {
    blank.AddFrame(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), 0.0, {});
    FAIL() << "a blank first image was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("features"), std::string::npos) << error.what();
  }
  TeachBuilder builder(TeachOptions{}, 320, 240, 30.0);
  EXPECT_THROW(builder.AddFrame(cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)), 0.0, {}), InputError);
  EXPECT_THROW(builder.AddFrame(LabTaught().db.segments[0].first_image, 0.0, {NAN, 0, 0}), InputError);
}

// Sec. 3.4.3: an omnidirectional camera teaches from the front half of its donut only (rows
// above cy); other cameras, and a mask given by the caller, are left as they are.
TEST(TeachTest, OmniCameraTeachesFromTheFrontHalfOfTheDonut) {
  io::CameraInfo omni;
  omni.model = io::CameraModel::kOmni;
  omni.width_px = 320;
  omni.height_px = 240;
  omni.cy_px = 118.5;
  const TeachOptions o = TeachOptionsForCamera(TeachOptions{}, omni);
  ASSERT_EQ(o.feature_mask.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::countNonZero(o.feature_mask.rowRange(0, 118)), 118 * 320);
  EXPECT_EQ(cv::countNonZero(o.feature_mask.rowRange(118, 240)), 0);
  io::CameraInfo pinhole = omni;
  pinhole.model = io::CameraModel::kPinhole;
  EXPECT_TRUE(TeachOptionsForCamera(TeachOptions{}, pinhole).feature_mask.empty());
  TeachOptions given;
  given.feature_mask = cv::Mat(240, 320, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(cv::countNonZero(TeachOptionsForCamera(given, omni).feature_mask), 320 * 240);
}

// Replays the taught lab path in `session` until the replay finishes (at most 600 frames);
// a stop fails the test. Returns the last decision.
ReplayDecision ReplayToTheEnd(sim::SimSession* session, Replayer* replayer) {
  cv::Mat gray;
  ReplayDecision d;
  for (int k = 0; k < 600 && d.state != ReplayState::kFinished; ++k) {
    cv::cvtColor(session->frame().images[0], gray, cv::COLOR_BGR2GRAY);
    d = replayer->Step(gray, session->frame().t_s, session->frame().odometry);
    EXPECT_NE(d.state, ReplayState::kStopped) << "frame " << k << ": " << d.reason;
    if (d.state == ReplayState::kStopped) break;
    if (d.state != ReplayState::kFinished) session->Step(d.v_mps, d.omega_radps);
  }
  return d;
}

// Closed loop: replay from a start 0.25 m to the side of the taught one. The funnel lane
// pulls the robot back (Fig. 3.17, where the error halves in about 20 m): after 4.5 m the
// error is clearly below the start offset, and the robot stops at the end.
TEST(ReplayTest, ConvergesFromALateralStartOffsetAndFinishes) {
  const Taught& taught = LabTaught();
  for (Variant variant : {Variant::kCombination, Variant::kVisionOnly}) {
    sim::SessionOptions so;
    so.seed = 11;
    so.replay = true;
    so.start = Pose2{0.0, 0.25, 0.0};
    sim::SimSession session(sim::MakeScenario("lab", 4), so);
    ReplayOptions ro;
    ro.variant = variant;
    Replayer replayer(&taught.db, ro);
    const ReplayDecision d = ReplayToTheEnd(&session, &replayer);
    EXPECT_EQ(d.state, ReplayState::kFinished) << ToString(variant);
    EXPECT_EQ(d.v_mps, 0.0);
    const Pose2 end = session.frame().truth, goal = taught.truth.back();
    EXPECT_LT(std::abs(end.y_m - goal.y_m), 0.8 * 0.25) << ToString(variant) << " lateral error at the end";
    EXPECT_LT(std::abs(end.x_m - goal.x_m), 0.3) << ToString(variant) << " along-track error at the end";
  }
}

// The end of the path by vision (replay.h, end_by_vision): with wheel slip in the replay
// (the odometry reads 12 % more than was driven), the taught odometry of the last segment
// is "driven" well short of the goal; the end by vision stops where the view matches the
// last milestone instead.
TEST(ReplayTest, EndsWhereTheViewMatchesTheLastMilestone) {
  const Taught& taught = LabTaught();
  double along_error[2] = {0, 0};
  for (bool by_vision : {true, false}) {
    sim::SessionOptions so;
    so.seed = 12;
    so.replay = true;
    so.robot.slip_frac = 0.12;
    sim::SimSession session(sim::MakeScenario("lab", 4), so);
    ReplayOptions ro;
    ro.end_by_vision = by_vision;
    Replayer replayer(&taught.db, ro);
    const ReplayDecision d = ReplayToTheEnd(&session, &replayer);
    ASSERT_EQ(d.state, ReplayState::kFinished) << by_vision;
    if (by_vision) {
      EXPECT_NE(d.reason.find("view matches the last milestone"), std::string::npos) << d.reason;
    }
    const Pose2 end = session.frame().truth, goal = taught.truth.back();
    along_error[by_vision ? 0 : 1] = end.x_m - goal.x_m;  // the path runs along +x
  }
  std::printf("along-track error at the end: by vision %.3f m, by odometry %.3f m\n", along_error[0], along_error[1]);
  EXPECT_LT(std::abs(along_error[0]), 0.10);
  EXPECT_LT(along_error[1], -0.15);
}

// Sec. 3.4.2: a sudden loss of most features (an occluder filling the view) stops the robot
// with a reason; it goes on once the view returns. Bad frames give an error or a stop.
TEST(ReplayTest, StopsOnSuddenFeatureLossAndResumes) {
  const Taught& taught = LabTaught();
  sim::SessionOptions so;
  so.seed = 5;
  so.replay = true;
  sim::SimSession session(sim::MakeScenario("lab", 4), so);
  Replayer replayer(&taught.db, ReplayOptions{});
  cv::Mat gray;
  bool stopped = false, resumed = false;
  for (int k = 0; k < 120; ++k) {
    cv::cvtColor(session.frame().images[0], gray, cv::COLOR_BGR2GRAY);
    if (k >= 40 && k < 55) gray(cv::Rect(0, 0, 320, 240)).setTo(90);  // the view blocked
    const ReplayDecision d = replayer.Step(gray, session.frame().t_s, session.frame().odometry);
    if (k >= 40 && k < 55) {
      EXPECT_EQ(d.state, ReplayState::kStopped) << k;
      EXPECT_EQ(d.v_mps, 0.0);
      EXPECT_EQ(d.omega_radps, 0.0);
      stopped = stopped || d.reason.find("feature loss") != std::string::npos;
    }
    if (k > 55 && d.state == ReplayState::kFollowing) resumed = true;
    session.Step(d.v_mps, d.omega_radps);
  }
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(resumed);

  Replayer fresh(&taught.db, ReplayOptions{});
  EXPECT_THROW(fresh.Step(cv::Mat(10, 10, CV_8UC1), 0.0, {}), InputError);
  const ReplayDecision nan = fresh.Step(taught.db.segments[0].first_image, 0.0, {NAN, 0, 0});
  EXPECT_EQ(nan.state, ReplayState::kStopped);
  EXPECT_EQ(nan.v_mps, 0.0);
}

}  // namespace
}  // namespace otsv::pathfollow
