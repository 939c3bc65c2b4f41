#include "otsv/sim/textures.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

// How the textures are built. Everything lives on a torus of size n x n pixels:
//  - noise is value noise on a wrapped lattice (bicubic interpolation whose lattice
//    indices wrap), so it is periodic by construction; blurs pad with BORDER_WRAP for the
//    same reason;
//  - shapes (bricks, boards, tiles, threads) are functions of the pixel's position in
//    layout units that wrap exactly at the texture's edge, placed so that the seam runs
//    through the middle of a brick, board, tile or thread rather than along a joint;
//  - drawn shapes (blades, leaves, stones, pores) are drawn again at +-n wherever they
//    cross an edge.
// The layout (positions of bricks, knots, blades) is drawn from the generator before any
// per-pixel noise, and each noise field gets its own generator forked from the main one,
// so the layout does not change with size_px.

namespace otsv::sim {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// Deterministic random numbers from std::mt19937's raw outputs (which the standard fixes),
// not std::*_distribution (whose results the standard leaves to the library).
class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  // Uniform in [0, 1).
  double Uniform() { return (gen_() >> 8) * (1.0 / 16777216.0); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform in {0, ..., n - 1}.
  int Int(int n) { return std::min(n - 1, static_cast<int>(Uniform() * n)); }
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller).
  double Gauss() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  // An independent generator for one noise field.
  Rng Fork() { return Rng(gen_()); }

 private:
  std::mt19937 gen_;
};

int Mod(int a, int m) {
  const int r = a % m;
  return r < 0 ? r + m : r;
}

// The signed distance from 0 on a circle of circumference 1: in [-0.5, 0.5).
double Wrap(double d) { return d - std::floor(d + 0.5); }

float Smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Catmull-Rom taps for resampling `cells` periodic lattice values onto n pixels: pixel x
// sits at lattice coordinate (x + 0.5) * cells / n - 0.5, between four wrapped indices.
struct CubicTaps {
  std::vector<std::array<int, 4>> index;
  std::vector<std::array<float, 4>> weight;
};

CubicTaps MakeCubicTaps(int n, int cells) {
  CubicTaps taps;
  taps.index.resize(n);
  taps.weight.resize(n);
  for (int x = 0; x < n; ++x) {
    const double t = (x + 0.5) * cells / n - 0.5;
    const int i = static_cast<int>(std::floor(t));
    const float f = static_cast<float>(t - i);
    taps.weight[x] = {((-0.5f * f + 1.0f) * f - 0.5f) * f, (1.5f * f - 2.5f) * f * f + 1.0f,
                      ((-1.5f * f + 2.0f) * f + 0.5f) * f, (0.5f * f - 0.5f) * f * f};
    for (int k = 0; k < 4; ++k) taps.index[x][k] = Mod(i - 1 + k, cells);
  }
  return taps;
}

// Periodic value noise, CV_32F n x n: a cells_x x cells_y lattice of uniform values in
// [-1, 1] on a torus, interpolated bicubically (separably: along x, then along y).
cv::Mat ValueNoise(int n, int cells_x, int cells_y, Rng rng) {
  cells_x = std::clamp(cells_x, 1, n);
  cells_y = std::clamp(cells_y, 1, n);
  cv::Mat lattice(cells_y, cells_x, CV_32F);
  for (int y = 0; y < cells_y; ++y) {
    float* row = lattice.ptr<float>(y);
    for (int x = 0; x < cells_x; ++x) row[x] = static_cast<float>(2.0 * rng.Uniform() - 1.0);
  }
  if (cells_x == n && cells_y == n) return lattice;
  const CubicTaps tx = MakeCubicTaps(n, cells_x), ty = MakeCubicTaps(n, cells_y);
  cv::Mat along_x(cells_y, n, CV_32F);
  for (int j = 0; j < cells_y; ++j) {
    const float* l = lattice.ptr<float>(j);
    float* row = along_x.ptr<float>(j);
    for (int x = 0; x < n; ++x) {
      const auto& i = tx.index[x];
      const auto& w = tx.weight[x];
      row[x] = w[0] * l[i[0]] + w[1] * l[i[1]] + w[2] * l[i[2]] + w[3] * l[i[3]];
    }
  }
  cv::Mat out(n, n, CV_32F);
  for (int y = 0; y < n; ++y) {
    const auto& i = ty.index[y];
    const auto& w = ty.weight[y];
    const float* r0 = along_x.ptr<float>(i[0]);
    const float* r1 = along_x.ptr<float>(i[1]);
    const float* r2 = along_x.ptr<float>(i[2]);
    const float* r3 = along_x.ptr<float>(i[3]);
    float* row = out.ptr<float>(y);
    for (int x = 0; x < n; ++x) row[x] = w[0] * r0[x] + w[1] * r1[x] + w[2] * r2[x] + w[3] * r3[x];
  }
  return out;
}

