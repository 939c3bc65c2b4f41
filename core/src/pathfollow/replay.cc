#include "otsv/pathfollow/replay.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "otsv/base/error.h"
#include "otsv/pathfollow/funnel_lane.h"

namespace otsv::pathfollow {
namespace {

double WrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// Progress along a segment, step by step the larger of the distance driven and kTurnRadius
// times the heading change, so that a teach run that turned on the spot (no distance)
// still advances, while the small heading corrections of straight driving add nothing
// (summed, they made replays fall behind on long paths); in metres. Replays measure it the
// same way from their odometry.
constexpr double kTurnRadiusM = 0.5;
// How far (in progress) the teach clock may run ahead of the robot.
constexpr double kProgressSlackM = 0.05;

double StepProgress(double distance_m, double heading_change_rad) {
  return std::max(std::abs(distance_m), kTurnRadiusM * std::abs(heading_change_rad));
}

// Progress at each teach sample of a segment.
std::vector<double> ProfileProgress(const io::TeachSegment& s) {
  std::vector<double> p(s.profile.size(), 0.0);
  for (std::size_t k = 1; k < s.profile.size(); ++k) {
    p[k] = p[k - 1] + StepProgress(s.profile[k].distance_m - s.profile[k - 1].distance_m,
                                   WrapAngle(s.profile[k].heading_rad - s.profile[k - 1].heading_rad));
  }
  return p;
}

}  // namespace

std::string_view ToString(Variant v) {
  return v == Variant::kCombination ? "combination" : "vision_only";
}

std::string_view ToString(ReplayState s) {
  switch (s) {
    case ReplayState::kFollowing: return "following";
    case ReplayState::kStopped: return "stopped";
    case ReplayState::kFinished: return "finished";
  }
  return "?";
}

bool ReplayOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(gamma_rad_per_px > 0)) return fail("gamma must be > 0");
  if (!(beta >= 0 && beta <= 1)) return fail("beta must be in [0, 1]");
  if (!(turn_gain_per_s > 0) || !(bang_bang_turn_radps > 0) || !(bang_bang_dead_band_rad >= 0)) {
    return fail("turn gains must be > 0");
  }
  if (!(max_speed_mps > 0) || !(max_turn_radps > 0) || !(lag_stop_rad > 0)) {
    return fail("speed limits and lag_stop_rad must be > 0");
  }
  if (transition_window < 3) return fail("transition window must be >= 3 frames");
  if (!(odometry_sigma_fraction > 0 && odometry_sigma_fraction <= 10)) return fail("odometry sigma fraction must be in (0, 10]");
  if (!(min_progress > 0 && min_progress < 1 && max_progress > 1)) {
    return fail("progress bounds must satisfy 0 < min < 1 < max");
  }
  if (!(end_min_progress >= 0 && end_min_progress <= 1) || end_window < 2 || !(end_lead_frames >= 0) ||
      !(end_overrun_m >= 0)) {
    return fail("end-by-vision settings out of range");
  }
  if (!(lookahead_s >= 0 && lookahead_s < 10)) {
    return fail("lookahead must be in [0, 10) s");
  }
  if (!(loss_fraction > 0 && loss_fraction < 1) || !(loss_window_s > 0) || min_features < 1 ||
      !(resume_fraction > 0 && resume_fraction <= 1)) {
    return fail("feature-loss settings out of range");
  }
  return tracker.Check(error);
}

Replayer::Replayer(const io::TeachDatabase* db, const ReplayOptions& options)
    : db_(db), options_(options), tracker_(options.tracker), rng_(options.seed) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument("replay options: " + error);
  if (db == nullptr || !db->Check(&error)) throw InputError("replay: invalid teach database: " + error);
}

Replayer::~Replayer() = default;

