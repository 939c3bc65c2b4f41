#pragma once

// Binocular Sparse Feature Segmentation (BSFS, Ch. 4): the person follower.
//
//   BsfsTracker bsfs(options);
//   for each stereo pair: BsfsFrame out = bsfs.Process(left, right);   // track + command
//
// Modes (Fig. 4.1, 4.5):
//   detection: features selected over the left image and matched into the right one
//     (Sec. 4.2) are tracked to the next frame and matched again, and the three steps of
//     Sec. 4.3 segment the person from (x, y, d) in both frames. Enough person features:
//     tracking. Some, but too few: waiting (the person stands still and step 2 takes the
//     features for background; the robot waits until enough are found, Fig. 4.5).
//   tracking: the person's features are tracked frame to frame in the left image (KLT) and
//     matched into the right one; features whose disparity leaves the person's by more
//     than epsilon_d are dropped (Sec. 4.4); with too few left, back to detection.
// In both modes the face detector runs every face_interval frames; a face gives the
// person's disparity when there is none yet, and features outside the body box below it
// are discarded (Sec. 4.3).
//
// Additions of ours, each an option: in tracking mode, new features are selected inside
// the person's box and kept when their disparity is the person's (top_up), so that the
// feature set is renewed as the person turns; and Initialize(box) starts tracking from a
// given box (the OTB protocol used by the open-loop eval, which initialises every tracker
// from the first ground-truth box). The command of Eq. (4.5) takes the person's disparity
// less the rig's estimated disparity offset (estimate_disparity_offset).

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/image/pyramid.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"
#include "otsv/person/control.h"
#include "otsv/person/face_detector.h"
#include "otsv/person/segmentation.h"
#include "otsv/person/stereo_disparity.h"

namespace otsv::io {
struct CameraInfo;
}  // namespace otsv::io