// Zero-mean, unit-variance fractal noise: octaves of value noise from `cells` lattice cells
// across (doubling each octave), each `gain` times the last. aspect > 1 makes the noise
// finer in y than in x (streaks along x).
cv::Mat Fbm(int n, int cells, int octaves, double gain, Rng& rng, int aspect = 1) {
  cv::Mat sum = cv::Mat::zeros(n, n, CV_32F);
  double amplitude = 1.0;
  for (int o = 0; o < octaves; ++o) {
    const int c = cells << o;
    if (c > n) break;
    cv::scaleAdd(ValueNoise(n, c, c * aspect, rng.Fork()), amplitude, sum, sum);
    amplitude *= gain;
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(sum, mean, stddev);
  sum -= mean[0];
  if (stddev[0] > 0) sum *= 1.0 / stddev[0];
  return sum;
}

// Per-pixel standard normal noise, CV_32F.
cv::Mat WhiteNoise(int n, Rng rng) {
  cv::Mat out(n, n, CV_32F);
  for (int y = 0; y < n; ++y) {
    float* row = out.ptr<float>(y);
    for (int x = 0; x < n; ++x) row[x] = static_cast<float>(rng.Gauss());
  }
  return out;
}

// Gaussian blur on the torus.
cv::Mat WrapBlur(const cv::Mat& src, double sigma) {
  const int pad = static_cast<int>(std::ceil(3.0 * sigma)) + 1;
  cv::Mat padded, blurred;
  cv::copyMakeBorder(src, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
  cv::GaussianBlur(padded, blurred, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
  return blurred(cv::Rect(pad, pad, src.cols, src.rows)).clone();
}

// Fine grain: white noise softened a little, rescaled to unit variance.
cv::Mat Grain(int n, Rng rng, double sigma_px = 0.6) {
  cv::Mat g = WrapBlur(WhiteNoise(n, rng), sigma_px);
  cv::Scalar mean, stddev;
  cv::meanStdDev(g, mean, stddev);
  if (stddev[0] > 0) g *= 1.0 / stddev[0];
  return g;
}

// Sub-pixel drawing with OpenCV's fixed-point coordinates.
constexpr int kShift = 4;
cv::Point Fix(double x, double y) {
  return cv::Point(static_cast<int>(std::lround(x * (1 << kShift))),
                   static_cast<int>(std::lround(y * (1 << kShift))));
}

// Shapes are drawn on a canvas padded by kCanvasPad pixels on every side and then cut
// out: OpenCV's anti-aliased drawing is wrong in the outermost pixels of an image, which
// here would be the seam.
constexpr int kCanvasPad = 8;

cv::Mat PadCanvas(const cv::Mat& image) {
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, kCanvasPad, kCanvasPad, kCanvasPad, kCanvasPad,
                     cv::BORDER_WRAP);
  return padded;
}

cv::Mat UnpadCanvas(const cv::Mat& canvas) {
  return canvas(cv::Rect(kCanvasPad, kCanvasPad, canvas.cols - 2 * kCanvasPad,
                         canvas.rows - 2 * kCanvasPad))
      .clone();
}

// Calls draw(dx, dy) for each copy of a shape at (x, y) with the given radius, shifted by
// whole periods, that reaches the padded canvas of an n x n texture; (dx, dy) is the
// shift plus the padding.
template <class Draw>
void ForEachWrap(double x, double y, double radius, int n, Draw&& draw) {
  for (int j = -1; j <= 1; ++j) {
    const double dy = j * n + kCanvasPad;
    if (y + dy + radius < -1 || y + dy - radius > n + 2 * kCanvasPad + 1) continue;
    for (int i = -1; i <= 1; ++i) {
      const double dx = i * n + kCanvasPad;
      if (x + dx + radius < -1 || x + dx - radius > n + 2 * kCanvasPad + 1) continue;
      draw(dx, dy);
    }
  }
}

cv::Vec3f Bgr(double b, double g, double r) {
  return cv::Vec3f(static_cast<float>(b), static_cast<float>(g), static_cast<float>(r));
}

cv::Scalar ToScalar(const cv::Vec3f& c) { return cv::Scalar(c[0], c[1], c[2]); }

cv::Mat ToU8(const cv::Mat& f) {
  cv::Mat u;
  f.convertTo(u, CV_8U);
  return u;
}

cv::Mat ToF32(const cv::Mat& u) {
  cv::Mat f;
  u.convertTo(f, CV_32F);
  return f;
}

// Adds `amplitude` * noise to every channel.
void AddNoise(cv::Mat& bgr, const cv::Mat& noise, double amplitude) {
  for (int y = 0; y < bgr.rows; ++y) {
    cv::Vec3f* row = bgr.ptr<cv::Vec3f>(y);
    const float* nz = noise.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const float d = static_cast<float>(amplitude) * nz[x];
      row[x] += cv::Vec3f(d, d, d);
    }
  }
}

// ---------------------------------------------------------------------------------------
// The kinds. Each returns CV_32FC3 BGR on roughly 0..255.

// Brick: 4 bricks across and 12 courses down, stretcher bond (each course shifted by half a
// brick). A brick is 215 x 65 mm with 10 mm joints, i.e. 3 x 1 course heights of 75 mm,
// so the texture is a 0.9 m square.
cv::Mat Brick(int n, Rng& rng) {
  constexpr int kAcross = 4, kCourses = 12;
  constexpr float kBrickLength = 3.0f;     // in course heights
  constexpr float kHalfJoint = 0.0667f;    // 5 mm, in course heights
  std::array<cv::Vec3f, kAcross * kCourses> colour;
  std::array<cv::Point, kAcross * kCourses> grain_shift;
  for (int i = 0; i < kAcross * kCourses; ++i) {
    double tone = rng.Uniform(0.78, 1.18);
    if (rng.Chance(0.12)) tone *= 0.68;  // an over-burnt brick
    const double warm = rng.Uniform(-1, 1);
    colour[i] = Bgr(54 * tone * (1 - 0.10 * warm), 70 * tone * (1 + 0.10 * warm),
                    152 * tone * (1 + 0.04 * warm));
    grain_shift[i] = cv::Point(rng.Int(n), rng.Int(n));
  }
  const cv::Mat jitter = Fbm(n, 16, 3, 0.6, rng);  // ragged joint edges
  const cv::Mat grain = Fbm(n, 8, 5, 0.65, rng);   // clay mottling
  const cv::Mat spots = Fbm(n, 32, 2, 0.5, rng);   // dark flecks
  const cv::Mat mortar_noise = Fbm(n, 32, 3, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork());

  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    // The seam rows fall in the middle of a course, the seam columns a quarter of a brick
    // from its ends (in both the shifted and unshifted courses).
    const float v = (y + 0.5f) / n * kCourses + 0.5f;
    const int course_raw = static_cast<int>(std::floor(v));
    const float fv = v - course_raw;
    const int course = Mod(course_raw, kCourses);
    for (int x = 0; x < n; ++x) {
      const float u = (x + 0.5f) / n * kAcross + 0.25f + 0.5f * (course & 1);
      const int brick_raw = static_cast<int>(std::floor(u));
      const float fu = u - brick_raw;
      const int id = course * kAcross + Mod(brick_raw, kAcross);
      // Distance to the nearest joint centre line, in course heights.
      const float d = std::min(std::min(fu, 1 - fu) * kBrickLength, std::min(fv, 1 - fv)) +
                      0.012f * jitter.at<float>(y, x);
      if (d < kHalfJoint) {
        // Mortar: light grey, sandy, darker deep in the joint.
        const float m = 1.0f + 0.06f * mortar_noise.at<float>(y, x) - 0.12f * (1 - d / kHalfJoint);
        row[x] = Bgr(168, 172, 176) * m;
        const float s = 11.0f * fine.at<float>(y, x);
        row[x] += cv::Vec3f(s, s, s);
      } else {
        const cv::Point& sh = grain_shift[id];
        const int gy = (y + sh.y) & (n - 1), gx = (x + sh.x) & (n - 1);
        const float bevel = -0.22f * std::exp(-(d - kHalfJoint) / 0.025f);
        const float fleck = -0.35f * Smoothstep(1.6f, 2.4f, spots.at<float>(gy, gx));
        const float m = 1.0f + 0.09f * grain.at<float>(gy, gx) + bevel + fleck;
        row[x] = colour[id] * m;
        const float s = 8.0f * fine.at<float>(y, x);
        row[x] += cv::Vec3f(s, s, s);
      }
    }
  }
  return out;
}

// Plaster: off-white, with faint large blotches; almost nothing for a corner detector.
cv::Mat Plaster(int n, Rng& rng) {
  const cv::Mat low = Fbm(n, 2, 4, 0.55, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 1.0);
  cv::Mat out(n, n, CV_32FC3);
  const cv::Vec3f base = Bgr(204, 211, 217);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) {
      const float m = 1.0f + 0.016f * low.at<float>(y, x);
      const float s = 0.5f * fine.at<float>(y, x);
      row[x] = base * m + cv::Vec3f(s, s, s);
    }
  }
  return out;
}

