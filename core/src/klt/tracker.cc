#include "otsv/klt/tracker.h"

#include <Eigen/Core>
#include <Eigen/Cholesky>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace otsv::klt {
namespace {

// Stopping threshold of the levels above the finest, in pixels of that level.
constexpr double kCoarseEpsilonPx = 0.05;

// Bilinear interpolation of Eq. (A.13) at one point, borders replicated.
inline float SampleClamped(const cv::Mat& img, float x, float y) {
  const int w = img.cols, h = img.rows;
  x = std::clamp(x, 0.0f, static_cast<float>(w - 1));
  y = std::clamp(y, 0.0f, static_cast<float>(h - 1));
  const int x0 = std::min(static_cast<int>(x), w - 2 >= 0 ? w - 2 : 0);
  const int y0 = std::min(static_cast<int>(y), h - 2 >= 0 ? h - 2 : 0);
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y1);
  return (1 - ax) * (1 - ay) * r0[x0] + ax * (1 - ay) * r0[x1] + (1 - ax) * ay * r1[x0] +
         ax * ay * r1[x1];
}

// Samples an n x n grid centred at (cx, cy) with unit spacing into out (row major). All
// samples share one fractional offset, so the weights of Eq. (A.13) are computed once; the
// slow clamped path is taken only near the border.
// The helpers below take the patch side as a template argument when it is known at compile
// time (kN > 0; the default 7x7 window), so that the compiler unrolls and vectorises their
// short loops, and at run time otherwise (kN = 0).
template <int kN>
void SamplePatch(const cv::Mat& img, float cx, float cy, int n_run, float* __restrict out) {
  const int n = kN > 0 ? kN : n_run;
  const int half = n / 2;
  const float fx = std::floor(cx), fy = std::floor(cy);
  const int x0 = static_cast<int>(fx) - half, y0 = static_cast<int>(fy) - half;
  const float ax = cx - fx, ay = cy - fy;
  if (x0 >= 0 && y0 >= 0 && x0 + n < img.cols && y0 + n < img.rows) {
    const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay,
                w11 = ax * ay;
    for (int j = 0; j < n; ++j) {
      const float* __restrict r0 = img.ptr<float>(y0 + j) + x0;
      const float* __restrict r1 = img.ptr<float>(y0 + j + 1) + x0;
      float* __restrict o = out + j * n;
      for (int i = 0; i < n; ++i) {
        o[i] = w00 * r0[i] + w01 * r0[i + 1] + w10 * r1[i] + w11 * r1[i + 1];
      }
    }
    return;
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      out[j * n + i] = SampleClamped(img, cx + static_cast<float>(i - half),
                                     cy + static_cast<float>(j - half));
    }
  }
}

// Central-difference gradients of the inner (n-2) x (n-2) part of an n x n patch, in grey
// levels per pixel. (A Scharr stencil, which OpenCV's tracker uses, was measured too: it
// lost survival in every brightness condition of `otsv bench klt` on the real images, by
// 0.014 on average, and gained nothing on the synthetic or held-out ones.)
template <int kN>
void PatchGradients(const float* __restrict patch, int n_run, float* __restrict gx,
                    float* __restrict gy) {
  const int n = kN > 0 ? kN : n_run;
  const int m = n - 2;
  for (int j = 0; j < m; ++j) {
    const float* up = patch + j * n + 1;
    const float* mid = up + n;
    const float* down = mid + n;
    for (int i = 0; i < m; ++i) {
      gx[j * m + i] = 0.5f * (mid[i + 1] - mid[i - 1]);
      gy[j * m + i] = 0.5f * (down[i] - up[i]);
    }
  }
}

struct Moments {
  double mean = 0, mean_sq = 0;
};

// E(.) and E(.^2) over the (2r+1)^2 pixels around the nearest pixel to c, clipped to the
// image.
Moments BoxMoments(const cv::Mat& img, cv::Point2f c, int r) {
  const int cx = cvRound(c.x), cy = cvRound(c.y);
  const int x0 = std::max(cx - r, 0), x1 = std::min(cx + r, img.cols - 1);
  const int y0 = std::max(cy - r, 0), y1 = std::min(cy + r, img.rows - 1);
  if (x0 > x1 || y0 > y1) return {};
  double s = 0, s2 = 0;
  for (int y = y0; y <= y1; ++y) {
    const float* row = img.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      s += row[x];
      s2 += static_cast<double>(row[x]) * row[x];
    }
  }
  const double count = static_cast<double>(x1 - x0 + 1) * (y1 - y0 + 1);
  return {s / count, s2 / count};
}

