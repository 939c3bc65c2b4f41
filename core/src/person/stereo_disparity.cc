#include "otsv/person/stereo_disparity.h"

#include <cmath>

#include "otsv/base/error.h"

namespace otsv::person {

bool StereoOptions::Check(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (!(epsilon_t_px > 0)) return fail("epsilon_t must be > 0");
  if (!(max_vertical_px > 0)) return fail("max_vertical_px must be > 0");
  if (!std::isfinite(min_disparity_px)) return fail("min_disparity_px must be finite");
  return tracker.Check(error);
}

StereoMatcher::StereoMatcher(const StereoOptions& options) : options_(options), tracker_(options.tracker) {
  std::string error;
  if (!options_.Check(&error)) throw InputError("stereo options: " + error);
}

void StereoMatcher::Match(const image::Pyramid& left, const image::Pyramid& right,
                          std::span<const cv::Point2f> left_pts, std::vector<StereoMatch>* out) {
  const std::size_t n = left_pts.size();
  out->assign(n, StereoMatch{});
  if (n == 0) return;
  forward_.resize(n);
  backward_.resize(n);
  tracker_.Track(left, right, left_pts, forward_);
  right_pts_.resize(n);
  for (std::size_t i = 0; i < n; ++i) right_pts_[i] = forward_[i].pt;
  // The back-match starts from the right point itself (no hint from the left one), so that
  // it is an independent check (Sec. 4.2).
  tracker_.Track(right, left, right_pts_, backward_);
  const double eps2 = options_.epsilon_t_px * options_.epsilon_t_px;
  for (std::size_t i = 0; i < n; ++i) {
    if (forward_[i].status != klt::TrackStatus::kTracked || backward_[i].status != klt::TrackStatus::kTracked) {
      continue;
    }
    const cv::Point2f back = backward_[i].pt - left_pts[i];
    if (back.x * back.x + back.y * back.y > eps2) continue;
    const cv::Point2f shift = left_pts[i] - forward_[i].pt;
    if (std::abs(shift.y) > options_.max_vertical_px || shift.x < options_.min_disparity_px) continue;
    (*out)[i] = {true, shift.x, forward_[i].pt};
  }
}

}  // namespace otsv::person