// Wood: 4 floor boards along x, each cut by two end joints into two planks; each plank has
// its own grain (growth rings seen as stripes, wavy) and tone, and some have knots that the
// rings bend round.
cv::Mat Wood(int n, Rng& rng) {
  constexpr int kBoards = 4;
  struct Knot {
    float x, t, radius, strength;  // x in texture widths, t and radius in board heights
  };
  struct Plank {
    float rings, offset, tone;
    std::vector<Knot> knots;
  };
  struct Board {
    float joint0, joint1;  // texture widths
    std::array<Plank, 2> planks;
  };
  std::array<Board, kBoards> boards;
  for (Board& b : boards) {
    b.joint0 = static_cast<float>(rng.Uniform(0.1, 0.5));
    b.joint1 = b.joint0 + static_cast<float>(rng.Uniform(0.3, 0.4));
    for (int p = 0; p < 2; ++p) {
      Plank& pl = b.planks[p];
      pl.rings = static_cast<float>(rng.Uniform(4.0, 9.0));
      pl.offset = static_cast<float>(rng.Uniform(-2.0, 2.0));
      pl.tone = static_cast<float>(rng.Uniform(0.82, 1.12));
      const float start = p == 0 ? b.joint0 : b.joint1;
      const float length = p == 0 ? b.joint1 - b.joint0 : 1.0f - (b.joint1 - b.joint0);
      const int knots = rng.Chance(0.55) ? 1 + rng.Int(2) : 0;
      for (int k = 0; k < knots; ++k) {
        Knot kn;
        kn.x = start + length * static_cast<float>(rng.Uniform(0.15, 0.85));
        kn.t = static_cast<float>(rng.Uniform(-0.25, 0.25));
        kn.radius = static_cast<float>(rng.Uniform(0.05, 0.11));
        kn.strength = static_cast<float>(rng.Uniform(1.5, 3.0));
        pl.knots.push_back(kn);
      }
    }
  }
  const cv::Mat warp = Fbm(n, 2, 3, 0.5, rng);
  const cv::Mat fibre = Fbm(n, 4, 3, 0.6, rng, 16);  // long streaks along the grain
  const cv::Mat fine = Grain(n, rng.Fork());

  const cv::Vec3f light = Bgr(92, 148, 204), dark = Bgr(42, 82, 138), gap = Bgr(22, 34, 52);
  const float gap_half = std::max(0.0025f, 0.6f / n);  // texture widths; at least ~1 px wide
  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    // The seam rows fall in the middle of a board.
    const float v = (y + 0.5f) / n * kBoards + 0.5f;
    const int board_raw = static_cast<int>(std::floor(v));
    const float t = v - board_raw - 0.5f;  // -0.5 .. 0.5 across the board
    const Board& b = boards[Mod(board_raw, kBoards)];
    for (int x = 0; x < n; ++x) {
      const float xn = (x + 0.5f) / n;
      const float rel = xn - b.joint0 - std::floor(xn - b.joint0);  // [0, 1) from joint0
      const bool second = rel >= b.joint1 - b.joint0;
      const Plank& pl = b.planks[second ? 1 : 0];
      float phase = pl.rings * (t - pl.offset) + 0.7f * warp.at<float>(y, x);
      float knot_dark = 0.0f;
      for (const Knot& k : pl.knots) {
        const float dx = static_cast<float>(Wrap(xn - k.x)) * kBoards / 1.5f;  // oval along x
        const float dt = t - k.t;
        const float d2 = (dx * dx + dt * dt) / (k.radius * k.radius);
        phase += k.strength * std::exp(-0.35f * d2);
        knot_dark = std::max(knot_dark, std::exp(-1.5f * d2));
      }
      const float c = 0.5f + 0.5f * std::cos(2 * kPi * phase);
      const float late = c * c * c;  // narrow dark latewood lines
      const float mix = std::clamp(0.55f * late + 0.7f * knot_dark, 0.0f, 1.0f);
      cv::Vec3f colour = (light * (1 - mix) + dark * mix) *
                         (pl.tone * (1.0f + 0.05f * fibre.at<float>(y, x)));
      // Gaps between boards and at the end joints, with a slight bevel.
      const float gap_t = (0.5f - std::abs(t)) / kBoards;  // texture heights
      const float gap_x = std::min(std::abs(static_cast<float>(Wrap(xn - b.joint0))),
                                   std::abs(static_cast<float>(Wrap(xn - b.joint1))));
      const float edge = std::min(gap_t, gap_x);
      if (edge < gap_half) {
        colour = gap;
      } else {
        colour *= 1.0f - 0.18f * std::exp(-(edge - gap_half) / 0.004f);
      }
      const float s = 4.0f * fine.at<float>(y, x);
      row[x] = colour + cv::Vec3f(s, s, s);
    }
  }
  return out;
}

// Asphalt: dark grey binder with worn patches, fine speckle and small stones, some dark,
// some light (about 2600 stones of 1.5 to 5 mm in the patch).
cv::Mat Asphalt(int n, Rng& rng) {
  struct Stone {
    double x, y, a, b, angle, grey;
  };
  std::vector<Stone> stones(2600);
  for (Stone& s : stones) {
    s.x = rng.Uniform() * n;
    s.y = rng.Uniform() * n;
    s.a = n * (0.0012 + 0.0035 * std::pow(rng.Uniform(), 2.0));
    s.b = s.a * rng.Uniform(0.55, 1.0);
    s.angle = rng.Uniform(0, 180);
    s.grey = rng.Chance(0.5) ? rng.Uniform(30, 55) : rng.Uniform(105, 165);
  }
  const cv::Mat low = Fbm(n, 2, 4, 0.55, rng);
  const cv::Mat mid = Fbm(n, 16, 3, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);

  cv::Mat base(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = base.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) {
      const float m = 1.0f + 0.07f * low.at<float>(y, x) + 0.06f * mid.at<float>(y, x);
      row[x] = Bgr(74, 74, 76) * m;
    }
  }
  cv::Mat canvas = PadCanvas(ToU8(base));
  for (const Stone& s : stones) {
    ForEachWrap(s.x, s.y, s.a + 1, n, [&](double dx, double dy) {
      cv::ellipse(canvas, Fix(s.x + dx, s.y + dy), cv::Size(Fix(s.a, s.b)), s.angle, 0, 360,
                  cv::Scalar(s.grey, s.grey, s.grey + 2), cv::FILLED, cv::LINE_AA, kShift);
    });
  }
  cv::Mat out = ToF32(UnpadCanvas(canvas));
  AddNoise(out, fine, 13.0);
  return out;
}

// Grass: about 7000 blades, mostly upright, slightly curved, in varied greens with a few
// dry ones, over dark soil; later (upper) blades are lit more.
cv::Mat Grass(int n, Rng& rng) {
  struct Blade {
    double x, y, length, angle, bend, width;
    cv::Vec3f colour;
  };
  constexpr int kBlades = 7000;
  std::vector<Blade> blades(kBlades);
  for (int i = 0; i < kBlades; ++i) {
    Blade& b = blades[i];
    b.x = rng.Uniform() * n;
    b.y = rng.Uniform() * n;
    b.length = n * rng.Uniform(0.025, 0.07);
    b.angle = (rng.Uniform() - 0.5) * 1.1;
    b.bend = (rng.Uniform() - 0.5) * 0.9;
    b.width = std::max(1.0, n / 420.0 * rng.Uniform(0.8, 1.7));
    const double g = rng.Uniform(95, 175);
    const bool dry = rng.Chance(0.07);
    const double lit = 0.55 + 0.65 * i / kBlades;
    b.colour = dry ? Bgr(g * 0.45 * lit, g * lit, g * 0.9 * lit)
                   : Bgr(g * rng.Uniform(0.22, 0.45) * lit, g * lit,
                         g * rng.Uniform(0.35, 0.7) * lit);
  }
  const cv::Mat low = Fbm(n, 4, 4, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);
  cv::Mat soil(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = soil.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) row[x] = Bgr(28, 62, 52) * (1.0f + 0.18f * low.at<float>(y, x));
  }
  cv::Mat canvas = PadCanvas(ToU8(soil));
  for (const Blade& b : blades) {
    const double half = 0.5 * b.length;
    const double x1 = b.x + half * std::sin(b.angle), y1 = b.y - half * std::cos(b.angle);
    const double a2 = b.angle + b.bend;
    const double x2 = x1 + half * std::sin(a2), y2 = y1 - half * std::cos(a2);
    const int thick = static_cast<int>(std::lround(b.width));
    ForEachWrap(b.x, b.y, b.length + b.width, n, [&](double dx, double dy) {
      cv::line(canvas, Fix(b.x + dx, b.y + dy), Fix(x1 + dx, y1 + dy), ToScalar(b.colour),
               thick, cv::LINE_AA, kShift);
      cv::line(canvas, Fix(x1 + dx, y1 + dy), Fix(x2 + dx, y2 + dy), ToScalar(b.colour * 1.1f),
               std::max(1, thick - 1), cv::LINE_AA, kShift);
    });
  }
  cv::Mat out = ToF32(UnpadCanvas(canvas));
  AddNoise(out, fine, 5.0);
  return out;
}

