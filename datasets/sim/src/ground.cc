#include "otsv/sim/ground.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "otsv/base/error.h"

namespace otsv::sim {
namespace {

constexpr double kPi = std::numbers::pi;

bool Finite(std::initializer_list<double> values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// Uniform in [0, 1) from std::mt19937's raw output (fixed by the standard, unlike the
// distributions), as textures.cc does.
double Uniform(std::mt19937& gen) { return (gen() >> 8) * (1.0 / 16777216.0); }

// smoothstep(t) = 3 t^2 - 2 t^3 on [0, 1] (clamped), and its derivative.
double Smooth(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
double SmoothDerivative(double t) { return (t <= 0.0 || t >= 1.0) ? 0.0 : 6.0 * t * (1.0 - t); }

}  // namespace

// ----------------------------------------------------------------------------- ramp

bool RampOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = "ramp: " + what;
    return false;
  };
  if (!Finite({origin_x_m, origin_y_m, heading_rad, round_m})) return fail("values must be finite");
  if (keys.size() < 2) return fail("at least two keys expected");
  if (!(round_m >= 0)) return fail("round_m must be >= 0");
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (!Finite({keys[k].s_m, keys[k].height_m})) return fail("key values must be finite");
    if (k > 0 && !(keys[k].s_m - keys[k - 1].s_m >= std::max(round_m, 1e-6))) {
      return fail("keys must increase in s_m by at least round_m");
    }
  }
  return true;
}

RampGround::RampGround(const RampOptions& options) : options_(options) {
  std::string error;
  if (!options.Check(&error)) throw InputError(error);
}

namespace {

// The slope of the segment that ends at key k (0 before the first key).
double SlopeInto(const std::vector<RampOptions::Key>& keys, std::size_t k) {
  if (k == 0) return 0.0;
  return (keys[k].height_m - keys[k - 1].height_m) / (keys[k].s_m - keys[k - 1].s_m);
}
// ... and of the segment that starts at key k (0 after the last).
double SlopeOutOf(const std::vector<RampOptions::Key>& keys, std::size_t k) {
  return k + 1 < keys.size() ? SlopeInto(keys, k + 1) : 0.0;
}

}  // namespace

double RampGround::HeightAlong(double s) const {
  const auto& keys = options_.keys;
  const double half = 0.5 * options_.round_m;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (half > 0 && std::abs(s - keys[k].s_m) < half) {
      // The parabola that leaves the incoming line at s_k - r/2 and meets the outgoing
      // one at s_k + r/2 with both slopes (C1).
      const double in = SlopeInto(keys, k), delta = SlopeOutOf(keys, k) - in;
      const double t = s - (keys[k].s_m - half);
      return keys[k].height_m + in * (s - keys[k].s_m) + delta * t * t / (2.0 * options_.round_m);
    }
  }
  if (s <= keys.front().s_m) return keys.front().height_m;
  if (s >= keys.back().s_m) return keys.back().height_m;
  const auto next = std::upper_bound(keys.begin(), keys.end(), s,
                                     [](double v, const RampOptions::Key& key) { return v < key.s_m; });
  const auto prev = next - 1;
  return prev->height_m + (s - prev->s_m) * (next->height_m - prev->height_m) / (next->s_m - prev->s_m);
}

double RampGround::SlopeAlong(double s) const {
  const auto& keys = options_.keys;
  const double half = 0.5 * options_.round_m;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (half > 0 && std::abs(s - keys[k].s_m) < half) {
      const double in = SlopeInto(keys, k), delta = SlopeOutOf(keys, k) - in;
      return in + delta * (s - (keys[k].s_m - half)) / options_.round_m;
    }
  }
  if (s <= keys.front().s_m || s >= keys.back().s_m) return 0.0;
  const auto next = std::upper_bound(keys.begin(), keys.end(), s,
                                     [](double v, const RampOptions::Key& key) { return v < key.s_m; });
  return SlopeInto(keys, static_cast<std::size_t>(next - keys.begin()));
}

double RampGround::HeightAt(double x_m, double y_m) const {
  const double s = (x_m - options_.origin_x_m) * std::cos(options_.heading_rad) +
                   (y_m - options_.origin_y_m) * std::sin(options_.heading_rad);
  return HeightAlong(s);
}

// ---------------------------------------------------------------------------- rough

bool RoughOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = "rough terrain: " + what;
    return false;
  };
  if (!Finite({x0_m, y0_m, x1_m, y1_m, margin_m, max_slope_deg, min_wavelength_m, max_wavelength_m})) {
    return fail("values must be finite");
  }
  if (!(margin_m > 0)) return fail("margin_m must be > 0");
  if (!(x1_m - x0_m > 2 * margin_m && y1_m - y0_m > 2 * margin_m)) {
    return fail("the rectangle must be wider and longer than twice the margin");
  }
  if ((x1_m - x0_m) * (y1_m - y0_m) > 1e6) return fail("the rectangle must be at most 1 km^2");
  if (!(max_slope_deg > 0 && max_slope_deg < 45)) return fail("max_slope_deg must be in (0, 45)");
  if (!(min_wavelength_m > 0 && max_wavelength_m >= min_wavelength_m)) {
    return fail("wavelengths must be > 0, min <= max");
  }
  if (components < 1 || components > 256) return fail("components must be 1..256");
  return true;
}

