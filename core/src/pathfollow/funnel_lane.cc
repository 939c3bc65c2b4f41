#include "otsv/pathfollow/funnel_lane.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace otsv::pathfollow {

double SignedDistanceToDiagonal(double u_c, double u_d) {
  const double diff = u_c - u_d;
  return (diff > 0 ? 1.0 : diff < 0 ? -1.0 : 0.0) * std::sqrt(0.5 * diff * diff);
}

double FeatureHeadingRight(double u_c, double u_d, double gamma) {
  if (u_c > 0 && u_c > u_d) return gamma * std::min(u_c, SignedDistanceToDiagonal(u_c, u_d));
  if (u_c < 0 && u_c < u_d) return gamma * std::max(u_c, SignedDistanceToDiagonal(u_c, u_d));
  return 0.0;
}

Vote FeatureVote(double u_c, double u_d) {
  if (u_c > 0 && u_c > u_d) return Vote::kRight;
  if (u_c < 0 && u_c < u_d) return Vote::kLeft;
  return Vote::kNone;
}

double CombinedHeadingRight(std::span<const FeaturePair> features, double gamma, double beta,
                            double odometry_heading_right_rad) {
  if (!(beta >= 0.0 && beta <= 1.0)) throw std::invalid_argument("funnel lane: beta must be in [0, 1]");
  double visual = 0.0;
  for (const FeaturePair& f : features) visual += FeatureHeadingRight(f.u_current_px, f.u_milestone_px, gamma);
  if (!features.empty()) visual /= static_cast<double>(features.size());
  return beta * visual + (1.0 - beta) * odometry_heading_right_rad;
}

double NormalizedCoordinate(double u_c, double u_d) {
  if (u_d == 0.0) throw std::invalid_argument("funnel lane: milestone coordinate is 0");
  return u_d < 0 ? 1.0 + u_c / std::abs(u_d) : u_c / std::abs(u_d);
}

}  // namespace otsv::pathfollow
