#include "otsv/sim/world.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "otsv/base/error.h"
#include "otsv/image/image_io.h"
#include "otsv/sim/renderer.h"

namespace otsv::sim {
namespace {

using Json = nlohmann::json;

// Parsing context: the source and the JSON path of the value at hand, for error messages.
class Parser {
 public:
  explicit Parser(std::filesystem::path source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& path, const std::string& why) const {
    throw InputError(source_, path + ": " + why);
  }

  void CheckKeys(const Json& obj, const std::string& path,
                 const std::set<std::string>& required,
                 const std::set<std::string>& optional) const {
    if (!obj.is_object()) Fail(path, "an object expected");
    for (const auto& [key, value] : obj.items()) {
      if (!required.count(key) && !optional.count(key)) {
        Fail(Join(path, key), "unknown key");
      }
    }
    for (const std::string& key : required) {
      if (!obj.contains(key)) Fail(Join(path, key), "missing");
    }
  }

  double Number(const Json& v, const std::string& path) const {
    if (!v.is_number()) Fail(path, "a number expected");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(path, "not a finite number");
    return x;
  }

  double Positive(const Json& v, const std::string& path) const {
    const double x = Number(v, path);
    if (!(x > 0)) Fail(path, "must be > 0");
    return x;
  }

  Eigen::Vector3d Vec3(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3) Fail(path, "[x, y, z] expected");
    return {Number(v[0], path + "[0]"), Number(v[1], path + "[1]"), Number(v[2], path + "[2]")};
  }

  cv::Scalar Bgr(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 3) Fail(path, "[b, g, r] expected");
    cv::Scalar out;
    for (int k = 0; k < 3; ++k) {
      const double c = Number(v[static_cast<std::size_t>(k)], fmt::format("{}[{}]", path, k));
      if (c < 0 || c > 255) Fail(path, "colour values must be 0..255");
      out[k] = c;
    }
    return out;
  }

  static std::string Join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::filesystem::path source_;
};

// Refuses repeated or collinear corners and quads that are not planar.
void CheckQuad(const Parser& p, const std::array<Eigen::Vector3d, 4>& c, const std::string& path) {
  for (int k = 0; k < 4; ++k) {
    if ((c[static_cast<std::size_t>(k)] - c[static_cast<std::size_t>((k + 1) % 4)]).norm() < 1e-6) {
      p.Fail(path, "degenerate quad: repeated corners");
    }
  }
  const Eigen::Vector3d normal = (c[1] - c[0]).cross(c[3] - c[0]);
  const double scale = std::max((c[2] - c[0]).norm(), (c[3] - c[1]).norm());
  if (normal.norm() < 1e-9 * scale * scale) p.Fail(path, "degenerate quad: collinear corners");
  const double off_plane = std::abs(normal.normalized().dot(c[2] - c[0]));
  if (off_plane > 1e-3 * scale) p.Fail(path, "quad corners are not in one plane");
}

void ParseSurface(const Parser& p, const Json& j, const std::string& path, const World& world,
                  WorldQuad* q) {
  if (!j["texture"].is_string()) p.Fail(path + ".texture", "a texture name expected");
  q->texture = j["texture"].get<std::string>();
  if (!world.textures.count(q->texture)) {
    p.Fail(path + ".texture", "no texture named '" + q->texture + "' in \"textures\"");
  }
  if (j.contains("tile_m")) q->tile_m = p.Positive(j["tile_m"], path + ".tile_m");
  if (j.contains("shade")) {
    const double s = p.Number(j["shade"], path + ".shade");
    if (s < 0 || s > 2) p.Fail(path + ".shade", "must be 0..2");
    q->shade = static_cast<float>(s);
  }
}

}  // namespace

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

