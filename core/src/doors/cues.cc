#include "otsv/doors/cues.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

#include "otsv/base/error.h"
#include "otsv/image/graph_segmentation.h"

namespace otsv::doors {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
// Eq. (5.13): N_tex = 16 magnitude and M_tex = 8 phase bins.
constexpr int kTextureMagBins = 16;
constexpr int kTexturePhaseBins = 8;

double Gauss(double d, double sigma) { return std::exp(-d * d / (2 * sigma * sigma)); }

// Sec. 5.3.1: a 3-tap separable Gaussian derivative of sigma 1 px: smoothing taps
// g(-1), g(0), g(1) normalised, derivative taps -x g(x) normalised to a unit slope.
void GaussianDerivative(const cv::Mat& gray, cv::Mat* gx, cv::Mat* gy) {
  const double g1 = std::exp(-0.5), g0 = 1.0;
  const cv::Mat smooth = (cv::Mat_<float>(1, 3) << g1 / (g0 + 2 * g1), g0 / (g0 + 2 * g1), g1 / (g0 + 2 * g1));
  const cv::Mat deriv = (cv::Mat_<float>(1, 3) << -0.5f, 0.0f, 0.5f);
  cv::Mat f;
  gray.convertTo(f, CV_32F);
  cv::sepFilter2D(f, *gx, CV_32F, deriv, smooth.t(), cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::sepFilter2D(f, *gy, CV_32F, smooth, deriv.t(), cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
}

// The mean of the cross products of pairs of lines (Eq. 5.15; homogeneous, as
// LineSegment::Homogeneous gives them), each product scaled to unit length with w >= 0 so
// that products of the same point do not cancel.
std::optional<Eigen::Vector2d> MeanIntersection(const std::vector<Eigen::Vector3d>& lines) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int pairs = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    for (std::size_t j = i + 1; j < lines.size(); ++j) {
      Eigen::Vector3d p = lines[i].cross(lines[j]);
      const double n = p.norm();
      if (n < 1e-12) continue;
      p /= n;
      if (p.z() < 0) p = -p;
      sum += p;
      ++pairs;
    }
  }
  if (pairs == 0 || sum.z() <= 1e-9 * sum.norm()) return std::nullopt;
  return Eigen::Vector2d(sum.x() / sum.z(), sum.y() / sum.z());
}

// Per column, the wall-floor boundary L_f: non-vertical lines below the horizon voted by
// the length of the lines collinear with them; the best one and, for corridor views with
// a wall on each side, a second one on the other side of the vanishing point.
void FindFloorLines(DoorScene* s) {
  std::vector<const LineSegment*> below;
  for (const auto& l : s->horizontals) {
    if (std::min(l.p0.y(), l.p1.y()) > s->horizon_row + 2 && l.Length() >= 12) below.push_back(&l);
  }
  auto support = [&](const LineSegment& c, double* x_min, double* x_max) {
    double total = 0;
    *x_min = std::min(c.p0.x(), c.p1.x());
    *x_max = std::max(c.p0.x(), c.p1.x());
    for (const LineSegment* o : below) {
      if (c.DistanceToLine(o->p0) < 2.5 && c.DistanceToLine(o->p1) < 2.5) {
        total += o->Length();
        *x_min = std::min({*x_min, o->p0.x(), o->p1.x()});
        *x_max = std::max({*x_max, o->p0.x(), o->p1.x()});
      }
    }
    return total;
  };
  s->floor_y.assign(s->width, kNaN);
  std::vector<bool> used(below.size(), false);
  for (int round = 0; round < 2; ++round) {
    double best = 0, best_x0 = 0, best_x1 = 0;
    int best_i = -1;
    for (std::size_t i = 0; i < below.size(); ++i) {
      if (used[i]) continue;
      double x0, x1;
      const double sup = support(*below[i], &x0, &x1);
      if (sup > best) {
        best = sup;
        best_i = static_cast<int>(i);
        best_x0 = x0;
        best_x1 = x1;
      }
    }
    if (best_i < 0 || best < 0.1 * s->width) break;
    const LineSegment& f = *below[best_i];
    s->floor_lines.push_back(f);
    for (std::size_t i = 0; i < below.size(); ++i) {
      if (f.DistanceToLine(below[i]->p0) < 2.5 && f.DistanceToLine(below[i]->p1) < 2.5) used[i] = true;
    }
    // The piece covers its supporters' columns, extended towards the image border away
    // from the vanishing point (a wall continues to the border).
    const double vx = s->vanishing_point ? s->vanishing_point->x() : 0.5 * s->width;
    double x0 = best_x0 - 20, x1 = best_x1 + 20;
    if (best_x1 <= vx + 5) x0 = 0;
    if (best_x0 >= vx - 5) x1 = s->width - 1;
    for (int x = std::max(0, static_cast<int>(x0)); x <= std::min(s->width - 1, static_cast<int>(x1)); ++x) {
      if (std::isnan(s->floor_y[x])) s->floor_y[x] = f.YAtColumn(x);
    }
  }
}

void FindTopLines(DoorScene* s) {
  s->top_y.assign(s->width, 0.0);
  std::vector<double> best(s->width, std::numeric_limits<double>::infinity());
  for (const auto& l : s->horizontals) {
    if (std::max(l.p0.y(), l.p1.y()) >= s->horizon_row - 2 || l.Length() < 8) continue;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min(l.p0.x(), l.p1.x()))));
    const int x1 = std::min(s->width - 1, static_cast<int>(std::floor(std::max(l.p0.x(), l.p1.x()))));
    for (int x = x0; x <= x1; ++x) {
      const double y = l.YAtColumn(x);
      if (y < best[x]) best[x] = y;
    }
  }
  for (int x = 0; x < s->width; ++x) {
    if (std::isfinite(best[x])) s->top_y[x] = best[x];
  }
}

