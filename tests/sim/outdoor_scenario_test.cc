// The outdoor scenarios (datasets/sim/src/scenario_outdoor.cc): their paths, ground,
// GNSS, lighting and determinism.

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

#include "otsv/klt/feature_selector.h"
#include "otsv/sim/renderer.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/sensor.h"
#include "otsv/sim/session.h"

namespace otsv::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Drive {
  std::vector<Pose2> poses;
  double length_m = 0;
  bool done = false;
};

// The teach run's poses, driven by the script as `otsv sim render` does (no rendering).
Drive DriveScript(const Scenario& s) {
  RobotOptions o;
  SimRobot robot(s.start, o, 1);
  TeleopDriver driver(s.teleop);
  Drive d;
  d.poses.push_back(robot.true_pose());
  for (int k = 0; k < 300 * 30 && !driver.done(); ++k) {
    const Pose2 before = robot.true_pose();
    const Eigen::Vector2d cmd = driver.Command(before, o);
    robot.Step(cmd.x(), cmd.y(), 1.0 / s.rate_hz);
    d.length_m += std::hypot(robot.true_pose().x_m - before.x_m, robot.true_pose().y_m - before.y_m);
    d.poses.push_back(robot.true_pose());
  }
  d.done = driver.done();
  return d;
}

TEST(OutdoorScenarioTest, PathsHaveTheAdvertisedLengthsAndAreOutdoors) {
  const std::pair<const char*, double> expected[] = {
      {"parking", 60.0}, {"rough", 40.0}, {"ramp", 40.0}, {"lighting", 40.0}};
  for (const auto& [name, length_m] : expected) {
    const Scenario s = MakeScenario(name, 3);
    EXPECT_EQ(s.name, name);
    EXPECT_TRUE(s.world.geodetic_origin.has_value()) << name;
    const Drive d = DriveScript(s);
    EXPECT_TRUE(d.done) << name;
    EXPECT_NEAR(d.length_m, length_m, 0.1 * length_m) << name;
    // The operator drives at the dissertation's outdoor 0.75 m/s (Sec. 3.4.2), slower in
    // the turns: the average lies between.
    const double mean_speed = d.length_m / ((d.poses.size() - 1) / s.rate_hz);
    EXPECT_GT(mean_speed, 0.6) << name;
    EXPECT_LE(mean_speed, 0.75 + 1e-9) << name;
  }
}

TEST(OutdoorScenarioTest, RoughTerrainRollsAndTiltsTheRobotUpToFiveDegrees) {
  const Scenario s = MakeScenario("rough", 1);
  ASSERT_TRUE(s.world.ground);
  double max_roll = 0, max_pitch = 0;
  for (const Pose2& p : DriveScript(s).poses) {
    const PoseRpy b = BodyPoseOnGround(s.world.ground.get(), p);
    max_roll = std::max(max_roll, std::abs(b.roll_rad));
    max_pitch = std::max(max_pitch, std::abs(b.pitch_rad));
  }
  EXPECT_LE(max_roll, 5.0 * kDeg);
  EXPECT_LE(max_pitch, 5.0 * kDeg);
  EXPECT_GE(std::max(max_roll, max_pitch), 2.0 * kDeg);  // Sec. 3.4.3: "up to 5 degrees"
  EXPECT_GE(std::min(max_roll, max_pitch), 1.0 * kDeg);  // both roll and tilt
}

TEST(OutdoorScenarioTest, RampGoesDownAndUpAgain) {
  const Scenario s = MakeScenario("ramp", 1);
  ASSERT_TRUE(s.world.ground);
  double lowest = 0, max_pitch = 0, min_pitch = 0;
  for (const Pose2& p : DriveScript(s).poses) {
    const PoseRpy b = BodyPoseOnGround(s.world.ground.get(), p);
    lowest = std::min(lowest, b.z_m);
    max_pitch = std::max(max_pitch, b.pitch_rad);
    min_pitch = std::min(min_pitch, b.pitch_rad);
  }
  EXPECT_NEAR(lowest, -1.0, 0.01);
  EXPECT_NEAR(max_pitch, std::atan(1.0 / 8.0), 0.2 * kDeg);   // nose down on the way down
  EXPECT_NEAR(min_pitch, -std::atan(1.0 / 8.0), 0.2 * kDeg);  // nose up on the way up
}

