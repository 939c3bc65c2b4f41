#include "otsv/doors/open_door.h"

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "otsv/base/error.h"
#include "otsv/geometry/homography.h"
#include "otsv/image/pyramid.h"

namespace otsv::doors {
namespace {

// A post as a line correspondence (Sec. 5.7: "using those feature points on the lines, line
// correspondences are acquired by least squares line fitting"). The post's points are
// edge points: KLT cannot place them along the edge (Z is rank one there) but they need not
// be placed along it, only across. So each row's point is found in the next frame by a 1-D
// search across the post: the normalised cross-correlation of a short horizontal strip
// (cv::matchTemplate) on the post's outer side (the frame and the wall: the post plane;
// inside an open door the room moves otherwise), refined to sub-pixel by a parabola
// through the peak. Lines through both point sets by least squares (cv::fitLine).
struct PostLine {
  geometry::Line2 src, dst;
  std::vector<Eigen::Vector2d> dst_points;  // the matches the dst line was fitted to
};

geometry::Line2 FitLine(const std::vector<cv::Point2f>& pts) {
  cv::Vec4f f;
  cv::fitLine(pts, f, cv::DIST_L2, 0, 0.01, 0.01);
  const Eigen::Vector2d n(-f[1], f[0]);  // normal of the direction (vx, vy)
  return {n.x(), n.y(), -(n.x() * f[2] + n.y() * f[3])};
}

double DistanceToLine(const geometry::Line2& l, const Eigen::Vector2d& p) {
  return std::abs(l.x() * p.x() + l.y() * p.y() + l.z()) / l.head<2>().norm();
}

// `outward`: -1 for the left post (the wall is to its left), +1 for the right one.
std::optional<PostLine> TrackPost(const cv::Mat& prev, const cv::Mat& next, double x_top, double y_top,
                                  double x_bottom, double y_bottom, int outward, double prior_dx,
                                  const OpenDoorOptions& o) {
  const int half_w = 8, half_h = 2;
  const int search = static_cast<int>(std::ceil(o.line_search_px));
  const double length = y_bottom - y_top;
  if (!(length > 4 * o.line_sample_px)) return std::nullopt;
  std::vector<cv::Point2f> src, dst;
  int sampled = 0;
  for (double y = y_top + o.line_sample_px; y <= y_bottom - o.line_sample_px; y += o.line_sample_px) {
    ++sampled;
    const double x = x_top + (x_bottom - x_top) * (y - y_top) / length;
    // The strip's centre: half a strip outside the post, so that it ends one pixel inside.
    const int xi = static_cast<int>(std::lround(x)) + outward * (half_w - 1), yi = static_cast<int>(std::lround(y));
    const int cx = xi + static_cast<int>(std::lround(prior_dx));
    const cv::Rect tmpl(xi - half_w, yi - half_h, 2 * half_w + 1, 2 * half_h + 1);
    const cv::Rect area(cx - half_w - search, yi - half_h, 2 * (half_w + search) + 1, 2 * half_h + 1);
    const cv::Rect image(0, 0, prev.cols, prev.rows);
    if ((tmpl & image) != tmpl || (area & image) != area) continue;
    cv::Scalar mean, stddev;
    cv::meanStdDev(prev(tmpl), mean, stddev);
    if (stddev[0] < 3.0) continue;  // a flat strip: nothing to place
    cv::Mat score;
    cv::matchTemplate(next(area), prev(tmpl), score, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    if (!(best >= o.line_min_correlation) || at.x == 0 || at.x == score.cols - 1) continue;
    const float l = score.at<float>(0, at.x - 1), c = score.at<float>(0, at.x), r = score.at<float>(0, at.x + 1);
    const double denom = l - 2 * c + r;
    const double sub = denom < 0 ? 0.5 * (l - r) / denom : 0.0;
    // The template's centre column sits at xi in prev.
    const double dx = (area.x + at.x + sub + half_w) - xi;
    src.emplace_back(static_cast<float>(x), static_cast<float>(y));
    dst.emplace_back(static_cast<float>(x + dx), static_cast<float>(y));
  }
  if (sampled == 0 || static_cast<int>(dst.size()) < std::max(4, sampled / 2)) return std::nullopt;
  PostLine line{FitLine(src), FitLine(dst), {}};
  double sq = 0;
  for (const cv::Point2f& p : dst) {
    line.dst_points.emplace_back(p.x, p.y);
    sq += std::pow(DistanceToLine(line.dst, line.dst_points.back()), 2);
  }
  if (std::sqrt(sq / static_cast<double>(dst.size())) > o.inlier_px) return std::nullopt;  // not one straight edge
  return line;
}

// RANSAC for the post plane's H over the post points and `lines`, then the share of inner
// points it does not explain.
OpenDoorEvidence FitPostPlane(const std::vector<Eigen::Vector2d>& post_src, const std::vector<Eigen::Vector2d>& post_dst,
                              const std::vector<Eigen::Vector2d>& inner_src,
                              const std::vector<Eigen::Vector2d>& inner_dst, const std::vector<PostLine>& lines,
                              const OpenDoorOptions& o) {
  OpenDoorEvidence e;
  e.post_points = static_cast<int>(post_src.size());
  e.inner_points = static_cast<int>(inner_src.size());
  e.post_lines = static_cast<int>(lines.size());
  // A line constrains H as two points do (two rows of the DLT each).
  const int post_constraints = e.post_points + 2 * e.post_lines;
  if (post_constraints < o.min_post_points || e.post_points < 3 || e.post_points + e.post_lines < 4 ||
      e.inner_points < o.min_inner_points) {
    return e;
  }

  auto point_inliers = [&](const Eigen::Matrix3d& h, const std::vector<Eigen::Vector2d>& src,
                           const std::vector<Eigen::Vector2d>& dst) {
    int n = 0;
    for (std::size_t i = 0; i < src.size(); ++i) n += (geometry::Apply(h, src[i]) - dst[i]).norm() <= o.inlier_px;
    return n;
  };
  // A line fits H when its matches lie within inlier_px of H^-T l on average.
  auto line_fits = [&](const Eigen::Matrix3d& h, const PostLine& l) {
    const geometry::Line2 mapped = h.inverse().transpose() * l.src;
    if (!mapped.allFinite() || mapped.head<2>().norm() == 0) return false;
    double sum = 0;
    for (const Eigen::Vector2d& p : l.dst_points) sum += DistanceToLine(mapped, p);
    return sum / static_cast<double>(l.dst_points.size()) <= o.inlier_px;
  };
  auto score = [&](const Eigen::Matrix3d& h) {
    int n = point_inliers(h, post_src, post_dst);
    for (const PostLine& l : lines) n += 2 * line_fits(h, l);
    return n;
  };
  auto solve = [&](const std::vector<std::size_t>& points, const std::vector<std::size_t>& line_ids) {
    std::vector<Eigen::Vector2d> s, d;
    std::vector<geometry::Line2> ls, ld;
    for (std::size_t k : points) {
      s.push_back(post_src[k]);
      d.push_back(post_dst[k]);
    }
    for (std::size_t j : line_ids) {
      ls.push_back(lines[j].src);
      ld.push_back(lines[j].dst);
    }
    return geometry::HomographyFromPointsAndLines(s, d, ls, ld);
  };
  // RANSAC over samples of four: well-spaced points and the post lines (element i >=
  // post_points is line i - post_points). A sample holds at least three points: the posts
  // are (nearly) parallel, and lines through their common vanishing point say nothing of
  // where along them a point goes, so two points and two posts leave a family of H.
  std::mt19937 rng(o.seed);
  const std::size_t elements = post_src.size() + lines.size();
  std::uniform_int_distribution<std::size_t> pick(0, elements - 1);
  int best = -1;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    std::vector<std::size_t> points, line_ids;
    for (int tries = 0; points.size() + line_ids.size() < 4 && tries < 100; ++tries) {
      const std::size_t k = pick(rng);
      if (k >= post_src.size()) {
        const std::size_t j = k - post_src.size();
        if (std::find(line_ids.begin(), line_ids.end(), j) == line_ids.end()) line_ids.push_back(j);
        continue;
      }
      const bool spaced = std::all_of(points.begin(), points.end(), [&](std::size_t q) {
        return (post_src[q] - post_src[k]).norm() >= o.min_spacing_px;
      });
      if (spaced) points.push_back(k);
    }
    if (points.size() + line_ids.size() < 4 || points.size() < 3) continue;
    Eigen::Matrix3d h;
    try {
      h = solve(points, line_ids);
    } catch (const std::invalid_argument&) {
      continue;  // a degenerate sample (collinear points)
    }
    const int n = score(h);
    if (n > best) {
      best = n;
      e.post_homography = h;
    }
  }
  if (best < o.min_post_points) return e;
  // Refit on every inlier, as the last step of RANSAC.
  std::vector<std::size_t> points, line_ids;
  for (std::size_t i = 0; i < post_src.size(); ++i) {
    if ((geometry::Apply(e.post_homography, post_src[i]) - post_dst[i]).norm() <= o.inlier_px) points.push_back(i);
  }
  for (std::size_t j = 0; j < lines.size(); ++j) {
    if (line_fits(e.post_homography, lines[j])) line_ids.push_back(j);
  }
  try {
    const Eigen::Matrix3d refit = solve(points, line_ids);
    if (score(refit) >= best) e.post_homography = refit;
  } catch (const std::invalid_argument&) {
  }
  e.valid = true;
  e.post_inliers = point_inliers(e.post_homography, post_src, post_dst);
  e.post_line_inliers = 0;
  for (const PostLine& l : lines) e.post_line_inliers += line_fits(e.post_homography, l);
  e.inner_off_plane = e.inner_points - point_inliers(e.post_homography, inner_src, inner_dst);
  e.off_plane_fraction = static_cast<double>(e.inner_off_plane) / e.inner_points;
  return e;
}

}  // namespace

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
  if (!(line_sample_px >= 1) || !(line_search_px >= 1) || !(line_min_correlation > 0 && line_min_correlation <= 1)) {
    return fail("open door: post line sampling >= 1 px, search >= 1 px, correlation in (0, 1]");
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
  // The posts' points alone, and where they are too few (OpenDoorOptions::post_lines), the
  // posts as line correspondences too, searched around the post points' median motion.
  if (o.post_lines != PostLines::kAlways) {
    const OpenDoorEvidence points_only = FitPostPlane(post_src, post_dst, inner_src, inner_dst, {}, o);
    if (o.post_lines == PostLines::kNever || points_only.valid) return points_only;
  }
  std::vector<double> dx;
  for (std::size_t i = 0; i < post_src.size(); ++i) dx.push_back(post_dst[i].x() - post_src[i].x());
  double prior = 0;
  if (!dx.empty()) {
    std::nth_element(dx.begin(), dx.begin() + static_cast<std::ptrdiff_t>(dx.size() / 2), dx.end());
    prior = dx[dx.size() / 2];
  }
  std::vector<PostLine> lines;
  if (std::optional<PostLine> l = TrackPost(prev, next, door.x_l, door.y_lt, door.x_l, door.y_lb, -1, prior, o)) {
    lines.push_back(*l);
  }
  if (std::optional<PostLine> l = TrackPost(prev, next, door.x_r, door.y_rt, door.x_r, door.y_rb, +1, prior, o)) {
    lines.push_back(*l);
  }
  return FitPostPlane(post_src, post_dst, inner_src, inner_dst, lines, o);
}

}  // namespace otsv::doors