struct Clamped {
  double x_l, x_r, y_lt, y_lb, y_rt, y_rb;
};

// The top and bottom rows of the door at column x (linear between the edges).
double TopAt(const Clamped& c, double x) {
  const double t = (x - c.x_l) / std::max(1e-9, c.x_r - c.x_l);
  return c.y_lt + t * (c.y_rt - c.y_lt);
}
double BottomAt(const Clamped& c, double x) {
  const double t = (x - c.x_l) / std::max(1e-9, c.x_r - c.x_l);
  return c.y_lb + t * (c.y_rb - c.y_lb);
}

// |grad I . n| at (x, y), the largest within one pixel across the edge (labels and edges
// differ by up to a pixel: the rendered edge against the labelled wall-plane edge); (dx, dy)
// is n rounded to a pixel step.
float GradAlong(const DoorScene& s, int x, int y, double nx, double ny, int dx, int dy) {
  float best = 0;
  for (int k = -1; k <= 1; ++k) {
    const int xx = std::clamp(x + k * dx, 0, s.width - 1);
    const int yy = std::clamp(y + k * dy, 0, s.height - 1);
    best = std::max(best, std::abs(static_cast<float>(s.gx.at<float>(yy, xx) * nx + s.gy.at<float>(yy, xx) * ny)));
  }
  return best;
}

// g1, Eq. (5.9). As written, exp(-sum |grad . n|) falls as the edges get stronger and
// with the edge length; we use 1 - exp(-mean / scale), which rises with the mean edge
// strength and is in [0, 1) as the text requires.
double EdgeGradientCue(const DoorScene& s, const Clamped& c, bool lintel) {
  double sum = 0;
  int n = 0;
  // The vertical edges from the column sums of |dI/dx| (normal (1, 0)).
  for (double x : {c.x_l, c.x_r}) {
    const double y0 = x == c.x_l ? c.y_lt : c.y_rt;
    const double y1 = x == c.x_l ? c.y_lb : c.y_rb;
    const int xi = std::clamp(static_cast<int>(std::lround(x)), 0, s.width - 1);
    const int ya = std::clamp(static_cast<int>(std::ceil(y0)), 0, s.height);
    const int yb = std::clamp(static_cast<int>(std::floor(y1)) + 1, 0, s.height);
    if (yb <= ya) continue;
    sum += s.gx_column_sum.at<float>(yb, xi) - s.gx_column_sum.at<float>(ya, xi);
    n += yb - ya;
  }
  auto horizontal_edge = [&](double ya, double yb) {
    const double len = std::hypot(c.x_r - c.x_l, yb - ya);
    const double nx = -(yb - ya) / len, ny = (c.x_r - c.x_l) / len;
    const int dx = static_cast<int>(std::lround(nx)), dy = static_cast<int>(std::lround(ny));
    for (int x = static_cast<int>(std::ceil(c.x_l)); x <= static_cast<int>(std::floor(c.x_r)); ++x) {
      const double t = (x - c.x_l) / std::max(1e-9, c.x_r - c.x_l);
      const int y = static_cast<int>(std::lround(ya + t * (yb - ya)));
      if (y < 0 || y >= s.height) continue;
      sum += GradAlong(s, x, y, nx, ny, dx, dy);
      ++n;
    }
  };
  horizontal_edge(c.y_lb, c.y_rb);
  if (lintel) horizontal_edge(c.y_lt, c.y_rt);
  if (n == 0) return 0;
  return 1.0 - std::exp(-(sum / n) / s.options.gradient_scale);
}

