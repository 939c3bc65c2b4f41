#pragma once

// The replay phase of Sec. 3.3: the robot, placed near the taught start, proceeds through
// the taught segments. At each segment's start the KLT tracker puts the segment's taught
// features into correspondence with the current image (from the segment's first teach
// image); the features are then tracked frame to frame and compared with their milestone
// positions, after roll compensation (roll.h), to give the funnel-lane heading of
// Sec. 3.1.2, combined with the taught odometry heading by Eq. (3.1) (funnel_lane.h). The
// segment ends when the likelihood delta of Eq. (3.2) has passed its peak (the 5-frame
// majority test); the robot stops when a large share of the features is suddenly lost
// (an occluder, Sec. 3.4.2) and goes on once they are reacquired. Speed follows the teach
// run's, so the robot slows in turns (Sec. 3.4.3).
//
// Two variants (Table 3.1): kCombination, this dissertation's; and kVisionOnly, the earlier
// algorithm [23]: vision alone (beta = 1, transitions from the feature term of delta
// alone), bang-bang turning, no roll compensation.
//
// Interpretation of Sec. 3.3's transition rule (the text says "if most delta increase, the
// algorithm transitions", but delta as defined is a likelihood that peaks at the milestone):
// we transition when most of the last five changes of delta are decreases, i.e. after its
// peak, and only once min_progress of the segment's taught time is replayed (by a teach
// clock that waits for the robot, see replay.cc; plain time for kVisionOnly); or when the
// clock has reached the segment's end and delta has stopped rising. A transition is forced
// at max_progress times the taught time. The last segment (combination) ends where its
// taught odometry is driven, or, with end_by_vision (our addition), where the view matches
// the last milestone best: where the spread of the features' offsets from their milestone
// positions stops shrinking, bounded by the taught odometry plus end_overrun_m, and by the
// taught odometry alone with too few features. The
// previous/next-segment checks become: never transition back, and at most one transition per
// five frames.
//
// Pure core code: no I/O; one Replayer per replay; Step() per frame.

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/base/pose.h"
#include "otsv/image/pyramid.h"
#include "otsv/io/teach_db.h"
#include "otsv/klt/tracker.h"
#include "otsv/pathfollow/funnel_lane.h"
#include "otsv/pathfollow/roll.h"

namespace otsv::pathfollow {

enum class Variant { kCombination, kVisionOnly };
std::string_view ToString(Variant variant);  // "combination", "vision_only"

struct ReplayOptions {
  Variant variant = Variant::kCombination;
  // Sec. 3.1.2: "pixels to radians". 1 / focal length would be 0.0036 for a 60-degree
  // webcam at 320 px; as a gain of the controller it is larger, since the mean of
  // Eq. (3.1) counts the features that do not vote. Chosen on `lab`, seed 1 (README).
  double gamma_rad_per_px = 0.02;
  // Eq. (3.1): weight of vision against the taught odometry heading.
  double beta = 0.5;
  // Turn rate per radian of desired heading (combination): omega = -gain * theta_d.
  double turn_gain_per_s = 1.5;
  // Looking ahead along the taught odometry profile for the desired heading.
  double lookahead_s = 0.4;
  // The combination slows when its heading lags the taught heading by more than 0.3 times
  // this, and turns on the spot at this lag (replay.cc).
  double lag_stop_rad = 0.35;
  // Bang-bang turning of [23]: this turn rate whenever |mean heading| exceeds the dead band.
  double bang_bang_turn_radps = 0.35;
  double bang_bang_dead_band_rad = 0.003;
  // Limits of the commands (the P3-AT's, Ch. 3).
  double max_speed_mps = 0.75;
  double max_turn_radps = 0.5236;
  RollOptions roll;
  bool roll_compensation = true;  // ignored (off) for kVisionOnly
  // Segment transitions (Eq. 3.2).
  int transition_window = 5;
  // sigma_o of Eq. (3.2) as a fraction of the segment's taught length (the text: 1). With
  // the whole length the odometry term is flat near the milestone and the 5-frame test
  // fires early, on noise. This and min_progress were chosen on `lab` and `parking`, seed 1
  // (README); `rough` was not looked at before the final run. min_progress was 0.8: in
  // `parking` (buildings 30-60 m away) the feature term of Eq. (3.2) hardly changes within a
  // segment, its noise made delta "peak" from 80 % of the taught time on, and the belief ran
  // ahead of the robot by up to 0.9 m at the end; 0.9 left `lab` unchanged (seeds 1-3).
  double odometry_sigma_fraction = 0.33;
  double min_progress = 0.9;
  double max_progress = 2.0;
  // The end of the path by vision (combination; see above): from end_min_progress of the
  // last segment's taught time, the path ends where the spread of the features' offsets
  // from the milestone is about to grow: a line fitted to its last end_window frame-to-frame
  // changes reaches zero within end_lead_frames; at the latest end_overrun_m (odometry
  // progress) beyond the taught length. Off (the default: in `lab` it did not beat the
  // taught odometry over held-out seeds, README): the taught odometry ends the path. On
  // for ground where the wheels slip, where the odometry's end falls short.
  bool end_by_vision = false;
  double end_min_progress = 0.7;
  int end_window = 5;
  double end_lead_frames = 2.0;
  double end_overrun_m = 1.5;
  // Sec. 3.4.2: stop when more than loss_fraction of the features present within the last
  // loss_window_s is lost (of at least 2 min_features), or, vision only, fewer than
  // min_features remain; resume when correspondence with the segment's first teach image
  // gives back resume_fraction of those at its start. With fewer than min_features the
  // combination follows the taught odometry alone.
  double loss_fraction = 0.5;
  double loss_window_s = 0.5;
  int min_features = 4;
  double resume_fraction = 0.5;
  klt::TrackerOptions tracker;
  std::uint32_t seed = 1;  // RANSAC