RoughGround::RoughGround(const RoughOptions& options) : options_(options) {
  std::string error;
  if (!options.Check(&error)) throw InputError(error);
  std::mt19937 gen(options.seed);
  const double log_min = std::log(options.min_wavelength_m), log_max = std::log(options.max_wavelength_m);
  for (int i = 0; i < options.components; ++i) {
    const double wavelength = std::exp(log_min + (log_max - log_min) * Uniform(gen));
    const double k = 2.0 * kPi / wavelength, direction = 2.0 * kPi * Uniform(gen);
    Wave w;
    w.kx = k * std::cos(direction);
    w.ky = k * std::sin(direction);
    w.phase = 2.0 * kPi * Uniform(gen);
    w.amplitude = wavelength * (0.5 + 0.5 * Uniform(gen));  // slope amplitude ~ the same
    waves_.push_back(w);
  }
  // Scale to the steepest slope: a grid search over the rectangle, then a local climb of
  // |gradient| from every sample near the best, since the maximum lies between samples.
  const double step = options.min_wavelength_m / 12.0;
  const int nx = static_cast<int>(std::ceil((options.x1_m - options.x0_m) / step));
  const int ny = static_cast<int>(std::ceil((options.y1_m - options.y0_m) / step));
  std::vector<std::pair<double, Eigen::Vector2d>> samples;
  samples.reserve(static_cast<std::size_t>(nx + 1) * (ny + 1));
  double best = 0.0;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const Eigen::Vector2d p(options.x0_m + i * step, options.y0_m + j * step);
      const double g = GradientAt(p.x(), p.y()).norm();
      samples.emplace_back(g, p);
      best = std::max(best, g);
    }
  }
  double steepest = best;
  for (const auto& [g, start] : samples) {
    if (g < 0.9 * best) continue;
    Eigen::Vector2d p = start;
    double value = g;
    for (double h = 0.5 * step; h > 1e-4; h *= 0.5) {
      bool moved = true;
      while (moved) {
        moved = false;
        for (const Eigen::Vector2d& d : {Eigen::Vector2d(h, 0), Eigen::Vector2d(-h, 0),
                                        Eigen::Vector2d(0, h), Eigen::Vector2d(0, -h)}) {
          const double v = GradientAt(p.x() + d.x(), p.y() + d.y()).norm();
          if (v > value) {
            value = v;
            p += d;
            moved = true;
          }
        }
      }
    }
    steepest = std::max(steepest, value);
  }
  if (!(steepest > 0)) throw InputError("rough terrain: degenerate height field");
  const double scale = std::tan(options.max_slope_deg * kPi / 180.0) / steepest;
  for (Wave& w : waves_) w.amplitude *= scale;
}

double RoughGround::Evaluate(double x, double y, Eigen::Vector2d* gradient) const {
  const RoughOptions& o = options_;
  if (x <= o.x0_m || x >= o.x1_m || y <= o.y0_m || y >= o.y1_m) {
    if (gradient != nullptr) gradient->setZero();
    return 0.0;
  }
  // Envelope: 1 inside, falling smoothly to 0 over the margin at each edge.
  const double m = o.margin_m;
  const double tx0 = (x - o.x0_m) / m, tx1 = (o.x1_m - x) / m;
  const double ty0 = (y - o.y0_m) / m, ty1 = (o.y1_m - y) / m;
  const double ex = Smooth(tx0) * Smooth(tx1), ey = Smooth(ty0) * Smooth(ty1);
  const double dex = (SmoothDerivative(tx0) * Smooth(tx1) - Smooth(tx0) * SmoothDerivative(tx1)) / m;
  const double dey = (SmoothDerivative(ty0) * Smooth(ty1) - Smooth(ty0) * SmoothDerivative(ty1)) / m;
  double h = 0.0, hx = 0.0, hy = 0.0;
  for (const Wave& w : waves_) {
    const double arg = w.kx * x + w.ky * y + w.phase;
    h += w.amplitude * std::sin(arg);
    const double c = w.amplitude * std::cos(arg);
    hx += c * w.kx;
    hy += c * w.ky;
  }
  if (gradient != nullptr) {
    *gradient = Eigen::Vector2d(ex * ey * hx + dex * ey * h, ex * ey * hy + ex * dey * h);
  }
  return ex * ey * h;
}

double RoughGround::HeightAt(double x_m, double y_m) const { return Evaluate(x_m, y_m, nullptr); }

Eigen::Vector2d RoughGround::GradientAt(double x_m, double y_m) const {
  Eigen::Vector2d g;
  Evaluate(x_m, y_m, &g);
  return g;
}

// ----------------------------------------------------------------------- tessellation