// g2, Eq. (5.10): tops against the topmost horizontal line between the edges, extended to
// them; y_hat = 0 when there is none (lintel occluded).
double TopEdgeCue(const DoorScene& s, const Clamped& c) {
  const double width = c.x_r - c.x_l;
  const LineSegment* top = nullptr;
  for (const auto& l : s.lintel_lines) {
    const double lx0 = std::min(l.p0.x(), l.p1.x()), lx1 = std::max(l.p0.x(), l.p1.x());
    const double overlap = std::min(lx1, c.x_r) - std::max(lx0, c.x_l);
    if (overlap < 0.5 * width) continue;
    const double ym = l.YAtColumn(0.5 * (c.x_l + c.x_r));
    if (top == nullptr || ym < top->YAtColumn(0.5 * (c.x_l + c.x_r))) top = &l;
  }
  const double yl_hat = top ? std::max(0.0, top->YAtColumn(c.x_l)) : 0.0;
  const double yr_hat = top ? std::max(0.0, top->YAtColumn(c.x_r)) : 0.0;
  const double sl = s.options.sigma_t_px;
  return std::exp(-(c.y_lt - yl_hat) * (c.y_lt - yl_hat) / (2 * sl * sl) -
                  (c.y_rt - yr_hat) * (c.y_rt - yr_hat) / (2 * sl * sl));
}

double FloorAt(const DoorScene& s, double x) {
  const int xi = std::clamp(static_cast<int>(std::lround(x)), 0, s.width - 1);
  return s.floor_y[xi];
}

// g3, Eq. (5.11): bottoms against the wall-floor boundary L_f.
double BottomEdgeCue(const DoorScene& s, const Clamped& c) {
  const double yl_hat = FloorAt(s, c.x_l), yr_hat = FloorAt(s, c.x_r);
  if (std::isnan(yl_hat) || std::isnan(yr_hat)) return 0;
  const double sb = s.options.sigma_b_px;
  return std::exp(-(c.y_lb - yl_hat) * (c.y_lb - yl_hat) / (2 * sb * sb) -
                  (c.y_rb - yr_hat) * (c.y_rb - yr_hat) / (2 * sb * sb));
}

// Calls add(bin) for the colour bin of every third pixel, in both directions, of columns
// [xa, xb] between the door's top and bottom rows.
template <typename Add>
void ForColumnBins(const DoorScene& s, const Clamped& c, double xa, double xb, Add&& add) {
  const int x0 = std::max(0, static_cast<int>(std::ceil(xa)));
  const int x1 = std::min(s.width - 1, static_cast<int>(std::floor(xb)));
  for (int x = x0; x <= x1; x += 3) {
    const double xc = std::clamp(static_cast<double>(x), c.x_l, c.x_r);
    const int y0 = std::max(0, static_cast<int>(std::ceil(TopAt(c, xc))));
    const int y1 = std::min(s.height - 1, static_cast<int>(std::floor(BottomAt(c, xc))));
    const std::uint16_t* bins = s.color_bin.ptr<std::uint16_t>() + x;
    const std::size_t step = s.color_bin.step1();
    for (int y = y0; y <= y1; y += 3) add(bins[static_cast<std::size_t>(y) * step]);
  }
}

