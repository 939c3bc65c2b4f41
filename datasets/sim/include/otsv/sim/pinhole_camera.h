#pragma once

// The simulator's pinhole camera, in OpenCV's convention: camera frame x right, y down,
// z forward; pixel (0, 0) is the centre of the top-left pixel, so a point at camera
// coordinates (x, y, z) projects to u = fx x / z + cx, v = fy y / z + cy.

#include <Eigen/Core>

#include <optional>
#include <string>

namespace otsv::sim {

struct PinholeCamera {
  int width_px = 320;
  int height_px = 240;
  double fx_px = 0, fy_px = 0;  // focal lengths
  double cx_px = 0, cy_px = 0;  // principal point

  // Square pixels, the principal point at the image centre, the given horizontal field of
  // view in degrees.
  static PinholeCamera FromHorizontalFov(int width_px, int height_px, double hfov_deg);

  // Pixel of a point in camera coordinates; empty when it is not in front of the camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_camera) const;

  bool Check(std::string* error) const;
};

}  // namespace otsv::sim
