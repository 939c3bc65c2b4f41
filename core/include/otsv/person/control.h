#pragma once

// The proportional controller of Sec. 4.4, Eq. (4.5): the driving speed follows the
// inverse of the person's disparity d and the turning speed the product of the person's
// horizontal image position p (relative to the centre) and d,
//     sigma_d = K1 / d,   sigma_t = K2 p d,      K1 = 80, K2 = 0.01.
// The printed equation reads sigma_d = K1 d, but the text says "proportional to the
// inverse of the disparity", which is what a follower needs (farther: faster); we follow
// the text. The dissertation gives no units; ours: sigma_t in degrees per second for p and
// d in pixels (K2 = 0.01 turns at about 1/s towards the person at 1.5 m in our rig), and
// sigma_d in units of drive_unit_mps. Ours too: a stop disparity, sigma_d =
// K1 (1/d - 1/d_stop), so the robot does not drive into a person who stops (the
// dissertation's robot instead waits in detection mode, Fig. 4.5). Both are clamped to the
// robot's limits (P3-AT: 0.75 m/s, 30 deg/s, Sec. 4.5), the speed at zero from below, and
// the command is zero when the person is lost.

#include <string>

namespace otsv::person {

struct ControlOptions {
  double k1 = 80.0;   // Eq. (4.5)
  double k2 = 0.01;   // Eq. (4.5)
  double drive_unit_mps = 0.15;     // ours: the unit of K1 / d
  double turn_unit_deg_s = 3.0;     // ours: the unit of K2 p d
  double stop_disparity_px = 18.0;  // ours: no forward speed at or above this disparity
  double max_speed_mps = 0.75;      // Sec. 4.5
  double max_turn_deg_s = 30.0;     // Sec. 4.5

  bool Check(std::string* error) const;
};

struct Command {
  double v_mps = 0.0;
  double omega_radps = 0.0;  // counter-clockwise (to the left) positive
};

// p_px: the person's x minus the image centre's (right positive); d_px the person's
// disparity; lost: no person, so a zero command.
Command PersonCommand(double p_px, double d_px, bool lost, const ControlOptions& options);

}  // namespace otsv::person
