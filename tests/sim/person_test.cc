#include "otsv/sim/person.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "otsv/sim/renderer.h"
#include "otsv/sim/robot.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"
#include "otsv/sim/sim_camera.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;
const cv::Scalar kBackground(255, 0, 255);  // magenta: no person texture has it

// A world holding only textures for one person, on a plain background.
World PlainWorld(Shirt shirt, std::uint32_t seed, PersonTextures* names) {
  World w;
  w.background_bgr = kBackground;
  *names = AddPersonTextures(&w, "p_", shirt, seed);
  return w;
}

// A camera 0.9 m up on a robot at the origin looking along +x.
Eigen::Isometry3d CameraAtOrigin(double z_m = 0.9, double y_m = 0.0) {
  CameraMount m;
  m.z_m = z_m;
  m.y_m = y_m;
  return WorldFromCamera(Pose2{0, 0, 0}, m);
}

cv::Rect MaskBox(const cv::Mat& bgr) {
  cv::Mat mask;
  cv::inRange(bgr, kBackground, kBackground, mask);
  cv::bitwise_not(mask, mask);
  return cv::boundingRect(mask);
}

cv::Mat Render(SimCamera& camera, const Person& person, double t_s, const Eigen::Isometry3d& pose) {
  std::vector<WorldQuad> quads;
  person.QuadsAt(t_s, &quads);
  return camera.Capture(pose, quads);
}

PersonOptions Walker(const PersonTextures& names, std::vector<PathWaypoint> path, double speed = 0.8) {
  PersonOptions o;
  o.path = std::move(path);
  o.speed_mps = speed;
  o.textures = names;
  return o;
}

