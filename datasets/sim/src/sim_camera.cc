#include "otsv/sim/sim_camera.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace otsv::sim {

std::vector<std::string> SimCameraModels() { return {"pinhole", "wide", "omni"}; }

namespace {

// The mount of the omni camera's mirror frame for a forward camera's mount: the same
// position, the rotation followed by the turn that takes the forward camera's axes (x
// right, y down, z forward) to the mirror's (x right, y backward, z down). In the robot
// frame that turn is Ry(90 degrees), so R' = Rz(yaw) Ry(pitch) Rx(roll) Ry(90 deg),
// decomposed again into yaw, pitch, roll (R' = Rz Ry Rx).
io::CameraMount MirrorMount(const io::CameraMount& mount) {
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(mount.yaw_rad, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(mount.pitch_rad, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(mount.roll_rad, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  io::CameraMount m = mount;
  m.pitch_rad = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  if (std::abs(std::cos(m.pitch_rad)) > 1e-9) {
    m.yaw_rad = std::atan2(r(1, 0), r(0, 0));
    m.roll_rad = std::atan2(r(2, 1), r(2, 2));
  } else {  // pitch +-90 degrees: only yaw -+ roll is defined; roll 0
    m.yaw_rad = std::atan2(-r(0, 1), r(1, 1));
    m.roll_rad = 0.0;
  }
  return m;
}

}  // namespace

bool SimCameraSpec::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  bool known = false;
  for (const std::string& m : SimCameraModels()) known = known || m == model;
  if (!known) return fail("camera model '" + model + "' unknown (pinhole, wide or omni)");
  if (width_px < 16 || height_px < 16 || width_px > 4096 || height_px > 4096) {
    return fail("camera width and height must be 16..4096 px");
  }
  if (!(hfov_deg > 1 && hfov_deg < 170)) return fail("camera field of view must be 1..170 deg");
  return true;
}

SimCamera::SimCamera(const SimCameraSpec& spec, const World& world) : spec_(spec) {
  std::string error;
  if (!spec.Check(&error)) throw std::invalid_argument(error);
  pinhole_ = PinholeCamera::FromHorizontalFov(spec.width_px, spec.height_px, spec.hfov_deg);
  if (spec.model == "wide") wide_ = std::make_unique<WideCamera>(spec.width_px, spec.height_px, 110.0);
  if (spec.model == "omni") omni_ = std::make_unique<OmniCamera>(spec.width_px, spec.height_px);
  const PinholeCamera& render = wide_ ? wide_->render_camera() : omni_ ? omni_->face_camera() : pinhole_;
  renderer_ = std::make_unique<Renderer>(render.width_px, render.height_px);
  texture_ids_ = AddWorldToRenderer(world, renderer_.get());
}

cv::Mat SimCamera::Capture(const Eigen::Isometry3d& world_from_camera,
                           const std::vector<WorldQuad>& dynamic_quads) {
  std::vector<TexturedQuad> quads;
  quads.reserve(dynamic_quads.size());
  for (const WorldQuad& q : dynamic_quads) quads.push_back(ToTexturedQuad(q, texture_ids_));
  renderer_->SetDynamicQuads(std::move(quads));
  if (wide_) return wide_->Distort(renderer_->Render(world_from_camera, wide_->render_camera()));
  if (omni_) return omni_->Render(renderer_.get(), world_from_camera);
  return renderer_->Render(world_from_camera, pinhole_);
}

std::optional<Eigen::Vector2d> SimCamera::Project(const Eigen::Vector3d& p) const {
  if (wide_) return wide_->Project(p);
  if (omni_) return omni_->Project(p);
  return pinhole_.Project(p);
}

io::CameraInfo SimCamera::Info(const std::string& name, const io::CameraMount& mount) const {
  io::CameraInfo c;
  c.name = name;
  c.width_px = spec_.width_px;
  c.height_px = spec_.height_px;
  c.mount = mount;
  if (omni_) {
    c.model = io::CameraModel::kOmni;
    c.fx_px = c.fy_px = omni_->f_px();
    c.cx_px = omni_->cx_px();
    c.cy_px = omni_->cy_px();
    c.distortion = {omni_->xi(), 0.0, 0.0, 0.0, 0.0};  // xi, k1, k2, p1, p2
    c.mount = MirrorMount(mount);
  } else if (wide_) {
    c.model = io::CameraModel::kWide;
    c.fx_px = c.fy_px = wide_->f_px();
    c.cx_px = wide_->cx_px();
    c.cy_px = wide_->cy_px();
  } else {
    c.model = io::CameraModel::kPinhole;
    c.fx_px = pinhole_.fx_px;
    c.fy_px = pinhole_.fy_px;
    c.cx_px = pinhole_.cx_px;
    c.cy_px = pinhole_.cy_px;
  }
  return c;
}

}  // namespace otsv::sim