TEST(OutdoorScenarioTest, ParkingGivesGnssFixesAndRichFramesDeterministically) {
  SessionOptions o;
  o.seed = 4;
  o.width_px = 160;
  o.height_px = 120;
  const Scenario scenario = MakeScenario("parking", 4);
  SimSession a(scenario, o);
  ASSERT_TRUE(a.frame().gnss.has_value());  // a fix at t = 0, then at 5 Hz
  int fixes = 1;
  for (int k = 0; k < 12; ++k) fixes += a.Step(0.75, 0.0).gnss.has_value() ? 1 : 0;
  EXPECT_EQ(fixes, 3);  // t = 0, 0.2, 0.4 s
  // The fix is near the true position: metres, not kilometres.
  const io::GeodeticOrigin& origin = *scenario.world.geodetic_origin;
  const io::GnssFix fix = *a.frame().gnss;
  const double north_m = (fix.lat_deg - origin.lat_deg) * 111000.0;
  const double east_m = (fix.lon_deg - origin.lon_deg) * 111000.0 * std::cos(origin.lat_deg * kDeg);
  EXPECT_NEAR(north_m, a.frame().truth.y_m, 10.0);
  EXPECT_NEAR(east_m, a.frame().truth.x_m, 10.0);
  EXPECT_TRUE(a.Record().gnss.has_value());

  // The same seed: byte-identical frames; another seed: different ones.
  SimSession b(MakeScenario("parking", 4), o);
  for (int k = 0; k < 12; ++k) b.Step(0.75, 0.0);
  EXPECT_EQ(cv::norm(a.frame().images[0], b.frame().images[0], cv::NORM_INF), 0.0);
  SessionOptions o5 = o;
  o5.seed = 5;
  SimSession c(MakeScenario("parking", 5), o5);
  for (int k = 0; k < 12; ++k) c.Step(0.75, 0.0);
  EXPECT_GT(cv::norm(a.frame().images[0], c.frame().images[0], cv::NORM_L1), 0.0);

  // Texture for the tracker (asphalt, cars, trees, facades), at a quarter of the pixels.
  cv::Mat grey;
  cv::cvtColor(a.frame().images[0], grey, cv::COLOR_BGR2GRAY);
  klt::SelectorOptions sel;
  sel.max_features = 100;
  EXPECT_GE(klt::SelectFeatures(grey, sel).size(), 30u);
}

TEST(OutdoorScenarioTest, RoughAndRampRenderDeterministicallyFromTheBodyPose) {
  for (const char* name : {"rough", "ramp"}) {
    SessionOptions o;
    o.width_px = 160;
    o.height_px = 120;
    const Scenario s = MakeScenario(name, 2);
    SimSession a(s, o), b(s, o);
    for (int k = 0; k < 3; ++k) {
      a.Step(0.75, 0.1);
      b.Step(0.75, 0.1);
    }
    EXPECT_EQ(cv::norm(a.frame().images[0], b.frame().images[0], cv::NORM_INF), 0.0) << name;
    EXPECT_EQ(a.frame().body.z_m, s.world.ground ? BodyPoseOnGround(s.world.ground.get(), a.frame().truth).z_m : 0.0);
  }
}