// Foliage: 60 clumps of leaves (ellipses with a darker midrib) lit from the upper left,
// over deep shadow.
cv::Mat Foliage(int n, Rng& rng) {
  struct Leaf {
    double x, y, a, b, angle;
    cv::Vec3f colour;
    double lit;
  };
  constexpr int kClumps = 60, kLeavesPerClump = 80;
  std::vector<std::vector<Leaf>> clumps(kClumps);
  for (auto& clump : clumps) {
    const double cx = rng.Uniform() * n, cy = rng.Uniform() * n;
    const double radius = n * rng.Uniform(0.04, 0.085);
    const double g = rng.Uniform(95, 165);
    const cv::Vec3f hue = Bgr(g * rng.Uniform(0.3, 0.55), g, g * rng.Uniform(0.4, 0.8));
    for (int i = 0; i < kLeavesPerClump; ++i) {
      Leaf l;
      const double ox = 0.55 * radius * rng.Gauss(), oy = 0.55 * radius * rng.Gauss();
      l.x = cx + ox;
      l.y = cy + oy;
      l.a = n * rng.Uniform(0.011, 0.022);
      l.b = l.a * rng.Uniform(0.35, 0.55);
      l.angle = rng.Uniform(0, 180);
      l.lit = std::clamp(0.5 - 0.5 * (ox + oy) / (1.3 * radius), 0.0, 1.0) * 0.8 +
              0.2 * rng.Uniform();
      l.colour = hue * static_cast<float>(0.3 + 0.85 * l.lit);
      clump.push_back(l);
    }
    // Leaves facing the light are on top.
    std::stable_sort(clump.begin(), clump.end(),
                     [](const Leaf& p, const Leaf& q) { return p.lit < q.lit; });
  }
  const cv::Mat low = Fbm(n, 4, 3, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);
  cv::Mat shadow(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = shadow.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) row[x] = Bgr(14, 30, 17) * (1.0f + 0.3f * low.at<float>(y, x));
  }
  cv::Mat canvas = PadCanvas(ToU8(shadow));
  for (const auto& clump : clumps) {
    for (const Leaf& l : clump) {
      ForEachWrap(l.x, l.y, l.a + 1, n, [&](double dx, double dy) {
        cv::ellipse(canvas, Fix(l.x + dx, l.y + dy), cv::Size(Fix(l.a, l.b)), l.angle, 0, 360,
                    ToScalar(l.colour), cv::FILLED, cv::LINE_AA, kShift);
        if (l.a > 3.0) {
          const double c = std::cos(l.angle * std::numbers::pi / 180) * l.a * 0.85;
          const double s = std::sin(l.angle * std::numbers::pi / 180) * l.a * 0.85;
          cv::line(canvas, Fix(l.x + dx - c, l.y + dy - s), Fix(l.x + dx + c, l.y + dy + s),
                   ToScalar(l.colour * 0.72f), 1, cv::LINE_AA, kShift);
        }
      });
    }
  }
  cv::Mat out = ToF32(UnpadCanvas(canvas));
  AddNoise(out, fine, 4.0);
  return out;
}

// Cloth: 64 threads each way in a twill or plain weave; plain, striped (warp bands) or
// checked (warp and weft bands) in shirt colours; per-thread tone, soft folds.
cv::Mat Cloth(int n, Rng& rng) {
  constexpr int kThreads = 64;
  const std::array<cv::Vec3f, 10> palette = {
      Bgr(92, 48, 30),    Bgr(200, 160, 112), Bgr(42, 40, 168),   Bgr(226, 228, 230),
      Bgr(62, 112, 44),   Bgr(122, 122, 120), Bgr(112, 160, 182), Bgr(38, 36, 36),
      Bgr(62, 188, 220),  Bgr(54, 32, 112)};
  const int style = rng.Int(3);  // 0 plain, 1 stripes, 2 checks
  const bool twill = rng.Chance(0.5);
  std::array<cv::Vec3f, kThreads> warp_colour, weft_colour;
  {
    const int c0 = rng.Int(static_cast<int>(palette.size()));
    const int c1 = (c0 + 1 + rng.Int(static_cast<int>(palette.size()) - 1)) % palette.size();
    const int c2 = (c0 + 1 + rng.Int(static_cast<int>(palette.size()) - 1)) % palette.size();
    const std::array<int, 3> colours = {c0, c1, c2};
    const int used = rng.Chance(0.5) ? 2 : 3;
    std::array<int, kThreads> band;
    int i = 0, k = 0;
    while (i < kThreads) {
      // Wide bands of the ground colour, narrower ones of the accents.
      const int which = (k++) % used;
      const int width = which == 0 ? 6 + 2 * rng.Int(5) : 2 + 2 * rng.Int(3);
      const int c = style == 0 ? c0 : colours[which];
      for (int w = 0; w < width && i < kThreads; ++w) band[i++] = c;
    }
    for (int t = 0; t < kThreads; ++t) {
      warp_colour[t] = palette[band[t]] * static_cast<float>(rng.Uniform(0.93, 1.07));
      weft_colour[t] = palette[style == 2 ? band[t] : c0] * static_cast<float>(rng.Uniform(0.93, 1.07));
    }
  }
  const cv::Mat folds = Fbm(n, 2, 3, 0.5, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);
  const float thread_px = static_cast<float>(n) / kThreads;
  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    // The seams fall in the middle of a thread.
    const float v = (y + 0.5f) / thread_px + 0.5f;
    const int j = static_cast<int>(std::floor(v));
    const float fv = v - j;
    for (int x = 0; x < n; ++x) {
      const float u = (x + 0.5f) / thread_px + 0.5f;
      const int i = static_cast<int>(std::floor(u));
      const float fu = u - i;
      const int wi = Mod(i, kThreads), wj = Mod(j, kThreads);
      const bool warp_over = twill ? Mod(wi + wj, 4) < 2 : Mod(wi + wj, 2) == 0;
      // Across the visible thread it is round (bright in the middle); along it, it dips
      // under its neighbours at the ends of the float.
      const float across = std::sin(kPi * (warp_over ? fu : fv));
      const float along = std::sin(kPi * (warp_over ? fv : fu));
      const float shade = (0.62f + 0.38f * std::sqrt(across)) * (0.86f + 0.14f * along) *
                          (1.0f + 0.05f * folds.at<float>(y, x));
      const cv::Vec3f& c = warp_over ? warp_colour[wi] : weft_colour[wj];
      const float s = 3.0f * fine.at<float>(y, x);
      row[x] = c * shade + cv::Vec3f(s, s, s);
    }
  }
  return out;
}

// Concrete: mid grey with cloudy mottling, sandy grain, about 1500 small dark pores and a
// few larger blow holes.
cv::Mat Concrete(int n, Rng& rng) {
  struct Pore {
    double x, y, r, grey;
  };
  std::vector<Pore> pores(1500);
  for (Pore& p : pores) {
    p.x = rng.Uniform() * n;
    p.y = rng.Uniform() * n;
    p.r = n * (0.0009 + 0.0035 * std::pow(rng.Uniform(), 3.0));
    p.grey = rng.Uniform(55, 95);
  }
  for (int i = 0; i < 16; ++i) {
    pores.push_back({rng.Uniform() * n, rng.Uniform() * n, n * rng.Uniform(0.005, 0.009),
                     rng.Uniform(45, 70)});
  }
  const cv::Mat low = Fbm(n, 2, 4, 0.55, rng);
  const cv::Mat mid = Fbm(n, 16, 3, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.6);
  cv::Mat base(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = base.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) {
      const float m = 1.0f + 0.05f * low.at<float>(y, x) + 0.035f * mid.at<float>(y, x);
      row[x] = Bgr(140, 143, 146) * m;
    }
  }
  cv::Mat canvas = PadCanvas(ToU8(base));
  for (const Pore& p : pores) {
    ForEachWrap(p.x, p.y, p.r + 1, n, [&](double dx, double dy) {
      cv::circle(canvas, Fix(p.x + dx, p.y + dy), static_cast<int>(std::lround(p.r * 16)),
                 cv::Scalar(p.grey, p.grey, p.grey), cv::FILLED, cv::LINE_AA, kShift);
    });
  }
  cv::Mat out = ToF32(UnpadCanvas(canvas));
  AddNoise(out, fine, 8.0);
  return out;
}

