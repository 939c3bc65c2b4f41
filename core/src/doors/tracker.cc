#include "otsv/doors/tracker.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include "otsv/base/error.h"

namespace otsv::doors {
namespace {

struct Box {
  double cx, cy, w, h;
};

Box BoxOf(const DoorHypothesis& d) {
  const double top = std::min(d.y_lt, d.y_rt), bottom = std::max(d.y_lb, d.y_rb);
  return {0.5 * (d.x_l + d.x_r), 0.5 * (top + bottom), d.x_r - d.x_l,
          0.5 * ((d.y_lb - d.y_lt) + (d.y_rb - d.y_rt))};
}

DoorHypothesis Shifted(DoorHypothesis d, double dx, double dy) {
  d.x_l += dx;
  d.x_r += dx;
  d.y_lt += dy;
  d.y_lb += dy;
  d.y_rt += dy;
  d.y_rb += dy;
  return d;
}

double Gauss(double diff, double sigma) { return std::exp(-(diff * diff) / (sigma * sigma)); }

// The shift s in [centre - search, centre + search] (pixels, x) that best moves the window
// of `prev` around (x, y) onto `next` (least SSD), refined by a parabola through the SSDs
// of s - 1, s, s + 1; nullopt when the window has too little contrast across the edge, is
// not inside both images, or the best shift lies on the search's border.
std::optional<double> EdgeShift(const cv::Mat& prev, const cv::Mat& next, double x, double y, int centre,
                                const DoorTrackerOptions& o) {
  const int r = o.edge_window_px, ry = 3;
  const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
  if (xi - r < 0 || xi + r >= prev.cols || yi - ry < 0 || yi + ry >= prev.rows) return std::nullopt;
  // Contrast across the edge: the window's grey range along its middle row.
  const std::uint8_t* mid = prev.ptr<std::uint8_t>(yi);
  const auto [lo, hi] = std::minmax_element(mid + xi - r, mid + xi + r + 1);
  if (*hi - *lo < o.edge_min_gradient) return std::nullopt;
  const int s0 = centre - o.edge_search_px, s1 = centre + o.edge_search_px;
  std::vector<double> ssd;
  ssd.reserve(static_cast<std::size_t>(s1 - s0 + 1));
  for (int s = s0; s <= s1; ++s) {
    if (xi + s - r < 0 || xi + s + r >= next.cols) {
      ssd.push_back(std::numeric_limits<double>::infinity());
      continue;
    }
    double sum = 0;
    for (int v = -ry; v <= ry; ++v) {
      const std::uint8_t* a = prev.ptr<std::uint8_t>(yi + v) + xi - r;
      const std::uint8_t* b = next.ptr<std::uint8_t>(yi + v) + xi + s - r;
      for (int u = 0; u <= 2 * r; ++u) {
        const double e = static_cast<double>(a[u]) - b[u];
        sum += e * e;
      }
    }
    ssd.push_back(sum);
  }
  const auto best = std::min_element(ssd.begin(), ssd.end());
  if (!std::isfinite(*best)) return std::nullopt;
  const std::size_t k = static_cast<std::size_t>(best - ssd.begin());
  if (k == 0 || k + 1 == ssd.size() || !std::isfinite(ssd[k - 1]) || !std::isfinite(ssd[k + 1])) return std::nullopt;
  const double denom = ssd[k - 1] - 2 * ssd[k] + ssd[k + 1];
  const double sub = denom > 0 ? 0.5 * (ssd[k - 1] - ssd[k + 1]) / denom : 0.0;
  return s0 + static_cast<double>(k) + sub;
}

// The tracked column of the edge at x from y0 to y1 (rows), at its middle row; nullopt when
// fewer than min_edge_points points were tracked.
std::optional<double> TrackEdge(const cv::Mat& prev, const cv::Mat& next, double x, double y0, double y1,
                                double predicted_dx, double dy, const DoorTrackerOptions& o) {
  std::vector<std::pair<double, double>> pts;  // (y in next, x in next)
  const int centre = static_cast<int>(std::lround(predicted_dx));
  for (int i = 0; i < o.edge_points; ++i) {
    const double y = y0 + (y1 - y0) * (i + 0.5) / o.edge_points;
    if (const auto s = EdgeShift(prev, next, x, y, centre, o)) pts.emplace_back(y + dy, x + *s);
  }
  const double y_mid = 0.5 * (y0 + y1) + dy;
  // Least squares x = a (y - y_mid) + b, then once more without points more than 2 px off.
  auto fit = [&](const std::vector<std::pair<double, double>>& p) {
    double sy = 0, sx = 0, syy = 0, sxy = 0;
    for (const auto& [y, xx] : p) {
      const double t = y - y_mid;
      sy += t;
      sx += xx;
      syy += t * t;
      sxy += t * xx;
    }
    const double n = static_cast<double>(p.size());
    const double det = n * syy - sy * sy;
    const double a = std::abs(det) > 1e-9 ? (n * sxy - sy * sx) / det : 0.0;
    return std::pair<double, double>{a, (sx - a * sy) / n};
  };
  if (static_cast<int>(pts.size()) < o.min_edge_points) return std::nullopt;
  auto [a, b] = fit(pts);
  std::vector<std::pair<double, double>> inliers;
  for (const auto& p : pts) {
    if (std::abs(a * (p.first - y_mid) + b - p.second) <= 2.0) inliers.push_back(p);
  }
  if (static_cast<int>(inliers.size()) < o.min_edge_points) return std::nullopt;
  std::tie(a, b) = fit(inliers);
  return b;
}

}  // namespace

bool DoorTrackerOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(sigma_pos_frac > 0) || !(sigma_size_frac > 0)) return fail("door tracker: the sigmas must be > 0");
  if (!(min_affinity >= 0 && min_affinity <= 1) || !(min_line_color >= 0 && min_line_color <= 1)) {
    return fail("door tracker: the affinity thresholds must be in [0, 1]");
  }
  if (confirm_frames < 1 || max_missed_frames < 1) return fail("door tracker: T must be >= 1");
  if (revive_frames < 0) return fail("door tracker: revive_frames must be >= 0");
  if (edge_points < 2 || min_edge_points < 2 || min_edge_points > edge_points) {
    return fail("door tracker: need 2 <= min_edge_points <= edge_points");
  }
  if (edge_window_px < 1 || edge_search_px < 1 || !(edge_min_gradient >= 0)) {
    return fail("door tracker: bad edge window, search or gradient");
  }
  return true;
}