TEST(PersonTest, RenderedSilhouetteBoxAgreesWithTheProjectedBox) {
  PersonTextures names;
  const World world = PlainWorld(Shirt::kBlue, 3, &names);
  SimCameraSpec spec;
  spec.hfov_deg = 60;
  SimCamera camera(spec, world);
  const Eigen::Isometry3d pose = CameraAtOrigin();
  // Walking across the view at 3.5 m (legs swinging), and standing facing the camera.
  const Person across(Walker(names, {{3.5, 1.5}, {3.5, -1.5}}));
  const Person facing(Walker(names, {{2.5, 0.3, 100.0, true}, {6.0, 0.3}}));
  int checked = 0;
  for (const auto& [person, t] : {std::pair{&across, 0.6}, {&across, 1.3}, {&across, 2.9}, {&facing, 1.0}}) {
    const cv::Mat image = Render(camera, *person, t, pose);
    const cv::Rect mask = MaskBox(image);
    const PersonView view = ViewPerson(*person, t, camera, pose);
    ASSERT_GT(mask.area(), 0) << t;
    ASSERT_GT(view.visible_frac, 0.99) << t;
    EXPECT_NEAR(mask.x, view.box.x, 1.5) << t;
    EXPECT_NEAR(mask.y, view.box.y, 1.5) << t;
    EXPECT_NEAR(mask.x + mask.width, view.box.x + view.box.width, 1.5) << t;
    EXPECT_NEAR(mask.y + mask.height, view.box.y + view.box.height, 1.5) << t;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

TEST(PersonTest, StereoDisparityOfTheTorsoIsFocalTimesBaselineOverDepth) {
  PersonTextures names;
  const World world = PlainWorld(Shirt::kTextured, 5, &names);
  SimCameraSpec spec;
  spec.width_px = 640;
  spec.height_px = 480;
  spec.hfov_deg = 45;
  SimCamera left(spec, world), right(spec, world);
  const double b = 0.055;
  const Eigen::Isometry3d pose_l = CameraAtOrigin(1.2, 0.5 * b), pose_r = CameraAtOrigin(1.2, -0.5 * b);
  const double fx = left.Info("left", {}).fx_px;
  for (double z : {1.5, 2.5}) {
    // Standing, the torso's front square to the cameras.
    const Person person(Walker(names, {{z, 0.0, 100.0, true}, {z + 5, 0.0}}));
    const cv::Mat l = Render(left, person, 1.0, pose_l), r = Render(right, person, 1.0, pose_r);
    const PersonTruth truth = PersonTruthAt(person, 1.0, left, pose_l, right, pose_r, b);
    EXPECT_NEAR(truth.disparity_px, fx * b / truth.left.depth_m, 1e-9);
    EXPECT_NEAR(truth.rig_disparity_px, truth.disparity_px, 1e-6);  // an aligned pair
    // Match a patch of the shirt (inside the torso's front) from left to right along the
    // row, to a tenth of a pixel by a parabola through the best three shifts.
    const Eigen::Vector3d torso_c = pose_l.inverse() * person.TorsoCentreAt(1.0);
    const double u = fx * torso_c.x() / torso_c.z() + 319.5, v = fx * torso_c.y() / torso_c.z() + 239.5;
    const int half = static_cast<int>(0.12 * fx / z);
    cv::Mat gl, gr;
    cv::cvtColor(l, gl, cv::COLOR_BGR2GRAY);
    cv::cvtColor(r, gr, cv::COLOR_BGR2GRAY);
    gl.convertTo(gl, CV_32F);
    gr.convertTo(gr, CV_32F);
    const cv::Rect patch(static_cast<int>(u) - half, static_cast<int>(v) - half, 2 * half, 2 * half);
    std::vector<double> ssd;
    for (int d = 0; d <= 40; ++d) ssd.push_back(cv::norm(gl(patch), gr(patch - cv::Point(d, 0)), cv::NORM_L2SQR));
    const int best = static_cast<int>(std::min_element(ssd.begin(), ssd.end()) - ssd.begin());
    ASSERT_GT(best, 0);
    ASSERT_LT(best, 40);
    const double denom = ssd[best - 1] - 2 * ssd[best] + ssd[best + 1];
    const double measured = best + 0.5 * (ssd[best - 1] - ssd[best + 1]) / denom;
    // The shirt's front is half the torso's depth (0.11 m at 1.75 m tall) nearer than its
    // centre.
    const double front_z = truth.left.depth_m - 0.11;
    EXPECT_NEAR(measured, fx * b / front_z, 0.5) << "z " << z << " truth " << truth.disparity_px;
  }
}

TEST(PersonTest, LegsSwingWithTheStepsAndStandStill) {
  PersonTextures names;
  const World world = PlainWorld(Shirt::kWhite, 1, &names);
  SimCameraSpec spec;
  SimCamera camera(spec, world);
  const Eigen::Isometry3d pose = CameraAtOrigin();
  const Person person(Walker(names, {{4.0, 2.0}, {4.0, -2.0, 5.0}}, 0.8));
  const double step_s = person.step_length_m() / 0.8;
  // Swing extremes at odd quarter-cycles: distance walked = (k + 1/2) steps.
  const double t_spread = 1.5 * step_s, t_together = 2.0 * step_s;
  EXPECT_GT(std::abs(person.StateAt(t_spread).leg_swing_rad), 0.3);
  EXPECT_LT(std::abs(person.StateAt(t_together).leg_swing_rad), 0.02);
  auto foot_width = [&](double t) {
    const cv::Mat image = Render(camera, person, t, pose);
    const cv::Rect box = MaskBox(image);
    const cv::Mat feet = image.rowRange(box.y + box.height * 9 / 10, box.y + box.height);
    return MaskBox(feet).width;
  };
  const double step_px = camera.Info("c", {}).fx_px * person.step_length_m() / 4.0;
  EXPECT_GT(foot_width(t_spread) - foot_width(t_together), 0.6 * step_px);
  // A stride later the legs are where they were, a whole stride further on.
  EXPECT_NEAR(person.StateAt(t_spread + 2 * step_s).leg_swing_rad, person.StateAt(t_spread).leg_swing_rad, 1e-9);
  // Standing at the end: no swing.
  const PersonState end = person.StateAt(person.pass_duration_s() - 1.0);
  EXPECT_FALSE(end.walking);
  EXPECT_EQ(end.leg_swing_rad, 0.0);
}

TEST(PersonTest, WalksThePathAtItsSpeedWithStopsAndHeadingAlongThePath) {
  PersonTextures names;
  World world = PlainWorld(Shirt::kWhite, 1, &names);
  PersonOptions o = Walker(names, {{0, 0}, {6, 0, 2.0}, {6, 4}, {0, 4}}, 0.5);
  o.start_s = 1.0;
  const Person person(o);
  EXPECT_DOUBLE_EQ(person.path_length_m(), 16.0);
  EXPECT_NEAR(person.pass_duration_s(), 16.0 / 0.5 + 2.0, 1e-9);
  // Before the start it stands at the first waypoint; then it covers 0.5 m a second.
  EXPECT_EQ(person.StateAt(0.5).x_m, 0.0);
  EXPECT_NEAR(person.StateAt(1.0 + 4.0).x_m, 2.0, 1e-9);
  EXPECT_NEAR(person.StateAt(1.0 + 4.0).heading_rad, 0.0, 1e-9);
  EXPECT_NEAR(person.StateAt(1.0 + 4.0).speed_mps, 0.5, 1e-12);
  // Standing at the corner for 2 s, then north along the second leg.
  const PersonState stop = person.StateAt(1.0 + 12.0 + 1.0);
  EXPECT_FALSE(stop.walking);
  EXPECT_NEAR(stop.x_m, 6.0, 1e-9);
  const PersonState north = person.StateAt(1.0 + 12.0 + 2.0 + 4.0);
  EXPECT_NEAR(north.y_m, 2.0, 1e-9);
  EXPECT_NEAR(north.heading_rad, kPi / 2, 1e-9);
  // Round the corner without a stop the heading turns smoothly: halfway at the corner.
  EXPECT_NEAR(person.StateAt(1.0 + 14.0 + 8.0).heading_rad, 0.75 * kPi, 1e-6);
  // Measured speed over a stretch of the last leg.
  const PersonState a = person.StateAt(25.0), b = person.StateAt(29.0);
  EXPECT_NEAR(std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / 4.0, 0.5, 1e-9);
  // A loop comes back to the start and goes round again.
  o.loop = true;
  const Person looping(o);
  EXPECT_NEAR(looping.pass_duration_s(), 20.0 / 0.5 + 2.0, 1e-9);
  EXPECT_NEAR(looping.StateAt(1.0 + 42.0 + 4.0).x_m, 2.0, 1e-9);
}

TEST(PersonTest, SameTimeGivesByteIdenticalFrames) {
  PersonTextures names;
  const World world = PlainWorld(Shirt::kTextured, 9, &names);
  SimCameraSpec spec;
  SimCamera a(spec, world), b(spec, world);
  const Person person(Walker(names, {{3.0, 1.0}, {3.0, -1.0}}));
  const cv::Mat x = Render(a, person, 1.23, CameraAtOrigin()), y = Render(b, person, 1.23, CameraAtOrigin());
  EXPECT_EQ(cv::norm(x, y, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(x, Render(a, person, 1.5, CameraAtOrigin()), cv::NORM_L1), 0.0);
}

// A walker whose path runs through a robot standing in the way walks round it, never
// nearer than the clearance (the script alone walks through it), and is back on its path
// once past; a robot driving at a walker who stands still pushes it aside.
TEST(YieldingWalkerTest, StepsRoundTheRobotAndBackOntoItsPath) {
  PersonTextures names;
  const World world = PlainWorld(Shirt::kBlue, 3, &names);
  const auto script = std::make_shared<Person>(Walker(names, {{0, 0.1}, {10, 0.1}}, 1.0));
  YieldingWalker walker(script, 0.8, 0.3);
  const double dt = 1.0 / 30;
  const Eigen::Vector2d robot(5, 0);
  double nearest = 1e9, beside_y = 0, fastest = 0;
  Eigen::Vector2d last = walker.PositionAt(0.0);
  for (int k = 1; k <= 30 * 15; ++k) {
    const double t = k * dt;
    walker.Advance(t, robot);
    const Eigen::Vector2d p = walker.PositionAt(t);
    nearest = std::min(nearest, (p - robot).norm());
    if (std::abs(p.x() - robot.x()) < 0.03) beside_y = p.y();
    fastest = std::max(fastest, (p - last).norm() / dt);
    last = p;
    if (k == 30 * 5) {
      // A camera exposed half a step earlier sees the walker half a step back.
      const Eigen::Vector2d half = walker.OffsetAt(t - 0.5 * dt);
      EXPECT_NEAR((half - 0.5 * (walker.OffsetAt(t) + walker.OffsetAt(t - dt))).norm(), 0.0, 1e-9);
    }
  }
  EXPECT_GE(nearest, 0.8 - 1e-9);
  EXPECT_NEAR(beside_y, 0.8, 0.02);        // round the side its path passed the robot
  EXPECT_LE(fastest, 1.0 + 0.3 + 1e-9);  // at most 0.3 m/s faster than it walks
  const PersonState through = script->StateAt(5.0);
  EXPECT_LT(std::hypot(through.x_m - robot.x(), through.y_m - robot.y()), 0.11);  // the script: through it
  EXPECT_NEAR(walker.OffsetAt(15.0).norm(), 0.0, 1e-9);  // back on the path, at its end
  EXPECT_NEAR((walker.PositionAt(15.0) - Eigen::Vector2d(10, 0.1)).norm(), 0.0, 1e-9);
  const auto fresh = std::dynamic_pointer_cast<YieldingWalker>(walker.Fresh());
  ASSERT_NE(fresh, nullptr);
  EXPECT_EQ(fresh->OffsetAt(7.0), Eigen::Vector2d::Zero());

  // Standing at the end of its path; the robot drives through at 0.75 m/s.
  YieldingWalker standing(script, 0.8, 0.3);
  nearest = 1e9;
  for (int k = 1; k <= 30 * 20; ++k) {
    const double t = 11.0 + k * dt;
    const Eigen::Vector2d at(5.0 + 0.75 * k * dt, 0.0);
    standing.Advance(t, at);
    nearest = std::min(nearest, (standing.PositionAt(t) - at).norm());
  }
  EXPECT_GE(nearest, 0.8 - 1e-9);

  // Its path ends where the robot stands: it waits at the clearance, not circling round.
  const auto to_robot = std::make_shared<Person>(Walker(names, {{0, 0}, {5, 0}}, 1.0));
  YieldingWalker arriving(to_robot, 0.8, 0.3);
  for (int k = 1; k <= 30 * 10; ++k) arriving.Advance(k * dt, robot);
  const Eigen::Vector2d waiting = arriving.PositionAt(10.0);
  EXPECT_NEAR(waiting.y(), 0.0, 1e-9);
  EXPECT_NEAR(waiting.x(), 4.2, 1.3 * dt);  // within a step of the clearance
  arriving.Advance(10.0 + dt, robot);
  EXPECT_EQ(arriving.PositionAt(10.0 + dt), waiting);

  EXPECT_THROW(YieldingWalker(nullptr), InputError);
  EXPECT_THROW(YieldingWalker(script, 0.0), InputError);
  EXPECT_THROW(YieldingWalker(script, 0.8, 0.0), InputError);
}

// Through the session: a robot standing on a walker's path; the session advances its own
// copy of the walker, which passes round the robot and is drawn where it walks; the
// scenario's walker is left as it was, so the scenario starts a second session afresh.
TEST(YieldingWalkerTest, TheSessionAdvancesItsOwnWalkersWithTheRobot) {
  Scenario s;
  s.name = "yield";
  PersonTextures names = AddPersonTextures(&s.world, "w_", Shirt::kWhite, 4);
  const auto script = std::make_shared<Person>(Walker(names, {{6, 0}, {-2, 0}}, 1.0));
  const auto walker = std::make_shared<YieldingWalker>(script, 0.8, 0.3);
  s.world.reactive_actors.push_back(walker);
  s.start = {0, 0, 0};
  SessionOptions o;
  o.width_px = 80;
  o.height_px = 60;
  SimSession session(s, o);
  const auto* own = dynamic_cast<const YieldingWalker*>(session.scenario().world.reactive_actors.at(0).get());
  ASSERT_NE(own, nullptr);
  EXPECT_NE(own, walker.get());
  double nearest = 1e9;
  cv::Mat scripted_frame;
  for (int k = 0; k < 30 * 6; ++k) {
    session.Step(0, 0);
    const double t = session.frame().t_s;
    nearest = std::min(nearest, own->PositionAt(t).norm());
    if (k == 30 * 4) {
      // 1 m away, straight ahead: where it walks, not off to the side.
      EXPECT_NEAR(own->OffsetAt(t).norm(), 0.0, 1e-9);
      EXPECT_NEAR(own->PositionAt(t).x(), 6.0 - t, 1e-9);
    }
  }
  EXPECT_GE(nearest, 0.8 - 1e-9);
  EXPECT_GT(own->OffsetAt(session.frame().t_s).norm(), 0.1);  // just past the robot
  EXPECT_EQ(walker->OffsetAt(session.frame().t_s), Eigen::Vector2d::Zero());
  // Drawn where it is: the quads move with the offset.
  std::vector<WorldQuad> drawn, scripted;
  own->QuadsAt(session.frame().t_s, &drawn);
  script->QuadsAt(session.frame().t_s, &scripted);
  ASSERT_EQ(drawn.size(), scripted.size());
  const Eigen::Vector2d off = own->OffsetAt(session.frame().t_s);
  EXPECT_NEAR((drawn[0].corners_m[0] - scripted[0].corners_m[0] - Eigen::Vector3d(off.x(), off.y(), 0)).norm(), 0.0,
              1e-9);
  SimSession again(s, o);
  const auto* other = dynamic_cast<const YieldingWalker*>(again.scenario().world.reactive_actors.at(0).get());
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(other->OffsetAt(1.0), Eigen::Vector2d::Zero());
}

// Viola-Jones (Sec. 4.3) on the procedural face: five people (seeds) stand facing the
// camera at 1-3 m, 320 x 240 with the 45-degree view of person_follow; and the back of the
// head as a control. Two mounts: level at face height (the detector alone), and the
// person_follow mount (1.2 m up, tilted up 4 degrees), where at 1-1.5 m a tall person's
// face is partly above the image (counted apart).
TEST(PersonTest, FrontalFaceCascadeFiresOnTheFaceAndNotOnTheBackOfTheHead) {
  const std::filesystem::path cascade_path = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";
  if (!std::filesystem::exists(cascade_path)) GTEST_SKIP() << "opencv-data is not installed";
  cv::CascadeClassifier cascade(cascade_path.string());
  ASSERT_FALSE(cascade.empty());
  SimCameraSpec spec;
  spec.hfov_deg = 45;
  auto mount = [](double z_m, double pitch_deg) {
    CameraMount m;
    m.z_m = z_m;
    m.pitch_rad = pitch_deg * kPi / 180.0;
    return WorldFromCamera(Pose2{0, 0, 0}, m);
  };
  const double distances[] = {1.0, 1.5, 2.0, 2.5, 3.0};
  for (const bool level : {true, false}) {
    const Eigen::Isometry3d pose = level ? mount(1.62, 0.0) : mount(1.2, -4.0);
    int hits[5] = {0}, in_view[5] = {0}, backs = 0;
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
      PersonTextures names;
      const World world = PlainWorld(Shirt::kWhite, seed, &names);
      SimCamera camera(spec, world);
      for (int k = 0; k < 5; ++k) {
        const double z = distances[k];
        for (bool back : {false, true}) {
          PersonOptions o = Walker(names, {{z, 0.1 * seed - 0.3, 100.0, !back}, {z + 5, 0.1 * seed - 0.3}});
          o.height_m = 1.70 + 0.03 * seed;
          const Person person(o);
          cv::Mat grey;
          cv::cvtColor(Render(camera, person, 1.0, pose), grey, cv::COLOR_BGR2GRAY);
          std::vector<cv::Rect> faces;
          cascade.detectMultiScale(grey, faces, 1.1, 3, 0, cv::Size(20, 20));
          const PersonView view = ViewPerson(person, 1.0, camera, pose);
          EXPECT_EQ(view.facing_camera, !back);
          bool hit = false;
          for (const cv::Rect& f : faces) {
            const cv::Rect2d truth = back ? view.box : view.face_box;
            const double overlap = (cv::Rect2d(f) & truth).area() / (cv::Rect2d(f) | truth).area();
            hit = hit || (back ? overlap > 0 : overlap > 0.3);
          }
          if (back) {
            backs += hit ? 1 : 0;
          } else {
            hits[k] += hit ? 1 : 0;
            // Whole in the image: not cut at the top (the only edge it can leave by here).
            in_view[k] += view.face_box.y > 0.0 ? 1 : 0;
          }
        }
      }
    }
    std::cout << "[ face     ] " << (level ? "level camera at face height" : "person_follow mount")
              << ": frontal faces detected (whole in view) of 5 at 1.0 1.5 2.0 2.5 3.0 m:";
    for (int k = 0; k < 5; ++k) std::cout << " " << hits[k] << " (" << in_view[k] << ")";
    std::cout << "; on the back of the head: " << backs << " of 25\n";
    EXPECT_EQ(backs, 0);
    if (level) {
      // Measured: every face at 1-3 m (22-65 px wide).
      for (int k = 0; k < 5; ++k) EXPECT_EQ(hits[k], 5) << distances[k] << " m";
    } else {
      // Measured: every face at 2-3 m; at 1-1.5 m the face of the taller ones is cut by the
      // top of the image, and the cascade misses some of those whole in view near the edge.
      for (int k = 2; k < 5; ++k) EXPECT_EQ(hits[k], 5) << distances[k] << " m";
    }
  }
}

TEST(PersonTest, BadOptionsAreClearErrors) {
  PersonOptions o;
  o.path = {{0, 0}};
  EXPECT_THAT(testing::InputErrorOf([&] { Person p(o); }), HasSubstr("at least 2 waypoints"));
  o.path = {{0, 0}, {0, 0}};
  EXPECT_THAT(testing::InputErrorOf([&] { Person p(o); }), HasSubstr("path[1] repeats"));
  o.path = {{0, 0}, {1, 0}};
  o.speed_mps = 0;
  EXPECT_THAT(testing::InputErrorOf([&] { Person p(o); }), HasSubstr("walking speed"));
  VanOptions v;
  v.to_m = v.from_m;
  EXPECT_THAT(testing::InputErrorOf([&] { Van van(v); }), HasSubstr("van path"));
  PersonFollowOptions f;
  f.person = 6;
  EXPECT_THAT(testing::InputErrorOf([&] { MakePersonFollowScenario(f, 1); }), HasSubstr("person must be 0..5"));
  EXPECT_EQ(ShirtFromString("background"), Shirt::kBackground);
  EXPECT_FALSE(ShirtFromString("red").has_value());
}

// ---------------------------------------------------------------------------------------
// The scenarios.

// The robot's poses along a scenario's teleoperation script (no rendering).
std::vector<Pose2> TeleopPoses(const Scenario& s, int max_frames) {
  RobotOptions o;
  SimRobot robot(s.start, o, 1);
  TeleopDriver driver(s.teleop);
  std::vector<Pose2> poses = {robot.true_pose()};
  for (int k = 0; k < max_frames && !driver.done(); ++k) {
    const Eigen::Vector2d cmd = driver.Command(robot.true_pose(), o);
    robot.Step(cmd.x(), cmd.y(), 1.0 / s.rate_hz);
    poses.push_back(robot.true_pose());
  }
  return poses;
}

TEST(PeopleScenarioTest, OccludersPedestrianAndVanAppearInTheTeachRun) {
  const Scenario s = MakeScenario("occluders", 1);
  ASSERT_EQ(s.world.actors.size(), 3u);
  const auto* walker = dynamic_cast<const Person*>(s.world.actors[0].get());
  const auto* van = dynamic_cast<const Van*>(s.world.actors[2].get());
  ASSERT_NE(walker, nullptr);
  ASSERT_NE(van, nullptr);
  const std::vector<Pose2> poses = TeleopPoses(s, 200 * 30);
  EXPECT_NEAR(poses.back().x_m, 80.0, 0.5);  // "a narrow road for 80 m"
  // The frames where each is biggest in view (by the truth), then rendered with and without
  // the actors: the box must differ.
  SimCameraSpec spec;
  spec.hfov_deg = s.hfov_deg;
  SimCamera camera(spec, s.world);
  auto best_frame = [&](auto&& box_at) {
    int best = -1;
    double best_area = 0;
    for (std::size_t k = 0; k < poses.size(); k += 5) {
      const double a = box_at(k).area();
      if (a > best_area) best_area = a, best = static_cast<int>(k);
    }
    return best;
  };
  auto view_at = [&](std::size_t k) { return WorldFromCamera(poses[k], s.mount); };
  const int k_walker = best_frame([&](std::size_t k) {
    const PersonView v = ViewPerson(*walker, k / s.rate_hz, camera, view_at(k));
    return v.visible_frac > 0.9 ? v.box : cv::Rect2d();
  });
  const int k_van = best_frame([&](std::size_t k) {
    int n = 0;
    const Eigen::Isometry3d c = view_at(k).inverse();
    std::vector<cv::Point2f> px;
    for (const Eigen::Vector3d& p : van->CornersAt(k / s.rate_hz)) {
      const Eigen::Vector3d q = c * p;
      if (q.z() > 0.1) ++n, px.push_back(cv::Point2f(static_cast<float>(camera.Project(q)->x()),
                                                     static_cast<float>(camera.Project(q)->y())));
    }
    return n == 8 ? cv::Rect2d(cv::boundingRect(px)) & cv::Rect2d(0, 0, 320, 240) : cv::Rect2d();
  });
  ASSERT_GE(k_walker, 0);
  ASSERT_GE(k_van, 0);
  EXPECT_LT(k_walker / s.rate_hz, 20.0);  // the pedestrian first,
  EXPECT_GT(k_van / s.rate_hz, 45.0);     // the van later
  for (int k : {k_walker, k_van}) {
    std::vector<WorldQuad> quads;
    for (const auto& a : s.world.actors) a->QuadsAt(k / s.rate_hz, &quads);
    const cv::Mat with = camera.Capture(view_at(static_cast<std::size_t>(k)), quads);
    const cv::Mat without = camera.Capture(view_at(static_cast<std::size_t>(k)), {});
    cv::Mat diff;
    cv::absdiff(with, without, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(diff > 20), 400) << "frame " << k;
  }
  // And through the session that `otsv sim render` drives: the pedestrian is in frame 90.
  SessionOptions so;
  SimSession session(MakeScenario("occluders", 1), so);
  TeleopDriver driver(session.scenario().teleop);
  for (int k = 0; k < 90; ++k) {
    const Eigen::Vector2d cmd = driver.Command(session.frame().truth, so.robot);
    session.Step(cmd.x(), cmd.y());
  }
  const PersonView v = ViewPerson(*walker, session.frame().t_s, session.camera(0), session.WorldFromCamera(0));
  EXPECT_GT(v.visible_frac, 0.9);
  EXPECT_GT(v.box.height, 20);
}

TEST(PeopleScenarioTest, PersonFollowStartsBehindThePersonWhoFacesTheRobot) {
  for (int person = 0; person < kPersonFollowPeople; ++person) {
    PersonFollowOptions o;
    o.person = person;
    o.speed_mps = person % 2 ? 0.5 : 0.8;
    const PersonFollowScenario f = MakePersonFollowScenario(o, 2);
    EXPECT_EQ(f.scenario.name, "person_follow");
    EXPECT_EQ(f.scenario.world.actors.size(), 1u);
    EXPECT_EQ(f.scenario.world.reactive_actors.size(), 3u);  // the other walkers
    EXPECT_EQ(f.scenario.world.actors[0].get(), f.person.get());
    EXPECT_EQ(f.person->options().speed_mps, o.speed_mps);
    // Five minutes of walking: the loop never ends, and its pass lasts minutes.
    EXPECT_GT(f.person->pass_duration_s(), 150.0);
    const PersonState s0 = f.person->StateAt(0.0);
    EXPECT_NEAR(std::hypot(s0.x_m - f.scenario.start.x_m, s0.y_m - f.scenario.start.y_m), 1.75, 1e-9);
    SimCameraSpec spec;
    spec.hfov_deg = f.scenario.hfov_deg;
    SimCamera camera(spec, f.scenario.world);
    const PersonView v = ViewPerson(*f.person, 0.0, camera, WorldFromCamera(f.scenario.start, f.scenario.mount));
    EXPECT_TRUE(v.facing_camera) << person;  // "to initialize, the person faced the robot"
    EXPECT_TRUE(v.torso_in_image);
    EXPECT_GT(v.face_box.area(), 20 * 20);
    // Still walking after five minutes.
    EXPECT_TRUE(f.person->StateAt(300.0).walking || f.person->StateAt(302.0).walking);
  }
  EXPECT_EQ(PersonFollowShirt(5), Shirt::kBackground);
  EXPECT_EQ(PersonFollowShirt(4), Shirt::kTextured);
}

}  // namespace
}  // namespace otsv::sim