// Tiles: 8 x 8 square glazed tiles (11 cm in a 0.9 m patch) in grout; one glaze colour or
// a checkerboard of two, per-tile shade, faint marbling and speckle, bevelled edges.
cv::Mat Tiles(int n, Rng& rng) {
  constexpr int kAcross = 8;
  constexpr float kHalfGrout = 0.035f;  // of a tile
  const std::array<cv::Vec3f, 6> palette = {Bgr(182, 204, 220), Bgr(224, 226, 228),
                                            Bgr(148, 150, 154), Bgr(62, 92, 168),
                                            Bgr(170, 124, 64),  Bgr(60, 60, 62)};
  const int a = rng.Int(static_cast<int>(palette.size()));
  const bool checker = rng.Chance(0.3);
  const int b = (a + 1 + rng.Int(static_cast<int>(palette.size()) - 1)) % palette.size();
  std::array<cv::Vec3f, kAcross * kAcross> colour;
  std::array<cv::Point, kAcross * kAcross> shift;
  for (int ty = 0; ty < kAcross; ++ty) {
    for (int tx = 0; tx < kAcross; ++tx) {
      const int id = ty * kAcross + tx;
      const bool second = checker && ((tx + ty) & 1);
      colour[id] = palette[second ? b : a] * static_cast<float>(rng.Uniform(0.92, 1.08));
      shift[id] = cv::Point(rng.Int(n), rng.Int(n));
    }
  }
  const cv::Mat marble = Fbm(n, 4, 5, 0.65, rng);
  const cv::Mat grout_noise = Fbm(n, 32, 2, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);
  const cv::Vec3f grout = Bgr(112, 118, 124);
  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    // The seams fall through the middle of a row and a column of tiles.
    const float v = (y + 0.5f) / n * kAcross + 0.5f;
    const int ty_raw = static_cast<int>(std::floor(v));
    const float fv = v - ty_raw;
    const int ty = Mod(ty_raw, kAcross);
    for (int x = 0; x < n; ++x) {
      const float u = (x + 0.5f) / n * kAcross + 0.5f;
      const int tx_raw = static_cast<int>(std::floor(u));
      const float fu = u - tx_raw;
      const int id = ty * kAcross + Mod(tx_raw, kAcross);
      const float d = std::min(std::min(fu, 1 - fu), std::min(fv, 1 - fv));
      const float s = fine.at<float>(y, x);
      if (d < kHalfGrout) {
        row[x] = grout * (1.0f + 0.06f * grout_noise.at<float>(y, x)) +
                 cv::Vec3f(9 * s, 9 * s, 9 * s);
      } else {
        const cv::Point& sh = shift[id];
        const int gy = (y + sh.y) & (n - 1), gx = (x + sh.x) & (n - 1);
        const float bevel = -0.2f * std::exp(-(d - kHalfGrout) / 0.02f);
        const float m = 1.0f + 0.045f * marble.at<float>(gy, gx) + bevel;
        row[x] = colour[id] * m + cv::Vec3f(4 * s, 4 * s, 4 * s);
      }
    }
  }
  return out;
}

// Facade: one bay of a building, a 3 m square: a window (two casements and a transom in a
// light frame, glass reflecting the sky brighter at the top) with a sill and its shadow,
// in a wall of the seed's colour, and the floor slab's band across the top and bottom edge
// (centred on the seam, so bays stack without a step).
cv::Mat Facade(int n, Rng& rng) {
  static const cv::Vec3f kWalls[] = {Bgr(178, 196, 212), Bgr(150, 152, 156), Bgr(82, 96, 158),
                                     Bgr(206, 212, 218), Bgr(112, 160, 196), Bgr(120, 132, 140)};
  const cv::Vec3f wall = kWalls[rng.Int(static_cast<int>(std::size(kWalls)))];
  const cv::Vec3f glass = Bgr(rng.Uniform(70, 100), rng.Uniform(60, 80), rng.Uniform(45, 65));
  const cv::Vec3f frame = rng.Chance(0.5) ? Bgr(215, 218, 220) : Bgr(60, 62, 66);
  const double streak_angle = rng.Uniform(0.6, 1.1), streak_phase = rng.Uniform();
  const cv::Mat low = Fbm(n, 2, 4, 0.55, rng);
  const cv::Mat mid = Fbm(n, 16, 3, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.6);
  // Window layout in tile units (row 0 at the top).
  constexpr float kX0 = 0.22f, kX1 = 0.78f, kY0 = 0.22f, kY1 = 0.76f, kFrame = 0.022f;
  constexpr float kTransom = 0.40f, kSillY1 = 0.79f, kSlab = 0.035f;
  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    const float v = (y + 0.5f) / n;
    for (int x = 0; x < n; ++x) {
      const float u = (x + 0.5f) / n;
      const float s = fine.at<float>(y, x);
      cv::Vec3f c = wall * (1.0f + 0.05f * low.at<float>(y, x) + 0.04f * mid.at<float>(y, x));
      if (v < kSlab || v > 1 - kSlab) c *= 0.82f;  // the slab band
      const bool in_window = u > kX0 && u < kX1 && v > kY0 && v < kY1;
      if (in_window) {
        const bool on_frame = u < kX0 + kFrame || u > kX1 - kFrame || v < kY0 + kFrame ||
                              v > kY1 - kFrame || std::abs(u - 0.5f) < 0.5f * kFrame ||
                              std::abs(v - kTransom) < 0.5f * kFrame;
        if (on_frame) {
          c = frame * (1.0f + 0.03f * mid.at<float>(y, x));
        } else {
          // Sky reflected brighter towards the top, and a soft diagonal streak.
          const float sky = 1.0f + 0.9f * (kY1 - v) / (kY1 - kY0);
          const double t = Wrap(u * std::cos(streak_angle) + v * std::sin(streak_angle) + streak_phase);
          const float streak = 0.35f * static_cast<float>(std::exp(-t * t / 0.004));
          c = glass * (sky + streak + 0.05f * low.at<float>(y, x));
        }
      } else if (u > kX0 - 0.02f && u < kX1 + 0.02f && v >= kY1 && v < kSillY1) {
        c = Bgr(196, 198, 200) * (1.0f + 0.04f * mid.at<float>(y, x));  // the sill
      } else if (u > kX0 - 0.02f && u < kX1 + 0.02f && v >= kSillY1 && v < kSillY1 + 0.03f) {
        c *= 0.6f + 0.4f * (v - kSillY1) / 0.03f;  // its shadow on the wall
      } else if (u > kX0 - 0.01f && u < kX1 + 0.01f && v > kY0 - 0.01f && v < kY1) {
        c *= 0.75f;  // the reveal round the window
      }
      row[x] = c + cv::Vec3f(5 * s, 5 * s, 5 * s);
    }
  }
  return out;
}