std::string ToString(DoorUpdate update) {
  switch (update) {
    case DoorUpdate::kDetection: return "detection";
    case DoorUpdate::kLines: return "lines";
    case DoorUpdate::kPredicted: return "predicted";
  }
  return "?";
}

double ColorAffinity(const ColorHistogram& phi1, const ColorHistogram& phi2) {
  double common = 0, total = 0;
  for (std::size_t i = 0; i < phi1.size(); ++i) {
    common += std::min(phi1[i], phi2[i]);
    total += phi1[i];
  }
  return total > 0 ? common / total : 0.0;
}

double PositionAffinity(const DoorHypothesis& a, const DoorHypothesis& b, const DoorTrackerOptions& o) {
  const Box p = BoxOf(a), q = BoxOf(b);
  const double sigma = std::max(1.0, o.sigma_pos_frac * 0.5 * (p.w + q.w));
  return Gauss(p.cx - q.cx, sigma) * Gauss(p.cy - q.cy, sigma);
}

double SizeAffinity(const DoorHypothesis& a, const DoorHypothesis& b, const DoorTrackerOptions& o) {
  const Box p = BoxOf(a), q = BoxOf(b);
  const double sigma = std::max(1.0, o.sigma_size_frac * 0.5 * (p.w + q.w));
  return Gauss(p.w - q.w, sigma) * Gauss(p.h - q.h, sigma);
}

DoorTracker::DoorTracker(const DoorTrackerOptions& options) : options_(options) {
  std::string error;
  if (!options.Check(&error)) throw InputError(error);
}

bool DoorTracker::FollowEdges(const DoorScene& scene, TrackedDoor* t) {
  const DoorHypothesis& d = t->door;
  const auto left = TrackEdge(prev_gray_, scene.gray, d.x_l, d.y_lt, d.y_lb, t->vx_px, t->vy_px, options_);
  const auto right = TrackEdge(prev_gray_, scene.gray, d.x_r, d.y_rt, d.y_rb, t->vx_px, t->vy_px, options_);
  if (!left || !right || *right - *left < 8.0) return false;
  DoorHypothesis moved = Shifted(d, 0.0, t->vy_px);
  moved.x_l = *left;
  moved.x_r = *right;
  if (ColorAffinity(t->color, DoorColorHistogram(scene, moved)) < options_.min_line_color) return false;
  t->door = moved;
  return true;
}