// E(.) and E(.^2) over the inner (n-2) x (n-2) part of an n x n patch.
template <int kN>
Moments InnerMoments(const float* patch, int n_run) {
  const int n = kN > 0 ? kN : n_run;
  const int m = n - 2;
  double s = 0, s2 = 0;
  for (int j = 0; j < m; ++j) {
    const float* row = patch + (j + 1) * n + 1;
    for (int i = 0; i < m; ++i) {
      s += row[i];
      s2 += static_cast<double>(row[i]) * row[i];
    }
  }
  const double count = static_cast<double>(m) * m;
  return {s / count, s2 / count};
}

// alpha and beta of Sec. 3.2 for one window.
void SolveGainBias(GainModel model, const Moments& i, const Moments& j, float* alpha,
                   float* beta) {
  constexpr double kMinAlpha = 0.1, kMaxAlpha = 10.0;
  double a = 1.0;
  switch (model) {
    case GainModel::kNone:
      *alpha = 1.0f;
      *beta = 0.0f;
      return;
    case GainModel::kDissertation:
      // E(I^2) = alpha^2 E(J^2), then E(I) = alpha E(J) + beta.
      if (j.mean_sq > 1e-9) a = std::sqrt(i.mean_sq / j.mean_sq);
      break;
    case GainModel::kMeanStd: {
      const double var_i = std::max(i.mean_sq - i.mean * i.mean, 0.0);
      const double var_j = std::max(j.mean_sq - j.mean * j.mean, 0.0);
      if (var_j > 1e-6) a = std::sqrt(var_i / var_j);
      break;
    }
  }
  a = std::clamp(a, kMinAlpha, kMaxAlpha);
  *alpha = static_cast<float>(a);
  *beta = static_cast<float>(i.mean - a * j.mean);
}

// Smaller eigenvalue of a symmetric 2x2 matrix, Eq. (A.15).
inline double MinEigenvalue(double gxx, double gxy, double gyy) {
  return 0.5 * (gxx + gyy - std::sqrt((gxx - gyy) * (gxx - gyy) + 4.0 * gxy * gxy));
}

inline bool InsideWithMargin(const cv::Mat& img, cv::Point2f p, float margin) {
  return p.x >= margin && p.y >= margin && p.x <= static_cast<float>(img.cols - 1) - margin &&
         p.y <= static_cast<float>(img.rows - 1) - margin;
}

// T of Eq. (A.20) from the gradients of I's w x w window, factorised.
void BuildAffineNormalMatrix(const float* i_gx, const float* i_gy, int w,
                             Eigen::LDLT<Eigen::Matrix<float, 6, 6>>* ldlt) {
  const int h = w / 2;
  // Steepest-descent rows (x gx, y gx, x gy, y gy, gx, gy) and T = sum row row^T, lower
  // triangle accumulated by hand (a rank update per pixel through Eigen does not inline).
  float t_sum[21] = {};
  for (int j = 0; j < w; ++j) {
    for (int i = 0; i < w; ++i) {
      const std::size_t g = static_cast<std::size_t>(j * w + i);
      const float x = static_cast<float>(i - h), y = static_cast<float>(j - h);
      const float gx = i_gx[g], gy = i_gy[g];
      const float row[6] = {x * gx, y * gx, x * gy, y * gy, gx, gy};
      int k = 0;
      for (int r = 0; r < 6; ++r) {
        for (int c = 0; c <= r; ++c) t_sum[k++] += row[r] * row[c];
      }
    }
  }
  Eigen::Matrix<float, 6, 6> T;
  for (int r = 0, k = 0; r < 6; ++r) {
    for (int c = 0; c <= r; ++c, ++k) T(r, c) = T(c, r) = t_sum[k];
  }

  ldlt->compute(T);
}

}  // namespace

