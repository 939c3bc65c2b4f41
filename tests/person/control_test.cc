#include "otsv/person/control.h"

#include <gtest/gtest.h>

#include <numbers>

namespace otsv::person {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(ControlTest, Eq45ValuesWithTheDefaultGains) {
  const ControlOptions o;  // K1 = 80, K2 = 0.01, units 0.15 m/s and 3 deg/s, d_stop 18 px
  // d = 10 px, p = 20 px: sigma_d = 0.15 * 80 * (1/10 - 1/18) = 0.5333 m/s,
  // sigma_t = 3 * 0.01 * 20 * 10 = 6 deg/s, clockwise (the person is right of centre).
  const Command c = PersonCommand(20, 10, false, o);
  EXPECT_NEAR(c.v_mps, 0.15 * 80 * (1.0 / 10 - 1.0 / 18), 1e-12);
  EXPECT_NEAR(c.omega_radps, -6.0 * kDeg, 1e-12);
  // Left of centre: counter-clockwise, the same size.
  EXPECT_NEAR(PersonCommand(-20, 10, false, o).omega_radps, 6.0 * kDeg, 1e-12);
  // Farther (smaller d): faster (the text's "inverse of the disparity").
  EXPECT_GT(PersonCommand(0, 8, false, o).v_mps, PersonCommand(0, 12, false, o).v_mps);
}

TEST(ControlTest, ClampedToTheRobotsLimits) {
  const ControlOptions o;
  const Command far = PersonCommand(150, 3, false, o);  // 0.15 * 80 * (1/3 - 1/18) > 0.75
  EXPECT_DOUBLE_EQ(far.v_mps, 0.75);
  const Command turn = PersonCommand(150, 30, false, o);  // 3 * 0.01 * 150 * 30 > 30 deg/s
  EXPECT_NEAR(turn.omega_radps, -30 * kDeg, 1e-12);
  EXPECT_NEAR(PersonCommand(-150, 30, false, o).omega_radps, 30 * kDeg, 1e-12);
  // Nearer than the stop disparity: no forward speed, never backwards.
  EXPECT_DOUBLE_EQ(turn.v_mps, 0.0);
}

TEST(ControlTest, ZeroWhenLost) {
  const ControlOptions o;
  const Command c = PersonCommand(50, 10, true, o);
  EXPECT_EQ(c.v_mps, 0.0);
  EXPECT_EQ(c.omega_radps, 0.0);
  const Command bad = PersonCommand(50, 0, false, o);
  EXPECT_EQ(bad.v_mps, 0.0);
  EXPECT_EQ(bad.omega_radps, 0.0);
}

}  // namespace
}  // namespace otsv::person