namespace otsv::person {

enum class Mode : std::uint8_t { kDetection, kWaiting, kTracking };
std::string_view ToString(Mode mode);

struct BsfsOptions {
  StereoOptions stereo;
  SegmentationOptions segmentation;
  ControlOptions control;
  klt::TrackerOptions tracker;  // frame to frame in the left image (Sec. 4.4)
  klt::SelectorOptions detection_selector = [] {
    klt::SelectorOptions s;
    s.max_features = 150;
    s.min_distance_px = 8.0;
    return s;
  }();
  // Detection segments the motion over this many frames (ours: the dissertation ran at
  // 16 Hz; at 30 Hz a person walking away moves too little in one frame for Eq. 4.4).
  int detection_interval_frames = 5;
  // Ours: within reacquire_frames of losing the track, the disparity-gated features near
  // the person's last position re-acquire it when steps 2 and 3 find nothing (see
  // Reacquire in bsfs.cc).
  bool reacquire = true;
  int reacquire_frames = 90;
  double reacquire_radius_px = 60.0;
  double reacquire_gate_fraction = 0.5;  // |d - d~| <= this * d~, at most
  // The gate opens from reacquire_gate_start_fraction at the loss by
  // reacquire_gate_growth_per_frame per frame since, up to reacquire_gate_fraction: the
  // relative change of the disparity is the relative change of the depth, about 0.36 per
  // second (0.012 per frame at 30 Hz) for a person 2.5 m away walking off at 0.9 m/s from
  // the stopped robot. Opened fully at once, the gate let a nearer walker who had just
  // occluded the person (disparity 15-17 against the person's 10) re-acquire the track a
  // few frames after the loss (closed loop, seed 1, trials 0 and 7: lost at 165 s).
  double reacquire_gate_start_fraction = 0.15;
  double reacquire_gate_growth_per_frame = 0.012;
  // Re-acquisition joins the gated features along the horizontal axis with a gap of this
  // many px per px of d~ (at least the segmentation's component_gap_px). An untextured
  // shirt has features only at its sides and on the head, as far apart as the torso is
  // wide: about 0.45 m, which on the 5.5 cm rig is 0.45 / 0.055 = 8.2 px per px of
  // disparity (width / depth = d / baseline). The fixed 18 px gap split a near person in
  // two, and a person walking away from the stopped robot was not found again (Sec. 4.5's
  // one failure). 5 px per px bridges 0.6 torso widths. Detection's step 3 keeps the fixed
  // gap: a wider one there cost precision on the background-coloured shirt.
  double reacquire_gap_per_disparity = 5.0;
  // Ours: detection gates by the person's disparity d~ (step 1 of Sec. 4.3) only within this
  // many frames of d~'s last update (by the tracker or a face). After that d~ is stale (a
  // person walking away from a stopped robot leaves it within a second) and detection
  // searches every disparity, as at the start.
  int disparity_prior_frames = 30;
  // Person features needed to leave detection for tracking ("exceeds a threshold").
  int detect_min_features = 12;
  // Tracking gives up below this many features ("a significant number ... lost").
  int track_min_features = 6;
  // ...or when fewer than this share of the features it started from are left, unless
  // top_up renews them.
  double track_min_fraction = 0.25;
  // Ours: renew the person's features every top_up_interval frames.
  bool top_up = true;
  int top_up_interval = 2;
  int max_person_features = 80;
  // A top-up adds at most this share of the features already kept (0: no cap), and only
  // near them: within top_up_reach_px of their trimmed extent (inside the box). Else an
  // object at the person's depth entering the box (a pillar passed, another walker)
  // outnumbers the person's features at once and takes the box over.
  double top_up_max_share = 0.5;
  double top_up_reach_px = 12.0;
  // Tracking mode: keep only the features that follow the dominant affine motion of the
  // person's features (step 3 of Sec. 4.3 applied while tracking); for one camera, where no
  // disparity gate exists. Tolerance in pixels (legs and arms move unlike the torso).
  bool track_motion_check = false;
  double track_motion_epsilon_px = 3.0;
  klt::SelectorOptions top_up_selector = [] {
    klt::SelectorOptions s;
    s.max_features = 80;
    s.min_distance_px = 5.0;
    s.min_eigenvalue = 10.0;
    return s;
  }();
  // The face detector (Sec. 4.3); off: motion and disparity only (e.g. one camera).
  bool use_face = true;
  int face_interval = 10;  // frames ("applied at constant intervals")
  FaceDetectorOptions face;
  // Ours: the box from the person's geometry. A person standing on a flat floor, seen by a
  // level camera, has image width and height proportional to the disparity d (both to
  // 1 / depth) and a head top at horizon - k d: from the box the track starts from (the
  // given box of Initialize, or below a face: the face's top) the three coefficients are
  // learnt once, and while tracking and on re-detection the box's size and vertical place
  // come from them and d; only its horizontal centre from the features. Without it the box
  // follows the features' median flow vertically and slides down an untextured shirt.
  // horizon_row_fraction: the horizon's image row as a share of the height (0.5: a level
  // camera). A start box reaching the image's bottom is taken to be cut off there: its full
  // height is box_aspect times its width (a standing person's box with the arms in).
  bool box_from_geometry = true;
  double horizon_row_fraction = 0.5;
  double box_aspect = 2.0;
  // The box reported around the person's features: the trimmed extent (these quantiles)
  // widened by a margin in pixels.
  double box_quantile = 0.05;
  double box_margin_px = 6.0;
  // Ours, for other walkers (Sec. 4.5 has them around; in the closed loop trials 2, 3 and
  // 9 were lost to one passing beside or in front of the person). Stereo only. The
  // person's disparity d~ and the box's horizontal centre come from the established
  // features, those tracked for at least established_age_frames, when at least
  // track_min_features of them are left (else from all). A walker at the person's depth
  // adds features through top_up faster than the person's are renewed; counted only once
  // established, it does not pull the track over before it has stayed this long.
  // (A gate on each feature's horizontal motion against the established ones' median,
  // 2 px per frame, was tried with it and gave 1775 s followed of 3000 against 1874 s
  // without; not kept.)
  int established_age_frames = 15;
  // Ours: the shirt's colour as a check of identity (colour input only; off for grey
  // images). A histogram of the torso (the box's middle half in width, 22-47% of its
  // height down): 16 hues x 3 saturations, and 4 values for the achromatic pixels
  // (saturation < 40), learnt when the track starts from a given box or a face. While
  // tracking, every colour_interval frames the torso's histogram is compared with it
  // (Bhattacharyya distance); colour_misses checks in a row above colour_max_distance end
  // the track, and the disparity and position of the last agreeing check become
  // detection's prior (the walker that took the track over is not the one to look for).
  // A re-detection, a re-acquisition or a face must agree too; re-acquisition slides the
  // person's box across a candidate group of features to the best-agreeing place (two
  // people side by side at one depth form one group), and its radius grows by
  // reacquire_radius_growth_px per frame since the loss (the person walks on while the
  // robot stands). It rescues the trials a walker took over (closed loop, trial 2: 68 s
  // followed without, 300 s with).
  bool colour_check = true;
  double colour_max_distance = 0.5;
  int colour_interval = 10;
  int colour_misses = 2;
  double reacquire_radius_growth_px = 3.0;
  // The model follows the shirt's slow changes (auto-gain, shade, the person turning): a
  // check closer than colour_adapt_max_distance blends the torso's histogram into the
  // model with weight colour_adapt_rate (0: the model learnt at the start stays). With a
  // fixed model the person's own torso lay 0.24-0.38 (median per trial) from it and white
  // shirts were lost to false misses; adapted, 0.07-0.11.
  double colour_adapt_rate = 0.1;
  double colour_adapt_max_distance = 0.35;
  // The model is kept only when, as learnt, it lies at least this far (Bhattacharyya) from
  // the background beside the person, one box width to either side: a shirt the colour of
  // the background (Fig. 4.7) is left to disparity and motion, where the colour would
  // slide a re-acquired box along the wall it matches (0 keeps every model). Measured when
  // learnt: 0.57 on the background-coloured shirt's sequence, 0.66 and 0.89 on the white
  // one's; 0.52-0.99 in the closed-loop trials. The threshold lies between close values.
  double colour_min_contrast = 0.6;
  // Ours: the rig's disparity offset. A small yaw between the two uncalibrated cameras adds
  // about the same number of pixels to every disparity (f times the yaw: 0.4 degrees is
  // 2.7 px on person_follow's rig), and Eq. (4.5) then holds the person nearer or farther
  // than it would on an aligned rig: in the closed loop (seed 1) the speed saturated with
  // the person at 1.9 m on one rig and at 3.0 m on another, where a 0.8 m/s walker got
  // away from the 0.75 m/s robot. Two cameras see the far background at about the same
  // place, so its disparity is the offset: every offset_interval frames features are
  // selected over the whole left image and matched (Sec. 4.2), and their offset_quantile is
  // one sample; the estimate is the offset_samples_quantile of the last offset_samples
  // samples (a near wall filling the view for a while does not move it). It is subtracted
  // from the person's disparity for Eq. (4.5) only (PersonTrack::disparity_px stays as
  // measured). Off, or before the first sample, or with one camera: no offset. In the
  // closed-loop trials (seeds 1 and 11, rigs' offsets -2.7 to +2.8 px) the estimate lay a
  // median 0.1-1.6 px above the offset (the background's own disparity: the hall's far
  // walls are plain, so the lowest disparities often come from nearer things).
  bool estimate_disparity_offset = true;
  int offset_interval = 30;
  double offset_quantile = 0.05;
  int offset_samples = 60;
  double offset_samples_quantile = 0.2;

