#include "otsv/doors/lines.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "otsv/base/error.h"

namespace otsv::doors {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The 8 neighbours in circular order: N, NE, E, SE, S, SW, W, NW.
constexpr std::array<int, 8> kDx = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr std::array<int, 8> kDy = {-1, -1, 0, 1, 1, 1, 0, -1};

// Least-squares line through chain[a..b], returned as the segment between the
// projections of chain[a] and chain[b] onto it.
LineSegment FitSegment(const std::vector<Eigen::Vector2d>& chain, int a, int b) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = a; k <= b; ++k) mean += chain[k];
  mean /= static_cast<double>(b - a + 1);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int k = a; k <= b; ++k) {
    const Eigen::Vector2d d = chain[k] - mean;
    cov += d * d.transpose();
  }
  Eigen::Vector2d dir = chain[b] - chain[a];
  if (b - a >= 2) {
    // Principal direction of the points (closed form for a symmetric 2x2 matrix).
    const double angle = 0.5 * std::atan2(2 * cov(0, 1), cov(0, 0) - cov(1, 1));
    Eigen::Vector2d principal(std::cos(angle), std::sin(angle));
    if (principal.dot(dir) < 0) principal = -principal;
    dir = principal;
  }
  if (dir.norm() < 1e-12) return {chain[a], chain[b]};
  dir.normalize();
  LineSegment s;
  s.p0 = mean + dir * dir.dot(chain[a] - mean);
  s.p1 = mean + dir * dir.dot(chain[b] - mean);
  return s;
}

double AngleBetweenDeg(const LineSegment& s, const LineSegment& t) {
  const Eigen::Vector2d a = (s.p1 - s.p0).normalized();
  const Eigen::Vector2d b = (t.p1 - t.p0).normalized();
  const double c = std::min(1.0, std::abs(a.dot(b)));
  return std::acos(c) * 180.0 / kPi;
}

// The segment between the two farthest-apart of the four end points.
LineSegment Span(const LineSegment& s, const LineSegment& t) {
  const std::array<Eigen::Vector2d, 4> p = {s.p0, s.p1, t.p0, t.p1};
  LineSegment best = s;
  double best_d = -1;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      const double d = (p[i] - p[j]).squaredNorm();
      if (d > best_d) {
        best_d = d;
        best = {p[i], p[j]};
      }
    }
  }
  return best;
}

}  // namespace

double LineSegment::DegreesFromVertical() const {
  const Eigen::Vector2d d = p1 - p0;
  return std::atan2(std::abs(d.x()), std::abs(d.y())) * 180.0 / kPi;
}

Eigen::Vector3d LineSegment::Homogeneous() const {
  Eigen::Vector3d l = p0.homogeneous().cross(p1.homogeneous());
  const double n = l.head<2>().norm();
  return n > 0 ? Eigen::Vector3d(l / n) : l;
}

double LineSegment::DistanceToLine(const Eigen::Vector2d& p) const {
  const Eigen::Vector3d l = Homogeneous();
  return std::abs(l.dot(p.homogeneous()));
}

double LineSegment::XAtRow(double y) const {
  const double dy = p1.y() - p0.y();
  if (std::abs(dy) < 1e-12) return MeanX();
  return p0.x() + (y - p0.y()) * (p1.x() - p0.x()) / dy;
}

double LineSegment::YAtColumn(double x) const {
  const double dx = p1.x() - p0.x();
  if (std::abs(dx) < 1e-12) return 0.5 * (p0.y() + p1.y());
  return p0.y() + (x - p0.x()) * (p1.y() - p0.y()) / dx;
}

bool LineDetectorOptions::Check(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(canny_low > 0 && canny_high >= canny_low)) return fail("canny thresholds: need 0 < low <= high");
  if (min_edge_length_px < 2) return fail("min_edge_length_px must be >= 2");
  if (!(delta > 0)) return fail("delta must be > 0");
  if (!(beta > 1)) return fail("beta must be > 1 (Eq. B.1)");
  if (!(merge_angle_deg >= 0 && merge_gap_px >= 0 && merge_offset_px >= 0)) return fail("merge limits must be >= 0");
  return true;
}

double DAllowed(double length_px, double delta, double beta) {
  const double e = std::exp(-std::abs(length_px));
  return delta * (beta - e) / (beta + e);  // Eq. (B.1)
}