// Car paint: one colour of the usual palette (by seed), soft horizontal reflections of the
// surroundings and fine metallic flecks; nearly flat, like a real car body.
cv::Mat CarPaint(int n, Rng& rng) {
  static const cv::Vec3f kPaints[] = {Bgr(232, 234, 236), Bgr(176, 176, 174), Bgr(38, 38, 40),
                                      Bgr(40, 42, 160),   Bgr(140, 72, 30),   Bgr(62, 92, 44),
                                      Bgr(108, 110, 112), Bgr(40, 120, 190)};
  const cv::Vec3f paint = kPaints[rng.Int(static_cast<int>(std::size(kPaints)))];
  const cv::Mat streaks = Fbm(n, 2, 3, 0.5, rng, 4);
  const cv::Mat mid = Fbm(n, 8, 2, 0.5, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);
  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) {
      const float m = 1.0f + 0.10f * streaks.at<float>(y, x) + 0.03f * mid.at<float>(y, x);
      const float s = 4.0f * fine.at<float>(y, x);
      row[x] = paint * m + Bgr(18, 18, 18) * std::max(0.0f, streaks.at<float>(y, x) - 1.0f) +
               cv::Vec3f(s, s, s);
    }
  }
  return out;
}

// Gravel: packed brown dirt with about 2400 small stones and 140 pebbles, each pebble with
// a shadow to the lower right and a highlight to the upper left.
cv::Mat Gravel(int n, Rng& rng) {
  struct Stone {
    double x, y, a, b, angle;
    cv::Vec3f colour;
  };
  std::vector<Stone> small(2400), pebbles(140);
  auto stone_colour = [&](double lo, double hi) {
    const double g = rng.Uniform(lo, hi), warm = rng.Uniform(0.0, 0.25);
    return Bgr(g * (1 - warm), g * (1 - 0.3 * warm), g);
  };
  for (Stone& s : small) {
    s.x = rng.Uniform() * n;
    s.y = rng.Uniform() * n;
    s.a = n * (0.002 + 0.004 * std::pow(rng.Uniform(), 2.0));
    s.b = s.a * rng.Uniform(0.5, 1.0);
    s.angle = rng.Uniform(0, 180);
    s.colour = stone_colour(60, 190);
  }
  for (Stone& s : pebbles) {
    s.x = rng.Uniform() * n;
    s.y = rng.Uniform() * n;
    s.a = n * rng.Uniform(0.009, 0.022);
    s.b = s.a * rng.Uniform(0.55, 0.95);
    s.angle = rng.Uniform(0, 180);
    s.colour = stone_colour(100, 200);
  }
  const cv::Mat low = Fbm(n, 3, 4, 0.6, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);
  cv::Mat dirt(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = dirt.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) row[x] = Bgr(78, 100, 122) * (1.0f + 0.15f * low.at<float>(y, x));
  }
  cv::Mat canvas = PadCanvas(ToU8(dirt));
  for (const Stone& s : small) {
    ForEachWrap(s.x, s.y, s.a + 1, n, [&](double dx, double dy) {
      cv::ellipse(canvas, Fix(s.x + dx, s.y + dy), cv::Size(Fix(s.a, s.b)), s.angle, 0, 360,
                  ToScalar(s.colour), cv::FILLED, cv::LINE_AA, kShift);
    });
  }
  for (const Stone& s : pebbles) {
    const double off = 0.25 * s.a;
    ForEachWrap(s.x, s.y, s.a + off + 1, n, [&](double dx, double dy) {
      cv::ellipse(canvas, Fix(s.x + dx + off, s.y + dy + off), cv::Size(Fix(s.a, s.b)), s.angle,
                  0, 360, cv::Scalar(38, 48, 58), cv::FILLED, cv::LINE_AA, kShift);
      cv::ellipse(canvas, Fix(s.x + dx, s.y + dy), cv::Size(Fix(s.a, s.b)), s.angle, 0, 360,
                  ToScalar(s.colour), cv::FILLED, cv::LINE_AA, kShift);
      cv::ellipse(canvas, Fix(s.x + dx - 0.3 * s.a, s.y + dy - 0.3 * s.b),
                  cv::Size(Fix(0.35 * s.a, 0.3 * s.b)), s.angle, 0, 360,
                  ToScalar(s.colour * 1.25f), cv::FILLED, cv::LINE_AA, kShift);
    });
  }
  cv::Mat out = ToF32(UnpadCanvas(canvas));
  AddNoise(out, fine, 6.0);
  return out;
}

// A billboard: colour (CV_32FC3) and coverage (CV_8UC1, 0 or 255 with anti-aliased edges).
struct Billboard {
  cv::Mat colour;
  cv::Mat alpha;
};

// A leafy crown inside the ellipse (cx, cy, rx, ry) in pixels: dark inner masses, then
// clumps of leaves lit from the upper left (as Foliage, but cut out).
void DrawCrown(double cx, double cy, double rx, double ry, int clumps, Rng& rng, Billboard* b) {
  const int n = b->colour.rows;
  const double g = rng.Uniform(95, 150);
  const cv::Vec3f hue = Bgr(g * rng.Uniform(0.3, 0.5), g, g * rng.Uniform(0.45, 0.8));
  cv::Mat canvas;
  b->colour.convertTo(canvas, CV_8UC3);
  // Inner masses: the crown is dense in the middle, ragged at the rim.
  for (int i = 0; i < 7; ++i) {
    const double a = rng.Uniform(0, 2 * std::numbers::pi), r = 0.35 * rng.Uniform();
    const cv::Point c = Fix(cx + r * rx * std::cos(a), cy + r * ry * std::sin(a));
    const cv::Size axes(Fix(0.55 * rx, 0.55 * ry));
    cv::ellipse(canvas, c, axes, 0, 0, 360, ToScalar(hue * 0.28f), cv::FILLED, cv::LINE_AA, kShift);
    cv::ellipse(b->alpha, c, axes, 0, 0, 360, cv::Scalar(255), cv::FILLED, cv::LINE_AA, kShift);
  }
  for (int k = 0; k < clumps; ++k) {
    // A clump centre inside the ellipse (rejection sampling).
    double ux = 0, uy = 0;
    do {
      ux = rng.Uniform(-1, 1);
      uy = rng.Uniform(-1, 1);
    } while (ux * ux + uy * uy > 1.0);
    const double kx = cx + 0.85 * rx * ux, ky = cy + 0.85 * ry * uy;
    const double radius = std::min(rx, ry) * rng.Uniform(0.12, 0.22);
    for (int i = 0; i < 55; ++i) {
      const double ox = 0.55 * radius * rng.Gauss(), oy = 0.55 * radius * rng.Gauss();
      const double x = kx + ox, y = ky + oy;
      const double a = n * rng.Uniform(0.008, 0.016), bb = a * rng.Uniform(0.35, 0.6);
      const double angle = rng.Uniform(0, 180);
      // Lit from the upper left: across the crown and within the clump.
      const double lit = std::clamp(0.5 - 0.3 * ((x - cx) / rx + (y - cy) / ry) -
                                        0.25 * (ox + oy) / radius, 0.0, 1.0) * 0.8 +
                         0.2 * rng.Uniform();
      const cv::Vec3f colour = hue * static_cast<float>(0.3 + 0.85 * lit);
      cv::ellipse(canvas, Fix(x, y), cv::Size(Fix(a, bb)), angle, 0, 360, ToScalar(colour),
                  cv::FILLED, cv::LINE_AA, kShift);
      cv::ellipse(b->alpha, Fix(x, y), cv::Size(Fix(a, bb)), angle, 0, 360, cv::Scalar(255),
                  cv::FILLED, cv::LINE_AA, kShift);
    }
  }
  canvas.convertTo(b->colour, CV_32FC3);
}