  bool Check(std::string* error) const;
};

// BsfsOptions::horizon_row_fraction for the left camera of a rig whose tilt is known: the
// horizon's row is cy - fy tan(pitch) (the mount's pitch, nose down positive as in
// io::CameraMount), in the boxes' corner convention (+0.5 px), as a share of the height.
// The person_follow rig looks up 4 degrees: row 147 of 240. The level camera's 120 put the
// geometric box's top about 10 px above the head at 2.5-3 m when it was learnt nearer
// (closed loop, seed 1, trial 6, its first 84 s: precision at 20 px 0.33; with the rig's
// horizon 0.89). nullopt for a camera that is not a pinhole one (its horizon is not a row).
std::optional<double> HorizonRowFraction(const io::CameraInfo& camera);
// `options` with horizon_row_fraction from the left camera where HorizonRowFraction gives
// one (the evals and the runner, whose sources describe their cameras), else unchanged.
BsfsOptions WithCameraHorizon(BsfsOptions options, const io::CameraInfo& left);

// What BSFS knows of the person in a frame (DESIGN.md's PersonTrack).
struct PersonTrack {
  Mode mode = Mode::kDetection;
  bool found = false;           // tracking: a person box and disparity
  cv::Rect2d box;               // left image, pixels; empty when not found
  double disparity_px = 0.0;    // d~
  double disparity_offset_px = 0.0;  // the rig's estimated offset, subtracted for Eq. (4.5)
  int features_kept = 0;        // person features after this frame
  bool face_seen = false;       // the face detector ran and found a face this frame
  std::vector<cv::Point2f> features;  // the person's features (left image)
};

struct BsfsFrame {
  PersonTrack track;
  Command command;
};

class BsfsTracker {
 public:
  // Throws InputError when the options fail Check() or the face cascade cannot be loaded.
  explicit BsfsTracker(const BsfsOptions& options);
  ~BsfsTracker();

  // One stereo pair (8-bit grey or BGR, the same size). Throws InputError when the sizes
  // differ or an image is empty.
  BsfsFrame Process(const cv::Mat& left, const cv::Mat& right);
  // Starts tracking from `box` in this pair's left image (the person's disparity is the
  // median of the box's matched features).
  BsfsFrame Initialize(const cv::Mat& left, const cv::Mat& right, const cv::Rect2d& box);

  // One camera only (Sec. 4.3 without disparity: the "motion only" tracking mode used on
  // mono video): every feature gets disparity 0 and the disparity gate passes all.
  BsfsFrame ProcessMono(const cv::Mat& gray);
  BsfsFrame InitializeMono(const cv::Mat& gray, const cv::Rect2d& box);

