#include "otsv/person/segmentation.h"

#include <gtest/gtest.h>

#include <random>

namespace otsv::person {
namespace {

// A scene of Sec. 4.3: background features (far, d about 3) moving with the robot, the
// person (d about 12) moving 6 px to the right, and another walker at the person's
// disparity moving 7 px to the left, farther from the person's previous position.
TEST(SegmentationTest, ThreeStepsKeepThePerson) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0, 0.2);
  std::uniform_real_distribution<double> ux(0, 320), uy(0, 240);
  std::vector<FeatureMotion> m;
  auto add = [&](double x, double y, double d, double dx, double dy) {
    const Eigen::Vector3d cur(x, y, d);
    m.push_back({cur - Eigen::Vector3d(dx + noise(rng), dy + noise(rng), 0.05 * noise(rng)), cur});
  };
  for (int i = 0; i < 60; ++i) {
    const double x = ux(rng), y = uy(rng);
    add(x, y, 3 + 0.5 * noise(rng), 0.01 * (x - 160) + 2, 0.01 * (y - 120));  // robot turning and advancing
  }
  std::uniform_real_distribution<double> px(130, 170), wx(250, 290), py(40, 220);
  for (int i = 0; i < 25; ++i) add(px(rng), py(rng), 12 + noise(rng), 6, 0);
  for (int i = 0; i < 12; ++i) add(wx(rng), py(rng), 12 + noise(rng), -7, 0);
  SegmentationInput in;
  in.motions = m;
  in.person_disparity_px = 12.0;
  in.previous_x_px = 145;
  const SegmentationResult r = SegmentPerson(in, SegmentationOptions{});
  EXPECT_TRUE(r.background_found);
  EXPECT_EQ(r.after_disparity.size(), 37u);  // step 1 passes person and walker only
  int person = 0, other = 0;
  for (int i : r.person) (i >= 60 && i < 85 ? person : other)++;
  EXPECT_GE(person, 22);
  EXPECT_EQ(other, 0);
}

TEST(SegmentationTest, LargestHorizontalComponent) {
  const std::vector<double> xs = {10, 15, 100, 22, 105, 200, 110, 118};
  const std::vector<int> c = LargestHorizontalComponent(xs, 10.0);
  EXPECT_EQ(c, (std::vector<int>{2, 4, 6, 7}));
  EXPECT_TRUE(LargestHorizontalComponent({}, 5.0).empty());
}

TEST(SegmentationTest, HorizontalComponentsLargestFirst) {
  // Three groups: {10, 15, 22} (3), {100, 105, 110, 118} (4), {200} (1).
  const std::vector<double> xs = {10, 15, 100, 22, 105, 200, 110, 118};
  const std::vector<std::vector<int>> c = HorizontalComponents(xs, 10.0);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0], (std::vector<int>{2, 4, 6, 7}));
  EXPECT_EQ(c[1], (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(c[2], (std::vector<int>{5}));
  // Equal sizes: the leftmost first.
  const std::vector<std::vector<int>> e = HorizontalComponents(std::vector<double>{50, 0, 52, 2}, 5.0);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], (std::vector<int>{1, 3}));
  EXPECT_TRUE(HorizontalComponents({}, 5.0).empty());
}

}  // namespace
}  // namespace otsv::person