// Teach in the sun, replay under clouds; and sun to shade: the shadow is darker, and the
// lagging auto-gain first lets the image darken, then brightens it.
TEST(OutdoorScenarioTest, LightingChangesBetweenTeachAndReplayAndInTheShade) {
  const Scenario s = MakeScenario("lighting", 1);
  ASSERT_TRUE(s.replay_sensor.has_value());
  const SensorModel teach(s.sensor, 1), replay(*s.replay_sensor, 1);
  EXPECT_EQ(teach.LightingAt(25.0), 1.0);
  EXPECT_EQ(replay.LightingAt(0.0), 1.0);
  EXPECT_EQ(replay.LightingAt(25.0), 0.5);
  EXPECT_NEAR(replay.LightingAt(60.0), 0.9, 1e-12);

  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(160, 120, s.hfov_deg);
  Renderer r(160, 120);
  AddWorldToRenderer(s.world, &r);
  const cv::Mat sun = r.Render(WorldFromCamera(Pose2{2.0, 0.0, 0.0}, s.mount), cam);
  const cv::Mat shade = r.Render(WorldFromCamera(Pose2{20.0, 0.0, 0.0}, s.mount), cam);
  // The lower half (ground) in the shadow is far darker.
  const double sun_ground = cv::mean(sun.rowRange(80, 120))[1];
  const double shade_ground = cv::mean(shade.rowRange(80, 120))[1];
  EXPECT_LT(shade_ground, 0.6 * sun_ground);
  SensorOptions quiet = s.sensor;
  quiet.noise_sigma = 0;
  SensorModel webcam(quiet, 1);
  double t = 0;
  for (; t < 5.0; t += 1.0 / 30) webcam.Apply(sun, t);
  const double gain_sun = webcam.gain();
  const double first_shade = cv::mean(webcam.Apply(shade, t))[1];
  for (t += 1.0 / 30; t < 12.0; t += 1.0 / 30) webcam.Apply(shade, t);
  const double later_shade = cv::mean(webcam.Apply(shade, t))[1];
  EXPECT_GT(webcam.gain(), gain_sun * 1.1);  // brightened in the shade ...
  EXPECT_GT(later_shade, first_shade * 1.1);  // ... after a lag
}

// Trees are cut-out billboards: the sky shows between their leaves and beside the trunk,
// inside the quad's outline.
TEST(OutdoorScenarioTest, TreeBillboardsAreCutOut) {
  World w;
  w.background_bgr = cv::Scalar(255, 0, 255);  // magenta, nowhere in a tree
  w.textures["tree"] = TextureSpec{TextureKind::kTree, 256, 3, {-1, -1, -1}};
  WorldQuad q;  // 4 m square, 6 m ahead, facing the camera, top row first
  q.corners_m = {Eigen::Vector3d(6, 2, 4), Eigen::Vector3d(6, -2, 4), Eigen::Vector3d(6, -2, 0),
                 Eigen::Vector3d(6, 2, 0)};
  q.texture = "tree";
  q.tile_m = 4.0;
  w.quads.push_back(q);
  Renderer r(320, 240);
  AddWorldToRenderer(w, &r);
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  const cv::Mat img = r.Render(WorldFromCamera(Pose2{0, 0, 0}, DefaultCameraMount()), cam);
  // Inside the quad's outline (columns of y in [-2, 2] at 6 m): both tree and background.
  cv::Mat magenta;
  cv::inRange(img, cv::Scalar(250, 0, 250), cv::Scalar(255, 5, 255), magenta);
  const cv::Rect inside(70, 0, 180, 120);
  const int through = cv::countNonZero(magenta(inside));
  EXPECT_GT(through, inside.area() / 20);
  EXPECT_LT(through, inside.area() * 0.8);
  // The trunk stands on the ground at the bottom centre (dark brown, not magenta).
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(Pose2{0, 0, 0}, DefaultCameraMount());
  const Eigen::Vector2d trunk_px = *cam.Project(world_from_camera.inverse() * Eigen::Vector3d(6, 0, 0.4));
  const cv::Vec3b trunk = img.at<cv::Vec3b>(static_cast<int>(std::lround(trunk_px.y())),
                                            static_cast<int>(std::lround(trunk_px.x())));
  EXPECT_FALSE(trunk[0] > 250 && trunk[2] > 250);
  EXPECT_LT(trunk[0] + trunk[1] + trunk[2], 3 * 120);
}

}  // namespace
}  // namespace otsv::sim
