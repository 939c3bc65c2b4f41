#include "otsv/sim/wide_camera.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace otsv::sim {
namespace {

// The unit ray of an output pixel under r = f theta.
Eigen::Vector3d Ray(double u, double v, double f, double cx, double cy) {
  const double dx = (u - cx) / f, dy = (v - cy) / f;
  const double theta = std::hypot(dx, dy);
  if (theta < 1e-12) return {0, 0, 1};
  const double s = std::sin(theta) / theta;
  return {dx * s, dy * s, std::cos(theta)};
}

}  // namespace

WideCamera::WideCamera(int width_px, int height_px, double hfov_deg)
    : width_(width_px), height_(height_px) {
  if (width_px < 2 || height_px < 2 || !(hfov_deg > 1 && hfov_deg < 179)) {
    throw std::invalid_argument("WideCamera: bad size or field of view");
  }
  cx_ = 0.5 * (width_px - 1);
  cy_ = 0.5 * (height_px - 1);
  const double half_rad = 0.5 * hfov_deg * std::numbers::pi / 180.0;
  f_ = 0.5 * width_px / half_rad;  // the left and right borders at +-hfov/2
  // The widest tangent any border pixel needs, horizontally and vertically.
  double max_tx = 0, max_ty = 0;
  auto cover = [&](int u, int v) {
    const Eigen::Vector3d r = Ray(u, v, f_, cx_, cy_);
    if (!(r.z() > 0.05)) throw std::invalid_argument("WideCamera: field of view too wide");
    max_tx = std::max(max_tx, std::abs(r.x() / r.z()));
    max_ty = std::max(max_ty, std::abs(r.y() / r.z()));
  };
  for (int u = -1; u <= width_px; ++u) {
    cover(u, -1);
    cover(u, height_px);
  }
  for (int v = -1; v <= height_px; ++v) {
    cover(-1, v);
    cover(width_px, v);
  }
  // Same focal length as this camera at the centre, so the centre keeps its detail.
  render_.fx_px = render_.fy_px = f_;
  render_.width_px = static_cast<int>(std::ceil(2.0 * f_ * max_tx)) + 4;
  render_.height_px = static_cast<int>(std::ceil(2.0 * f_ * max_ty)) + 4;
  render_.cx_px = 0.5 * (render_.width_px - 1);
  render_.cy_px = 0.5 * (render_.height_px - 1);

  map_x_.create(height_px, width_px, CV_32FC1);
  map_y_.create(height_px, width_px, CV_32FC1);
  for (int v = 0; v < height_px; ++v) {
    for (int u = 0; u < width_px; ++u) {
      const Eigen::Vector3d r = Ray(u, v, f_, cx_, cy_);
      map_x_.at<float>(v, u) = static_cast<float>(render_.fx_px * r.x() / r.z() + render_.cx_px);
      map_y_.at<float>(v, u) = static_cast<float>(render_.fy_px * r.y() / r.z() + render_.cy_px);
    }
  }
}

cv::Mat WideCamera::Distort(const cv::Mat& pinhole_render) const {
  CV_Assert(pinhole_render.cols == render_.width_px && pinhole_render.rows == render_.height_px);
  cv::Mat out;
  // Area-like sampling is not needed: the render has the output's resolution at the centre
  // and more towards the border, where bilinear sampling of a denser image suffices.
  cv::remap(pinhole_render, out, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

std::optional<Eigen::Vector2d> WideCamera::Project(const Eigen::Vector3d& p) const {
  const double rho = std::hypot(p.x(), p.y());
  const double theta = std::atan2(rho, p.z());
  if (!(theta < 0.5 * std::numbers::pi * 0.999)) return std::nullopt;
  if (rho < 1e-12) return Eigen::Vector2d(cx_, cy_);
  const double r = f_ * theta;
  return Eigen::Vector2d(cx_ + r * p.x() / rho, cy_ + r * p.y() / rho);
}

}  // namespace otsv::sim
