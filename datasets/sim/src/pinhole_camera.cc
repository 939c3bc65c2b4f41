#include "otsv/sim/pinhole_camera.h"

#include <cmath>
#include <numbers>

namespace otsv::sim {

PinholeCamera PinholeCamera::FromHorizontalFov(int width_px, int height_px, double hfov_deg) {
  PinholeCamera c;
  c.width_px = width_px;
  c.height_px = height_px;
  const double half = 0.5 * hfov_deg * std::numbers::pi / 180.0;
  c.fx_px = c.fy_px = 0.5 * width_px / std::tan(half);
  // Pixel centres at integers: the image centre is at (w - 1) / 2.
  c.cx_px = 0.5 * (width_px - 1);
  c.cy_px = 0.5 * (height_px - 1);
  return c;
}

std::optional<Eigen::Vector2d> PinholeCamera::Project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(fx_px * p.x() / p.z() + cx_px, fy_px * p.y() / p.z() + cy_px);
}

bool PinholeCamera::Check(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (width_px < 1 || height_px < 1 || width_px > 8192 || height_px > 8192) {
    return fail("camera size must be 1..8192 pixels");
  }
  if (!(fx_px > 0) || !(fy_px > 0)) return fail("camera focal lengths must be > 0");
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px)) return fail("principal point not finite");
  return true;
}

}  // namespace otsv::sim