// Bin counts and the bins that are not empty (a door's few hundred samples fill few of the
// 512 bins, so the Bhattacharyya sum runs over those only).
struct BinCounts {
  std::array<int, kColorBins> count{};
  std::array<std::uint16_t, kColorBins> filled;
  int n_filled = 0;
  int total = 0;
  void Add(std::uint16_t bin) {
    if (count[bin]++ == 0) filled[static_cast<std::size_t>(n_filled++)] = bin;
    ++total;
  }
};

// g4, Eq. (5.12): 1 - Bhattacharyya coefficient between the door's histogram and the wall
// model. Without a wall model (Sec. 5.6 builds one from a sequence) the wall is the door's
// flanks: strips half the door's width on either side, over the same rows.
double ColorCue(const DoorScene& s, const Clamped& c) {
  BinCounts door;
  ForColumnBins(s, c, c.x_l + 2, c.x_r - 2, [&](std::uint16_t b) { door.Add(b); });
  if (door.total < 4) return 0;
  // sum_b sqrt(door_b wall_b) over the door's filled bins, door_b as counts.
  auto coefficient = [&](const auto& wall) {
    double sum = 0;
    for (int k = 0; k < door.n_filled; ++k) {
      const std::uint16_t b = door.filled[static_cast<std::size_t>(k)];
      sum += std::sqrt(static_cast<double>(door.count[b]) * wall[b]);
    }
    return sum;
  };
  double bc = 0;
  if (s.wall_model) {
    bc = coefficient(*s.wall_model) / std::sqrt(static_cast<double>(door.total));
  } else {
    std::array<int, kColorBins> wall{};
    int n_wall = 0;
    auto add = [&](std::uint16_t b) {
      ++wall[b];
      ++n_wall;
    };
    const double half = 0.5 * (c.x_r - c.x_l);
    ForColumnBins(s, c, c.x_l - half, c.x_l - 3, add);
    ForColumnBins(s, c, c.x_r + 3, c.x_r + half, add);
    if (n_wall < 4) return 0;
    bc = coefficient(wall) / std::sqrt(static_cast<double>(door.total) * n_wall);
  }
  return std::clamp(1.0 - bc, 0.0, 1.0);
}

// v log v for the counts of the texture histogram, tabulated.
double CountLogCount(int v) {
  static const std::array<double, 4096> table = [] {
    std::array<double, 4096> t{};
    for (std::size_t i = 1; i < t.size(); ++i) t[i] = static_cast<double>(i) * std::log(static_cast<double>(i));
    return t;
  }();
  return v < static_cast<int>(table.size()) ? table[static_cast<std::size_t>(v)] : v * std::log(static_cast<double>(v));
}

// g5, Eq. (5.13): 1 - normalised entropy of the gradient magnitude x phase histogram of
// the door's bottom half (16 x 8 bins). (The text's eta = log(N M)^-1 with the sum's sign
// as written would not stay in [0, 1]; we divide the entropy by log(N M).)
double TextureCue(const DoorScene& s, const Clamped& c) {
  std::array<int, kTextureMagBins * kTexturePhaseBins> h{};
  int n = 0;
  const int x0 = std::max(0, static_cast<int>(std::ceil(c.x_l + 2)));
  const int x1 = std::min(s.width - 1, static_cast<int>(std::floor(c.x_r - 2)));
  const std::size_t step = s.texture_bin.step1();
  // Every other pixel in both directions: the histogram, not the pixel set, matters.
  for (int x = x0; x <= x1; x += 2) {
    const double top = TopAt(c, x), bottom = BottomAt(c, x);
    const int y0 = std::max(0, static_cast<int>(std::ceil(0.5 * (top + bottom))));
    const int y1 = std::min(s.height - 1, static_cast<int>(std::floor(bottom - 2)));
    const std::uint8_t* bins = s.texture_bin.ptr<std::uint8_t>() + x;
    for (int y = y0; y <= y1; y += 2) ++h[bins[static_cast<std::size_t>(y) * step]];
    n += y1 >= y0 ? (y1 - y0) / 2 + 1 : 0;
  }
  if (n < 8) return 0;
  // -sum (v / n) log(v / n) = log n - sum v log v / n.
  double sum = 0;
  for (int v : h) sum += CountLogCount(v);
  const double entropy = std::log(static_cast<double>(n)) - sum / n;
  return std::clamp(1.0 - entropy / std::log(static_cast<double>(kTextureMagBins * kTexturePhaseBins)), 0.0, 1.0);
}

