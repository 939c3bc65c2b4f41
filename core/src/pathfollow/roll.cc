#include "otsv/pathfollow/roll.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace otsv::pathfollow {
namespace {

double AngleBetween(const cv::Point2f& a, const cv::Point2f& b) {
  return std::atan2(static_cast<double>(a.x) * b.y - static_cast<double>(a.y) * b.x,
                    static_cast<double>(a.x) * b.x + static_cast<double>(a.y) * b.y);
}

double Norm(const cv::Point2f& a) { return std::hypot(a.x, a.y); }

}  // namespace

cv::Point2f RotateAbout(const cv::Point2f& p, const cv::Point2f& center, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const double dx = p.x - center.x, dy = p.y - center.y;
  return {static_cast<float>(center.x + c * dx - s * dy), static_cast<float>(center.y + s * dx + c * dy)};
}

RollEstimate EstimateRoll(std::span<const cv::Point2f> milestone, std::span<const cv::Point2f> current,
                          const RollOptions& o, std::mt19937* rng) {
  RollEstimate best;
  const std::size_t n = std::min(milestone.size(), current.size());
  if (n < static_cast<std::size_t>(std::max(2, o.min_inliers))) return best;
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::vector<double> angles;
  std::vector<double> best_angles;
  for (int it = 0; it < o.iterations; ++it) {
    const std::size_t i = pick(*rng), j = pick(*rng);
    if (i == j) continue;
    const cv::Point2f a = milestone[j] - milestone[i], b = current[j] - current[i];
    if (Norm(a) < o.min_pair_distance_px || Norm(b) < o.min_pair_distance_px) continue;
    const double angle = AngleBetween(a, b);
    if (std::abs(angle) > o.max_roll_rad) continue;
    const cv::Point2f mid_m = 0.5f * (milestone[i] + milestone[j]);
    const cv::Point2f mid_c = 0.5f * (current[i] + current[j]);
    angles.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const cv::Point2f dm = milestone[k] - mid_m, dc = current[k] - mid_c;
      if (Norm(dm) < 0.5 * o.min_pair_distance_px || Norm(dc) < 0.5 * o.min_pair_distance_px) continue;
      const double ak = AngleBetween(dm, dc);
      if (std::abs(ak - angle) < o.inlier_tolerance_rad) angles.push_back(ak);
    }
    if (static_cast<int>(angles.size()) > best.inliers) {
      best.inliers = static_cast<int>(angles.size());
      best.angle_rad = angle;
      best_angles = angles;
    }
  }
  if (best.inliers < o.min_inliers) return RollEstimate{};
  std::nth_element(best_angles.begin(), best_angles.begin() + best_angles.size() / 2, best_angles.end());
  best.angle_rad = best_angles[best_angles.size() / 2];
  best.valid = true;
  return best;
}

}  // namespace otsv::pathfollow
