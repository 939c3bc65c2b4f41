#include "otsv/person/affine_motion.h"

#include <Eigen/Dense>

#include <algorithm>
#include <random>

namespace otsv::person {

bool RansacOptions::Check(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (sample_size < 4) return fail("ransac sample_size must be >= 4 (H has 12 unknowns)");
  if (iterations < 1) return fail("ransac iterations must be >= 1");
  if (!(epsilon_h > 0)) return fail("epsilon_h must be > 0");
  if (!(min_sample_spacing_px >= 0)) return fail("min_sample_spacing_px must be >= 0");
  if (!(max_sample_radius_px >= 0) || !(ridge >= 0)) return fail("max_sample_radius_px and ridge must be >= 0");
  return true;
}

Affine3 FitAffine3(std::span<const FeatureMotion> motions, std::span<const int> indices, double ridge) {
  // Eq. (4.2): H^T = [F_{t+1} F_{t+1}^T]^{-1} F_{t+1} F_t^T, the least-squares solution of
  // F_{t+1}^T H^T = F_t^T. Ours: a small ridge pulls the linear part towards the identity
  // (translation is free). A group of five features on one person has nearly one
  // disparity, so the d column is nearly the constant one, and the plain solution fits
  // noise with huge d coefficients; the ridge leaves well-determined coefficients as they
  // are (their curvature is orders of magnitude larger) and keeps the others at "d stays d".
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Matrix<double, 4, 3> atb = Eigen::Matrix<double, 4, 3>::Zero();
  for (int idx : indices) {
    const FeatureMotion& m = motions[static_cast<std::size_t>(idx)];
    const Eigen::Vector4d a(m.cur.x(), m.cur.y(), m.cur.z(), 1.0);
    ata += a * a.transpose();
    atb += a * m.prev.transpose();
  }
  Eigen::Matrix<double, 4, 3> prior = Eigen::Matrix<double, 4, 3>::Zero();
  prior.topRows<3>().setIdentity();
  for (int k = 0; k < 3; ++k) {
    ata(k, k) += ridge;
    atb.row(k) += ridge * prior.row(k);
  }
  const Eigen::Matrix<double, 4, 3> ht = ata.completeOrthogonalDecomposition().solve(atb);
  return ht.transpose();
}

double AffineResidual(const Affine3& h, const FeatureMotion& m) {
  return (h.leftCols<3>() * m.cur + h.col(3) - m.prev).norm();  // Eq. (4.4)
}

RansacResult RansacAffine3(std::span<const FeatureMotion> motions, std::span<const int> candidates,
                           const RansacOptions& o) {
  RansacResult best;
  const int n = static_cast<int>(candidates.size());
  if (n < o.sample_size) return best;
  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  const double spacing2 = o.min_sample_spacing_px * o.min_sample_spacing_px;
  std::vector<int> sample;
  std::vector<int> inliers;
  for (int it = 0; it < o.iterations; ++it) {
    // Draw well-spaced features (Sec. 4.3); a draw too close to one already taken is
    // retried a few times.
    sample.clear();
    for (int tries = 0; tries < 16 * o.sample_size && static_cast<int>(sample.size()) < o.sample_size; ++tries) {
      const int c = candidates[static_cast<std::size_t>(pick(rng))];
      const Eigen::Vector2d p = motions[static_cast<std::size_t>(c)].cur.head<2>();
      const bool spaced = std::all_of(sample.begin(), sample.end(), [&](int s) {
        return (motions[static_cast<std::size_t>(s)].cur.head<2>() - p).squaredNorm() >= spacing2;
      });
      const bool near = o.max_sample_radius_px <= 0 || sample.empty() ||
                        (motions[static_cast<std::size_t>(sample.front())].cur.head<2>() - p).norm() <=
                            o.max_sample_radius_px;
      if (!near) continue;
      if (spaced) sample.push_back(c);
    }
    if (static_cast<int>(sample.size()) < o.sample_size) continue;
    const Affine3 h = FitAffine3(motions, sample, o.ridge);
    inliers.clear();
    for (int c : candidates) {
      if (AffineResidual(h, motions[static_cast<std::size_t>(c)]) <= o.epsilon_h) inliers.push_back(c);
    }
    if (!best.found || inliers.size() > best.inliers.size()) {
      best.found = true;
      best.h = h;
      best.inliers = inliers;
    }
  }
  if (best.found && o.refit && static_cast<int>(best.inliers.size()) >= o.sample_size) {
    const Affine3 h = FitAffine3(motions, best.inliers, o.ridge);
    inliers.clear();
    for (int c : candidates) {
      if (AffineResidual(h, motions[static_cast<std::size_t>(c)]) <= o.epsilon_h) inliers.push_back(c);
    }
    if (inliers.size() >= best.inliers.size()) {
      best.h = h;
      best.inliers = inliers;
    }
  }
  return best;
}

}  // namespace otsv::person
