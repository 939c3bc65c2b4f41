#include "otsv/sim/person.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "otsv/base/error.h"
#include "otsv/sim/sim_camera.h"

namespace otsv::sim {
namespace {

constexpr double kPi = std::numbers::pi;

double WrapAngle(double a) { return std::remainder(a, 2.0 * kPi); }
double LerpAngle(double a, double b, double s) { return a + s * WrapAngle(b - a); }
double Smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

// A fixed light from above, a little in front of the world's x axis: the faces of moving
// things get a Lambert shade from it, so that a turning body changes its shading the way a
// real one does.
double ShadeFor(const Eigen::Vector3d& normal) {
  static const Eigen::Vector3d kLight = Eigen::Vector3d(0.35, 0.25, 0.90).normalized();
  return 0.72 + 0.32 * std::max(0.0, normal.dot(kLight));
}

// The six faces of a box (half sizes h along the box frame's axes) placed by
// world_from_box. textures: +x (front), -x, +y, -y, +z, -z. The front face's first corner
// is its top left as seen from in front of it (texture row 0 at the top), so that a face
// texture stands upright.
void AddOrientedBox(const Eigen::Isometry3d& world_from_box, const Eigen::Vector3d& h,
                    const std::array<const std::string*, 6>& textures, double tile_m,
                    std::vector<WorldQuad>* quads) {
  auto corner = [&](double sx, double sy, double sz) {
    return world_from_box * Eigen::Vector3d(sx * h.x(), sy * h.y(), sz * h.z());
  };
  // Corners in box-frame signs, per face, first corner top left seen from outside.
  static constexpr int kFaces[6][4][3] = {
      {{1, -1, 1}, {1, 1, 1}, {1, 1, -1}, {1, -1, -1}},      // +x: seen from the front
      {{-1, 1, 1}, {-1, -1, 1}, {-1, -1, -1}, {-1, 1, -1}},  // -x
      {{1, 1, 1}, {-1, 1, 1}, {-1, 1, -1}, {1, 1, -1}},      // +y
      {{-1, -1, 1}, {1, -1, 1}, {1, -1, -1}, {-1, -1, -1}},  // -y
      {{-1, -1, 1}, {-1, 1, 1}, {1, 1, 1}, {1, -1, 1}},      // +z
      {{1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, {-1, -1, -1}},  // -z
  };
  static const Eigen::Vector3d kNormals[6] = {Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(),
                                              Eigen::Vector3d::UnitY(),  -Eigen::Vector3d::UnitY(),
                                              Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
  for (int f = 0; f < 6; ++f) {
    if (textures[static_cast<std::size_t>(f)] == nullptr) continue;
    WorldQuad q;
    for (int k = 0; k < 4; ++k) {
      q.corners_m[static_cast<std::size_t>(k)] = corner(kFaces[f][k][0], kFaces[f][k][1], kFaces[f][k][2]);
    }
    q.texture = *textures[static_cast<std::size_t>(f)];
    q.tile_m = tile_m;
    q.shade = static_cast<float>(ShadeFor(world_from_box.linear() * kNormals[f]));
    quads->push_back(q);
  }
}

void BoxCorners(const Eigen::Isometry3d& world_from_box, const Eigen::Vector3d& h,
                std::vector<Eigen::Vector3d>* out) {
  for (int k = 0; k < 8; ++k) {
    out->push_back(world_from_box * Eigen::Vector3d((k & 1 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(),
                                                    (k & 4 ? 1 : -1) * h.z()));
  }
}

bool Finite(double x) { return std::isfinite(x); }

cv::Rect2d ClipToImage(const cv::Rect2d& r, int w, int h) {
  const double x0 = std::clamp(r.x, 0.0, static_cast<double>(w));
  const double y0 = std::clamp(r.y, 0.0, static_cast<double>(h));
  const double x1 = std::clamp(r.x + r.width, 0.0, static_cast<double>(w));
  const double y1 = std::clamp(r.y + r.height, 0.0, static_cast<double>(h));
  if (x1 <= x0 || y1 <= y0) return {};
  return {x0, y0, x1 - x0, y1 - y0};
}

// The box of the projected points, in the corner convention of PersonView (a pixel centre
// u covers [u - 0.5, u + 0.5)); `in_front` counts the points the camera sees.
std::optional<cv::Rect2d> ProjectedBox(const std::vector<Eigen::Vector3d>& world_points,
                                       const SimCamera& camera, const Eigen::Isometry3d& world_from_camera,
                                       int* in_front) {
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  *in_front = 0;
  for (const Eigen::Vector3d& p : world_points) {
    const Eigen::Vector3d c = camera_from_world * p;
    if (c.z() < 0.05) continue;
    const std::optional<Eigen::Vector2d> uv = camera.Project(c);
    if (!uv) continue;
    ++*in_front;
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  if (*in_front == 0) return std::nullopt;
  return cv::Rect2d(u0 + 0.5, v0 + 0.5, u1 - u0, v1 - v0);
}

}  // namespace

std::string_view ToString(Shirt shirt) {
  switch (shirt) {
    case Shirt::kWhite: return "white";
    case Shirt::kYellow: return "yellow";
    case Shirt::kBlue: return "blue";
    case Shirt::kTextured: return "textured";
    case Shirt::kBackground: return "background";
  }
  return "unknown";
}

std::optional<Shirt> ShirtFromString(std::string_view name) {
  for (Shirt s : {Shirt::kWhite, Shirt::kYellow, Shirt::kBlue, Shirt::kTextured, Shirt::kBackground}) {
    if (ToString(s) == name) return s;
  }
  return std::nullopt;
}

bool PersonOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (path.size() < 2) return fail("a person's path needs at least 2 waypoints");
  for (std::size_t i = 0; i < path.size(); ++i) {
    const PathWaypoint& w = path[i];
    if (!Finite(w.x_m) || !Finite(w.y_m)) return fail("path[" + std::to_string(i) + "] is not finite");
    if (!(w.stop_s >= 0 && w.stop_s < 1e6)) {
      return fail("path[" + std::to_string(i) + "].stop_s must be >= 0");
    }
    if (i > 0 && std::hypot(w.x_m - path[i - 1].x_m, w.y_m - path[i - 1].y_m) < 0.01) {
      return fail("path[" + std::to_string(i) + "] repeats the waypoint before it");
    }
  }
  if (!(speed_mps >= 0.05 && speed_mps <= 3.0)) return fail("walking speed must be 0.05..3 m/s");
  if (!(start_s >= 0 && start_s < 1e6)) return fail("start time must be >= 0 s");
  if (!(height_m >= 1.0 && height_m <= 2.2)) return fail("person height must be 1.0..2.2 m");
  if (!(shoulder_width_m >= 0.25 && shoulder_width_m <= 0.6)) return fail("shoulder width must be 0.25..0.6 m");
  for (const std::string* t : {&textures.shirt, &textures.trousers, &textures.skin, &textures.face,
                               &textures.hair, &textures.shoes}) {
    if (t->empty()) return fail("person texture names must not be empty");
  }
  return true;
}

// One rigid part of the body: a box in the body frame (x forward, y left, z up, origin on
// the floor under the hips), turned about the body's y axis by `pitch_rad` round `pivot`.
struct Person::Part {
  Eigen::Vector3d pivot;      // body frame
  Eigen::Vector3d centre;     // relative to the pivot, before the turn
  Eigen::Vector3d half;
  double pitch_rad = 0;       // positive: the part's lower end swings forward
  std::array<const std::string*, 6> textures;
  double tile_m = 0.3;
};

Person::Person(PersonOptions options) : options_(std::move(options)) {
  std::string error;
  if (!options_.Check(&error)) throw InputError("person: " + error);
  // Step length grows with speed (about 0.5 m at 0.5 m/s, 0.62 m at 0.8 m/s), so the
  // cadence does too (1.0 and 1.3 steps/s): gait tables give roughly this for adults.
  step_m_ = std::clamp(0.30 + 0.40 * options_.speed_mps, 0.35, 0.85) * options_.height_m / 1.75;
  std::vector<Eigen::Vector2d> p;
  for (const PathWaypoint& w : options_.path) p.emplace_back(w.x_m, w.y_m);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walks;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) walks.emplace_back(p[i], p[i + 1]);
  const bool closing = options_.loop && (p.back() - p.front()).norm() >= 0.01;
  if (closing) walks.emplace_back(p.back(), p.front());
  auto heading_of = [](const std::pair<Eigen::Vector2d, Eigen::Vector2d>& w) {
    const Eigen::Vector2d d = w.second - w.first;
    return std::atan2(d.y(), d.x());
  };
  double t = 0, s = 0;
  auto add_stop = [&](const PathWaypoint& w, double h_in) {
    if (w.stop_s <= 0) return;
    Leg leg{t, t + w.stop_s, {w.x_m, w.y_m}, {w.x_m, w.y_m}, w.turn_round ? h_in + kPi : h_in, s, true};
    legs_.push_back(leg);
    t += w.stop_s;
  };
  // The first waypoint's stop, facing (or, turned round, facing away from) the first leg.
  add_stop(options_.path.front(), heading_of(walks.front()));
  for (std::size_t i = 0; i < walks.size(); ++i) {
    const double len = (walks[i].second - walks[i].first).norm();
    const double dur = len / options_.speed_mps;
    legs_.push_back(Leg{t, t + dur, walks[i].first, walks[i].second, heading_of(walks[i]), s, false});
    t += dur;
    s += len;
    // Arrived at waypoint i + 1; the closing leg arrives at the first waypoint, whose stop
    // opens the next pass.
    if (i + 1 < p.size()) add_stop(options_.path[i + 1], heading_of(walks[i]));
  }
  pass_s_ = t;
  path_m_ = s;
}

PersonState Person::StateAt(double t_s) const {
  PersonState st;
  double t = t_s - options_.start_s;
  double laps_m = 0;
  const bool before = t < 0;
  if (before) t = 0;
  bool later_lap = false;
  if (options_.loop && pass_s_ > 0 && t >= pass_s_) {
    const double lap = std::floor(t / pass_s_);
    t -= lap * pass_s_;
    laps_m = lap * path_m_;
    later_lap = true;
  }
  if (!options_.loop && t >= pass_s_) t = pass_s_;
  // The leg at t (the last one at the end of a pass).
  std::size_t i = 0;
  while (i + 1 < legs_.size() && t >= legs_[i].t1_s) ++i;
  const Leg& leg = legs_[i];
  const std::size_t n = legs_.size();
  // The first pass starts in the first stop's own heading; later passes arrive there by the
  // loop's closing leg.
  const bool has_prev = i > 0 || (options_.loop && later_lap);
  const bool has_next = i + 1 < n || options_.loop;
  const Leg& prev = legs_[i > 0 ? i - 1 : n - 1];
  const Leg& next = legs_[i + 1 < n ? i + 1 : 0];
  const double dur = std::max(1e-9, leg.t1_s - leg.t0_s);
  const double a = std::clamp((t - leg.t0_s) / dur, 0.0, 1.0);
  const Eigen::Vector2d pos = leg.from + a * (leg.to - leg.from);
  st.x_m = pos.x();
  st.y_m = pos.y();
  const double dist = laps_m + leg.s0_m + (leg.stop ? 0.0 : a * (leg.to - leg.from).norm());
  // Turning takes time: up to 0.8 s for a turn round, within the stop; at a corner without
  // a stop the heading blends over 0.3 s either side of the corner.
  constexpr double kTurnS = 0.8, kCornerS = 0.3;
  if (leg.stop) {
    const double h_in = has_prev && !prev.stop ? prev.heading_rad : leg.heading_rad;
    const double h_out = has_next && !next.stop ? next.heading_rad : h_in;
    const double turn = std::min(kTurnS, 0.5 * dur);
    const double tin = t - leg.t0_s, tout = leg.t1_s - t;
    const bool at_start_of_path = i == 0 && !options_.loop;
    // A stop at the very start (the person waiting to be followed) begins already turned.
    double h = (at_start_of_path || before) ? leg.heading_rad : LerpAngle(h_in, leg.heading_rad, Smooth(tin / turn));
    if (!before && has_next && !next.stop) h = LerpAngle(h_out, h, Smooth(tout / turn));
    st.heading_rad = h;
  } else {
    const double tin = t - leg.t0_s, tout = leg.t1_s - t;
    const double blend = std::min(kCornerS, 0.5 * dur);
    double h = leg.heading_rad;
    if (!before && has_prev && !prev.stop && tin < blend) {
      h = LerpAngle(LerpAngle(prev.heading_rad, leg.heading_rad, 0.5), leg.heading_rad, tin / blend);
    }
    if (has_next && !next.stop && tout < blend) {
      h = LerpAngle(LerpAngle(leg.heading_rad, next.heading_rad, 0.5), h, tout / blend);
    }
    st.heading_rad = h;
  }
  st.heading_rad = WrapAngle(st.heading_rad);
  st.walking = !before && !leg.stop && a < 1.0;
  st.speed_mps = st.walking ? options_.speed_mps : 0.0;
  // Legs swing with the distance walked: a half cycle per step. The swing fades in over
  // 0.4 s when setting off and out when coming to a stand.
  double envelope = 0;
  if (st.walking) {
    constexpr double kFadeS = 0.4;
    envelope = 1.0;
    if (!has_prev || prev.stop) envelope = std::min(envelope, Smooth((t - leg.t0_s) / kFadeS));
    if (!has_next || next.stop) envelope = std::min(envelope, Smooth((leg.t1_s - t) / kFadeS));
  }
  const double leg_m = 0.88 * options_.height_m / 1.75;
  const double amplitude = std::asin(std::min(0.9, step_m_ / (2.0 * leg_m)));
  st.leg_swing_rad = envelope * amplitude * std::sin(kPi * dist / step_m_);
  return st;
}

void Person::Pose(double t_s, std::vector<Part>* parts) const {
  const PersonState st = StateAt(t_s);
  const double k = options_.height_m / 1.75;
  const PersonTextures& tx = options_.textures;
  const std::string* shirt = &tx.shirt;
  const std::string* trousers = &tx.trousers;
  const std::string* skin = &tx.skin;
  const std::string* hair = &tx.hair;
  const std::string* shoes = &tx.shoes;
  const double leg_m = 0.88 * k;
  const double swing = st.leg_swing_rad;
  const double arm_swing = -0.6 * swing;  // arms swing against the legs of their side
  const double sw = options_.shoulder_width_m;
  auto all = [](const std::string* t) { return std::array<const std::string*, 6>{t, t, t, t, t, t}; };
  parts->clear();
  // Legs and shoes (left: +y), from the hip joint.
  for (int side : {1, -1}) {
    const double pitch = side * swing;
    const Eigen::Vector3d hip(0, side * 0.09 * k, leg_m);
    const double shin = leg_m - 0.07 * k;
    parts->push_back({hip, {0, 0, -0.5 * shin}, {0.075 * k, 0.068 * k, 0.5 * shin}, pitch, all(trousers), 0.3});
    parts->push_back({hip, {0.05 * k, 0, -leg_m + 0.035 * k}, {0.13 * k, 0.052 * k, 0.035 * k}, pitch,
                      all(shoes), 0.3});
  }
  // Pelvis (trousers), torso (shirt), neck.
  const double pelvis_top = leg_m + 0.06 * k;
  parts->push_back({{0, 0, 0}, {0, 0, 0.5 * (leg_m - 0.08 * k + pelvis_top)},
                    {0.105 * k, 0.17 * k, 0.5 * (pelvis_top - (leg_m - 0.08 * k))}, 0, all(trousers), 0.3});
  const double torso_top = 1.46 * k;
  parts->push_back({{0, 0, 0}, {0, 0, 0.5 * (pelvis_top + torso_top)},
                    {0.11 * k, 0.5 * sw, 0.5 * (torso_top - pelvis_top)}, 0, all(shirt), 0.3});
  parts->push_back({{0, 0, 0}, {0, 0, 1.495 * k}, {0.055 * k, 0.055 * k, 0.04 * k}, 0, all(skin), 0.3});
  // Arms (sleeves) with hands, from the shoulders.
  for (int side : {1, -1}) {
    const Eigen::Vector3d shoulder(0, side * (0.5 * sw + 0.05 * k), 1.42 * k);
    const double arm = 0.58 * k;
    parts->push_back({shoulder, {0, 0, -0.5 * arm + 0.03 * k}, {0.05 * k, 0.045 * k, 0.5 * arm}, side * arm_swing,
                      all(shirt), 0.3});
    parts->push_back({shoulder, {0, 0, -arm - 0.02 * k}, {0.045 * k, 0.04 * k, 0.055 * k}, side * arm_swing,
                      all(skin), 0.3});
  }
  // Head: skin (the face is a quad of its own in front of it), hair on top and behind.
  const double head_half_w = 0.085 * k, head_half_d = 0.105 * k;
  const double head_bottom = 1.52 * k, head_top = 1.75 * k;
  parts->push_back({{0, 0, 0}, {0, 0, 0.5 * (head_bottom + head_top)},
                    {head_half_d, head_half_w, 0.5 * (head_top - head_bottom)}, 0,
                    {skin, hair, skin, skin, hair, skin}, 0.3});
  const double face_top = head_bottom + 0.005 * k + 2 * head_half_w;
  parts->push_back({{0, 0, 0}, {-0.004 * k, 0, 0.5 * (face_top + head_top + 0.01 * k)},
                    {head_half_d + 0.012 * k, head_half_w + 0.01 * k, 0.5 * (head_top + 0.01 * k - face_top)}, 0,
                    all(hair), 0.3});
  parts->push_back({{0, 0, 0}, {-0.5 * head_half_d - 0.006 * k, 0, 0.5 * (1.56 * k + head_top)},
                    {0.5 * head_half_d + 0.006 * k, head_half_w + 0.008 * k, 0.5 * (head_top - 1.56 * k)}, 0,
                    {hair, hair, hair, hair, nullptr, hair}, 0.3});
}

namespace {
// The body frame in the world at a state, the hips dropped as the legs spread.
Eigen::Isometry3d WorldFromBody(const PersonState& st, double leg_m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(st.x_m, st.y_m, leg_m * (std::cos(st.leg_swing_rad) - 1.0));
  t.linear() = Eigen::AngleAxisd(st.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Eigen::Isometry3d WorldFromPart(const Eigen::Isometry3d& world_from_body, const Eigen::Vector3d& pivot,
                                const Eigen::Vector3d& centre, double pitch_rad) {
  // Lower end forward for positive pitch: a rotation of -pitch about the body's y axis.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(-pitch_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.translation() = pivot + t.linear() * centre;
  return world_from_body * t;
}
}  // namespace

void Person::QuadsAt(double t_s, std::vector<WorldQuad>* quads) const {
  const PersonState st = StateAt(t_s);
  const double k = options_.height_m / 1.75;
  const Eigen::Isometry3d body = WorldFromBody(st, 0.88 * k);
  std::vector<Part> parts;
  Pose(t_s, &parts);
  for (const Part& p : parts) {
    AddOrientedBox(WorldFromPart(body, p.pivot, p.centre, p.pitch_rad), p.half, p.textures, p.tile_m, quads);
  }
  // The face: one square, mapped once (u, v 0..1), 3 mm in front of the head.
  const std::array<Eigen::Vector3d, 4> c = FaceCornersAt(t_s);
  WorldQuad face;
  face.corners_m = c;
  face.texture = options_.textures.face;
  face.tile_m = (c[1] - c[0]).norm();
  face.shade = static_cast<float>(std::min(1.0, ShadeFor(body.linear() * Eigen::Vector3d::UnitX()) + 0.08));
  quads->push_back(face);
}

std::array<Eigen::Vector3d, 4> Person::FaceCornersAt(double t_s) const {
  const PersonState st = StateAt(t_s);
  const double k = options_.height_m / 1.75;
  const Eigen::Isometry3d body = WorldFromBody(st, 0.88 * k);
  const double x = 0.105 * k + 0.003, w = 0.085 * k;
  const double bottom = 1.525 * k, top = bottom + 2 * w;
  return {body * Eigen::Vector3d(x, -w, top), body * Eigen::Vector3d(x, w, top),
          body * Eigen::Vector3d(x, w, bottom), body * Eigen::Vector3d(x, -w, bottom)};
}

Eigen::Vector3d Person::TorsoCentreAt(double t_s) const {
  const PersonState st = StateAt(t_s);
  const double k = options_.height_m / 1.75;
  const Eigen::Isometry3d body = WorldFromBody(st, 0.88 * k);
  return body * Eigen::Vector3d(0, 0, 0.5 * (0.94 + 1.46) * k);
}

std::vector<Eigen::Vector3d> Person::CornersAt(double t_s) const {
  const PersonState st = StateAt(t_s);
  const double k = options_.height_m / 1.75;
  const Eigen::Isometry3d body = WorldFromBody(st, 0.88 * k);
  std::vector<Part> parts;
  Pose(t_s, &parts);
  std::vector<Eigen::Vector3d> corners;
  corners.reserve(parts.size() * 8);
  for (const Part& p : parts) BoxCorners(WorldFromPart(body, p.pivot, p.centre, p.pitch_rad), p.half, &corners);
  return corners;
}

PersonView ViewPerson(const Person& person, double t_s, const SimCamera& camera,
                      const Eigen::Isometry3d& world_from_camera) {
  PersonView view;
  const int w = camera.spec().width_px, h = camera.spec().height_px;
  const std::vector<Eigen::Vector3d> corners = person.CornersAt(t_s);
  int in_front = 0;
  const std::optional<cv::Rect2d> box = ProjectedBox(corners, camera, world_from_camera, &in_front);
  if (box) {
    view.box = ClipToImage(*box, w, h);
    const double full = box->area();
    view.visible_frac = full > 0 ? view.box.area() / full * in_front / static_cast<double>(corners.size()) : 0.0;
  }
  const Eigen::Vector3d torso = person.TorsoCentreAt(t_s);
  const Eigen::Vector3d camera_centre = world_from_camera.translation();
  view.distance_m = (torso - camera_centre).norm();
  const Eigen::Vector3d torso_camera = world_from_camera.inverse() * torso;
  view.depth_m = torso_camera.z();
  if (view.depth_m > 0.05) {
    const std::optional<Eigen::Vector2d> uv = camera.Project(torso_camera);
    view.torso_in_image = uv && uv->x() >= -0.5 && uv->y() >= -0.5 && uv->x() < w - 0.5 && uv->y() < h - 0.5;
  }
  const std::array<Eigen::Vector3d, 4> face = person.FaceCornersAt(t_s);
  const Eigen::Vector3d face_centre = 0.25 * (face[0] + face[1] + face[2] + face[3]);
  const PersonState st = person.StateAt(t_s);
  const Eigen::Vector3d forward(std::cos(st.heading_rad), std::sin(st.heading_rad), 0);
  const Eigen::Vector3d to_camera = (camera_centre - face_centre).normalized();
  view.facing_camera = forward.dot(to_camera) > std::cos(kPi / 4);
  if (view.facing_camera) {
    int face_in_front = 0;
    const std::optional<cv::Rect2d> fb =
        ProjectedBox(std::vector<Eigen::Vector3d>(face.begin(), face.end()), camera, world_from_camera, &face_in_front);
    if (fb && face_in_front == 4) view.face_box = ClipToImage(*fb, w, h);
  }
  return view;
}

PersonTruth PersonTruthAt(const Person& person, double t_s, const SimCamera& left,
                          const Eigen::Isometry3d& world_from_left, const SimCamera& right,
                          const Eigen::Isometry3d& world_from_right, double baseline_m,
                          double right_lag_s) {
  PersonTruth truth;
  truth.t_s = t_s;
  truth.state = person.StateAt(t_s);
  truth.left = ViewPerson(person, t_s, left, world_from_left);
  const double t_right_s = t_s - right_lag_s;
  truth.right = ViewPerson(person, t_right_s, right, world_from_right);
  const double fx = left.Info("left", {}).fx_px;
  truth.disparity_px = truth.left.depth_m > 0.05 ? fx * baseline_m / truth.left.depth_m : 0.0;
  const Eigen::Vector3d torso = person.TorsoCentreAt(t_s);
  const Eigen::Vector3d cl = world_from_left.inverse() * torso;
  const Eigen::Vector3d cr = world_from_right.inverse() * person.TorsoCentreAt(t_right_s);
  const auto ul = cl.z() > 0.05 ? left.Project(cl) : std::nullopt;
  const auto ur = cr.z() > 0.05 ? right.Project(cr) : std::nullopt;
  truth.rig_disparity_px = ul && ur ? ul->x() - ur->x() : 0.0;
  return truth;
}

PersonTextures AddPersonTextures(World* world, const std::string& prefix, Shirt shirt,
                                 std::uint32_t seed, const cv::Scalar& background_bgr) {
  std::mt19937 rng(seed);
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<std::uint32_t>(n)); };
  PersonTextures names;
  names.shirt = prefix + "shirt";
  names.trousers = prefix + "trousers";
  names.skin = prefix + "skin";
  names.face = prefix + "face";
  names.hair = prefix + "hair";
  names.shoes = prefix + "shoes";
  TextureSpec s;
  s.size_px = 256;
  s.seed = static_cast<std::uint32_t>(rng());
  switch (shirt) {
    // Plain shirts: near-flat plaster recoloured (untextured cotton at following range).
    case Shirt::kWhite: s.kind = TextureKind::kPlaster; s.tint_bgr = {228, 230, 232}; break;
    case Shirt::kYellow: s.kind = TextureKind::kPlaster; s.tint_bgr = {40, 205, 232}; break;
    case Shirt::kBlue: s.kind = TextureKind::kPlaster; s.tint_bgr = {170, 92, 40}; break;
    case Shirt::kBackground: {
      s.kind = TextureKind::kPlaster;
      s.tint_bgr = background_bgr[0] >= 0 ? background_bgr : cv::Scalar(180, 190, 200);
      break;
    }
    case Shirt::kTextured: {
      // A patterned (striped or checked) cloth: of the cloth seeds from here on, the first
      // whose pattern shows at following range (strong contrast after a blur of a few
      // threads). The layout is the same at every texture size, so 64 px decides it.
      s.kind = TextureKind::kCloth;
      for (int tries = 0; tries < 32; ++tries, ++s.seed) {
        cv::Mat g, blurred;
        cv::cvtColor(MakeTexture(TextureKind::kCloth, 64, s.seed), g, cv::COLOR_BGR2GRAY);
        cv::GaussianBlur(g, blurred, cv::Size(), 2.0);
        cv::Scalar mean, stddev;
        cv::meanStdDev(blurred, mean, stddev);
        if (stddev[0] > 25) break;
      }
      break;
    }
  }
  world->textures[names.shirt] = s;
  const cv::Scalar trousers[] = {{110, 70, 42}, {38, 38, 40}, {92, 92, 95}, {118, 158, 172}};
  world->textures[names.trousers] =
      TextureSpec{TextureKind::kCloth, 128, static_cast<std::uint32_t>(rng()), trousers[pick(4)]};
  const cv::Scalar skins[] = {{150, 172, 214}, {118, 146, 196}, {96, 128, 172}, {74, 100, 146}};
  const cv::Scalar skin = skins[pick(4)];
  world->textures[names.skin] = TextureSpec{TextureKind::kPlaster, 128, static_cast<std::uint32_t>(rng()), skin};
  // The face's mean is a little darker than its skin (brows, eyes, mouth).
  world->textures[names.face] =
      TextureSpec{TextureKind::kFace, 256, static_cast<std::uint32_t>(rng()), skin * 0.92};
  world->textures[names.hair] = TextureSpec{TextureKind::kHair, 128, static_cast<std::uint32_t>(rng()), {-1, -1, -1}};
  world->textures[names.shoes] =
      TextureSpec{TextureKind::kPlaster, 64, static_cast<std::uint32_t>(rng()), {34, 34, 38}};
  return names;
}

YieldingWalker::YieldingWalker(std::shared_ptr<const Person> person, double clearance_m, double return_mps)
    : person_(std::move(person)), clearance_m_(clearance_m), return_mps_(return_mps) {
  if (!person_) throw InputError("yielding walker: no person");
  if (!(clearance_m_ > 0)) throw InputError("yielding walker: clearance_m must be > 0");
  if (!(return_mps_ > 0)) throw InputError("yielding walker: return_mps must be > 0");
}

std::shared_ptr<ReactiveActor> YieldingWalker::Fresh() const {
  return std::make_shared<YieldingWalker>(person_, clearance_m_, return_mps_);
}

Eigen::Vector2d YieldingWalker::OffsetAt(double t_s) const {
  if (t_s >= t_s_ || t_s_ <= prev_t_s_) return offset_;
  if (t_s <= prev_t_s_) return prev_offset_;
  const double a = (t_s - prev_t_s_) / (t_s_ - prev_t_s_);
  return prev_offset_ + a * (offset_ - prev_offset_);
}

Eigen::Vector2d YieldingWalker::PositionAt(double t_s) const {
  const PersonState st = person_->StateAt(t_s);
  return Eigen::Vector2d(st.x_m, st.y_m) + OffsetAt(t_s);
}

void YieldingWalker::Advance(double t_s, const Eigen::Vector2d& robot_xy_m) {
  const double dt = t_s - t_s_;
  const PersonState st = person_->StateAt(t_s);
  const Eigen::Vector2d scripted(st.x_m, st.y_m);
  const Eigen::Vector2d at = PositionAt(t_s_);
  prev_t_s_ = t_s_;
  prev_offset_ = offset_;
  t_s_ = t_s;
  // outward(v): the unit vector along v (v from the robot's centre); on the centre itself,
  // the walker's left.
  const Eigen::Vector2d left(-std::sin(st.heading_rad), std::cos(st.heading_rad));
  auto outward = [&](const Eigen::Vector2d& v) -> Eigen::Vector2d { return v.norm() > 1e-9 ? v.normalized() : left; };
  // Towards the scripted position, at most a little faster than the walker walks.
  Eigen::Vector2d step = scripted - at;
  const double reach = (person_->options().speed_mps + return_mps_) * std::max(0.0, dt);
  if (step.norm() > reach) step *= reach / step.norm();
  Eigen::Vector2d next = at + step;
  if ((next - robot_xy_m).norm() < clearance_m_ && step.norm() > 0) {
    if ((scripted - robot_xy_m).norm() >= clearance_m_) {
      // The step leads into the clearance, the scripted place lies beyond it: round the
      // robot along the circle, on the side the step leans to (left when straight at it).
      const Eigen::Vector2d n = outward(at - robot_xy_m);
      Eigen::Vector2d tangent(-n.y(), n.x());
      if (step.dot(tangent) < -1e-12 * step.norm()) tangent = -tangent;
      next = at + step.norm() * tangent;
    } else {
      next = at;  // the scripted place is where the robot is: wait
    }
  }
  // Never within the clearance (the robot may have come at the walker): out to its circle.
  if ((next - robot_xy_m).norm() < clearance_m_) next = robot_xy_m + clearance_m_ * outward(next - robot_xy_m);
  offset_ = next - scripted;
}

void YieldingWalker::QuadsAt(double t_s, std::vector<WorldQuad>* quads) const {
  const std::size_t first = quads->size();
  person_->QuadsAt(t_s, quads);
  const Eigen::Vector2d o = OffsetAt(t_s);
  if (o.isZero(0.0)) return;
  for (std::size_t i = first; i < quads->size(); ++i) {
    for (Eigen::Vector3d& c : (*quads)[i].corners_m) c += Eigen::Vector3d(o.x(), o.y(), 0.0);
  }
}

bool VanOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!from_m.allFinite() || !to_m.allFinite()) return fail("van path must be finite");
  if ((to_m - from_m).norm() < 0.01) return fail("van path must be at least 1 cm long");
  if (!(speed_mps > 0 && speed_mps <= 40)) return fail("van speed must be 0..40 m/s");
  if (!(start_s >= 0 && start_s < 1e6)) return fail("van start time must be >= 0 s");
  if (!(length_m >= 2 && length_m <= 12 && width_m >= 1 && width_m <= 3 && height_m >= 1 && height_m <= 4)) {
    return fail("van size must be 2..12 x 1..3 x 1..4 m");
  }
  if (body_texture.empty() || window_texture.empty() || tyre_texture.empty()) {
    return fail("van texture names must not be empty");
  }
  return true;
}

Van::Van(VanOptions options) : options_(std::move(options)) {
  std::string error;
  if (!options_.Check(&error)) throw InputError("van: " + error);
}

Eigen::Vector2d Van::PositionAt(double t_s) const {
  const Eigen::Vector2d d = options_.to_m - options_.from_m;
  const double s = std::clamp((t_s - options_.start_s) * options_.speed_mps / d.norm(), 0.0, 1.0);
  return options_.from_m + s * d;
}

namespace {
Eigen::Isometry3d WorldFromVan(const VanOptions& o, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = o.to_m - o.from_m;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(std::atan2(d.y(), d.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x(), p.y(), 0);
  return t;
}
}  // namespace

void Van::QuadsAt(double t_s, std::vector<WorldQuad>* quads) const {
  const VanOptions& o = options_;
  const Eigen::Isometry3d van = WorldFromVan(o, PositionAt(t_s));
  auto place = [&](const Eigen::Vector3d& centre) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = centre;
    return van * t;
  };
  const std::string* body = &o.body_texture;
  const std::string* glass = &o.window_texture;
  const std::string* tyre = &o.tyre_texture;
  const double l = o.length_m, w = o.width_m, h = o.height_m, floor_m = 0.35;
  AddOrientedBox(place({0, 0, 0.5 * (floor_m + h)}), {0.5 * l, 0.5 * w, 0.5 * (h - floor_m)},
                 {body, body, body, body, body, body}, 0.8, quads);
  // Windscreen and the cab's side windows, a centimetre proud of the body; a rear window.
  const double win_lo = floor_m + 0.58 * (h - floor_m), win_hi = h - 0.12;
  const std::array<const std::string*, 6> front_only = {glass, nullptr, nullptr, nullptr, nullptr, nullptr};
  AddOrientedBox(place({0.5 * l - 0.005, 0, 0.5 * (win_lo + win_hi)}), {0.015, 0.5 * w - 0.12, 0.5 * (win_hi - win_lo)},
                 front_only, 0.5, quads);
  const std::array<const std::string*, 6> back_only = {nullptr, glass, nullptr, nullptr, nullptr, nullptr};
  AddOrientedBox(place({-0.5 * l + 0.005, 0, 0.5 * (win_lo + win_hi)}),
                 {0.015, 0.5 * w - 0.35, 0.5 * (win_hi - win_lo) * 0.8}, back_only, 0.5, quads);
  const std::array<const std::string*, 6> sides = {nullptr, nullptr, glass, glass, nullptr, nullptr};
  AddOrientedBox(place({0.5 * l - 0.55, 0, 0.5 * (win_lo + win_hi)}), {0.4, 0.5 * w + 0.01, 0.5 * (win_hi - win_lo)},
                 sides, 0.5, quads);
  // Wheels: 0.7 m tyres, a little outside the body.
  for (double sx : {1.0, -1.0}) {
    for (double sy : {1.0, -1.0}) {
      AddOrientedBox(place({sx * (0.5 * l - 0.85), sy * (0.5 * w - 0.1), 0.35}), {0.35, 0.125, 0.35},
                     {tyre, tyre, tyre, tyre, tyre, tyre}, 0.5, quads);
    }
  }
}

std::vector<Eigen::Vector3d> Van::CornersAt(double t_s) const {
  const VanOptions& o = options_;
  std::vector<Eigen::Vector3d> corners;
  Eigen::Isometry3d box = WorldFromVan(o, PositionAt(t_s));
  box.translation().z() = 0.5 * o.height_m;
  BoxCorners(box, {0.5 * o.length_m, 0.5 * o.width_m + 0.03, 0.5 * o.height_m}, &corners);
  return corners;
}

void AddVanTextures(World* world, std::uint32_t seed, const VanOptions& van) {
  std::mt19937 rng(seed);
  world->textures[van.body_texture] =
      TextureSpec{TextureKind::kPlaster, 128, static_cast<std::uint32_t>(rng()), {228, 226, 224}};
  world->textures[van.window_texture] =
      TextureSpec{TextureKind::kPlaster, 64, static_cast<std::uint32_t>(rng()), {62, 52, 46}};
  world->textures[van.tyre_texture] =
      TextureSpec{TextureKind::kAsphalt, 64, static_cast<std::uint32_t>(rng()), {26, 26, 28}};
}

bool FollowCriterion::Check(std::string* error) const {
  if (follow_distance_m > 0 && lost_timeout_s >= 0 && std::isfinite(lost_timeout_s)) return true;
  if (error != nullptr) *error = "the following distance must be > 0 and the lost timeout >= 0";
  return false;
}

void FollowJudge::Add(const PersonTruth& truth, double dt_s) {
  if (failed()) return;
  ++frames_;
  const bool in_view = truth.left.torso_in_image;
  frames_in_view_ += in_view;
  distance_sum_m_ += truth.left.distance_m;
  max_distance_m_ = std::max(max_distance_m_, truth.left.distance_m);
  out_of_view_s_ = in_view ? 0 : out_of_view_s_ + dt_s;
  too_far_s_ = truth.left.distance_m <= criterion_.follow_distance_m ? 0 : too_far_s_ + dt_s;
  if (out_of_view_s_ > criterion_.lost_timeout_s || too_far_s_ > criterion_.lost_timeout_s) {
    failure_ = out_of_view_s_ > criterion_.lost_timeout_s ? "out of view" : "too far";
    time_followed_s_ = std::max(0.0, truth.t_s - criterion_.lost_timeout_s);
    return;
  }
  time_followed_s_ = truth.t_s;
}

}  // namespace otsv::sim