const std::vector<TrackedDoor>& DoorTracker::Update(const DoorScene& scene,
                                                    const std::vector<DoorHypothesis>& detections) {
  if (scene.gray.empty() || scene.gray.type() != CV_8UC1) throw InputError("door tracker: the scene has no grey image");
  if (frames_ > 0 && (scene.width != width_ || scene.height != height_)) {
    throw InputError(fmt::format("door tracker: frame of {}x{} after frames of {}x{}", scene.width, scene.height, width_,
                                 height_));
  }
  width_ = scene.width;
  height_ = scene.height;

  std::vector<ColorHistogram> colors;
  colors.reserve(detections.size());
  for (const DoorHypothesis& d : detections) colors.push_back(DoorColorHistogram(scene, d));

  // Eq. (5.29) for every (door, detection) pair against the door's predicted position;
  // greedy association, the highest S first.
  struct Pair {
    double s;
    std::size_t door, detection;
  };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < doors_.size(); ++i) {
    const DoorHypothesis predicted = Shifted(doors_[i].door, doors_[i].vx_px, doors_[i].vy_px);
    for (std::size_t j = 0; j < detections.size(); ++j) {
      const double s = PositionAffinity(predicted, detections[j], options_) *
                       SizeAffinity(predicted, detections[j], options_) * ColorAffinity(doors_[i].color, colors[j]);
      if (s >= options_.min_affinity) pairs.push_back({s, i, j});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return std::tie(b.s, a.door, a.detection) < std::tie(a.s, b.door, b.detection);
  });
  std::vector<int> match(doors_.size(), -1);
  std::vector<bool> used(detections.size(), false);
  for (const Pair& p : pairs) {
    if (match[p.door] >= 0 || used[p.detection]) continue;
    match[p.door] = static_cast<int>(p.detection);
    used[p.detection] = true;
  }

  std::vector<TrackedDoor> alive;
  for (std::size_t i = 0; i < doors_.size(); ++i) {
    TrackedDoor t = doors_[i];
    const Box before = BoxOf(t.door);
    ++t.age;
    if (match[i] >= 0) {
      const auto j = static_cast<std::size_t>(match[i]);
      t.door = detections[j];
      t.color = colors[j];
      ++t.detections;
      ++t.consecutive;
      t.missed = 0;
      t.last_update = DoorUpdate::kDetection;
      t.tracked = t.tracked || t.consecutive >= options_.confirm_frames;
    } else {
      // A door not yet tracked needs T consecutive detections: it starts again.
      if (!t.tracked) continue;
      t.consecutive = 0;
      if (++t.missed >= options_.max_missed_frames) {
        if (options_.revive_frames > 0) ended_.push_back({t, frames_});
        continue;
      }
      if (options_.track_lines && !prev_gray_.empty() && FollowEdges(scene, &t)) {
        t.last_update = DoorUpdate::kLines;
      } else {
        t.door = Shifted(t.door, t.vx_px, t.vy_px);
        t.last_update = DoorUpdate::kPredicted;
      }
    }
    // The velocity: smoothed over the updates that measured the door (detections jump by a
    // few pixels from frame to frame), bounded by a quarter of its width per frame, and
    // halved on every frame that only predicted it, so that a lost door does not run away.
    const Box after = BoxOf(t.door);
    if (t.last_update == DoorUpdate::kPredicted) {
      t.vx_px *= 0.5;
      t.vy_px *= 0.5;
    } else if (t.age > 1) {
      const double limit = 0.25 * std::max(1.0, after.w);
      t.vx_px = std::clamp(0.5 * t.vx_px + 0.5 * (after.cx - before.cx), -limit, limit);
      t.vy_px = std::clamp(0.5 * t.vy_px + 0.5 * (after.cy - before.cy), -limit, limit);
    }
    if (t.door.x_r < 0 || t.door.x_l > width_ - 1) continue;  // left the image
    alive.push_back(t);
  }
  // Doors ended too long ago are forgotten; the others may be revived by a detection that
  // no live door took, the best match first.
  std::erase_if(ended_, [&](const Ended& e) { return frames_ - e.frame > options_.revive_frames; });
  for (std::size_t j = 0; j < detections.size(); ++j) {
    if (used[j]) continue;
    double best = options_.min_affinity;
    std::size_t best_k = ended_.size();
    for (std::size_t k = 0; k < ended_.size(); ++k) {
      const TrackedDoor& e = ended_[k].door;
      const double gap = frames_ - ended_[k].frame + 1;
      const DoorHypothesis predicted = Shifted(e.door, gap * e.vx_px, gap * e.vy_px);
      const double s = PositionAffinity(predicted, detections[j], options_) *
                       SizeAffinity(predicted, detections[j], options_) * ColorAffinity(e.color, colors[j]);
      if (s >= best) {
        best = s;
        best_k = k;
      }
    }
    if (best_k == ended_.size()) continue;
    TrackedDoor t = ended_[best_k].door;
    t.door = detections[j];
    t.color = colors[j];
    ++t.detections;
    t.consecutive = 1;
    t.missed = 0;
    t.age += frames_ - ended_[best_k].frame + 1;
    t.last_update = DoorUpdate::kDetection;
    t.vx_px = t.vy_px = 0;
    alive.push_back(t);
    used[j] = true;
    ended_.erase(ended_.begin() + static_cast<std::ptrdiff_t>(best_k));
  }
  for (std::size_t j = 0; j < detections.size(); ++j) {
    if (used[j]) continue;
    TrackedDoor t;
    t.id = next_id_++;
    t.door = detections[j];
    t.color = colors[j];
    t.detections = t.consecutive = 1;
    t.tracked = options_.confirm_frames <= 1;
    alive.push_back(t);
  }
  doors_ = std::move(alive);
  scene.gray.copyTo(prev_gray_);
  ++frames_;
  return doors_;
}

}  // namespace otsv::doors
