#include "otsv/sim/scenario.h"

#include <gtest/gtest.h>
#include <gmock/gmock.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "otsv/klt/feature_selector.h"
#include "otsv/sim/contact_sheet.h"
#include "otsv/sim/renderer.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

using ::testing::HasSubstr;

cv::Mat RenderStart(const Scenario& s) {
  const PinholeCamera cam = PinholeCamera::FromHorizontalFov(320, 240, s.hfov_deg);
  Renderer r(320, 240);
  AddWorldToRenderer(s.world, &r);
  return r.Render(WorldFromCamera(s.start, s.mount), cam);
}

TEST(ScenarioTest, UnknownScenarioNamesTheBuiltOnes) {
  const std::string error = testing::InputErrorOf([] { MakeScenario("moon", 1); });
  EXPECT_THAT(error, HasSubstr("unknown scenario 'moon' (built: lab, hallway, "));
  for (const std::string& name : ScenarioNames()) EXPECT_THAT(error, HasSubstr(name));
  EXPECT_GE(ScenarioNames().size(), 5u);
}

TEST(ScenarioTest, TeleopDrivesTheLabPathToItsEnd) {
  const Scenario s = MakeScenario("lab", 1);
  RobotOptions o;
  SimRobot robot(s.start, o, 1);
  TeleopDriver driver(s.teleop);
  double travelled_m = 0;
  const double dt = 1.0 / s.rate_hz;
  int steps = 0;
  for (; steps < 120 * 30 && !driver.done(); ++steps) {
    const Pose2 before = robot.true_pose();
    const Eigen::Vector2d cmd = driver.Command(before, o);
    robot.Step(cmd.x(), cmd.y(), dt);
    travelled_m += std::hypot(robot.true_pose().x_m - before.x_m, robot.true_pose().y_m - before.y_m);
  }
  ASSERT_TRUE(driver.done()) << "still driving after " << steps << " steps";
  EXPECT_NEAR(robot.true_pose().x_m, s.teleop.back().x_m, 0.3);
  EXPECT_NEAR(robot.true_pose().y_m, s.teleop.back().y_m, 0.3);
  EXPECT_NEAR(travelled_m, 15.0, 1.0);  // "a 15 m indoor path"
}

TEST(ScenarioTest, LabRendersDeterministicallyWithRichTexture) {
  const cv::Mat a = RenderStart(MakeScenario("lab", 5));
  const cv::Mat b = RenderStart(MakeScenario("lab", 5));
  const cv::Mat c = RenderStart(MakeScenario("lab", 6));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  cv::Mat grey;
  cv::cvtColor(a, grey, cv::COLOR_BGR2GRAY);
  klt::SelectorOptions sel;
  sel.max_features = 200;
  // Enough corners for the path follower everywhere in view.
  EXPECT_GE(klt::SelectFeatures(grey, sel).size(), 100u);
}

TEST(ScenarioTest, HallwayHasLittleToTrackAndItsScriptTurnsTheCorner) {
  const Scenario hall = MakeScenario("hallway", 5);
  cv::Mat grey;
  cv::cvtColor(RenderStart(hall), grey, cv::COLOR_BGR2GRAY);
  klt::SelectorOptions sel;
  sel.max_features = 200;
  cv::Mat lab_grey;
  cv::cvtColor(RenderStart(MakeScenario("lab", 5)), lab_grey, cv::COLOR_BGR2GRAY);
  // Untextured: far fewer corners than the lab (Sec. 3.4.1's hard case).
  EXPECT_LT(klt::SelectFeatures(grey, sel).size() * 3, klt::SelectFeatures(lab_grey, sel).size());

  RobotOptions o;
  SimRobot robot(hall.start, o, 1);
  TeleopDriver driver(hall.teleop);
  for (int k = 0; k < 120 * 30 && !driver.done(); ++k) {
    const Eigen::Vector2d cmd = driver.Command(robot.true_pose(), o);
    robot.Step(cmd.x(), cmd.y(), 1.0 / hall.rate_hz);
    // The robot stays inside the corridor all the way.
    const Pose2& p = robot.true_pose();
    const bool first_leg = p.x_m <= 15 && std::abs(p.y_m) < 1;
    const bool second_leg = p.x_m > 13 && p.x_m < 15 && p.y_m < 8;
    ASSERT_TRUE(first_leg || second_leg) << p.x_m << ", " << p.y_m;
  }
  EXPECT_TRUE(driver.done());
  EXPECT_NEAR(robot.true_pose().y_m, 7.0, 0.3);
}

TEST(ContactSheetTest, OneRowPerScenarioOneTilePerView) {
  const cv::Mat sheet = MakeContactSheet({"lab", "hallway"}, 1, 3);
  EXPECT_EQ(sheet.size(), cv::Size(3 * 320, 2 * 240));
  EXPECT_EQ(sheet.type(), CV_8UC3);
  // The views along the path differ: the robot moved.
  EXPECT_GT(cv::norm(sheet(cv::Rect(0, 20, 320, 220)), sheet(cv::Rect(640, 20, 320, 220)),
                     cv::NORM_L1), 0.0);
}

}  // namespace
}  // namespace otsv::sim
