#include "otsv/sim/omni_camera.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "otsv/sim/renderer.h"

namespace otsv::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

Eigen::Matrix3d Axes(const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z) {
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return m;
}

}  // namespace

bool OmniCameraOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = "omni camera: " + what;
    return false;
  };
  if (!(std::isfinite(xi) && std::isfinite(elevation_min_deg) && std::isfinite(elevation_max_deg))) {
    return fail("values must be finite");
  }
  // The side faces reach atan(1 / sqrt(2)) = 35.26 degrees above the horizon at their
  // corners; nothing renders the sky above.
  if (!(elevation_max_deg > 0 && elevation_max_deg <= 35.0)) return fail("elevation_max_deg must be in (0, 35]");
  if (!(elevation_min_deg > -89.0 && elevation_min_deg < 0)) return fail("elevation_min_deg must be in (-89, 0)");
  // Mei's denominator Xs.z + xi must stay positive up to the outer rim (z points down).
  if (!(xi <= 1.0 && xi > std::sin(elevation_max_deg * kDegToRad) + 1e-3)) {
    return fail("xi must be in (sin(elevation_max), 1]");
  }
  if (face_px != 0 && (face_px < 16 || face_px > 2048)) return fail("face_px must be 0 or 16..2048");
  return true;
}

OmniCamera::OmniCamera(int width_px, int height_px, const OmniCameraOptions& options)
    : width_(width_px), height_(height_px), options_(options) {
  std::string error;
  if (width_px < 16 || height_px < 16) throw std::invalid_argument("OmniCamera: image size must be >= 16 px");
  if (!options.Check(&error)) throw std::invalid_argument(error);
  cx_ = 0.5 * (width_px - 1);
  cy_ = 0.5 * (height_px - 1);
  f_ = (0.5 * std::min(width_px, height_px) - 1.0) / RadiusAtElevation(options.elevation_max_deg * kDegToRad);

  // Faces: as many pixels per radian at their centre as 1.25 times the donut's along the
  // horizon (f / xi), which leaves the outer rim a little soft and the inner ring sharp.
  int n = options.face_px;
  if (n == 0) n = std::max(32, 2 * static_cast<int>(std::ceil(1.25 * f_ / options.xi + 2.0)));
  face_.width_px = face_.height_px = n;
  face_.cx_px = face_.cy_px = 0.5 * (n - 1);
  face_.fx_px = face_.fy_px = 0.5 * n - 2.0;  // 45 degrees two pixels inside the edge

  // Face axes in the omni frame (x right, y backward, z down).
  const Eigen::Vector3d right(1, 0, 0), back(0, 1, 0), down(0, 0, 1);
  camera_from_face_ = {Axes(right, down, -back),   // front
                       Axes(back, down, right),    // right
                       Axes(-right, down, back),   // back
                       Axes(-back, down, -right),  // left
                       Axes(right, back, down)};   // down: forward at the top of the face

  map_x_.create(height_px, width_px, CV_32FC1);
  map_y_.create(height_px, width_px, CV_32FC1);
  for (int v = 0; v < height_px; ++v) {
    for (int u = 0; u < width_px; ++u) {
      float mx = -1.0f, my = -1.0f;  // outside the donut: the constant black border
      if (const auto ray = Unproject(Eigen::Vector2d(u, v))) {
        int best = 0;
        double best_z = -2.0;
        for (int k = 0; k < kFaces; ++k) {
          const double z = camera_from_face_[k].col(2).dot(*ray);
          if (z > best_z) {
            best_z = z;
            best = k;
          }
        }
        const Eigen::Vector3d p = camera_from_face_[best].transpose() * *ray;
        mx = static_cast<float>(best * n + face_.fx_px * p.x() / p.z() + face_.cx_px);
        my = static_cast<float>(face_.fy_px * p.y() / p.z() + face_.cy_px);
      }
      map_x_.at<float>(v, u) = mx;
      map_y_.at<float>(v, u) = my;
    }
  }
}

double OmniCamera::RadiusAtElevation(double e) const {
  return std::cos(e) / (options_.xi - std::sin(e));
}

double OmniCamera::inner_radius_px() const {
  return f_ * RadiusAtElevation(options_.elevation_min_deg * kDegToRad);
}

double OmniCamera::outer_radius_px() const {
  return f_ * RadiusAtElevation(options_.elevation_max_deg * kDegToRad);
}

cv::Mat OmniCamera::Render(Renderer* renderer, const Eigen::Isometry3d& world_from_camera) const {
  std::array<cv::Mat, kFaces> faces;
  for (int k = 0; k < kFaces; ++k) {
    Eigen::Isometry3d world_from_face = world_from_camera;
    world_from_face.linear() = world_from_camera.linear() * camera_from_face_[k];
    faces[k] = renderer->Render(world_from_face, face_);
  }
  return Compose(faces);
}

cv::Mat OmniCamera::Compose(const std::array<cv::Mat, kFaces>& faces) const {
  for (const cv::Mat& f : faces) {
    CV_Assert(f.type() == CV_8UC3 && f.cols == face_.width_px && f.rows == face_.height_px);
  }
  cv::Mat atlas, out;
  cv::hconcat(std::vector<cv::Mat>(faces.begin(), faces.end()), atlas);
  cv::remap(atlas, out, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

std::optional<Eigen::Vector2d> OmniCamera::Project(const Eigen::Vector3d& p) const {
  const double norm = p.norm();
  if (!(norm > 1e-12)) return std::nullopt;
  const Eigen::Vector3d s = p / norm;
  const double elevation = std::asin(std::clamp(-s.z(), -1.0, 1.0));  // z points down
  if (elevation < options_.elevation_min_deg * kDegToRad ||
      elevation > options_.elevation_max_deg * kDegToRad) {
    return std::nullopt;
  }
  const double d = s.z() + options_.xi;
  return Eigen::Vector2d(f_ * s.x() / d + cx_, f_ * s.y() / d + cy_);
}

std::optional<Eigen::Vector3d> OmniCamera::Unproject(const Eigen::Vector2d& pixel) const {
  const double mx = (pixel.x() - cx_) / f_, my = (pixel.y() - cy_) / f_;
  const double r2 = mx * mx + my * my, xi = options_.xi;
  // The sphere point on the ray through (mx, my, 1) from (0, 0, -xi) (Mei's inverse).
  const double lambda = (xi + std::sqrt(1.0 + (1.0 - xi * xi) * r2)) / (1.0 + r2);
  const Eigen::Vector3d s(lambda * mx, lambda * my, lambda - xi);
  const double elevation = std::asin(std::clamp(-s.z(), -1.0, 1.0));
  if (elevation < options_.elevation_min_deg * kDegToRad ||
      elevation > options_.elevation_max_deg * kDegToRad) {
    return std::nullopt;
  }
  return s.normalized();
}

cv::Mat OmniCamera::FrontHalfMask() const {
  cv::Mat mask(height_, width_, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < height_ && v <= cy_; ++v) {
    for (int u = 0; u < width_; ++u) {
      if (Unproject(Eigen::Vector2d(u, v))) mask.at<unsigned char>(v, u) = 255;
    }
  }
  return mask;
}

}  // namespace otsv::sim