std::vector<int> SplitDouglasPeucker(const std::vector<Eigen::Vector2d>& chain, double delta, double beta) {
  std::vector<int> splits;
  if (chain.empty()) return splits;
  if (chain.size() == 1) return {0};
  std::function<void(int, int)> split = [&](int a, int b) {
    // Step 2(a)-(c): the virtual line from chain[a] to chain[b]; split at the farthest
    // point when it deviates more than d_allowed(|s|).
    const Eigen::Vector2d pa = chain[a], pb = chain[b];
    const double length = (pb - pa).norm();
    int farthest = -1;
    double max_dev = 0;
    for (int k = a + 1; k < b; ++k) {
      double dev;
      if (length < 1e-9) {
        dev = (chain[k] - pa).norm();
      } else {
        const Eigen::Vector2d d = pb - pa;
        dev = std::abs(d.x() * (chain[k].y() - pa.y()) - d.y() * (chain[k].x() - pa.x())) / length;
      }
      if (dev > max_dev) {
        max_dev = dev;
        farthest = k;
      }
    }
    if (farthest >= 0 && max_dev > DAllowed(length, delta, beta)) {
      split(a, farthest);
      split(farthest, b);
    } else {
      splits.push_back(b);
    }
  };
  splits.push_back(0);
  split(0, static_cast<int>(chain.size()) - 1);
  return splits;
}

std::vector<std::vector<Eigen::Vector2d>> LabelEdges(const cv::Mat& edges, int min_length_px) {
  const int w = edges.cols, h = edges.rows;
  // 1 edge, 2 junction (not traced); a one-pixel zero border avoids bounds checks.
  cv::Mat kind = cv::Mat::zeros(h + 2, w + 2, CV_8U);
  for (int y = 0; y < h; ++y) {
    const auto* row = edges.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) kind.at<std::uint8_t>(y + 1, x + 1) = row[x] != 0 ? 1 : 0;
  }
  cv::Mat is_edge = kind.clone();
  for (int y = 1; y <= h; ++y) {
    for (int x = 1; x <= w; ++x) {
      if (is_edge.at<std::uint8_t>(y, x) == 0) continue;
      int crossings = 0;
      for (int k = 0; k < 8; ++k) {
        const bool a = is_edge.at<std::uint8_t>(y + kDy[k], x + kDx[k]) != 0;
        const bool b = is_edge.at<std::uint8_t>(y + kDy[(k + 1) % 8], x + kDx[(k + 1) % 8]) != 0;
        if (!a && b) ++crossings;
      }
      // A junction: the edge leaves in three or more directions (Step 1(a)).
      if (crossings >= 3) kind.at<std::uint8_t>(y, x) = 2;
    }
  }
  cv::Mat visited = cv::Mat::zeros(h + 2, w + 2, CV_8U);
  auto next = [&](int x, int y, int* nx, int* ny) {
    // 4-neighbours first, so a staircase is walked pixel by pixel.
    for (int pass = 0; pass < 2; ++pass) {
      for (int k = pass; k < 8; k += 2) {
        const int xx = x + kDx[k], yy = y + kDy[k];
        if (kind.at<std::uint8_t>(yy, xx) == 1 && visited.at<std::uint8_t>(yy, xx) == 0) {
          *nx = xx;
          *ny = yy;
          return true;
        }
      }
    }
    return false;
  };
  auto trace = [&](int x, int y, std::vector<Eigen::Vector2d>* out) {
    int nx, ny;
    while (next(x, y, &nx, &ny)) {
      visited.at<std::uint8_t>(ny, nx) = 1;
      out->emplace_back(nx - 1, ny - 1);
      x = nx;
      y = ny;
    }
  };
  std::vector<std::vector<Eigen::Vector2d>> chains;
  for (int y = 1; y <= h; ++y) {
    for (int x = 1; x <= w; ++x) {
      if (kind.at<std::uint8_t>(y, x) != 1 || visited.at<std::uint8_t>(y, x) != 0) continue;
      visited.at<std::uint8_t>(y, x) = 1;
      std::vector<Eigen::Vector2d> forward, backward;
      trace(x, y, &forward);
      trace(x, y, &backward);
      std::vector<Eigen::Vector2d> chain(backward.rbegin(), backward.rend());
      chain.emplace_back(x - 1, y - 1);
      chain.insert(chain.end(), forward.begin(), forward.end());
      // Step 1(b): isolated edges and spurs (chains cut off at a junction) below the
      // minimum length go.
      if (static_cast<int>(chain.size()) >= min_length_px) chains.push_back(std::move(chain));
    }
  }
  return chains;
}