// g6, Eq. (5.14): a Felzenszwalb region between the edges at the bottom of the door, about
// a quarter of the height to the horizon high; the best such region counts, 0 if none.
double KickPlateCue(const DoorScene& s, const Clamped& c) {
  const double width = c.x_r - c.x_l;
  const double bottom = 0.5 * (c.y_lb + c.y_rb);
  const double dy = bottom - s.horizon_row;
  if (dy <= 4 || width < 6) return 0;
  const double kx_hat = 0.5 * (c.x_l + c.x_r);  // the text's "x_r - x_l" is the centre
  const double ky_hat = bottom - 0.25 * dy;
  double best = 0;
  for (const Region& r : s.regions) {
    if (r.x0 < c.x_l - 3 || r.x1 > c.x_r + 3) continue;
    if (r.x1 - r.x0 < 0.6 * width) continue;
    if (std::abs(r.y1 - bottom) > 0.15 * dy + 3) continue;
    const double h = r.y1 - r.y0 + 1;
    if (h < 0.2 * dy || h > 0.8 * dy) continue;
    best = std::max(best, Gauss(r.cx - kx_hat, 0.25 * width) * Gauss(r.cy - ky_hat, 0.25 * dy));
  }
  return best;
}

// g7, Eq. (5.15)-(5.16): the vanishing point of the non-vertical lines inside the door
// region against that of the whole image (precomputed once per image, as an approximation
// of "outside the door": a door's few lines barely move it).
double VanishingPointCue(const DoorScene& s, const Clamped& c) {
  if (!s.vanishing_point) return 0;
  const double top = std::min(c.y_lt, c.y_rt) - 3, bottom = std::max(c.y_lb, c.y_rb) + 3;
  std::vector<Eigen::Vector3d> inside;
  for (std::size_t i = 0; i < s.horizontals.size(); ++i) {
    const LineSegment& l = s.horizontals[i];
    auto in = [&](const Eigen::Vector2d& p) {
      return p.x() >= c.x_l - 3 && p.x() <= c.x_r + 3 && p.y() >= top && p.y() <= bottom;
    };
    if (in(l.p0) && in(l.p1)) inside.push_back(s.horizontals_homogeneous[i]);
  }
  const auto v = MeanIntersection(inside);
  if (!v) return 0;
  return Gauss(v->x() - s.vanishing_point->x(), 0.1 * s.width) * Gauss(v->y() - s.vanishing_point->y(), 0.1 * s.height);
}

// g8, Eq. (5.17)-(5.19): the slim "U" (a vertical line beside a door edge, w_u from it)
// and the recession of the bottom edge above the wall-floor line.
double ConcavityCue(const DoorScene& s, const Clamped& c) {
  const double width = c.x_r - c.x_l;
  const double w_u_hat = 0.25 * width;
  double h_u = 0;
  for (int side = 0; side < 2; ++side) {
    const double xe = side == 0 ? c.x_l : c.x_r;
    const double y0 = side == 0 ? c.y_lt : c.y_rt, y1 = side == 0 ? c.y_lb : c.y_rb;
    double w_u = std::numeric_limits<double>::infinity();
    for (const auto& v : s.verticals) {
      const double overlap = std::min(v.BottomY(), y1) - std::max(v.TopY(), y0);
      if (overlap < 0.3 * (y1 - y0)) continue;
      const double d = std::abs(v.MeanX() - xe);
      if (d >= 1.0 && d <= 0.5 * width) w_u = std::min(w_u, d);
    }
    if (std::isfinite(w_u)) h_u = std::max(h_u, Gauss(w_u - w_u_hat, s.options.sigma_u_px));
  }
  const double xm = 0.5 * (c.x_l + c.x_r);
  const double y_floor = FloorAt(s, xm);
  if (std::isnan(y_floor)) return 0;
  const double y_b = BottomAt(c, xm);
  const double h_r = Gauss(y_floor - y_b - s.options.recession_px, 0.25 * width);
  return h_u * h_r;
}

