#include "otsv/sim/sim_camera.h"

#include <stdexcept>

namespace otsv::sim {

std::vector<std::string> SimCameraModels() { return {"pinhole", "wide"}; }

bool SimCameraSpec::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  bool known = false;
  for (const std::string& m : SimCameraModels()) known = known || m == model;
  if (!known) return fail("camera model '" + model + "' unknown (pinhole or wide)");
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
  const PinholeCamera& render = wide_ ? wide_->render_camera() : pinhole_;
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
  return renderer_->Render(world_from_camera, pinhole_);
}

std::optional<Eigen::Vector2d> SimCamera::Project(const Eigen::Vector3d& p) const {
  if (wide_) return wide_->Project(p);
  return pinhole_.Project(p);
}

io::CameraInfo SimCamera::Info(const std::string& name, const io::CameraMount& mount) const {
  io::CameraInfo c;
  c.name = name;
  c.width_px = spec_.width_px;
  c.height_px = spec_.height_px;
  c.mount = mount;
  if (wide_) {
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