std::string_view ToString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTracked: return "tracked";
    case TrackStatus::kOutOfImage: return "out_of_image";
    case TrackStatus::kSmallEigenvalue: return "small_eigenvalue";
    case TrackStatus::kNoConvergence: return "no_convergence";
    case TrackStatus::kHighResidue: return "high_residue";
  }
  return "unknown";
}

std::string_view ToString(GainModel model) {
  switch (model) {
    case GainModel::kNone: return "none";
    case GainModel::kDissertation: return "dissertation";
    case GainModel::kMeanStd: return "mean_std";
  }
  return "unknown";
}

bool TrackerOptions::Check(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (window_size < 3 || window_size % 2 == 0 || window_size > 63) {
    return fail("window_size must be odd, 3..63");
  }
  if (affine_window_size < 3 || affine_window_size % 2 == 0 || affine_window_size > 63) {
    return fail("affine_window_size must be odd, 3..63");
  }
  if (pyramid_levels < 0 || pyramid_levels > 8) return fail("pyramid_levels must be 0..8");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(epsilon_px > 0)) return fail("epsilon_px must be > 0");
  if (!(min_eigenvalue >= 0)) return fail("min_eigenvalue must be >= 0");
  if (affine_iterations < 1) return fail("affine_iterations must be >= 1");
  if (!(max_residue > 0)) return fail("max_residue must be > 0");
  return true;
}

Tracker::Tracker(const TrackerOptions& options) : options_(options) {
  const int n = std::max(options_.window_size, options_.affine_window_size) + 2;
  const auto area = static_cast<std::size_t>(n * n);
  for (auto* v : {&i_patch_, &j_patch_, &i_gx_, &i_gy_, &j_gx_, &j_gy_}) v->assign(area, 0.0f);
}

void Tracker::Track(const image::Pyramid& prev, const image::Pyramid& next,
                    std::span<const cv::Point2f> prev_pts, std::span<TrackResult> results,
                    std::span<const cv::Point2f> initial_guess) {
  CV_Assert(results.size() == prev_pts.size());
  CV_Assert(initial_guess.empty() || initial_guess.size() == prev_pts.size());
  CV_Assert(prev.num_levels() > options_.pyramid_levels &&
            next.num_levels() > options_.pyramid_levels);
  CV_Assert(prev.level(0).size() == next.level(0).size());
  const bool window7 = options_.window_size == 7;
  for (std::size_t k = 0; k < prev_pts.size(); ++k) {
    const cv::Point2f guess = initial_guess.empty() ? prev_pts[k] : initial_guess[k];
    results[k] = window7 ? TrackOne<7>(prev, next, prev_pts[k], guess)
                         : TrackOne<0>(prev, next, prev_pts[k], guess);
  }
}

