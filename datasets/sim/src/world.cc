#include "otsv/sim/world.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <numbers>

#include "otsv/base/error.h"
#include "otsv/image/image_io.h"
#include "otsv/sim/renderer.h"

namespace otsv::sim {

void AddBoxFaces(const Eigen::Vector3d& center, const Eigen::Vector3d& size, double yaw_rad,
                 const WorldQuad& surface, std::vector<WorldQuad>* quads) {
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto corner = [&](double sx, double sy, double sz) {
    return Eigen::Vector3d(center + rot * Eigen::Vector3d(sx * size.x(), sy * size.y(), sz * size.z()) * 0.5);
  };
  // Four sides (bottom edge first, so textures stand upright), the top and the bottom.
  const double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  for (int k = 0; k < 4; ++k) {
    WorldQuad q = surface;
    const auto* a = s[k];
    const auto* b = s[(k + 1) % 4];
    q.corners_m = {corner(a[0], a[1], -1), corner(b[0], b[1], -1), corner(b[0], b[1], 1),
                   corner(a[0], a[1], 1)};
    quads->push_back(q);
  }
  for (double z : {1.0, -1.0}) {
    WorldQuad q = surface;
    q.corners_m = {corner(-1, -1, z), corner(1, -1, z), corner(1, 1, z), corner(-1, 1, z)};
    quads->push_back(q);
  }
}

void AddCrossedBillboards(const Eigen::Vector2d& at_m, double base_z_m, double size_m, double yaw_rad,
                          const WorldQuad& surface, std::vector<WorldQuad>* quads) {
  for (double a : {yaw_rad, yaw_rad + 0.5 * std::numbers::pi}) {
    const Eigen::Vector2d half = 0.5 * size_m * Eigen::Vector2d(std::cos(a), std::sin(a));
    const Eigen::Vector2d p0 = at_m - half, p1 = at_m + half;
    WorldQuad q = surface;
    q.tile_m = size_m;
    q.corners_m = {Eigen::Vector3d(p0.x(), p0.y(), base_z_m + size_m),
                   Eigen::Vector3d(p1.x(), p1.y(), base_z_m + size_m), Eigen::Vector3d(p1.x(), p1.y(), base_z_m),
                   Eigen::Vector3d(p0.x(), p0.y(), base_z_m)};
    quads->push_back(q);
  }
}

void AddParkedCar(const Eigen::Vector2d& at_m, double base_z_m, double yaw_rad, const std::string& paint,
                  const std::string& glass, const std::string& tyre, std::vector<WorldQuad>* quads) {
  const Eigen::Vector2d fwd(std::cos(yaw_rad), std::sin(yaw_rad));
  WorldQuad body;
  body.texture = paint;
  body.tile_m = 2.0;
  AddBoxFaces({at_m.x(), at_m.y(), base_z_m + 0.65}, {4.5, 1.8, 0.75}, yaw_rad, body, quads);
  WorldQuad cabin;
  cabin.texture = glass;
  cabin.tile_m = 1.5;
  const Eigen::Vector2d cabin_at = at_m - 0.25 * fwd;
  AddBoxFaces({cabin_at.x(), cabin_at.y(), base_z_m + 1.27}, {2.4, 1.6, 0.5}, yaw_rad, cabin, quads);
  WorldQuad wheels;
  wheels.texture = tyre;
  wheels.tile_m = 0.5;
  for (double along : {-1.45, 1.4}) {
    const Eigen::Vector2d axle = at_m + along * fwd;
    AddBoxFaces({axle.x(), axle.y(), base_z_m + 0.31}, {0.64, 1.86, 0.6}, yaw_rad, wheels, quads);
  }
}

cv::Mat WorldTexture(const World& world, const std::string& name, const TextureSpec& spec) {
  if (!world.photo_textures_dir.empty()) {
    for (const char* ext : {".png", ".jpg", ".jpeg"}) {
      const std::filesystem::path path = world.photo_textures_dir / (name + ext);
      if (!std::filesystem::is_regular_file(path)) continue;
      cv::Mat photo = image::ReadImage(path, image::ColorMode::kBgr);
      cv::resize(photo, photo, cv::Size(spec.size_px, spec.size_px), 0, 0, cv::INTER_AREA);
      if (spec.tint_bgr[0] >= 0 && spec.tint_bgr[1] >= 0 && spec.tint_bgr[2] >= 0) {
        // Keep the photo's pattern, with the spec's mean colour (as MakeTexture's tint).
        cv::Mat f;
        photo.convertTo(f, CV_32FC3);
        const cv::Scalar mean = cv::mean(f);
        std::vector<cv::Mat> ch;
        cv::split(f, ch);
        for (int c = 0; c < 3; ++c) ch[c] *= spec.tint_bgr[c] / std::max(1.0, mean[c]);
        cv::merge(ch, f);
        f.convertTo(photo, CV_8UC3);
      }
      return photo;
    }
  }
  return MakeTexture(spec.kind, spec.size_px, spec.seed, spec.tint_bgr);
}

bool IsFloorQuad(const WorldQuad& quad) {
  for (const Eigen::Vector3d& c : quad.corners_m) {
    if (std::abs(c.z()) > 1e-9) return false;
  }
  return true;
}

TexturedQuad ToTexturedQuad(const WorldQuad& q, const TextureIds& ids) {
  const auto it = ids.find(q.texture);
  if (it == ids.end()) throw InputError("world: quad with unknown texture '" + q.texture + "'");
  TexturedQuad t;
  t.corners = q.corners_m;
  t.texture = it->second;
  t.u_repeat = (q.corners_m[1] - q.corners_m[0]).norm() / q.tile_m;
  t.v_repeat = (q.corners_m[3] - q.corners_m[0]).norm() / q.tile_m;
  t.shade = q.shade;
  return t;
}

TextureIds AddWorldToRenderer(const World& world, Renderer* renderer) {
  TextureIds ids;
  for (const auto& [name, spec] : world.textures) {
    ids[name] = renderer->AddTexture(WorldTexture(world, name, spec));
  }
  for (const WorldQuad& q : world.quads) {
    TexturedQuad t = ToTexturedQuad(q, ids);
    t.reflective = world.floor_reflectivity > 0.0f && IsFloorQuad(q);
    renderer->AddQuad(t);
  }
  renderer->set_background(world.background_bgr);
  renderer->set_floor_reflectivity(world.floor_reflectivity);
  return ids;
}

}  // namespace otsv::sim
