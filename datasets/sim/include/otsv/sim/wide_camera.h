#pragma once

// A wide-angle camera with strong radial distortion (the dissertation's 110-degree webcam,
// Sec. 3.4.3), simulated as the issue asks: the renderer draws a wider pinhole image, and
// cv::remap resamples it through the distortion model. The model is the equidistant
// fisheye r = f * theta (theta: angle between the ray and the optical axis, r: distance
// from the principal point in pixels), whose straight lines bend strongly near the border.

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <optional>

#include "otsv/sim/pinhole_camera.h"

namespace otsv::sim {

class WideCamera {
 public:
  // A camera of the given size whose horizontal field of view is hfov_deg (< 180).
  WideCamera(int width_px, int height_px, double hfov_deg);

  // The pinhole camera to render with, wide enough to cover every ray of this camera and
  // with the same resolution at the image centre.
  const PinholeCamera& render_camera() const { return render_; }

  // Resamples a render of render_camera() (CV_8UC3 or CV_8UC1) into this camera's image.
  cv::Mat Distort(const cv::Mat& pinhole_render) const;

  // Pixel of a point in camera coordinates (x right, y down, z forward); empty behind the
  // camera or outside the model's 180-degree limit.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_camera) const;

  int width_px() const { return width_; }
  int height_px() const { return height_; }
  double f_px() const { return f_; }
  double cx_px() const { return cx_; }
  double cy_px() const { return cy_; }

 private:
  int width_, height_;
  double f_, cx_, cy_;
  PinholeCamera render_;
  cv::Mat map_x_, map_y_;  // CV_32FC1: for each output pixel, where to sample the render
};

}  // namespace otsv::sim