template <int kW>
TrackResult Tracker::TrackOne(const image::Pyramid& prev, const image::Pyramid& next,
                              cv::Point2f p, cv::Point2f guess) {
  constexpr int kN = kW > 0 ? kW + 2 : 0;
  TrackResult result;
  const int w = kW > 0 ? kW : options_.window_size;
  const int n = w + 2;  // one pixel of border for the gradient stencil
  const int area = w * w;
  const int top = options_.pyramid_levels;
  const bool use_gain = options_.gain_model != GainModel::kNone;
  const double min_eig = options_.min_eigenvalue * area;
  const double eps2 = options_.epsilon_px * options_.epsilon_px;

  // d at the coarsest level from the initial guess; Eq. (A.23) doubles it level to level.
  const float top_scale = 1.0f / static_cast<float>(1 << top);
  cv::Point2f d = (guess - p) * top_scale;
  float alpha = 1.0f, beta = 0.0f;

  for (int level = top; level >= 0; --level) {
    const cv::Mat& I = prev.level(level);
    const cv::Mat& J = next.level(level);
    const float scale = 1.0f / static_cast<float>(1 << level);
    const cv::Point2f p_i = p * scale;

    // The I-window stays at p: sample it and its gradients once per level.
    SamplePatch<kN>(I, p_i.x, p_i.y, n, i_patch_.data());
    PatchGradients<kN>(i_patch_.data(), n, i_gx_.data(), i_gy_.data());
    const Moments mi = use_gain ? InnerMoments<kN>(i_patch_.data(), n) : Moments{};

    // Sec. 3.2 solves alpha and beta per window. At the coarsest level, where the window
    // starts far from its match, re-solving them at every step cancels the windows' mean
    // difference, the strongest cue of the first alignment, and features slide off. There a
    // first phase holds alpha and beta at the values of the (2w+1)^2 neighbourhoods of p and
    // of the initial guess; once it has converged the per-window estimate takes over.
    // When it was introduced, on the real images of `otsv bench klt` (default settings), it
    // raised survival at gain 1.0 from 0.899 to 0.903 and under the vignetting ramp from
    // 0.861 to 0.884 (with the Scharr gradients of that time).
    bool fixed_photometry = use_gain && level == top;
    if (fixed_photometry) {
      SolveGainBias(options_.gain_model, BoxMoments(I, p_i, w), BoxMoments(J, p_i + d, w),
                    &alpha, &beta);
    }
    bool converged = false;
    int k = 0;
    double prev_dx = 0, prev_dy = 0;
    // Coarse levels only seed the next one, whose error is twice theirs anyway, so they stop
    // at a looser threshold; the accuracy threshold applies at the finest level.
    const double level_eps2 =
        level == 0 ? eps2 : std::max(eps2, kCoarseEpsilonPx * kCoarseEpsilonPx);
    for (; k < options_.max_iterations; ++k) {
      const cv::Point2f p_j = p_i + d;
      // Far outside the image there is nothing to match, at any level.
      if (!InsideWithMargin(J, p_j, -static_cast<float>(w))) {
        result.status = TrackStatus::kOutOfImage;
        result.pt = p + d * static_cast<float>(1 << level);
        return result;
      }
      SamplePatch<kN>(J, p_j.x, p_j.y, n, j_patch_.data());
      PatchGradients<kN>(j_patch_.data(), n, j_gx_.data(), j_gy_.data());
      if (use_gain && !fixed_photometry) {
        SolveGainBias(options_.gain_model, mi, InnerMoments<kN>(j_patch_.data(), n), &alpha, &beta);
      }

      // Z = sum g g^T, e = sum g [I - (alpha J + beta)], g = (grad I + alpha grad J) / 2.
      double zxx = 0, zxy = 0, zyy = 0, ex = 0, ey = 0;
      for (int j = 0; j < w; ++j) {
        const float* ip = i_patch_.data() + (j + 1) * n + 1;
        const float* jp = j_patch_.data() + (j + 1) * n + 1;
        const float* igx = i_gx_.data() + j * w;
        const float* igy = i_gy_.data() + j * w;
        const float* jgx = j_gx_.data() + j * w;
        const float* jgy = j_gy_.data() + j * w;
        float sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0;
        for (int i = 0; i < w; ++i) {
          const float gx = 0.5f * (igx[i] + alpha * jgx[i]);
          const float gy = 0.5f * (igy[i] + alpha * jgy[i]);
          const float r = ip[i] - (alpha * jp[i] + beta);
          sxx += gx * gx;
          sxy += gx * gy;
          syy += gy * gy;
          sx += gx * r;
          sy += gy * r;
        }
        zxx += sxx;
        zxy += sxy;
        zyy += syy;
        ex += sx;
        ey += sy;
      }
      if (MinEigenvalue(zxx, zxy, zyy) < min_eig) {
        // A weak window at a coarse level (blurred texture, or the border) only ends that
        // level's refinement, as in Bouguet's implementation; at the finest level the
        // feature is lost, out of the image when its window left it.
        if (level > 0) break;
        result.status = InsideWithMargin(J, p_j, static_cast<float>(w / 2 + 1))
                            ? TrackStatus::kSmallEigenvalue
                            : TrackStatus::kOutOfImage;
        result.pt = p + d;
        return result;
      }
      const double det = zxx * zyy - zxy * zxy;
      const double dx = (zyy * ex - zxy * ey) / det;
      const double dy = (zxx * ey - zxy * ex) / det;
      d.x += static_cast<float>(dx);
      d.y += static_cast<float>(dy);
      // A step that undoes the previous one oscillates about the minimum: take the middle.
      const bool oscillating = k > 0 && std::abs(dx + prev_dx) < options_.epsilon_px &&
                               std::abs(dy + prev_dy) < options_.epsilon_px;
      if (oscillating) {
        d.x -= static_cast<float>(0.5 * dx);
        d.y -= static_cast<float>(0.5 * dy);
      }
      prev_dx = dx;
      prev_dy = dy;
      if (oscillating || dx * dx + dy * dy < level_eps2) {
        if (fixed_photometry) {  // end of the first phase, go on with per-window alpha, beta
          fixed_photometry = false;
          prev_dx = prev_dy = 0;
          continue;
        }
        converged = true;
        ++k;
        break;
      }
    }
    if (level == 0) {
      result.iterations = static_cast<std::uint8_t>(std::min(k, 255));
      if (!converged) {
        result.pt = p + d;
        result.status = InsideWithMargin(J, p_i + d, static_cast<float>(w / 2 + 1))
                            ? TrackStatus::kNoConvergence
                            : TrackStatus::kOutOfImage;
        return result;
      }
    } else {
      d *= 2.0f;  // Eq. (A.23)
    }
  }

  result.pt = p + d;
  result.gain = alpha;
  result.bias = beta;
  const float margin = static_cast<float>(std::max(w, options_.affine_window_size) / 2 + 1);
  if (!InsideWithMargin(next.level(0), result.pt, margin)) {
    result.status = TrackStatus::kOutOfImage;
    return result;
  }
  if (options_.affine_check) {
    result.residue = AffineResidue(prev.level(0), next.level(0), p, result.pt);
    if (!(result.residue <= options_.max_residue)) result.status = TrackStatus::kHighResidue;
  }
  return result;
}