// g9, Eq. (5.20): the fraction of bottom-edge columns whose vertical profile has an
// extremum near its centre standing out from the profile's ends.
double BottomGapCue(const DoorScene& s, const Clamped& c) {
  const int r = s.options.gap_profile_half_px;
  int n_b = 0, n_g = 0;
  for (int x = static_cast<int>(std::ceil(c.x_l + 2)); x <= static_cast<int>(std::floor(c.x_r - 2)); ++x) {
    if (x < 0 || x >= s.width) continue;
    const int yc = static_cast<int>(std::lround(BottomAt(c, x)));
    if (yc - r < 0 || yc + r >= s.height) continue;
    ++n_b;
    int imin = 0, imax = 0;
    double vmin = 1e9, vmax = -1e9;
    for (int k = -r; k <= r; ++k) {
      const double v = s.gray.at<std::uint8_t>(yc + k, x);
      if (v < vmin) {
        vmin = v;
        imin = k;
      }
      if (v > vmax) {
        vmax = v;
        imax = k;
      }
    }
    // An extremum, not a step: it must stand out from the profile's ends on both sides.
    const double above = 0.5 * (s.gray.at<std::uint8_t>(yc - r, x) + s.gray.at<std::uint8_t>(yc - r + 1, x));
    const double below = 0.5 * (s.gray.at<std::uint8_t>(yc + r, x) + s.gray.at<std::uint8_t>(yc + r - 1, x));
    const int tol = s.options.gap_centre_tolerance_px;
    const double c = s.options.gap_min_contrast;
    const bool dark = std::abs(imin) <= tol && vmin <= std::min(above, below) - c;
    const bool bright = std::abs(imax) <= tol && vmax >= std::max(above, below) + c;
    if (dark || bright) ++n_g;
  }
  return n_b > 0 ? static_cast<double>(n_g) / n_b : 0.0;
}

// f1, Eq. (5.5), and f2, Eq. (5.6)-(5.7), through the floor homography; without it the
// uncalibrated variant: rho from the image alone with the door taken parallel to the
// image plane (x~ = x_l), the horizon from the vanishing point, hinged on the right (f2)
// or on the left (f1).
void PriorCues(const DoorScene& s, const Clamped& c, double* f1, double* f2) {
  *f1 = *f2 = 0;
  const double dyl = c.y_lb - s.horizon_row, dyr = c.y_rb - s.horizon_row;
  if (dyl <= 1 || dyr <= 1) return;  // bottoms must be on the floor, below the horizon
  const CueOptions& o = s.options;
  if (!s.calibration) {
    const double rho_l = (c.x_r - c.x_l) / dyl, rho_r = (c.x_r - c.x_l) / dyr;
    *f1 = Gauss(rho_l - o.rho_hat_uncalibrated, o.sigma_rho);
    *f2 = Gauss(rho_r - o.rho_hat_uncalibrated, o.sigma_rho);
    return;
  }
  const Eigen::Matrix3d& Hinv = s.floor_from_image;
  const Eigen::Vector3d pl = Hinv * Eigen::Vector3d(c.x_l, c.y_lb, 1);
  const Eigen::Vector3d pr = Hinv * Eigen::Vector3d(c.x_r, c.y_rb, 1);
  if (std::abs(pl.z()) < 1e-12 || std::abs(pr.z()) < 1e-12) return;
  const Eigen::Vector2d ql = pl.hnormalized(), qr = pr.hnormalized();
  const double w = (ql - qr).norm();
  *f1 = Gauss(w - o.w_hat_m, o.sigma_w_m);
  // The circle of radius w about the hinge (right bottom) on the floor, C, seen in the
  // image as the conic E = H^-T C H^-1; where it crosses row y_rb left of x_r is x~.
  Eigen::Matrix3d C;
  C << 1, 0, -qr.x(), 0, 1, -qr.y(), -qr.x(), -qr.y(), qr.squaredNorm() - w * w;
  const Eigen::Matrix3d E = Hinv.transpose() * C * Hinv;
  const double v = c.y_rb;
  // (u, v, 1) E (u, v, 1)^T = a u^2 + b u + k.
  const double a = E(0, 0);
  const double b = 2 * (E(0, 1) * v + E(0, 2));
  const double k = E(1, 1) * v * v + 2 * E(1, 2) * v + E(2, 2);
  const double disc = b * b - 4 * a * k;
  if (std::abs(a) < 1e-15 || disc < 0) return;
  const double u1 = (-b - std::sqrt(disc)) / (2 * a), u2 = (-b + std::sqrt(disc)) / (2 * a);
  const double x_tilde = std::min(u1, u2);
  if (!(x_tilde < c.x_r)) return;
  const double rho = (c.x_r - x_tilde) / dyr;  // Eq. (5.7)
  const double rho_hat = o.rho_hat > 0 ? o.rho_hat : o.w_hat_m / s.calibration->camera_height_m;
  *f2 = Gauss(rho - rho_hat, o.sigma_rho);
}

}  // namespace

