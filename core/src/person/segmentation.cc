#include "otsv/person/segmentation.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace otsv::person {

bool SegmentationOptions::Check(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (!(epsilon_d_px > 0) || !(epsilon_d_fraction >= 0)) return fail("epsilon_d must be > 0");
  if (!(component_gap_px > 0)) return fail("component_gap_px must be > 0");
  if (min_group_features < 1) return fail("min_group_features must be >= 1");
  return ransac.Check(error);
}

double SegmentationOptions::EpsilonD(double d) const {
  return std::max(epsilon_d_px, epsilon_d_fraction * std::abs(d));
}

std::vector<std::vector<int>> HorizontalComponents(std::span<const double> xs, double gap_px) {
  std::vector<int> order(xs.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return xs[static_cast<std::size_t>(a)] < xs[static_cast<std::size_t>(b)]; });
  std::vector<std::vector<int>> out;
  for (std::size_t begin = 0; begin < order.size();) {
    std::size_t end = begin + 1;
    while (end < order.size() &&
           xs[static_cast<std::size_t>(order[end])] - xs[static_cast<std::size_t>(order[end - 1])] <= gap_px) {
      ++end;
    }
    std::vector<int> c(order.begin() + static_cast<std::ptrdiff_t>(begin), order.begin() + static_cast<std::ptrdiff_t>(end));
    std::sort(c.begin(), c.end());
    out.push_back(std::move(c));
    begin = end;
  }
  // Largest first; among equals, the leftmost (stable).
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

std::vector<int> LargestHorizontalComponent(std::span<const double> xs, double gap_px) {
  std::vector<std::vector<int>> all = HorizontalComponents(xs, gap_px);
  return all.empty() ? std::vector<int>{} : std::move(all.front());
}

namespace {

double CentroidX(std::span<const FeatureMotion> motions, const std::vector<int>& group) {
  double sum = 0;
  for (int i : group) sum += motions[static_cast<std::size_t>(i)].cur.x();
  return group.empty() ? 0.0 : sum / static_cast<double>(group.size());
}

std::vector<int> Without(const std::vector<int>& all, const std::vector<int>& remove) {
  std::vector<int> out;
  std::set_difference(all.begin(), all.end(), remove.begin(), remove.end(), std::back_inserter(out));
  return out;
}

}  // namespace

SegmentationResult SegmentPerson(const SegmentationInput& in, const SegmentationOptions& o) {
  SegmentationResult r;
  const std::span<const FeatureMotion> m = in.motions;
  // Step 1: the disparity gate around the person's disparity (on the current frame).
  std::vector<int> background;
  for (int i = 0; i < static_cast<int>(m.size()); ++i) {
    const bool fore = !in.person_disparity_px ||
                      std::abs(m[static_cast<std::size_t>(i)].cur.z() - *in.person_disparity_px) <=
                          o.EpsilonD(*in.person_disparity_px);
    if (fore) r.after_disparity.push_back(i);
    if (!fore || !in.person_disparity_px) background.push_back(i);
  }
  // Step 2: the background motion H_b by RANSAC over the background features (Eq. 4.2),
  // and foreground features that fit it (Eq. 4.4) are discarded.
  RansacOptions ro = o.ransac;
  const RansacResult bg = RansacAffine3(m, background, ro);
  r.background_found = bg.found;
  if (bg.found) {
    for (int i : r.after_disparity) {
      if (AffineResidual(bg.h, m[static_cast<std::size_t>(i)]) > o.ransac.epsilon_h) r.after_background.push_back(i);
    }
  } else {
    r.after_background = r.after_disparity;
  }
  // Step 3: the dominant motion, then a second one among what it leaves.
  std::vector<int> groups[2];
  ro.seed = o.ransac.seed + 1;
  ro.max_sample_radius_px = o.motion_sample_radius_px;
  ro.min_sample_spacing_px = std::min(ro.min_sample_spacing_px, 0.2 * o.motion_sample_radius_px);
  const RansacResult first = RansacAffine3(m, r.after_background, ro);
  if (first.found && static_cast<int>(first.inliers.size()) >= o.min_group_features) {
    groups[0] = first.inliers;
    ro.seed = o.ransac.seed + 2;
    const std::vector<int> rest = Without(r.after_background, groups[0]);
    const RansacResult second = RansacAffine3(m, rest, ro);
    if (second.found && static_cast<int>(second.inliers.size()) >= o.min_group_features) groups[1] = second.inliers;
  } else {
    // Too few features for a motion model: whatever is left is the candidate.
    groups[0] = r.after_background;
  }
  int chosen = 0;
  if (!groups[1].empty()) {
    // n(s_i) - m(s_i): relative size against relative squared horizontal distance to the
    // person's previous position (Sec. 4.3).
    const double n1 = static_cast<double>(groups[0].size()), n2 = static_cast<double>(groups[1].size());
    const double m1 = std::pow(CentroidX(m, groups[0]) - in.previous_x_px, 2);
    const double m2 = std::pow(CentroidX(m, groups[1]) - in.previous_x_px, 2);
    const double msum = m1 + m2 > 0 ? m1 + m2 : 1.0;
    const double score1 = n1 / (n1 + n2) - m1 / msum, score2 = n2 / (n1 + n2) - m2 / msum;
    chosen = score2 > score1 ? 1 : 0;
  }
  const std::vector<int>& group = groups[chosen];
  std::vector<double> xs;
  xs.reserve(group.size());
  for (int i : group) xs.push_back(m[static_cast<std::size_t>(i)].cur.x());
  for (int k : LargestHorizontalComponent(xs, o.component_gap_px)) r.person.push_back(group[static_cast<std::size_t>(k)]);
  return r;
}

}  // namespace otsv::person