std::vector<LineSegment> MergeSegments(std::vector<LineSegment> segments, double angle_deg, double gap_px,
                                       double offset_px) {
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < segments.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < segments.size() && !merged; ++j) {
        const LineSegment& s = segments[i];
        const LineSegment& t = segments[j];
        if (AngleBetweenDeg(s, t) > angle_deg) continue;
        const double gap = std::min({(s.p0 - t.p0).norm(), (s.p0 - t.p1).norm(), (s.p1 - t.p0).norm(),
                                     (s.p1 - t.p1).norm()});
        if (gap > gap_px) continue;
        if (s.DistanceToLine(t.p0) > offset_px || s.DistanceToLine(t.p1) > offset_px ||
            t.DistanceToLine(s.p0) > offset_px || t.DistanceToLine(s.p1) > offset_px) {
          continue;
        }
        segments[i] = Span(s, t);
        segments.erase(segments.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
    }
  }
  return segments;
}

std::vector<LineSegment> DetectLines(const cv::Mat& image, const LineDetectorOptions& options) {
  if (image.empty() || (image.type() != CV_8UC1 && image.type() != CV_8UC3)) {
    throw InputError("line detector: the image must be 8-bit grey or BGR");
  }
  if (image.cols < 32 || image.rows < 24) {
    throw InputError("line detector: image " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     " is too small (at least 32x24)");
  }
  std::string error;
  if (!options.Check(&error)) throw InputError("line detector: " + error);
  cv::Mat smooth, edges;
  cv::GaussianBlur(image, smooth, cv::Size(0, 0), options.canny_blur_sigma);
  cv::Canny(smooth, edges, options.canny_low, options.canny_high, 3, true);
  std::vector<LineSegment> segments;
  for (const auto& chain : LabelEdges(edges, options.min_edge_length_px)) {
    const std::vector<int> splits = SplitDouglasPeucker(chain, options.delta, options.beta);
    for (std::size_t k = 1; k < splits.size(); ++k) {
      if (splits[k] - splits[k - 1] < 2) continue;
      segments.push_back(FitSegment(chain, splits[k - 1], splits[k]));
    }
  }
  segments = MergeSegments(std::move(segments), options.merge_angle_deg, options.merge_gap_px,
                           options.merge_offset_px);
  std::erase_if(segments, [&](const LineSegment& s) { return s.Length() < options.min_segment_length_px; });
  return segments;
}

std::vector<LineSegment> DoorCandidateLines(const std::vector<LineSegment>& lines, double vanishing_row,
                                            int image_height, const DoorLineOptions& options) {
  std::vector<LineSegment> vertical;
  for (const auto& s : lines) {
    if (s.DegreesFromVertical() > options.max_degrees_from_vertical) continue;
    LineSegment v = s;
    if (v.p0.y() > v.p1.y()) std::swap(v.p0, v.p1);  // p0 on top
    vertical.push_back(v);
  }
  // Join pieces of one edge broken by hinges and knobs (App. B).
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < vertical.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < vertical.size() && !merged; ++j) {
        LineSegment& a = vertical[i];
        const LineSegment& b = vertical[j];
        const double y_top = std::max(a.p0.y(), b.p0.y());
        const double y_bot = std::min(a.p1.y(), b.p1.y());
        const double gap = std::max(0.0, y_top - y_bot);
        const double row = 0.5 * (y_top + y_bot);
        if (gap > options.merge_gap_px || std::abs(a.XAtRow(row) - b.XAtRow(row)) > options.merge_dx_px) continue;
        LineSegment joined;
        joined.p0 = a.p0.y() <= b.p0.y() ? a.p0 : b.p0;
        joined.p1 = a.p1.y() >= b.p1.y() ? a.p1 : b.p1;
        a = joined;
        vertical.erase(vertical.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
      }
    }
  }
  std::vector<LineSegment> out;
  for (const auto& v : vertical) {
    if (v.p0.y() > vanishing_row - options.above_vanishing_px) continue;
    if (v.Length() < options.min_length_frac * image_height) continue;
    out.push_back(v);
  }
  std::sort(out.begin(), out.end(), [](const LineSegment& a, const LineSegment& b) { return a.MeanX() < b.MeanX(); });
  return out;
}

}  // namespace otsv::doors