DoorScene BuildDoorScene(const cv::Mat& image, const std::optional<FloorCalibration>& calibration,
                         const CueOptions& options) {
  if (image.empty()) throw InputError("door scene: the image is empty");
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    throw InputError("door scene: the image must be 8-bit BGR or grey");
  }
  DoorScene s;
  s.options = options;
  s.width = image.cols;
  s.height = image.rows;
  cv::Mat bgr;
  if (image.channels() == 1) {
    s.gray = image.clone();
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = image;
    cv::cvtColor(image, s.gray, cv::COLOR_BGR2GRAY);
  }
  s.lines = DetectLines(options.colour_edges ? bgr : s.gray, options.lines);  // throws for a too small image
  GaussianDerivative(s.gray, &s.gx, &s.gy);
  // |dI/dx|, the largest within one pixel across (see GradAlong), summed down each column.
  s.gx_column_sum = cv::Mat::zeros(s.height + 1, s.width, CV_32F);
  for (int y = 0; y < s.height; ++y) {
    const float* g = s.gx.ptr<float>(y);
    const float* above = s.gx_column_sum.ptr<float>(y);
    float* out = s.gx_column_sum.ptr<float>(y + 1);
    for (int x = 0; x < s.width; ++x) {
      float m = std::abs(g[x]);
      if (x > 0) m = std::max(m, std::abs(g[x - 1]));
      if (x + 1 < s.width) m = std::max(m, std::abs(g[x + 1]));
      out[x] = above[x] + m;
    }
  }
  s.texture_bin.create(s.height, s.width, CV_8U);
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const double gx = s.gx.at<float>(y, x), gy = s.gy.at<float>(y, x);
      const double mag = std::hypot(gx, gy);
      const int mi = std::min(kTextureMagBins - 1, static_cast<int>(mag / options.texture_max_gradient * kTextureMagBins));
      double phase = std::atan2(gy, gx);
      if (phase < 0) phase += kPi;
      const int pi = std::min(kTexturePhaseBins - 1, static_cast<int>(phase / kPi * kTexturePhaseBins));
      s.texture_bin.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(mi * kTexturePhaseBins + pi);
    }
  }

  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);  // H in [0, 180), S, V in [0, 256)
  s.color_bin.create(s.height, s.width, CV_16U);
  for (int y = 0; y < s.height; ++y) {
    const auto* p = hsv.ptr<cv::Vec3b>(y);
    auto* q = s.color_bin.ptr<std::uint16_t>(y);
    for (int x = 0; x < s.width; ++x) {
      const int h = std::min(7, p[x][0] * 8 / 180), sat = p[x][1] / 32, val = p[x][2] / 32;
      q[x] = static_cast<std::uint16_t>((h * 8 + sat) * 8 + val);
    }
  }

  // OpenCV ximgproc's Felzenszwalb segmentation, in linear time (image/graph_segmentation.h).
  int region_count = 0;
  s.region_label = image::SegmentGraph(
      bgr, {options.felzenszwalb_sigma, options.felzenszwalb_k, options.felzenszwalb_min_size}, &region_count);
  s.regions.assign(static_cast<std::size_t>(region_count), Region{s.width, s.height, -1, -1, 0, 0, 0});
  for (int y = 0; y < s.height; ++y) {
    const auto* l = s.region_label.ptr<int>(y);
    for (int x = 0; x < s.width; ++x) {
      Region& r = s.regions[l[x]];
      r.x0 = std::min(r.x0, x);
      r.y0 = std::min(r.y0, y);
      r.x1 = std::max(r.x1, x);
      r.y1 = std::max(r.y1, y);
      r.cx += x;
      r.cy += y;
      ++r.area;
    }
  }
  for (Region& r : s.regions) {
    if (r.area > 0) {
      r.cx /= r.area;
      r.cy /= r.area;
    }
  }

  for (const auto& l : s.lines) {
    const double deg = l.DegreesFromVertical();
    if (deg <= options.door_lines.max_degrees_from_vertical) s.verticals.push_back(l);
    if (deg >= 60) s.horizontals.push_back(l);
  }
  for (const auto& l : s.horizontals) s.horizontals_homogeneous.push_back(l.Homogeneous());
  std::vector<Eigen::Vector3d> non_vertical;
  for (const auto& l : s.lines) {
    if (l.DegreesFromVertical() > 20 && l.Length() >= 10) non_vertical.push_back(l.Homogeneous());
  }
  s.vanishing_point = MeanIntersection(non_vertical);
  if (calibration) {
    s.calibration = calibration;
    s.floor_from_image = calibration->image_from_floor.inverse();
    // The floor's line at infinity in the image: l = H^-T (0, 0, 1); its row at the centre.
    const Eigen::Vector3d l = s.floor_from_image.transpose() * Eigen::Vector3d(0, 0, 1);
    const double xc = 0.5 * (s.width - 1);
    s.horizon_row = std::abs(l.y()) > 1e-12 ? -(l.x() * xc + l.z()) / l.y() : 0.5 * (s.height - 1);
  } else if (s.vanishing_point && s.vanishing_point->y() > 0.2 * s.height && s.vanishing_point->y() < 0.8 * s.height &&
             std::abs(s.vanishing_point->x() - 0.5 * s.width) < s.width) {
    s.horizon_row = s.vanishing_point->y();
  } else {
    s.horizon_row = 0.5 * (s.height - 1);
  }
  for (const auto& l : s.horizontals) {
    if (l.DegreesFromVertical() >= 70 && l.BottomY() < s.horizon_row) s.lintel_lines.push_back(l);
  }
  s.candidates = DoorCandidateLines(s.lines, s.horizon_row, s.height, options.door_lines);
  FindFloorLines(&s);
  FindTopLines(&s);
  return s;
}

