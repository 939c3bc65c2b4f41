#pragma once

// An omnidirectional catadioptric camera (the 360-degree "donut" image of Sec. 3.4.3),
// simulated as issue 3 asks: the renderer draws five square pinhole faces of a cube round
// the camera (front, right, back, left, down), and cv::remap resamples them into the donut
// through the projection model.
//
// Projection model: Mei's unified model (C. Mei and P. Rives, ICRA 2007), the logged-run
// format's "omni" (io::CameraModel::kOmni, cv::omnidir's convention), with no distortion
// (k1 = k2 = p1 = p2 = 0). A point X in the camera frame goes to the unit sphere,
// Xs = X / |X|, then through a pinhole displaced by xi along the mirror axis:
//   u = f Xs.x / (Xs.z + xi) + cx,   v = f Xs.y / (Xs.z + xi) + cy.
// The default xi = 1 is exact for a paraboloidal mirror seen by an orthographic camera.
//
// The camera frame is the mirror's: z along the mirror axis pointing DOWN, x to the robot's
// right, y BACKWARD (for a level mount facing forward; SimCamera turns the scenario's mount
// into this frame, see sim_camera.h). So, in the image:
//   - straight down is the image centre; the horizon is the circle of radius f / xi; rays
//     above the horizon lie outside it, up to elevation_max_deg at the outer rim; the hole
//     in the middle (below elevation_min_deg) is the robot and the camera itself;
//   - what is ahead of the robot is at the TOP of the donut (v < cy), its right at the
//     right, what is behind it at the BOTTOM (v > cy), as on a map with forward up.
// The dissertation discards "the bottom half of the omnidirectional donut image", the half
// that "views the scene behind the robot" (Sec. 3.4.3): here that is rows v > cy
// (FrontHalfMask() keeps the rest). Pixels outside the donut are black.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <array>
#include <optional>
#include <string>

#include "otsv/sim/pinhole_camera.h"

namespace otsv::sim {

class Renderer;

struct OmniCameraOptions {
  double xi = 1.0;                 // Mei's mirror parameter, in (sin(elevation_max), 1]
  double elevation_min_deg = -50;  // the donut's inner rim (below the horizon)
  double elevation_max_deg = 30;   // its outer rim (above); < 35.26, what the side faces cover
  // Side of each square face render, pixels; 0: chosen from the donut's resolution (the
  // faces sample the horizon at 1.25 times the donut's pixels per radian).
  int face_px = 0;

  bool Check(std::string* error) const;
};

class OmniCamera {
 public:
  static constexpr int kFaces = 5;  // front, right, back, left, down

  // A donut of the given image size: centred, the outer rim one pixel inside the shorter
  // side. Throws std::invalid_argument for a bad size or options.
  OmniCamera(int width_px, int height_px, const OmniCameraOptions& options = {});

  // The square pinhole camera of every face (90 degrees plus a margin of two pixels, so
  // bilinear sampling never reads across a face's edge).
  const PinholeCamera& face_camera() const { return face_; }
  // Where face k looks: face camera axes (x right, y down, z forward) in the omni frame.
  const Eigen::Matrix3d& camera_from_face(int k) const { return camera_from_face_[k]; }

  // Renders the five faces with `renderer` (of face_camera()'s size) from the omni
  // camera's pose and composes the donut, CV_8UC3.
  cv::Mat Render(Renderer* renderer, const Eigen::Isometry3d& world_from_camera) const;
  // Composes the donut from five face renders (CV_8UC3, face_camera()'s size).
  cv::Mat Compose(const std::array<cv::Mat, kFaces>& faces) const;

  // Pixel of a point in the omni frame; empty for the origin and for directions outside
  // the donut's elevation band.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_camera) const;
  // The unit ray of a pixel (Mei's model inverted); empty outside the donut.
  std::optional<Eigen::Vector3d> Unproject(const Eigen::Vector2d& pixel) const;

  // CV_8UC1, 255 on the donut's pixels that look ahead of the robot (v <= cy), 0 elsewhere.
  cv::Mat FrontHalfMask() const;

  int width_px() const { return width_; }
  int height_px() const { return height_; }
  double f_px() const { return f_; }
  double cx_px() const { return cx_; }
  double cy_px() const { return cy_; }
  double xi() const { return options_.xi; }
  // Radii of the donut's rims and of the horizon, pixels.
  double inner_radius_px() const;
  double outer_radius_px() const;
  double horizon_radius_px() const { return f_ / options_.xi; }

 private:
  double RadiusAtElevation(double elevation_rad) const;  // in units of f

  int width_, height_;
  OmniCameraOptions options_;
  double f_, cx_, cy_;
  PinholeCamera face_;
  std::array<Eigen::Matrix3d, kFaces> camera_from_face_;
  cv::Mat map_x_, map_y_;  // into the atlas of faces side by side, CV_32FC1
};

}  // namespace otsv::sim