  bool Check(std::string* error) const;
};

enum class ReplayState { kFollowing, kStopped, kFinished };
std::string_view ToString(ReplayState state);

// What a step decided, and why (DESIGN.md's Decision).
struct ReplayDecision {
  double v_mps = 0.0;
  double omega_radps = 0.0;
  ReplayState state = ReplayState::kFollowing;
  std::string reason;  // for kStopped and kFinished, and for transitions
  int segment = 0;
  bool transitioned = false;  // this step entered `segment`
  int features = 0;           // tracked and compared this step
  int votes_left = 0, votes_right = 0;
  double delta = 0.0;  // Eq. (3.2)
  double heading_right_rad = 0.0;         // theta_d of Eq. (3.1), positive: turn right
  double vision_heading_right_rad = 0.0;  // its visual term (the mean of theta_d^(i))
  double odometry_heading_right_rad = 0.0;
  double roll_rad = 0.0;  // estimated roll of the current view against the milestone
  // Where along the teach run the replay believes the robot is: the current segment's
  // first teach frame plus its teach clock, in (fractional) teach frames. Compared with
  // where the robot truly is along the taught path, it is the along-path error of
  // Fig. 3.17b.
  double teach_frame = 0.0;
};

class Replayer {
 public:
  // `db` must outlive the replayer. Throws std::invalid_argument for bad options and
  // InputError for a database that fails its Check().
  Replayer(const io::TeachDatabase* db, const ReplayOptions& options);
  ~Replayer();

  // One frame: 8-bit grey of the database's size, its time and the odometry. Throws
  // InputError for a wrong image size; non-finite odometry or time gives a stop.
  ReplayDecision Step(const cv::Mat& gray, double t_s, const Pose2& odometry);

  int segment() const { return segment_; }
  bool finished() const { return finished_; }

 private:
  struct Tracked {
    cv::Point2f current, milestone;
    cv::Point2f previous;  // in the previous frame; equal to current after correspondence
  };
  // The change since the previous frame of the spread (variance) of the offsets
  // current - milestone over the tracked features (roll-compensated milestones), px^2;
  // 0 with fewer than two.
  static double SpreadChange(const std::vector<Tracked>& tracked, const std::vector<cv::Point2f>& milestones);
  ReplayDecision Decide(const cv::Mat& gray, double t_s, const Pose2& odometry);
  double TeachFrame() const;
  bool Correspond(const image::Pyramid& current);
  // Enters `segment`; `carried_m` / `carried_s` are how far (odometry progress) and how
  // long the robot has been past the previous milestone already.
  void StartSegment(int segment, const Pose2& odometry, double carried_m = 0.0, double carried_s = 0.0);
  double Delta(double distance_m, double heading_rad, double feature_mse) const;

  const io::TeachDatabase* db_;
  ReplayOptions options_;
  klt::Tracker tracker_;
  std::mt19937 rng_;
  image::Pyramid teach_pyramid_, prev_, current_;
  int teach_pyramid_segment_ = -1;
  int segment_ = 0;
  bool finished_ = false;
  bool corresponded_ = false;
  bool stopped_ = false;
  int start_features_ = 0;
  std::vector<Tracked> tracked_;
  std::vector<cv::Point2f> pts_;
  std::vector<cv::Point2f> milestones_, currents_;
  std::vector<FeaturePair> pairs_;
  std::vector<klt::TrackResult> results_;
  // Segment state. The taught heading at the segment's start in the replay's odometry
  // frame (see StartSegment in replay.cc).
  double segment_start_heading_rad_ = 0.0;
  Pose2 segment_start_odometry_;
  Pose2 prev_odometry_;
  double segment_distance_m_ = 0.0;  // progress by odometry (replay.cc: distance + turns)
  double teach_clock_s_ = 0.0;
  std::vector<double> segment_progress_;  // ProfileProgress of the current segment
  double prev_t_s_ = 0.0;
  int segment_frames_ = 0;
  int frames_since_transition_ = 0;
  double sigma_f_ = 1.0;
  struct DeltaSample {
    double delta, progress_m, t_s;
  };
  std::deque<DeltaSample> deltas_;
  std::deque<double> spread_changes_;  // the last end_window SpreadChange()s
  std::deque<std::pair<double, int>> counts_;  // (t_s, features) over the loss window
  bool have_prev_ = false;
};

}  // namespace otsv::pathfollow