Billboard NewBillboard(int n, const cv::Vec3f& fill) {
  // Transparent pixels carry a leaf-like colour so that mipmaps do not darken the rim.
  return {cv::Mat(n, n, CV_32FC3, ToScalar(fill)), cv::Mat::zeros(n, n, CV_8UC1)};
}

// Tree: a trunk from the bottom centre to the middle of a crown that fills the upper
// two thirds; a few branches into the crown.
Billboard Tree(int n, Rng& rng) {
  Billboard b = NewBillboard(n, Bgr(34, 70, 44));
  const double cx = n * rng.Uniform(0.47, 0.53), cy = n * rng.Uniform(0.34, 0.40);
  const double rx = n * rng.Uniform(0.36, 0.45), ry = n * rng.Uniform(0.28, 0.33);
  // Trunk: a tapered quadrilateral, bark with vertical streaks.
  const double base_w = n * rng.Uniform(0.030, 0.045), top_w = 0.5 * base_w;
  const double x0 = n * 0.5;
  const std::vector<cv::Point> trunk = {Fix(x0 - base_w, n - 2.0), Fix(x0 + base_w, n - 2.0),
                                        Fix(cx + top_w, cy), Fix(cx - top_w, cy)};
  cv::Mat canvas;
  b.colour.convertTo(canvas, CV_8UC3);
  cv::fillConvexPoly(canvas, trunk, cv::Scalar(44, 58, 74), cv::LINE_AA, kShift);
  cv::fillConvexPoly(b.alpha, trunk, cv::Scalar(255), cv::LINE_AA, kShift);
  for (int k = 0; k < 4; ++k) {
    const double a = rng.Uniform(-2.4, -0.7);  // up and to either side
    const double len = rng.Uniform(0.5, 0.9) * std::min(rx, ry);
    const double sy = cy + rng.Uniform(0.1, 0.5) * ry;
    const cv::Point p0 = Fix(cx, sy), p1 = Fix(cx + len * std::cos(a) * (k % 2 ? -1 : 1), sy + len * std::sin(a));
    const int thick = std::max(1, static_cast<int>(std::lround(0.6 * top_w)));
    cv::line(canvas, p0, p1, cv::Scalar(40, 52, 66), thick, cv::LINE_AA, kShift);
    cv::line(b.alpha, p0, p1, cv::Scalar(255), thick, cv::LINE_AA, kShift);
  }
  canvas.convertTo(b.colour, CV_32FC3);
  // Bark streaks on the trunk only (where the crown does not cover it later).
  const cv::Mat streaks = Fbm(n, 32, 2, 0.5, rng, 1);
  for (int y = static_cast<int>(cy); y < n; ++y) {
    cv::Vec3f* row = b.colour.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) {
      if (std::abs(x - x0) < base_w + 2) row[x] *= 1.0f + 0.18f * streaks.at<float>(0, x);
    }
  }
  DrawCrown(cx, cy, rx, ry, 46, rng, &b);
  return b;
}

// Bush: a wide, low crown whose lower edge is at the bottom of the image.
Billboard Bush(int n, Rng& rng) {
  Billboard b = NewBillboard(n, Bgr(30, 64, 40));
  const double ry = n * rng.Uniform(0.26, 0.34);
  DrawCrown(n * 0.5, n * 0.97 - ry, n * rng.Uniform(0.40, 0.46), ry, 34, rng, &b);
  return b;
}

// Face: a frontal face for OpenCV's Viola-Jones cascade (Sec. 4.3), drawn as a luminance
// field on skin. The cascade keys on the dark band of brows and eye sockets above lighter
// cheeks, the lit nose bridge between the eyes, and the dark mouth line, so those carry
// the contrast. Layout in units of the texture (u right, v down, 0..1): brows at v 0.27,
// eyes at 0.37 (u 0.30 and 0.70), nostrils at 0.65, mouth at 0.78. The face outline is an
// ellipse symmetric about v = 0.5, so the top and bottom rows, and the left and right
// columns, shade alike and the texture wraps without a seam.
cv::Mat Face(int n, Rng& rng) {
  const std::array<cv::Vec3f, 5> skins = {Bgr(150, 172, 214), Bgr(118, 146, 196), Bgr(96, 128, 172),
                                          Bgr(74, 100, 146), Bgr(58, 74, 110)};
  const cv::Vec3f skin = skins[static_cast<std::size_t>(rng.Int(static_cast<int>(skins.size())))] *
                         static_cast<float>(rng.Uniform(0.95, 1.05));
  const std::array<cv::Vec3f, 4> irises = {Bgr(40, 50, 70), Bgr(110, 90, 60), Bgr(60, 110, 80),
                                           Bgr(30, 35, 40)};
  const cv::Vec3f iris = irises[static_cast<std::size_t>(rng.Int(static_cast<int>(irises.size())))];
  const cv::Vec3f lips = Bgr(0.78 * skin[0], 0.74 * skin[1], 0.95 * skin[2]);
  // Small per-seed variation of the proportions (a few per cent of the face).
  const float eye_v = 0.37f + static_cast<float>(rng.Uniform(-0.015, 0.015));
  const float eye_du = 0.20f + static_cast<float>(rng.Uniform(-0.012, 0.012));
  const float mouth_v = 0.78f + static_cast<float>(rng.Uniform(-0.015, 0.015));
  const float mouth_w = 0.12f + static_cast<float>(rng.Uniform(-0.015, 0.015));
  const cv::Mat mottle = Fbm(n, 4, 4, 0.55, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.7);
  // exp(-(d / r)^2) blobs.
  auto blob = [](float du, float dv, float ru, float rv) {
    return std::exp(-(du * du) / (ru * ru) - (dv * dv) / (rv * rv));
  };
  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    const float v = (y + 0.5f) / n;
    for (int x = 0; x < n; ++x) {
      const float u = (x + 0.5f) / n;
      const float cu = u - 0.5f;
      const float au = std::abs(cu);
      // Round shading of the head: darker towards the sides and outside the face outline.
      float l = 1.0f - 0.28f * std::pow(2.0f * au, 3.0f);
      const float outline = (cu / 0.46f) * (cu / 0.46f) + ((v - 0.5f) / 0.60f) * ((v - 0.5f) / 0.60f);
      l *= 1.0f - 0.22f * Smoothstep(0.85f, 1.05f, outline);
      // Forehead and cheeks catch the light.
      l *= 1.0f + 0.06f * blob(cu, v - 0.12f, 0.25f, 0.08f);
      l *= 1.0f + 0.07f * (blob(au - eye_du, v - 0.56f, 0.09f, 0.06f));
      // Eye sockets, and the brows above them.
      const float eu = au - eye_du;
      l *= 1.0f - 0.30f * blob(eu, v - eye_v, 0.12f, 0.06f);
      const float brow_v = eye_v - 0.095f + 0.03f * (eu / 0.11f) * (eu / 0.11f);
      l *= 1.0f - 0.62f * blob(eu, v - brow_v, 0.10f, 0.016f);
      // Nose: a lit bridge and tip, shaded sides, dark nostrils, a shadow below.
      l *= 1.0f + 0.12f * blob(cu, v - 0.50f, 0.035f, 0.14f);
      l *= 1.0f + 0.08f * blob(cu, v - 0.61f, 0.04f, 0.03f);
      l *= 1.0f - 0.16f * blob(au - 0.065f, v - 0.56f, 0.02f, 0.07f);
      l *= 1.0f - 0.55f * blob(au - 0.045f, v - 0.655f, 0.022f, 0.012f);
      l *= 1.0f - 0.18f * blob(cu, v - 0.685f, 0.07f, 0.015f);
      // Mouth: the dark line between the lips and a shadow under the lower lip.
      l *= 1.0f - 0.65f * blob(cu, v - mouth_v, mouth_w * 0.75f, 0.011f);
      l *= 1.0f - 0.15f * blob(cu, v - mouth_v - 0.055f, 0.08f, 0.018f);
      l *= 1.0f + 0.04f * mottle.at<float>(y, x);
      cv::Vec3f c = skin;
      // Lips tint.
      const float lip = blob(cu, v - mouth_v, mouth_w, 0.03f);
      c = c * (1.0f - 0.8f * lip) + lips * (0.8f * lip);
      // Eyes: almond-shaped whites with the iris and pupil in the middle, a dark upper lid.
      const float edv = v - eye_v;
      const float almond = (eu / 0.058f) * (eu / 0.058f) + (edv / 0.022f) * (edv / 0.022f);
      if (almond < 1.3f) {
        const float white = 1.0f - Smoothstep(0.8f, 1.3f, almond);
        const float r = std::sqrt(eu * eu + edv * edv);
        const float in_iris = 1.0f - Smoothstep(0.018f, 0.024f, r);
        const float in_pupil = 1.0f - Smoothstep(0.007f, 0.010f, r);
        cv::Vec3f e = Bgr(205, 210, 215) * (1.0f - in_iris) + iris * in_iris;
        e = e * (1.0f - 0.7f * in_pupil);
        c = c * (1.0f - white) + e * white;
      }
      l *= 1.0f - 0.5f * blob(eu, edv + 0.02f, 0.06f, 0.006f);
      const float s = 2.0f * fine.at<float>(y, x);
      row[x] = c * l + cv::Vec3f(s, s, s);
    }
  }
  return out;
}