  Mode mode() const { return mode_; }
  const BsfsOptions& options() const { return options_; }
  int frame_index() const { return frame_; }

 private:
  struct Feature {
    cv::Point2f pt;
    float d = 0.0f;
    int age = 0;  // frames tracked since selected
  };
  void Prepare(const cv::Mat& left, const cv::Mat* right);
  void MatchStereo(std::vector<Feature>* features);
  // Features in `area` (clipped to the image), matched into the right image.
  std::vector<Feature> SelectAndMatch(const klt::SelectorOptions& selector, const cv::Rect& area,
                                      const std::vector<cv::Point2f>& existing);
  // Tracks features from the previous left image to this one and matches them into the
  // right one; survivors (when given) gets the input index of each feature kept.
  void TrackTemporal(std::vector<Feature>* features, std::vector<FeatureMotion>* motions,
                     std::vector<int>* survivors = nullptr);
  void DetectStep();
  void ResetDetection();
  bool Reacquire();
  cv::Rect2d RedetectedBox(const std::vector<Feature>& person) const;  // new detection features over the whole left image
  void TrackStep();
  void ApplyFace();
  void StartTracking(std::vector<Feature> features, const cv::Rect2d& box);
  void InitializeFrom(const cv::Rect2d& box);
  BsfsFrame Output();
  cv::Rect2d BoxOf(const std::vector<Feature>& features) const;
  double MedianDisparity(const std::vector<Feature>& features) const;

  BsfsOptions options_;
  StereoMatcher stereo_;
  klt::Tracker tracker_;
  std::unique_ptr<FaceDetector> face_;
  bool stereo_input_ = true;

  image::Pyramid left_, right_, prev_left_;
  cv::Mat gray_left_, gray_right_;
  bool have_prev_ = false;
  int frame_ = -1;

  Mode mode_ = Mode::kDetection;
  std::vector<Feature> person_;     // tracking: the person's features
  std::vector<Feature> detection_;  // detection: the features being followed
  std::vector<Eigen::Vector3d> detection_origin_;  // their (x, y, d) when selected
  int detection_age_ = 0;  // frames since they were selected
  int lost_frame_ = -1000000;  // the frame tracking was last lost
  int track_start_count_ = 0;
  std::optional<double> person_d_;
  int person_d_frame_ = -1000000;  // the frame person_d_ was last set
  double person_x_ = 0.0;
  bool face_seen_ = false;
  bool face_started_ = false;  // this frame's face started tracking
  std::optional<cv::Rect2d> body_box_;  // from this frame's face
  // Tracking: the person's box (unclipped), and its size at disparity box_d_.
  cv::Rect2d box_;
  cv::Size2d box_size_;
  double box_d_ = 0.0;
  // box_from_geometry: width, height and head depth below the horizon per px of disparity.
  bool geometry_known_ = false;
  double width_per_d_ = 0.0, height_per_d_ = 0.0, top_per_d_ = 0.0;
  void LearnGeometry(const cv::Rect2d& box, double top, double d);
  // The box of the person at disparity d with its horizontal centre at cx.
  cv::Rect2d GeometricBox(double cx, double d) const;
  // colour_check: this frame's left image in colour (empty for grey input), the shirt's
  // histogram, the misses in a row, and the last agreeing check's disparity and x.
  cv::Mat left_bgr_;
  cv::Mat colour_model_;
  int colour_misses_ = 0;
  double agreed_d_ = 0.0, agreed_x_ = 0.0;
  cv::Mat TorsoHistogram(const cv::Rect2d& person_box) const;  // empty: no colour or too small
  double ColourDistance(const cv::Rect2d& person_box) const;  // < 0: unknown
  bool ColourAgrees(const cv::Rect2d& person_box) const;      // true when unknown or off
  bool ColourKnown() const { return options_.colour_check && !colour_model_.empty(); }
  void LearnColour();
  // Tracking: the colour check of this frame; true when it ended the track.
  bool ColourLost();
  // Re-acquisition: moves the person's box across `person`'s extent to the place whose
  // colour agrees best, keeping the features inside; false when no place agrees.
  bool PlaceByColour(std::vector<Feature>* person, cv::Rect2d* box) const;
  // estimate_disparity_offset: the samples (a ring of offset_samples) and the estimate.
  std::vector<double> offset_samples_;
  std::size_t offset_next_ = 0;
  double disparity_offset_ = 0.0;
  void SampleDisparityOffset();
  // Scratch.
  std::vector<StereoMatch> matches_;
  std::vector<klt::TrackResult> track_results_;
  std::vector<cv::Point2f> pts_;
};

}  // namespace otsv::person