World ParseWorld(const std::string& json_text, const std::filesystem::path& source) {
  const Parser p(source);
  Json root;
  try {
    root = Json::parse(json_text);
  } catch (const Json::parse_error& e) {
    throw InputError(source, std::string("not valid JSON: ") + e.what());
  }
  p.CheckKeys(root, "", {"textures"}, {"background_bgr", "planes", "boxes"});

  World world;
  if (root.contains("background_bgr")) world.background_bgr = p.Bgr(root["background_bgr"], "background_bgr");

  if (!root["textures"].is_object()) p.Fail("textures", "an object of named textures expected");
  for (const auto& [name, spec] : root["textures"].items()) {
    const std::string path = "textures." + name;
    p.CheckKeys(spec, path, {"kind"}, {"size_px", "seed", "tint_bgr"});
    TextureSpec t;
    if (!spec["kind"].is_string()) p.Fail(path + ".kind", "a texture kind name expected");
    const auto kind = TextureKindFromString(spec["kind"].get<std::string>());
    if (!kind) p.Fail(path + ".kind", "unknown texture kind '" + spec["kind"].get<std::string>() + "'");
    t.kind = *kind;
    if (spec.contains("size_px")) {
      const double size = p.Number(spec["size_px"], path + ".size_px");
      const int s = static_cast<int>(size);
      if (s != size || s < 64 || s > 1024 || (s & (s - 1)) != 0) {
        p.Fail(path + ".size_px", "a power of two 64..1024 expected");
      }
      t.size_px = s;
    }
    if (spec.contains("seed")) {
      if (!spec["seed"].is_number_unsigned()) p.Fail(path + ".seed", "a non-negative integer expected");
      t.seed = spec["seed"].get<std::uint32_t>();
    }
    if (spec.contains("tint_bgr")) t.tint_bgr = p.Bgr(spec["tint_bgr"], path + ".tint_bgr");
    world.textures[name] = t;
  }

  if (root.contains("planes")) {
    if (!root["planes"].is_array()) p.Fail("planes", "an array expected");
    for (std::size_t i = 0; i < root["planes"].size(); ++i) {
      const std::string path = fmt::format("planes[{}]", i);
      const Json& j = root["planes"][i];
      p.CheckKeys(j, path, {"corners", "texture"}, {"tile_m", "shade"});
      if (!j["corners"].is_array() || j["corners"].size() != 4) p.Fail(path + ".corners", "4 corners expected");
      WorldQuad q;
      for (std::size_t k = 0; k < 4; ++k) {
        q.corners_m[k] = p.Vec3(j["corners"][k], fmt::format("{}.corners[{}]", path, k));
      }
      CheckQuad(p, q.corners_m, path + ".corners");
      ParseSurface(p, j, path, world, &q);
      world.quads.push_back(q);
    }
  }

  if (root.contains("boxes")) {
    if (!root["boxes"].is_array()) p.Fail("boxes", "an array expected");
    for (std::size_t i = 0; i < root["boxes"].size(); ++i) {
      const std::string path = fmt::format("boxes[{}]", i);
      const Json& j = root["boxes"][i];
      p.CheckKeys(j, path, {"center", "size", "texture"}, {"yaw_deg", "tile_m", "shade"});
      const Eigen::Vector3d center = p.Vec3(j["center"], path + ".center");
      const Eigen::Vector3d size = p.Vec3(j["size"], path + ".size");
      if (!(size.minCoeff() > 1e-6)) p.Fail(path + ".size", "degenerate box: sizes must be > 0");
      const double yaw_deg = j.contains("yaw_deg") ? p.Number(j["yaw_deg"], path + ".yaw_deg") : 0.0;
      WorldQuad surface;
      ParseSurface(p, j, path, world, &surface);
      AddBoxFaces(center, size, yaw_deg * std::numbers::pi / 180.0, surface, &world.quads);
    }
  }
  return world;
}

World ReadWorldFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open world file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseWorld(text.str(), path);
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
  for (const WorldQuad& q : world.quads) renderer->AddQuad(ToTexturedQuad(q, ids));
  renderer->set_background(world.background_bgr);
  return ids;
}

}  // namespace otsv::sim