// Hair: strands along x (streaks of fine noise, finer across than along), a darker
// undercoat showing between them; colour by seed.
cv::Mat Hair(int n, Rng& rng) {
  const std::array<cv::Vec3f, 5> colours = {Bgr(24, 24, 28), Bgr(30, 42, 62), Bgr(46, 72, 112),
                                            Bgr(96, 150, 190), Bgr(150, 150, 155)};
  const cv::Vec3f base = colours[static_cast<std::size_t>(rng.Int(static_cast<int>(colours.size())))];
  const cv::Mat strands = Fbm(n, 4, 5, 0.8, rng, 8);
  const cv::Mat clumps = Fbm(n, 3, 3, 0.5, rng);
  const cv::Mat fine = Grain(n, rng.Fork(), 0.5);
  cv::Mat out(n, n, CV_32FC3);
  for (int y = 0; y < n; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < n; ++x) {
      const float m = std::clamp(0.85f + 0.28f * strands.at<float>(y, x) + 0.10f * clumps.at<float>(y, x),
                                 0.35f, 1.6f);
      const float s = 3.0f * fine.at<float>(y, x);
      row[x] = base * m + cv::Vec3f(s, s, s);
    }
  }
  return out;
}
// Keeps the luminance pattern, with the mean colour tint_bgr.
void Recolour(cv::Mat& bgr, const cv::Scalar& tint) {
  cv::Mat luma(bgr.size(), CV_32F);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3f* row = bgr.ptr<cv::Vec3f>(y);
    float* l = luma.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      l[x] = 0.114f * row[x][0] + 0.587f * row[x][1] + 0.299f * row[x][2];
    }
  }
  const double mean = std::max(1.0, cv::mean(luma)[0]);
  const cv::Vec3f t = Bgr(tint[0] / mean, tint[1] / mean, tint[2] / mean);
  for (int y = 0; y < bgr.rows; ++y) {
    cv::Vec3f* row = bgr.ptr<cv::Vec3f>(y);
    const float* l = luma.ptr<float>(y);
    for (int x = 0; x < bgr.cols; ++x) row[x] = t * l[x];
  }
}

}  // namespace

std::string_view ToString(TextureKind kind) {
  switch (kind) {
    case TextureKind::kBrick: return "brick";
    case TextureKind::kPlaster: return "plaster";
    case TextureKind::kWood: return "wood";
    case TextureKind::kAsphalt: return "asphalt";
    case TextureKind::kGrass: return "grass";
    case TextureKind::kFoliage: return "foliage";
    case TextureKind::kCloth: return "cloth";
    case TextureKind::kConcrete: return "concrete";
    case TextureKind::kTiles: return "tiles";
    case TextureKind::kFacade: return "facade";
    case TextureKind::kCarPaint: return "car_paint";
    case TextureKind::kGravel: return "gravel";
    case TextureKind::kTree: return "tree";
    case TextureKind::kBush: return "bush";
    case TextureKind::kFace: return "face";
    case TextureKind::kHair: return "hair";
  }
  return "unknown";
}

std::optional<TextureKind> TextureKindFromString(std::string_view name) {
  for (TextureKind kind : kAllTextureKinds) {
    if (ToString(kind) == name) return kind;
  }
  for (TextureKind kind : kBillboardTextureKinds) {
    if (ToString(kind) == name) return kind;
  }
  return std::nullopt;
}

bool IsBillboard(TextureKind kind) {
  return std::find(std::begin(kBillboardTextureKinds), std::end(kBillboardTextureKinds), kind) !=
         std::end(kBillboardTextureKinds);
}

cv::Mat MakeTexture(TextureKind kind, int size_px, std::uint32_t seed,
                    const cv::Scalar& tint_bgr) {
  if (size_px < 64 || size_px > 1024 || (size_px & (size_px - 1)) != 0) {
    throw std::invalid_argument("MakeTexture: size_px must be a power of two in 64..1024, got " +
                                std::to_string(size_px));
  }
  Rng rng(seed);
  const int n = size_px;
  const bool tinted = tint_bgr[0] >= 0 && tint_bgr[1] >= 0 && tint_bgr[2] >= 0;
  if (IsBillboard(kind)) {
    Billboard b = kind == TextureKind::kTree ? Tree(n, rng) : Bush(n, rng);
    // Nothing on the outermost pixels: GL_REPEAT's bilinear filter reads across the edge.
    b.alpha.row(0).setTo(0);
    b.alpha.row(n - 1).setTo(0);
    b.alpha.col(0).setTo(0);
    b.alpha.col(n - 1).setTo(0);
    if (tinted) Recolour(b.colour, tint_bgr);
    cv::Mat bgr, out;
    b.colour.convertTo(bgr, CV_8UC3);
    cv::merge(std::vector<cv::Mat>{bgr, b.alpha}, out);  // BGR + alpha -> BGRA
    return out;
  }
  cv::Mat f;
  switch (kind) {
    case TextureKind::kBrick: f = Brick(n, rng); break;
    case TextureKind::kPlaster: f = Plaster(n, rng); break;
    case TextureKind::kWood: f = Wood(n, rng); break;
    case TextureKind::kAsphalt: f = Asphalt(n, rng); break;
    case TextureKind::kGrass: f = Grass(n, rng); break;
    case TextureKind::kFoliage: f = Foliage(n, rng); break;
    case TextureKind::kCloth: f = Cloth(n, rng); break;
    case TextureKind::kConcrete: f = Concrete(n, rng); break;
    case TextureKind::kTiles: f = Tiles(n, rng); break;
    case TextureKind::kFacade: f = Facade(n, rng); break;
    case TextureKind::kCarPaint: f = CarPaint(n, rng); break;
    case TextureKind::kGravel: f = Gravel(n, rng); break;
    case TextureKind::kFace: f = Face(n, rng); break;
    case TextureKind::kHair: f = Hair(n, rng); break;
    default: throw std::invalid_argument("MakeTexture: unknown texture kind");
  }
  if (tinted) Recolour(f, tint_bgr);
  cv::Mat out;
  f.convertTo(out, CV_8UC3);  // rounds and saturates
  return out;
}

}  // namespace otsv::sim