void Replayer::StartSegment(int segment, const Pose2& odometry, double carried_m, double carried_s) {
  if (segment == 0) {
    segment_start_heading_rad_ = odometry.theta_rad;
  } else {
    // The next segment's taught heading starts from the current one, so that a heading
    // correction vision has made is kept rather than undone, plus the part of the previous
    // segment's taught turn not yet done (at most that turn, in its direction), so that a
    // transition in the middle of a turn does not cut it short.
    const double turn = db_->segments[static_cast<std::size_t>(segment - 1)].heading_change_rad;
    const double unfinished = WrapAngle(segment_start_heading_rad_ + turn - odometry.theta_rad);
    segment_start_heading_rad_ = odometry.theta_rad + std::clamp(unfinished, std::min(0.0, turn), std::max(0.0, turn));
  }
  segment_ = segment;
  segment_start_odometry_ = odometry;
  segment_distance_m_ = carried_m;
  segment_frames_ = 0;
  teach_clock_s_ = 0.0;
  const io::TeachSegment& seg = db_->segments[static_cast<std::size_t>(segment)];
  segment_progress_ = ProfileProgress(seg);
  if (options_.variant == Variant::kVisionOnly) {
    teach_clock_s_ = std::min(carried_s, seg.duration_s);
  } else if (carried_m > 0 && seg.profile.size() > 1) {
    const std::vector<double>& p = segment_progress_;
    const auto it = std::lower_bound(p.begin(), p.end(), carried_m);
    teach_clock_s_ = static_cast<double>(it - p.begin()) * seg.duration_s / static_cast<double>(seg.profile.size() - 1);
  }
  frames_since_transition_ = 0;
  corresponded_ = false;
  tracked_.clear();
  deltas_.clear();
  spread_changes_.clear();
  counts_.clear();
}

// KLT from the segment's first teach image into the current image (Sec. 3.3).
bool Replayer::Correspond(const image::Pyramid& current) {
  const io::TeachSegment& s = db_->segments[static_cast<std::size_t>(segment_)];
  if (teach_pyramid_segment_ != segment_) {
    teach_pyramid_.Build(s.first_image, options_.tracker.pyramid_levels);
    teach_pyramid_segment_ = segment_;
  }
  pts_.clear();
  for (const io::TaughtFeature& f : s.features) pts_.push_back(f.first_px);
  results_.resize(pts_.size());
  tracker_.Track(teach_pyramid_, current, pts_, results_);
  tracked_.clear();
  for (std::size_t i = 0; i < results_.size(); ++i) {
    if (results_[i].status == klt::TrackStatus::kTracked) {
      tracked_.push_back({results_[i].pt, s.features[i].milestone_px, results_[i].pt});
    }
  }
  return static_cast<int>(tracked_.size()) >= options_.min_features;
}

double Replayer::SpreadChange(const std::vector<Tracked>& tracked, const std::vector<cv::Point2f>& milestones) {
  // The offsets current - milestone, now and a frame ago, less their means (a turn shifts
  // every feature alike and drops out, as pitch does in the rows). Driving toward the
  // milestone, features move out from the focus of expansion as their depth shrinks, so the
  // offsets' spread shrinks until the view matches the milestone best and grows past it.
  const std::size_t n = tracked.size();
  if (n < 2) return 0.0;
  cv::Point2d mean_now(0, 0), mean_prev(0, 0);
  for (std::size_t i = 0; i < n; ++i) {
    mean_now += cv::Point2d(tracked[i].current - milestones[i]);
    mean_prev += cv::Point2d(tracked[i].previous - milestones[i]);
  }
  mean_now *= 1.0 / static_cast<double>(n);
  mean_prev *= 1.0 / static_cast<double>(n);
  double change = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Point2d now = cv::Point2d(tracked[i].current - milestones[i]) - mean_now;
    const cv::Point2d prev = cv::Point2d(tracked[i].previous - milestones[i]) - mean_prev;
    change += now.dot(now) - prev.dot(prev);
  }
  return change / static_cast<double>(n);
}

double Replayer::Delta(double progress, double heading_rad, double feature_mse) const {
  const io::TeachSegment& s = db_->segments[static_cast<std::size_t>(segment_)];
  const double eps_f = feature_mse;
  double delta = std::exp(-eps_f * eps_f / (2.0 * sigma_f_ * sigma_f_));
  if (options_.variant == Variant::kVisionOnly) return delta;
  const std::vector<double>& p = segment_progress_;
  const double sigma_o = std::max(0.02, options_.odometry_sigma_fraction * p.back());
  const double eps_o = progress - p.back();
  const double sigma_h = std::max(2.0 * std::numbers::pi / 180.0, s.max_heading_variation_rad);
  const double eps_h = WrapAngle(heading_rad - s.heading_change_rad);
  delta *= std::exp(-eps_o * eps_o / (2.0 * sigma_o * sigma_o)) * std::exp(-eps_h * eps_h / (2.0 * sigma_h * sigma_h));
  return delta;
}