bool GroundTessellation::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = "ground tessellation: " + what;
    return false;
  };
  if (!Finite({x0_m, y0_m, x1_m, y1_m, cell_m, tile_m})) return fail("values must be finite");
  if (!(x1_m > x0_m && y1_m > y0_m)) return fail("the rectangle must have x1 > x0 and y1 > y0");
  if (!(cell_m > 0.01)) return fail("cell_m must be > 0.01");
  if ((x1_m - x0_m) / cell_m * ((y1_m - y0_m) / cell_m) > 4e6) return fail("more than 4 million cells");
  if (!(tile_m >= 0)) return fail("tile_m must be >= 0");
  if (!(shade >= 0 && shade <= 2)) return fail("shade must be 0..2");
  if (texture.empty() && !texture_at) return fail("no texture");
  return true;
}

std::vector<WorldQuad> TessellateGround(const GroundModel& ground, const GroundTessellation& t) {
  std::string error;
  if (!t.Check(&error)) throw InputError(error);
  // Square cells, the rectangle extended to whole cells.
  const double c = t.cell_m;
  const int nx = std::max(1, static_cast<int>(std::ceil((t.x1_m - t.x0_m) / c - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((t.y1_m - t.y0_m) / c - 1e-9)));
  auto x_of = [&](int i) { return t.x0_m + i * c; };
  auto y_of = [&](int j) { return t.y0_m + j * c; };
  std::vector<double> height(static_cast<std::size_t>(nx + 1) * (ny + 1));
  auto h = [&](int i, int j) -> double& { return height[static_cast<std::size_t>(j) * (nx + 1) + i]; };
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) h(i, j) = ground.HeightAt(x_of(i), y_of(j));
  }
  std::vector<std::string> texture(static_cast<std::size_t>(nx) * ny, t.texture);
  if (t.texture_at) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        texture[static_cast<std::size_t>(j) * nx + i] = t.texture_at(x_of(i) + 0.5 * c, y_of(j) + 0.5 * c);
      }
    }
  }
  auto tex = [&](int i, int j) -> const std::string& { return texture[static_cast<std::size_t>(j) * nx + i]; };
  std::vector<char> done(static_cast<std::size_t>(nx) * ny, 0);
  auto is_done = [&](int i, int j) -> char& { return done[static_cast<std::size_t>(j) * nx + i]; };

  const double tile = t.tile_m > 0 ? t.tile_m : c;
  std::vector<WorldQuad> quads;
  auto emit = [&](int i0, int j0, int i1, int j1) {  // cells i0..i1, j0..j1 inclusive
    WorldQuad q;
    q.corners_m = {Eigen::Vector3d(x_of(i0), y_of(j0), h(i0, j0)),
                   Eigen::Vector3d(x_of(i1 + 1), y_of(j0), h(i1 + 1, j0)),
                   Eigen::Vector3d(x_of(i1 + 1), y_of(j1 + 1), h(i1 + 1, j1 + 1)),
                   Eigen::Vector3d(x_of(i0), y_of(j1 + 1), h(i0, j1 + 1))};
    q.texture = tex(i0, j0);
    const double along = (q.corners_m[1] - q.corners_m[0]).norm();
    q.tile_m = along / std::max(1.0, std::round(along / tile));
    q.shade = t.shade;
    quads.push_back(q);
  };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (is_done(i, j)) continue;
      // The plane of the cell's corners (0, 0), (1, 0), (0, 1), in cell units.
      const double h0 = h(i, j), a = h(i + 1, j) - h0, b = h(i, j + 1) - h0;
      auto on_plane = [&](int vi, int vj) {
        const double expected = h0 + a * (vi - i) + b * (vj - j);
        return std::abs(h(vi, vj) - expected) <= 1e-9 + 1e-12 * std::abs(expected);
      };
      int i1 = i, j1 = j;
      if (on_plane(i + 1, j + 1)) {
        // Merge along x, then along y, while the ground stays exactly on the plane.
        while (i1 + 1 < nx && !is_done(i1 + 1, j) && tex(i1 + 1, j) == tex(i, j) &&
               on_plane(i1 + 2, j) && on_plane(i1 + 2, j + 1)) {
          ++i1;
        }
        for (bool grow = true; grow && j1 + 1 < ny;) {
          for (int k = i; k <= i1 && grow; ++k) grow = !is_done(k, j1 + 1) && tex(k, j1 + 1) == tex(i, j);
          for (int k = i; k <= i1 + 1 && grow; ++k) grow = on_plane(k, j1 + 2);
          if (grow) ++j1;
        }
      }
      for (int jj = j; jj <= j1; ++jj) {
        for (int ii = i; ii <= i1; ++ii) is_done(ii, jj) = 1;
      }
      emit(i, j, i1, j1);
    }
  }
  return quads;
}

double QuadNonPlanarity(const WorldQuad& quad) {
  const auto& c = quad.corners_m;
  const Eigen::Vector3d normal = (c[1] - c[0]).cross(c[3] - c[0]);
  if (normal.norm() < 1e-12) return 0.0;
  return std::abs(normal.normalized().dot(c[2] - c[0]));
}

}  // namespace otsv::sim
