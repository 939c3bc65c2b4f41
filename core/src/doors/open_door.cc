#include "otsv/doors/open_door.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

#include "otsv/base/error.h"
#include "otsv/geometry/homography.h"
#include "otsv/image/pyramid.h"

namespace otsv::doors {

bool OpenDoorOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(post_band_px > 0) || !(inner_margin_px >= 0) || !(inlier_px > 0) || !(min_spacing_px >= 0)) {
    return fail("open door: bands, margin and inlier tolerance must be positive");
  }
  if (ransac_iterations < 1 || min_post_points < 4 || min_inner_points < 1) {
    return fail("open door: need >= 1 iteration, >= 4 post points, >= 1 inner point");
  }
  return selector.Check(error) && tracker.Check(error);
}

OpenDoorEvidence PostPlaneTest(const cv::Mat& prev, const cv::Mat& next, const DoorHypothesis& door,
                               const OpenDoorOptions& o) {
  std::string error;
  if (!o.Check(&error)) throw InputError(error);
  if (prev.empty() || prev.type() != CV_8UC1 || next.type() != CV_8UC1 || prev.size() != next.size()) {
    throw InputError("open door: two 8-bit grey frames of one size are needed");
  }
  // Where features are selected: the post bands and the inner region, from the door's top
  // to its bottom.
  const int top = std::clamp(static_cast<int>(std::min(door.y_lt, door.y_rt)), 0, prev.rows - 1);
  const int bottom = std::clamp(static_cast<int>(std::max(door.y_lb, door.y_rb)), top, prev.rows - 1);
  auto band = [&](double x0, double x1, std::uint8_t value, cv::Mat* mask) {
    const int a = std::clamp(static_cast<int>(std::floor(x0)), 0, prev.cols);
    const int b = std::clamp(static_cast<int>(std::ceil(x1)), 0, prev.cols);
    if (b > a) (*mask)(cv::Rect(a, top, b - a, bottom - top + 1)).setTo(value);
  };
  cv::Mat region(prev.size(), CV_8UC1, cv::Scalar(0));
  // Each post and the wall beside it, outside the door (inside it, an open door shows the
  // room); the inner region keeps inner_margin_px from the posts.
  band(door.x_l - o.post_band_px, door.x_l + 2.0, 1, &region);
  band(door.x_r - 2.0, door.x_r + o.post_band_px, 1, &region);
  band(door.x_l + o.inner_margin_px, door.x_r - o.inner_margin_px, 2, &region);
  const std::vector<klt::SelectedFeature> selected = klt::SelectFeatures(prev, o.selector, {}, region);

  image::Pyramid p0, p1;
  p0.Build(prev, o.tracker.pyramid_levels);
  p1.Build(next, o.tracker.pyramid_levels);
  std::vector<cv::Point2f> pts;
  for (const auto& f : selected) pts.push_back(f.pt);
  std::vector<klt::TrackResult> tracked(pts.size());
  klt::Tracker tracker(o.tracker);
  tracker.Track(p0, p1, pts, tracked);

  std::vector<Eigen::Vector2d> post_src, post_dst, inner_src, inner_dst;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (tracked[i].status != klt::TrackStatus::kTracked) continue;
    const Eigen::Vector2d a(pts[i].x, pts[i].y), b(tracked[i].pt.x, tracked[i].pt.y);
    const std::uint8_t kind = region.at<std::uint8_t>(static_cast<int>(pts[i].y), static_cast<int>(pts[i].x));
    (kind == 1 ? post_src : inner_src).push_back(a);
    (kind == 1 ? post_dst : inner_dst).push_back(b);
  }
  OpenDoorEvidence e;
  e.post_points = static_cast<int>(post_src.size());
  e.inner_points = static_cast<int>(inner_src.size());
  if (e.post_points < o.min_post_points || e.inner_points < o.min_inner_points) return e;

  auto inliers_of = [&](const Eigen::Matrix3d& h, const std::vector<Eigen::Vector2d>& src,
                        const std::vector<Eigen::Vector2d>& dst) {
    int n = 0;
    for (std::size_t i = 0; i < src.size(); ++i) n += (geometry::Apply(h, src[i]) - dst[i]).norm() <= o.inlier_px;
    return n;
  };
  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, post_src.size() - 1);
  int best = -1;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    std::vector<std::size_t> sample;
    for (int tries = 0; sample.size() < 4 && tries < 100; ++tries) {
      const std::size_t k = pick(rng);
      const bool spaced = std::all_of(sample.begin(), sample.end(), [&](std::size_t j) {
        return (post_src[j] - post_src[k]).norm() >= o.min_spacing_px;
      });
      if (spaced) sample.push_back(k);
    }
    if (sample.size() < 4) continue;
    std::vector<Eigen::Vector2d> s, d;
    for (std::size_t k : sample) {
      s.push_back(post_src[k]);
      d.push_back(post_dst[k]);
    }
    Eigen::Matrix3d h;
    try {
      h = geometry::HomographyFromPointsAndLines(s, d, {}, {});
    } catch (const std::invalid_argument&) {
      continue;  // a degenerate sample (collinear points)
    }
    const int n = inliers_of(h, post_src, post_dst);
    if (n > best) {
      best = n;
      e.post_homography = h;
    }
  }
  if (best < o.min_post_points) return e;
  // Refit on every inlier, as the last step of RANSAC.
  std::vector<Eigen::Vector2d> s, d;
  for (std::size_t i = 0; i < post_src.size(); ++i) {
    if ((geometry::Apply(e.post_homography, post_src[i]) - post_dst[i]).norm() <= o.inlier_px) {
      s.push_back(post_src[i]);
      d.push_back(post_dst[i]);
    }
  }
  try {
    e.post_homography = geometry::HomographyFromPointsAndLines(s, d, {}, {});
  } catch (const std::invalid_argument&) {
  }
  e.valid = true;
  e.post_inliers = inliers_of(e.post_homography, post_src, post_dst);
  e.inner_off_plane = e.inner_points - inliers_of(e.post_homography, inner_src, inner_dst);
  e.off_plane_fraction = static_cast<double>(e.inner_off_plane) / e.inner_points;
  return e;
}

}  // namespace otsv::doors