ReplayDecision Replayer::Step(const cv::Mat& gray, double t_s, const Pose2& odometry) {
  ReplayDecision d = Decide(gray, t_s, odometry);
  d.teach_frame = TeachFrame();
  return d;
}

double Replayer::TeachFrame() const {
  const io::TeachSegment& seg = db_->segments[static_cast<std::size_t>(segment_)];
  if (finished_) return static_cast<double>(seg.last_frame);
  const double fraction = seg.duration_s > 0 ? std::clamp(teach_clock_s_ / seg.duration_s, 0.0, 1.0) : 1.0;
  return static_cast<double>(seg.first_frame) + fraction * static_cast<double>(seg.last_frame - seg.first_frame);
}

ReplayDecision Replayer::Decide(const cv::Mat& gray, double t_s, const Pose2& odometry) {
  ReplayDecision d;
  d.segment = segment_;
  if (finished_) {
    d.state = ReplayState::kFinished;
    d.reason = "path complete";
    return d;
  }
  if (gray.type() != CV_8UC1 || gray.cols != db_->width_px || gray.rows != db_->height_px) {
    throw InputError(fmt::format("replay: expected an 8-bit grey {}x{} image (the teach run's), got {}x{} type {}",
                                 db_->width_px, db_->height_px, gray.cols, gray.rows, gray.type()));
  }
  if (!std::isfinite(t_s) || !std::isfinite(odometry.x_m) || !std::isfinite(odometry.y_m) ||
      !std::isfinite(odometry.theta_rad)) {
    d.state = ReplayState::kStopped;
    d.reason = "odometry or time not finite";
    return d;
  }
  current_.Build(gray, options_.tracker.pyramid_levels);
  if (!have_prev_) {
    StartSegment(0, odometry);
    prev_odometry_ = odometry;
    have_prev_ = true;
  }
  const io::TeachSegment* seg = &db_->segments[static_cast<std::size_t>(segment_)];
  const bool vision_only = options_.variant == Variant::kVisionOnly;

  // Progress along the segment by odometry.
  const double step = std::hypot(odometry.x_m - prev_odometry_.x_m, odometry.y_m - prev_odometry_.y_m);
  segment_distance_m_ += StepProgress(step, WrapAngle(odometry.theta_rad - prev_odometry_.theta_rad));
  prev_odometry_ = odometry;
  ++segment_frames_;
  ++frames_since_transition_;

  // Features: correspondence at the segment's start (and while stopped), else tracking.
  const bool usable = static_cast<int>(seg->features.size()) >= options_.min_features;
  if (usable && (!corresponded_ || stopped_)) {
    const bool ok = Correspond(current_);
    if (!corresponded_) {
      corresponded_ = true;
      start_features_ = static_cast<int>(tracked_.size());
      double mse = 0;
      for (const Tracked& f : tracked_) {
        const cv::Point2f e = f.current - f.milestone;
        mse += e.dot(e);
      }
      sigma_f_ = std::max(1.0, tracked_.empty() ? 1.0 : mse / tracked_.size());
      counts_.clear();
    } else if (ok && static_cast<double>(tracked_.size()) >= options_.resume_fraction * start_features_) {
      stopped_ = false;
      counts_.clear();
      d.reason = fmt::format("features reacquired: {} of {}", tracked_.size(), start_features_);
    }
  } else if (usable && !tracked_.empty()) {
    pts_.clear();
    for (const Tracked& f : tracked_) pts_.push_back(f.current);
    results_.resize(pts_.size());
    tracker_.Track(prev_, current_, pts_, results_);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < tracked_.size(); ++i) {
      if (results_[i].status != klt::TrackStatus::kTracked) continue;
      tracked_[kept] = {results_[i].pt, tracked_[i].milestone, tracked_[i].current};
      ++kept;
    }
    tracked_.resize(kept);
  }
  std::swap(prev_, current_);

  // Sudden loss (Sec. 3.4.2).
  counts_.push_back({t_s, static_cast<int>(tracked_.size())});
  while (!counts_.empty() && counts_.front().first < t_s - options_.loss_window_s) counts_.pop_front();
  if (usable && !stopped_) {
    int recent = 0;
    for (const auto& c : counts_) recent = std::max(recent, c.second);
    const int n = static_cast<int>(tracked_.size());
    // A sudden loss of a large share counts only where there were enough features to lose;
    // with a handful left the combination goes on by odometry (vision-only cannot).
    const bool sudden = recent >= 2 * options_.min_features && n < (1.0 - options_.loss_fraction) * recent;
    if (sudden || (vision_only && n < options_.min_features)) {
      stopped_ = true;
      d.reason = fmt::format("feature loss: {} of {} features left within {} s", n, recent, options_.loss_window_s);
    }
  }
  if (!usable && vision_only) {
    d.state = ReplayState::kStopped;
    d.reason = fmt::format("segment {} has {} taught features, too few to follow by vision", segment_,
                           seg->features.size());
    return d;
  }
  if (stopped_) {
    d.state = ReplayState::kStopped;
    if (d.reason.empty()) d.reason = "waiting for features to be reacquired";
    return d;
  }

  // Roll compensation (Sec. 3.3), then the funnel lane (Sec. 3.1.2).
  const cv::Point2f center(static_cast<float>(db_->cx_px), static_cast<float>(db_->cy_px));
  // Per-step buffers are members, so the step reuses their storage frame after frame.
  std::vector<cv::Point2f>& milestones = milestones_;
  std::vector<cv::Point2f>& currents = currents_;
  milestones.clear();
  currents.clear();
  for (const Tracked& f : tracked_) {
    milestones.push_back(f.milestone);
    currents.push_back(f.current);
  }
  if (!vision_only && options_.roll_compensation) {
    const RollEstimate roll = EstimateRoll(milestones, currents, options_.roll, &rng_);
    if (roll.valid) {
      d.roll_rad = roll.angle_rad;
      for (cv::Point2f& m : milestones) m = RotateAbout(m, center, roll.angle_rad);
    }
  }
  std::vector<FeaturePair>& pairs = pairs_;
  pairs.clear();
  double mse = 0;
  for (std::size_t i = 0; i < milestones.size(); ++i) {
    pairs.push_back({currents[i].x - center.x, milestones[i].x - center.x});
    const Vote v = FeatureVote(pairs.back().u_current_px, pairs.back().u_milestone_px);
    d.votes_left += v == Vote::kLeft;
    d.votes_right += v == Vote::kRight;
    const cv::Point2f e = currents[i] - milestones[i];
    mse += e.dot(e);
  }
  if (!pairs.empty()) mse /= static_cast<double>(pairs.size());
  d.features = static_cast<int>(pairs.size());
  d.vision_heading_right_rad = CombinedHeadingRight(pairs, options_.gamma_rad_per_px, 1.0, 0.0);

  // The teach clock: taught time within the segment. It runs with real time but never
  // ahead of where the robot is: it stops at the taught time at which the taught progress
  // exceeds the replay's by progress_slack_m (the robot lags, e.g. turning on the spot).
  // Speed and heading reference come from the teach profile at the clock, so the replay
  // drives as the teach run did, slowing in turns (Sec. 3.4.3). [23] (vision only) has no
  // odometry: its clock is plain time.
  const std::vector<double>& progress = segment_progress_;
  const double teach_dt = seg->profile.size() > 1 ? seg->duration_s / static_cast<double>(seg->profile.size() - 1) : 0.0;
  const double dt = (segment_frames_ > 1 || segment_ > 0) ? std::max(0.0, t_s - prev_t_s_) : 0.0;
  prev_t_s_ = t_s;
  teach_clock_s_ += dt;
  if (!vision_only && teach_dt > 0) {
    const auto it = std::upper_bound(progress.begin(), progress.end(), segment_distance_m_ + kProgressSlackM);
    const double limit = static_cast<double>(it - progress.begin()) * teach_dt;
    teach_clock_s_ = std::min(teach_clock_s_, limit);
  }
  auto at_time = [&](double time_s, auto field) {
    if (teach_dt <= 0) return field(seg->profile.back());
    const double x = std::clamp(time_s / teach_dt, 0.0, static_cast<double>(seg->profile.size() - 1));
    const std::size_t k = static_cast<std::size_t>(x);
    if (k + 1 >= seg->profile.size()) return field(seg->profile.back());
    const double w = x - static_cast<double>(k);
    return (1 - w) * field(seg->profile[k]) + w * field(seg->profile[k + 1]);
  };
  auto speed = [](const io::TeachSample& s) { return s.speed_mps; };
  auto heading = [](const io::TeachSample& s) { return s.heading_rad; };
  const double heading_now = WrapAngle(odometry.theta_rad - segment_start_heading_rad_);
  const double v = std::clamp(at_time(teach_clock_s_, speed), 0.0, options_.max_speed_mps);
  double desired = at_time(teach_clock_s_ + options_.lookahead_s, heading);
  if (teach_clock_s_ + options_.lookahead_s > seg->duration_s &&
      segment_ + 1 < static_cast<int>(db_->segments.size())) {
    // Looking past the milestone: on into the next segment's profile.
    const io::TeachSegment& next = db_->segments[static_cast<std::size_t>(segment_ + 1)];
    const double over = teach_clock_s_ + options_.lookahead_s - seg->duration_s;
    const double next_dt = next.profile.size() > 1 ? next.duration_s / static_cast<double>(next.profile.size() - 1) : 1.0;
    const std::size_t k = std::min(next.profile.size() - 1, static_cast<std::size_t>(over / next_dt));
    desired = seg->heading_change_rad + next.profile[k].heading_rad;
  }
  d.odometry_heading_right_rad = -WrapAngle(desired - heading_now);

  double omega = 0;
  if (vision_only) {
    d.heading_right_rad = d.vision_heading_right_rad;
    if (std::abs(d.heading_right_rad) > options_.bang_bang_dead_band_rad) {
      omega = d.heading_right_rad > 0 ? -options_.bang_bang_turn_radps : options_.bang_bang_turn_radps;
    }
  } else {
    const double beta = pairs.empty() ? 0.0 : options_.beta;
    d.heading_right_rad = CombinedHeadingRight(pairs, options_.gamma_rad_per_px, beta, d.odometry_heading_right_rad);
    omega = -options_.turn_gain_per_s * d.heading_right_rad;
  }
  d.omega_radps = std::clamp(omega, -options_.max_turn_radps, options_.max_turn_radps);
  // While the robot's heading lags the taught one by more than 0.3 lag_stop_rad (it started a
  // turn late), it slows down, to turning on the spot at lag_stop_rad, as the operator did:
  // driving on at the taught speed would carry it off the turn.
  const double lag = std::abs(d.odometry_heading_right_rad);
  const double free = 0.3 * options_.lag_stop_rad;  // small lags: full speed
  d.v_mps = vision_only ? v : v * std::clamp((options_.lag_stop_rad - lag) / (options_.lag_stop_rad - free), 0.0, 1.0);

  // Segment transition (Eq. 3.2 and the 5-frame majority test).
  d.delta = Delta(segment_distance_m_, heading_now, mse);
  deltas_.push_back({d.delta, segment_distance_m_, t_s});
  while (static_cast<int>(deltas_.size()) > options_.transition_window + 1) deltas_.pop_front();
  int decreases = 0;
  for (std::size_t k = 1; k < deltas_.size(); ++k) decreases += deltas_[k].delta < deltas_[k - 1].delta;
  const bool window_full = static_cast<int>(deltas_.size()) == options_.transition_window + 1;
  const bool past_peak = window_full && 2 * decreases > options_.transition_window;
  // Past the peak, with at least min_progress of the taught segment behind (by the teach
  // clock); or settled at the milestone (the clock at the segment's end and delta no
  // longer rising); or forced at max_progress.
  const double done_fraction = seg->duration_s > 0 ? teach_clock_s_ / seg->duration_s : 1.0;
  const bool settled = window_full && done_fraction >= 1.0 && deltas_.back().delta <= deltas_.front().delta + 1e-3;
  const double max_fraction = options_.max_progress;
  // The last milestone is the end of the path: stopping early there is not made good by a
  // later segment, so its delta peak only counts from 90 % of the taught time on.
  const bool last = segment_ + 1 >= static_cast<int>(db_->segments.size());
  const double min_progress = last ? std::max(options_.min_progress, 0.9) : options_.min_progress;
  // The end of the path (combination): with end_by_vision, where the view matches the last
  // milestone best, the spread of the feature offsets about to stop shrinking, bounded by the
  // taught odometry plus end_overrun_m; else, and with too few features, where the taught
  // odometry is driven (replay.h).
  const bool end_vision = last && !vision_only && options_.end_by_vision &&
                          d.features >= options_.min_features;
  bool end_by_spread = false;
  if (end_vision) {
    spread_changes_.push_back(SpreadChange(tracked_, milestones));
    while (static_cast<int>(spread_changes_.size()) > options_.end_window) spread_changes_.pop_front();
    if (static_cast<int>(spread_changes_.size()) == options_.end_window && done_fraction >= options_.end_min_progress) {
      // A line through the last end_window changes (least squares over k = 0..w-1), read
      // end_lead_frames past the newest: the spread's minimum is where its change crosses
      // zero, and the line's centre lags the newest frame by (w - 1) / 2 frames.
      const int w = options_.end_window;
      double sk = 0, sg = 0, skk = 0, skg = 0;
      for (int k = 0; k < w; ++k) {
        const double g = spread_changes_[static_cast<std::size_t>(k)];
        sk += k;
        sg += g;
        skk += k * k;
        skg += k * g;
      }
      const double denominator = w * skk - sk * sk;
      const double slope = denominator > 0 ? (w * skg - sk * sg) / denominator : 0.0;
      const double intercept = (sg - slope * sk) / w;
      end_by_spread = intercept + slope * (w - 1 + options_.end_lead_frames) >= 0;
    }
  }
  const double end_m = progress.back() + (end_vision ? options_.end_overrun_m : 0.0);
  const bool end_by_odometry = last && !vision_only && segment_distance_m_ >= end_m;
  const bool by_delta = !end_vision && (((past_peak && done_fraction >= min_progress) || settled) &&
                                        frames_since_transition_ >= options_.transition_window);
  const bool transition = by_delta || done_fraction >= max_fraction || end_by_spread || end_by_odometry;
  if (transition) {
    std::string why;
    if (end_by_spread) {
      why = fmt::format("segment {}: the view matches the last milestone (feature offsets no longer shrinking)", segment_);
    } else if (by_delta && past_peak && done_fraction >= min_progress) {
      why = fmt::format("segment {} milestone reached (delta past its peak)", segment_);
    } else if (by_delta && settled) {
      why = fmt::format("segment {} milestone reached (delta settled at the segment's end)", segment_);
    } else if (end_by_odometry) {
      why = end_vision ? fmt::format("segment {}: {:.2f} m beyond its taught odometry (the view never matched the milestone)",
                                     segment_, options_.end_overrun_m)
                       : fmt::format("segment {}: the taught odometry of the last segment is driven", segment_);
    } else {
      why = fmt::format("segment {} forced at {:.0f}% of its taught time", segment_, 100 * done_fraction);
    }
    if (segment_ + 1 >= static_cast<int>(db_->segments.size())) {
      finished_ = true;
      d.state = ReplayState::kFinished;
      d.reason = why + "; path complete";
      d.v_mps = d.omega_radps = 0;
    } else {
      // The milestone was where delta peaked (past_peak) or where the taught length ended
      // (forced); what the robot has driven since is carried into the next segment, so
      // the detection delay of the 5-frame test does not pile up along the path.
      double carried_m = 0.0, carried_s = 0.0;
      if (past_peak) {
        const auto peak = std::max_element(deltas_.begin(), deltas_.end(),
                                           [](const DeltaSample& a, const DeltaSample& b) { return a.delta < b.delta; });
        carried_m = segment_distance_m_ - peak->progress_m;
        carried_s = t_s - peak->t_s;
      } else if (!settled) {
        carried_m = std::max(0.0, segment_distance_m_ - progress.back());
        carried_s = std::max(0.0, teach_clock_s_ - seg->duration_s);
      }
      StartSegment(segment_ + 1, odometry, carried_m, carried_s);
      d.segment = segment_;
      d.transitioned = true;
      d.reason = why;
    }
  }
  return d;
}

}  // namespace otsv::pathfollow
