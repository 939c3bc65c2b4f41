#include "otsv/person/control.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace otsv::person {

bool ControlOptions::Check(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (!(k1 >= 0) || !(k2 >= 0)) return fail("K1 and K2 must be >= 0");
  if (!(drive_unit_mps > 0) || !(turn_unit_deg_s > 0)) return fail("drive and turn units must be > 0");
  if (!(stop_disparity_px > 0)) return fail("stop_disparity_px must be > 0");
  if (!(max_speed_mps > 0) || !(max_turn_deg_s > 0)) return fail("robot limits must be > 0");
  return true;
}

Command PersonCommand(double p_px, double d_px, bool lost, const ControlOptions& o) {
  Command c;
  if (lost || !std::isfinite(p_px) || !std::isfinite(d_px) || d_px <= 0) return c;
  // Eq. (4.5), sigma_d after the text (inverse disparity) with our stop disparity.
  const double sigma_d = o.drive_unit_mps * o.k1 * (1.0 / d_px - 1.0 / o.stop_disparity_px);
  const double sigma_t_deg = o.turn_unit_deg_s * o.k2 * p_px * d_px;
  c.v_mps = std::clamp(sigma_d, 0.0, o.max_speed_mps);
  // A person right of centre (p > 0) needs a clockwise (negative) turn.
  c.omega_radps = -std::clamp(sigma_t_deg, -o.max_turn_deg_s, o.max_turn_deg_s) * std::numbers::pi / 180.0;
  return c;
}

}  // namespace otsv::person
