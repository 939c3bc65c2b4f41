#pragma once

// One simulated camera: a projection model (pinhole with a field of view, the 110-degree
// wide-angle of Sec. 3.4.3 remapped from a wider pinhole render, or the omnidirectional
// donut of Sec. 3.4.3 remapped from five cube faces, otsv/sim/omni_camera.h) with its own
// offscreen renderer holding the world. The session (otsv/sim/session.h) moves it with the
// robot.
//
// "omni": the camera frame is the mirror's (z down along the mirror axis, x right, y
// backward), not the forward camera's, so that the logged intrinsics are cv::omnidir's.
// Info() therefore turns the mount it is given (a forward camera's) nose down by 90
// degrees in the mount's own frame, and the session renders and projects with that mount.

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "otsv/io/logged_run.h"
#include "otsv/sim/omni_camera.h"
#include "otsv/sim/pinhole_camera.h"
#include "otsv/sim/renderer.h"
#include "otsv/sim/wide_camera.h"
#include "otsv/sim/world.h"

namespace otsv::sim {

struct SimCameraSpec {
  // "pinhole", "wide" or "omni".
  std::string model = "pinhole";
  int width_px = 320;
  int height_px = 240;
  // Horizontal field of view of the pinhole model (the wide one is always 110 degrees, the
  // omni one 360).
  double hfov_deg = 60.0;

  bool Check(std::string* error) const;
};

// The camera models SimCamera builds, for option help and checks.
std::vector<std::string> SimCameraModels();

class SimCamera {
 public:
  // Creates the renderer and uploads the world's textures and static quads. Throws
  // std::invalid_argument for a spec that fails Check().
  SimCamera(const SimCameraSpec& spec, const World& world);

  // The image seen from world_from_camera (camera axes x right, y down, z forward) with the
  // given moving quads (textures by World::textures name), CV_8UC3 BGR.
  cv::Mat Capture(const Eigen::Isometry3d& world_from_camera,
                  const std::vector<WorldQuad>& dynamic_quads);

  // Pixel of a point in camera coordinates under this camera's model; empty when the
  // camera does not see that direction.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_camera) const;

  // The logged-run description (model and intrinsics) under a name and mount (for "omni",
  // the mount turned into the mirror's frame, see above).
  io::CameraInfo Info(const std::string& name, const io::CameraMount& mount) const;

  const SimCameraSpec& spec() const { return spec_; }

 private:
  SimCameraSpec spec_;
  PinholeCamera pinhole_;                // the output camera of "pinhole"
  std::unique_ptr<WideCamera> wide_;     // "wide"
  std::unique_ptr<OmniCamera> omni_;     // "omni"
  std::unique_ptr<Renderer> renderer_;   // of the render camera's size
  TextureIds texture_ids_;
};

}  // namespace otsv::sim