// Appendix A.3: fit the affine model J(t + A w) to I(p_i + w), A = identity + D (the six
// parameters z of Eq. A.19), with the same gain/bias model, and return the mean absolute
// residue of Eq. (A.18). The tracked position itself is not changed: as the appendix
// argues, the affine model only serves for rejection.
//
// Solved by inverse-compositional Gauss-Newton (Baker and Matthews): the normal matrix T of
// Eq. (A.20) is built from the gradients of I's window once, so an iteration only warps J's
// window and accumulates the vector a of Eq. (A.21). This gives the same minimiser as the
// forward formulation at a fraction of the cost.
float Tracker::AffineResidue(const cv::Mat& I, const cv::Mat& J, cv::Point2f p_i,
                             cv::Point2f p_j) {
  const int w = options_.affine_window_size;
  const int n = w + 2;
  const int h = w / 2;
  const int area = w * w;
  const bool use_gain = options_.gain_model != GainModel::kNone;

  SamplePatch<0>(I, p_i.x, p_i.y, n, i_patch_.data());
  const Moments mi = use_gain ? InnerMoments<0>(i_patch_.data(), n) : Moments{};

  // Warp u = t + A w for window offsets w.
  float a00 = 1, a01 = 0, a10 = 0, a11 = 1;
  float tx = p_j.x, ty = p_j.y;
  float alpha = 1.0f, beta = 0.0f;
  float residue = std::numeric_limits<float>::infinity();
  Eigen::LDLT<Eigen::Matrix<float, 6, 6>> ldlt;
  float* warped = j_patch_.data();  // w x w samples of J(t + A w)
  const float max_x = static_cast<float>(J.cols - 1), max_y = static_cast<float>(J.rows - 1);

  for (int it = 0; it < options_.affine_iterations; ++it) {
    // Sample J over the warped window; unchecked when all four corners are inside.
    bool inside = true;
    for (const float cx : {-h, h}) {
      for (const float cy : {-h, h}) {
        const float u = tx + a00 * cx + a01 * cy, v = ty + a10 * cx + a11 * cy;
        inside = inside && u >= 0 && v >= 0 && u < max_x && v < max_y;
      }
    }
    for (int j = 0; j < w; ++j) {
      const float y = static_cast<float>(j - h);
      float u = tx - a00 * h + a01 * y, v = ty - a10 * h + a11 * y;
      float* out = warped + j * w;
      for (int i = 0; i < w; ++i, u += a00, v += a10) {
        if (!inside) {
          out[i] = SampleClamped(J, u, v);
          continue;
        }
        const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
        const float ax = u - static_cast<float>(x0), ay = v - static_cast<float>(y0);
        const float* r0 = J.ptr<float>(y0) + x0;
        const float* r1 = J.ptr<float>(y0 + 1) + x0;
        out[i] = (1 - ay) * (r0[0] + ax * (r0[1] - r0[0])) + ay * (r1[0] + ax * (r1[1] - r1[0]));
      }
    }
    if (use_gain) {
      double s = 0, s2 = 0;
      for (int k = 0; k < area; ++k) {
        s += warped[k];
        s2 += static_cast<double>(warped[k]) * warped[k];
      }
      // The check always normalises gain and bias exactly (mean and standard deviation):
      // with the literal equations of Sec. 3.2 a bias leaves a contrast error that the
      // affine terms would absorb as a zoom, inflating the residue of good features.
      SolveGainBias(GainModel::kMeanStd, mi, {s / area, s2 / area}, &alpha, &beta);
    }
    // a = sum row * (alpha J(W) + beta - I): the inverse-compositional error of Eq. (A.21),
    // from the gradients of I's window; `gradients` says whether they are computed yet.
    auto accumulate = [&](bool gradients) {
      Eigen::Matrix<float, 6, 1> acc = Eigen::Matrix<float, 6, 1>::Zero();
      float sum = 0.0f;
      for (int j = 0; j < w; ++j) {
        const float* ip = i_patch_.data() + (j + 1) * n + 1;
        const float* jp = warped + j * w;
        const float y = static_cast<float>(j - h);
        for (int i = 0; i < w; ++i) {
          const float e = alpha * jp[i] + beta - ip[i];
          sum += std::abs(e);
          if (!gradients) continue;
          const std::size_t g = static_cast<std::size_t>(j * w + i);
          const float x = static_cast<float>(i - h);
          const float ex = i_gx_[g] * e, ey = i_gy_[g] * e;
          acc[0] += x * ex;
          acc[1] += y * ex;
          acc[2] += x * ey;
          acc[3] += y * ey;
          acc[4] += ex;
          acc[5] += ey;
        }
      }
      return std::pair{acc, sum};
    };
    // The affine model contains the translation one, so the residue can only go down from
    // the first iterate: a window that already passes needs no affine fit. The decision
    // is the same as after a full fit; the fit (and the gradients it needs) runs only for
    // windows that might fail.
    auto [a, abs_sum] = accumulate(/*gradients=*/it > 0);
    residue = std::min(residue, abs_sum / static_cast<float>(area));
    if (residue <= options_.max_residue) break;
    if (it == 0) {
      PatchGradients<0>(i_patch_.data(), n, i_gx_.data(), i_gy_.data());
      BuildAffineNormalMatrix(i_gx_.data(), i_gy_.data(), w, &ldlt);
      a = accumulate(/*gradients=*/true).first;
    }
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::Matrix<float, 6, 1> z = ldlt.solve(a);
    if (!z.allFinite()) break;
    // Compose with the inverse increment: A <- A B^-1, t <- t - A B^-1 dt, B = I + dA.
    const float b00 = 1 + z[0], b01 = z[1], b10 = z[2], b11 = 1 + z[3];
    const float det_b = b00 * b11 - b01 * b10;
    if (!(std::abs(det_b) > 1e-3f)) break;
    const float i00 = b11 / det_b, i01 = -b01 / det_b, i10 = -b10 / det_b, i11 = b00 / det_b;
    const float n00 = a00 * i00 + a01 * i10, n01 = a00 * i01 + a01 * i11;
    const float n10 = a10 * i00 + a11 * i10, n11 = a10 * i01 + a11 * i11;
    tx -= n00 * z[4] + n01 * z[5];
    ty -= n10 * z[4] + n11 * z[5];
    a00 = n00;
    a01 = n01;
    a10 = n10;
    a11 = n11;
    const float det_a = a00 * a11 - a01 * a10;
    if (!(det_a > 0.25f && det_a < 4.0f)) break;  // a degenerate warp: keep the residue
    // Converged enough for a residue: the warp moves the window corners by < 0.05 px.
    if (z.head<4>().squaredNorm() * static_cast<float>(h * h) + z.tail<2>().squaredNorm() < 2.5e-3f) break;
  }
  return residue;
}

}  // namespace otsv::klt