CueVector ComputeCues(const DoorScene& s, const DoorHypothesis& d) {
  CueVector cues{};
  if (!(d.x_r - d.x_l >= 4) || !std::isfinite(d.x_l + d.x_r + d.y_lt + d.y_lb + d.y_rt + d.y_rb)) return cues;
  Clamped c{d.x_l, d.x_r, std::max(0.0, d.y_lt), std::min(s.height - 1.0, d.y_lb),
            std::max(0.0, d.y_rt), std::min(s.height - 1.0, d.y_rb)};
  if (c.y_lb - c.y_lt < 4 || c.y_rb - c.y_rt < 4) return cues;
  const bool lintel = d.y_lt > 0.5 && d.y_rt > 0.5;
  PriorCues(s, c, &cues[0], &cues[1]);
  cues[2] = EdgeGradientCue(s, c, lintel);
  cues[3] = TopEdgeCue(s, c);
  cues[4] = BottomEdgeCue(s, c);
  cues[5] = ColorCue(s, c);
  cues[6] = TextureCue(s, c);
  cues[7] = KickPlateCue(s, c);
  cues[8] = VanishingPointCue(s, c);
  cues[9] = ConcavityCue(s, c);
  cues[10] = BottomGapCue(s, c);
  return cues;
}

ColorHistogram DoorColorHistogram(const DoorScene& s, const DoorHypothesis& d) {
  ColorHistogram h{};
  double n = 0;
  Clamped c{d.x_l, d.x_r, std::max(0.0, d.y_lt), std::min(s.height - 1.0, d.y_lb),
            std::max(0.0, d.y_rt), std::min(s.height - 1.0, d.y_rb)};
  ForColumnBins(s, c, c.x_l + 2, c.x_r - 2, [&](std::uint16_t b) {
    h[b] += 1.0f;
    n += 1;
  });
  if (n > 0) {
    for (float& v : h) v = static_cast<float>(v / n);
  }
  return h;
}

}  // namespace otsv::doors
