#include "otsv/person/bsfs.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "otsv/base/error.h"
#include "otsv/io/logged_run.h"

namespace otsv::person {

std::string_view ToString(Mode mode) {
  switch (mode) {
    case Mode::kDetection: return "detection";
    case Mode::kWaiting: return "waiting";
    case Mode::kTracking: return "tracking";
  }
  return "?";
}

bool BsfsOptions::Check(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (!stereo.Check(error) || !segmentation.Check(error) || !control.Check(error) || !tracker.Check(error) ||
      !detection_selector.Check(error) || !top_up_selector.Check(error)) {
    return false;
  }
  if (detect_min_features < 1 || track_min_features < 1) return fail("feature thresholds must be >= 1");
  if (!(track_min_fraction >= 0 && track_min_fraction <= 1)) return fail("track_min_fraction must be in [0, 1]");
  if (top_up_interval < 1 || face_interval < 1 || detection_interval_frames < 1) {
    return fail("intervals must be >= 1 frame");
  }
  if (max_person_features < detect_min_features) return fail("max_person_features < detect_min_features");
  if (disparity_prior_frames < 0) return fail("disparity_prior_frames must be >= 0");
  if (!(reacquire_gap_per_disparity >= 0)) return fail("reacquire_gap_per_disparity must be >= 0");
  if (!(reacquire_gate_fraction > 0) || !(reacquire_gate_start_fraction >= 0) || !(reacquire_gate_growth_per_frame >= 0)) {
    return fail("reacquire_gate_fraction must be > 0, its start fraction and growth per frame >= 0");
  }
  if (!(top_up_max_share >= 0) || !(top_up_reach_px >= 0)) return fail("top_up_max_share and top_up_reach_px must be >= 0");
  if (!(box_quantile >= 0 && box_quantile < 0.5) || !(box_margin_px >= 0)) return fail("bad box quantile or margin");
  if (!(horizon_row_fraction >= 0 && horizon_row_fraction <= 1) || !(box_aspect > 0)) {
    return fail("horizon_row_fraction must be in [0, 1] and box_aspect > 0");
  }
  if (established_age_frames < 0 || !(reacquire_radius_growth_px >= 0)) {
    return fail("established_age_frames and reacquire_radius_growth_px must be >= 0");
  }
  if (colour_check && (!(colour_max_distance > 0 && colour_max_distance <= 1) || colour_interval < 1 || colour_misses < 1)) {
    return fail("colour_max_distance must be in (0, 1], colour_interval and colour_misses >= 1");
  }
  if (!(colour_adapt_rate >= 0 && colour_adapt_rate <= 1) || !(colour_adapt_max_distance >= 0) ||
      !(colour_min_contrast >= 0)) {
    return fail("colour_adapt_rate must be in [0, 1], colour_adapt_max_distance and colour_min_contrast >= 0");
  }
  if (estimate_disparity_offset &&
      (offset_interval < 1 || offset_samples < 1 || !(offset_quantile >= 0 && offset_quantile <= 1) ||
       !(offset_samples_quantile >= 0 && offset_samples_quantile <= 1))) {
    return fail("offset_interval and offset_samples must be >= 1, the offset quantiles in [0, 1]");
  }
  if (use_face && !face.Check(error)) return false;
  return true;
}

namespace {

// The Bhattacharyya distance of two colour histograms; < 0 when either is missing.
double HistogramDistance(const cv::Mat& a, const cv::Mat& b) {
  return a.empty() || b.empty() ? -1.0 : cv::compareHist(a, b, cv::HISTCMP_BHATTACHARYYA);
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void ToGray(const cv::Mat& in, cv::Mat* out, const char* which) {
  if (in.empty()) throw InputError(std::string("bsfs: the ") + which + " image is empty");
  if (in.type() == CV_8UC1) {
    *out = in;
  } else if (in.type() == CV_8UC3) {
    cv::cvtColor(in, *out, cv::COLOR_BGR2GRAY);
  } else {
    throw InputError(std::string("bsfs: the ") + which + " image is not 8-bit grey or BGR");
  }
}

}  // namespace

std::optional<double> HorizonRowFraction(const io::CameraInfo& camera) {
  if (camera.model != io::CameraModel::kPinhole || camera.height_px <= 0) return std::nullopt;
  const double row = camera.cy_px + 0.5 - camera.fy_px * std::tan(camera.mount.pitch_rad);
  if (!std::isfinite(row)) return std::nullopt;
  return std::clamp(row / camera.height_px, 0.0, 1.0);
}

BsfsOptions WithCameraHorizon(BsfsOptions options, const io::CameraInfo& left) {
  if (const std::optional<double> h = HorizonRowFraction(left)) options.horizon_row_fraction = *h;
  return options;
}

BsfsTracker::BsfsTracker(const BsfsOptions& options)
    : options_(options), stereo_(options.stereo), tracker_(options.tracker) {
  std::string error;
  if (!options_.Check(&error)) throw InputError("bsfs options: " + error);
  if (options_.use_face) face_ = std::make_unique<FaceDetector>(options_.face);
}

BsfsTracker::~BsfsTracker() = default;

void BsfsTracker::Prepare(const cv::Mat& left, const cv::Mat* right) {
  ToGray(left, &gray_left_, "left");
  left_bgr_ = left.channels() == 3 ? left : cv::Mat();
  if (right != nullptr) {
    ToGray(*right, &gray_right_, "right");
    if (left.size() != right->size()) {
      throw InputError("bsfs: left and right images differ in size (" + std::to_string(left.cols) + "x" +
                       std::to_string(left.rows) + " and " + std::to_string(right->cols) + "x" +
                       std::to_string(right->rows) + ")");
    }
  }
  if (left_.num_levels() > 0 && gray_left_.size() != left_.level(0).size()) {
    throw InputError("bsfs: the image size changed between frames");
  }
  stereo_input_ = right != nullptr;
  std::swap(prev_left_, left_);
  const int levels = std::max(options_.tracker.pyramid_levels, options_.stereo.tracker.pyramid_levels);
  left_.Build(gray_left_, levels);
  if (stereo_input_) right_.Build(gray_right_, levels);
  ++frame_;
  face_seen_ = false;
  body_box_.reset();
}

void BsfsTracker::MatchStereo(std::vector<Feature>* features) {
  if (!stereo_input_) {
    for (Feature& f : *features) f.d = 0.0f;
    return;
  }
  pts_.clear();
  for (const Feature& f : *features) pts_.push_back(f.pt);
  stereo_.Match(left_, right_, pts_, &matches_);
  std::size_t k = 0;
  for (std::size_t i = 0; i < features->size(); ++i) {
    if (!matches_[i].ok) continue;
    (*features)[k] = (*features)[i];
    (*features)[k++].d = matches_[i].disparity_px;
  }
  features->resize(k);
}

std::vector<BsfsTracker::Feature> BsfsTracker::SelectAndMatch(const klt::SelectorOptions& selector,
                                                              const cv::Rect& area,
                                                              const std::vector<cv::Point2f>& existing) {
  std::vector<Feature> out;
  for (const klt::SelectedFeature& s : klt::SelectFeaturesInRect(gray_left_, selector, existing, area)) {
    out.push_back({s.pt, 0.0f});
  }
  MatchStereo(&out);
  return out;
}

void BsfsTracker::TrackTemporal(std::vector<Feature>* features, std::vector<FeatureMotion>* motions,
                                std::vector<int>* survivors) {
  motions->clear();
  if (survivors) survivors->clear();
  std::vector<int> index;
  pts_.clear();
  for (const Feature& f : *features) pts_.push_back(f.pt);
  track_results_.resize(pts_.size());
  tracker_.Track(prev_left_, left_, pts_, track_results_);
  std::vector<Feature> moved, before;
  for (std::size_t i = 0; i < features->size(); ++i) {
    if (track_results_[i].status != klt::TrackStatus::kTracked) continue;
    moved.push_back({track_results_[i].pt, 0.0f, (*features)[i].age + 1});
    before.push_back((*features)[i]);
    index.push_back(static_cast<int>(i));
  }
  // Disparity at the new positions (Sec. 4.2), keeping the features that pass the check.
  std::vector<Feature> matched = moved;
  if (stereo_input_) {
    pts_.clear();
    for (const Feature& f : moved) pts_.push_back(f.pt);
    stereo_.Match(left_, right_, pts_, &matches_);
  }
  features->clear();
  for (std::size_t i = 0; i < moved.size(); ++i) {
    if (stereo_input_ && !matches_[i].ok) continue;
    Feature f = moved[i];
    f.d = stereo_input_ ? matches_[i].disparity_px : 0.0f;
    features->push_back(f);
    if (survivors) survivors->push_back(index[i]);
    motions->push_back({Eigen::Vector3d(before[i].pt.x, before[i].pt.y, before[i].d),
                        Eigen::Vector3d(f.pt.x, f.pt.y, f.d)});
  }
}

double BsfsTracker::MedianDisparity(const std::vector<Feature>& features) const {
  std::vector<double> d;
  for (const Feature& f : features) d.push_back(f.d);
  return Quantile(std::move(d), 0.5);
}

cv::Rect2d BsfsTracker::BoxOf(const std::vector<Feature>& features) const {
  if (features.empty()) return {};
  std::vector<double> xs, ys;
  for (const Feature& f : features) xs.push_back(f.pt.x), ys.push_back(f.pt.y);
  const double q = options_.box_quantile, m = options_.box_margin_px;
  const double x0 = Quantile(xs, q) - m, x1 = Quantile(xs, 1 - q) + m;
  const double y0 = Quantile(ys, q) - m, y1 = Quantile(ys, 1 - q) + m;
  return cv::Rect2d(x0, y0, x1 - x0, y1 - y0) & cv::Rect2d(0, 0, gray_left_.cols, gray_left_.rows);
}

void BsfsTracker::ApplyFace() {
  // While tracking, only a face whose centre lies in the person's box is used (below), so
  // the cascade scans that box and a margin of half its size for faces that reach out of
  // it (ours, for speed; the whole image otherwise).
  cv::Rect region(0, 0, gray_left_.cols, gray_left_.rows);
  if (mode_ == Mode::kTracking) {
    region = cv::Rect(cv::Rect2d(box_.x - 0.5 * box_.width, box_.y - 0.5 * box_.height, 2 * box_.width,
                                 2 * box_.height)) &
             region;
  }
  const std::vector<cv::Rect> faces = face_->Detect(gray_left_, region);
  if (faces.empty()) return;
  // The face nearest the person's last position, or the largest one without a person.
  const cv::Rect* best = &faces.front();
  for (const cv::Rect& f : faces) {
    const double cx = f.x + 0.5 * f.width, best_cx = best->x + 0.5 * best->width;
    const bool better = person_d_ ? std::abs(cx - person_x_) < std::abs(best_cx - person_x_) : f.area() > best->area();
    if (better) best = &f;
  }
  if (mode_ == Mode::kTracking && !box_.contains(cv::Point2d(best->x + 0.5 * best->width, best->y + 0.5 * best->height))) {
    return;  // another person's face (or a false one): not ours
  }
  face_seen_ = true;
  body_box_ = face_->BodyBox(*best, gray_left_.size());
  if (body_box_->area() > 0 && !ColourAgrees(*body_box_)) {
    body_box_.reset();  // the shirt below the face is not the person's: another person's face
    return;
  }
  if (mode_ != Mode::kTracking && body_box_->area() > 0) {
    // Initialisation from the face (Sec. 4.3): the body below it gives the person's
    // disparity; when enough of its features agree on it, tracking starts from them.
    const std::vector<Feature> body = SelectAndMatch(options_.top_up_selector, cv::Rect(*body_box_), {});
    if (static_cast<int>(body.size()) < options_.track_min_features) return;
    const double d = MedianDisparity(body);
    const double eps = options_.segmentation.EpsilonD(d);
    std::vector<Feature> agree;
    for (const Feature& f : body) {
      if (!stereo_input_ || std::abs(f.d - d) <= eps) agree.push_back(f);
    }
    person_d_ = d;
    person_d_frame_ = frame_;
    person_x_ = body_box_->x + 0.5 * body_box_->width;
    if (static_cast<int>(agree.size()) >= options_.detect_min_features) {
      const cv::Rect2d box = *body_box_;
      StartTracking(std::move(agree), box);
      face_started_ = true;
      if (stereo_input_) LearnGeometry(box, best->y, *person_d_);  // the head's top: the face's
      if (colour_model_.empty()) LearnColour();
    }
  }
}

void BsfsTracker::StartTracking(std::vector<Feature> features, const cv::Rect2d& box) {
  person_ = std::move(features);
  box_ = box;
  person_x_ = box.x + 0.5 * box.width;
  track_start_count_ = static_cast<int>(person_.size());
  person_d_ = MedianDisparity(person_);
  person_d_frame_ = frame_;
  box_d_ = *person_d_;
  box_size_ = box.size();
  mode_ = Mode::kTracking;
  detection_.clear();
  detection_origin_.clear();
}

void BsfsTracker::DetectStep() {
  if (have_prev_ && !detection_.empty()) {
    std::vector<FeatureMotion> step;
    std::vector<int> survivors;
    TrackTemporal(&detection_, &step, &survivors);
    std::vector<Eigen::Vector3d> origin;
    for (int i : survivors) origin.push_back(detection_origin_[static_cast<std::size_t>(i)]);
    detection_origin_ = std::move(origin);
    ++detection_age_;
    const bool enough = static_cast<int>(detection_.size()) >= options_.detect_min_features;
    if (enough && detection_age_ < options_.detection_interval_frames) return;  // still gathering motion
    if (enough) {
      // Sec. 4.3 on the motion since the features were selected.
      std::vector<FeatureMotion> motions;
      for (std::size_t i = 0; i < detection_.size(); ++i) {
        const Feature& f = detection_[i];
        motions.push_back({detection_origin_[i], Eigen::Vector3d(f.pt.x, f.pt.y, f.d)});
      }
      SegmentationInput in;
      in.motions = motions;
      const bool fresh = frame_ - person_d_frame_ <= options_.disparity_prior_frames;
      in.person_disparity_px = fresh ? person_d_ : std::nullopt;
      in.previous_x_px = person_d_ ? person_x_ : 0.5 * gray_left_.cols;
      const SegmentationResult seg = SegmentPerson(in, options_.segmentation);
      std::vector<Feature> person;
      for (int i : seg.person) {
        const Feature& f = detection_[static_cast<std::size_t>(i)];
        if (body_box_ && !body_box_->contains(cv::Point2d(f.pt.x, f.pt.y))) continue;
        person.push_back(f);
      }
      if (static_cast<int>(person.size()) >= options_.detect_min_features) {
        const cv::Rect2d box = RedetectedBox(person);
        if (ColourAgrees(box)) {
          StartTracking(std::move(person), box);
          return;
        }
      }
      mode_ = person.size() >= 3 ? Mode::kWaiting : Mode::kDetection;
      if (Reacquire()) return;
    }
  }
  ResetDetection();
}

bool BsfsTracker::Reacquire() {
  // Ours: soon after the track was lost, the person is where it was, at about its
  // disparity; when steps 2 and 3 take its features for background (the robot stopped and
  // the person moves as the background does, Fig. 4.5), the gated features' largest
  // horizontal component near the last position re-acquires it.
  const int since_loss = frame_ - lost_frame_;
  if (!options_.reacquire || !person_d_ || !stereo_input_ || since_loss > options_.reacquire_frames) {
    return false;
  }
  // The disparity gate opens with the time since the loss, up to a wide one: a person
  // walking away from the stopped robot changes disparity fast, but not at once.
  const double radius =
      options_.reacquire_radius_px + (ColourKnown() ? options_.reacquire_radius_growth_px * since_loss : 0.0);
  const double gate_fraction =
      std::min(options_.reacquire_gate_fraction,
               options_.reacquire_gate_start_fraction + options_.reacquire_gate_growth_per_frame * since_loss);
  std::vector<double> xs;
  std::vector<int> near;
  for (int i = 0; i < static_cast<int>(detection_.size()); ++i) {
    const Feature& f = detection_[static_cast<std::size_t>(i)];
    if (std::abs(f.d - *person_d_) > gate_fraction * *person_d_) continue;
    if (std::abs(f.pt.x - person_x_) > radius) continue;
    near.push_back(i);
    xs.push_back(f.pt.x);
  }
  const double gap = std::max(options_.segmentation.component_gap_px, options_.reacquire_gap_per_disparity * *person_d_);
  for (const std::vector<int>& component : HorizontalComponents(xs, gap)) {
    // Fewer than detection needs suffice: the prior (disparity, position) is strong, and
    // top_up renews the features at once.
    if (static_cast<int>(component.size()) < options_.track_min_features) return false;
    std::vector<Feature> person;
    for (int k : component) person.push_back(detection_[static_cast<std::size_t>(near[static_cast<std::size_t>(k)])]);
    // The largest group first; with the colour check, the first whose colour agrees
    // (another walker beside the person may form a larger group).
    cv::Rect2d box = RedetectedBox(person);
    if (!ColourAgrees(box) && !PlaceByColour(&person, &box)) {
      if (!ColourKnown()) return false;
      continue;
    }
    StartTracking(std::move(person), box);
    return true;
  }
  return false;
}

cv::Rect2d BsfsTracker::RedetectedBox(const std::vector<Feature>& person) const {
  const cv::Rect2d extent = BoxOf(person);
  if (!(box_d_ > 0) || box_size_.area() <= 0 || !stereo_input_) return extent;
  // Found again after a loss: at the features' horizontal centre, the box of the person's
  // geometry at their disparity; without it, the last box scaled by the disparity (size is
  // inversely proportional to depth) at the last box's vertical centre. Features rarely
  // cover the whole body, so their extent alone is small.
  const double cx = extent.x + 0.5 * extent.width;
  const double d = MedianDisparity(person);
  if (geometry_known_ && d > 0) return GeometricBox(cx, d);
  const double s = std::clamp(d / box_d_, 0.25, 4.0);
  const double w = s * box_size_.width, h = s * box_size_.height;
  const double cy = box_.y + 0.5 * box_.height;
  return {cx - 0.5 * w, cy - 0.5 * h, w, h};
}

void BsfsTracker::ResetDetection() {
  detection_ = SelectAndMatch(options_.detection_selector, cv::Rect(0, 0, gray_left_.cols, gray_left_.rows), {});
  detection_origin_.clear();
  for (const Feature& f : detection_) detection_origin_.emplace_back(f.pt.x, f.pt.y, f.d);
  detection_age_ = 0;
}

void BsfsTracker::TrackStep() {
  std::vector<FeatureMotion> motions;
  TrackTemporal(&person_, &motions);
  // Sec. 4.4: features whose disparity leaves the person's are dropped; and those outside
  // the body box below a face (Sec. 4.3).
  const double eps = options_.segmentation.EpsilonD(person_d_.value_or(0.0));
  std::vector<Feature> kept;
  std::vector<FeatureMotion> kept_motions;
  if (body_box_) {
    // Prune to the body box only when it keeps enough features (a face box too small or
    // misplaced would otherwise end the track).
    const auto inside = std::count_if(person_.begin(), person_.end(), [&](const Feature& f) {
      return body_box_->contains(cv::Point2d(f.pt.x, f.pt.y));
    });
    if (inside < options_.detect_min_features) body_box_.reset();
  }
  for (std::size_t i = 0; i < person_.size(); ++i) {
    const Feature& f = person_[i];
    if (stereo_input_ && std::abs(f.d - *person_d_) > eps) continue;
    if (body_box_ && !body_box_->contains(cv::Point2d(f.pt.x, f.pt.y))) continue;
    kept.push_back(f);
    kept_motions.push_back(motions[i]);
  }
  if (options_.track_motion_check && static_cast<int>(kept.size()) >= 2 * options_.segmentation.ransac.sample_size) {
    // The person's own motion (Step 3 of Sec. 4.3) among the tracked features: those that
    // move otherwise (onto the background) are dropped.
    std::vector<int> all(kept.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    RansacOptions ro = options_.segmentation.ransac;
    ro.epsilon_h = options_.track_motion_epsilon_px;
    const RansacResult r = RansacAffine3(kept_motions, all, ro);
    if (r.found && r.inliers.size() * 2 >= kept.size()) {
      std::vector<Feature> in;
      std::vector<FeatureMotion> in_motions;
      for (int i : r.inliers) {
        in.push_back(kept[static_cast<std::size_t>(i)]);
        in_motions.push_back(kept_motions[static_cast<std::size_t>(i)]);
      }
      kept = std::move(in);
      kept_motions = std::move(in_motions);
    }
  }
  // The box moves with the median displacement of the kept features (new features added
  // by top_up do not shift it) and, with two cameras, scales with the person's disparity
  // (image size is inversely proportional to depth, as disparity is).
  std::vector<double> dx, dy;
  for (const FeatureMotion& m : kept_motions) {
    dx.push_back(m.cur.x() - m.prev.x());
    dy.push_back(m.cur.y() - m.prev.y());
  }
  person_ = std::move(kept);
  const bool too_few = static_cast<int>(person_.size()) < options_.track_min_features ||
                       (!options_.top_up && person_.size() < options_.track_min_fraction * track_start_count_);
  if (too_few) {
    // Lost: back to detection, with the person's last disparity and position as the prior.
    mode_ = Mode::kDetection;
    person_.clear();
    lost_frame_ = frame_;
    ResetDetection();
    return;
  }
  // d~ and the box's centre from the established features when enough are left.
  std::vector<Feature> established;
  if (stereo_input_ && options_.established_age_frames > 0) {
    for (const Feature& f : person_) {
      if (f.age >= options_.established_age_frames) established.push_back(f);
    }
  }
  const std::vector<Feature>& basis =
      static_cast<int>(established.size()) >= options_.track_min_features ? established : person_;
  if (stereo_input_) {
    person_d_ = MedianDisparity(basis);
    person_d_frame_ = frame_;
  }
  // The kept features' trimmed extent: the box's horizontal centre and the top-up's reach.
  const cv::Rect2d extent = BoxOf(basis);
  {
    double cx = box_.x + 0.5 * box_.width + Quantile(dx, 0.5);
    const double cy = box_.y + 0.5 * box_.height + Quantile(dy, 0.5);
    if (stereo_input_ && static_cast<int>(person_.size()) >= options_.detect_min_features) {
      // Horizontally, the middle of the features' trimmed extent: they all have the
      // person's disparity, and median flow alone drifts as features slide off the body.
      cx = extent.x + 0.5 * extent.width;
    }
    if (stereo_input_ && geometry_known_ && *person_d_ > 0) {
      box_ = GeometricBox(cx, *person_d_);
    } else {
      const double s = stereo_input_ && box_d_ > 0 ? std::clamp(*person_d_ / box_d_, 0.25, 4.0) : 1.0;
      box_ = cv::Rect2d(cx - 0.5 * s * box_size_.width, cy - 0.5 * s * box_size_.height, s * box_size_.width,
                        s * box_size_.height);
    }
  }
  if (ColourLost()) return;
  const cv::Rect2d box = box_;
  person_x_ = box.x + 0.5 * box.width;
  if (options_.top_up && frame_ % options_.top_up_interval == 0 &&
      static_cast<int>(person_.size()) < options_.max_person_features) {
    const double r = options_.top_up_reach_px;
    const cv::Rect2d reach(extent.x - r, extent.y - r, extent.width + 2 * r, extent.height + 2 * r);
    const cv::Rect2d inner = box & reach & cv::Rect2d(0, 0, gray_left_.cols, gray_left_.rows);
    if (inner.area() >= 1) {
      std::vector<cv::Point2f> existing;
      for (const Feature& f : person_) existing.push_back(f.pt);
      std::size_t limit = static_cast<std::size_t>(options_.max_person_features);
      if (options_.top_up_max_share > 0) {
        limit = std::min(limit, person_.size() + static_cast<std::size_t>(
                                                     std::ceil(options_.top_up_max_share * person_.size())));
      }
      for (const Feature& f : SelectAndMatch(options_.top_up_selector, cv::Rect(inner), existing)) {
        if (person_.size() >= limit) break;
        if (stereo_input_ && std::abs(f.d - *person_d_) > 0.5 * eps) continue;
        person_.push_back(f);
      }
    }
  }
}

BsfsFrame BsfsTracker::Output() {
  BsfsFrame out;
  PersonTrack& t = out.track;
  t.mode = mode_;
  t.found = mode_ == Mode::kTracking;
  t.face_seen = face_seen_;
  if (t.found) {
    t.box = box_ & cv::Rect2d(0, 0, gray_left_.cols, gray_left_.rows);
    t.disparity_px = person_d_.value_or(0.0);
    t.features_kept = static_cast<int>(person_.size());
    for (const Feature& f : person_) t.features.push_back(f.pt);
  }
  t.disparity_offset_px = disparity_offset_;
  const double p = t.box.x + 0.5 * t.box.width - 0.5 * gray_left_.cols;
  // Less the rig's offset, at least 1 px: a person found is in front (an estimate above
  // the person's disparity, far away, drives at full speed rather than stopping).
  const double d = t.found ? std::max(1.0, t.disparity_px - disparity_offset_) : 0.0;
  out.command = PersonCommand(p, d, !t.found, options_.control);
  return out;
}

void BsfsTracker::SampleDisparityOffset() {
  if (!options_.estimate_disparity_offset || !stereo_input_ || frame_ % options_.offset_interval != 0) return;
  const std::vector<Feature> all =
      SelectAndMatch(options_.detection_selector, cv::Rect(0, 0, gray_left_.cols, gray_left_.rows), {});
  if (all.empty()) return;
  std::vector<double> d;
  for (const Feature& f : all) d.push_back(f.d);
  const double sample = Quantile(std::move(d), options_.offset_quantile);
  const std::size_t n = static_cast<std::size_t>(options_.offset_samples);
  if (offset_samples_.size() < n) {
    offset_samples_.push_back(sample);
  } else {
    offset_samples_[offset_next_] = sample;
    offset_next_ = (offset_next_ + 1) % n;
  }
  disparity_offset_ = Quantile(offset_samples_, options_.offset_samples_quantile);
}

BsfsFrame BsfsTracker::Process(const cv::Mat& left, const cv::Mat& right) {
  Prepare(left, &right);
  SampleDisparityOffset();
  face_started_ = false;
  if (options_.use_face && frame_ % options_.face_interval == 0) ApplyFace();
  if (face_started_) {
    // Tracking starts from the face's body box in this frame.
  } else if (mode_ == Mode::kTracking && have_prev_) {
    TrackStep();
  } else {
    DetectStep();
  }
  have_prev_ = true;
  return Output();
}

BsfsFrame BsfsTracker::ProcessMono(const cv::Mat& gray) {
  Prepare(gray, nullptr);
  if (mode_ == Mode::kTracking && have_prev_) {
    TrackStep();
  } else {
    DetectStep();
  }
  have_prev_ = true;
  return Output();
}

BsfsFrame BsfsTracker::Initialize(const cv::Mat& left, const cv::Mat& right, const cv::Rect2d& box) {
  Prepare(left, &right);
  SampleDisparityOffset();
  InitializeFrom(box);
  have_prev_ = true;
  return Output();
}

BsfsFrame BsfsTracker::InitializeMono(const cv::Mat& gray, const cv::Rect2d& box) {
  Prepare(gray, nullptr);
  InitializeFrom(box);
  have_prev_ = true;
  return Output();
}

void BsfsTracker::InitializeFrom(const cv::Rect2d& box) {
  klt::SelectorOptions sel = options_.top_up_selector;
  sel.max_features = options_.max_person_features;
  std::vector<Feature> feats = SelectAndMatch(sel, cv::Rect(box), {});
  if (feats.empty()) {
    mode_ = Mode::kDetection;
    return;
  }
  if (stereo_input_) {
    // The person's disparity: the median over the box's central half, where the body is.
    std::vector<Feature> centre;
    for (const Feature& f : feats) {
      if (std::abs(f.pt.x - (box.x + 0.5 * box.width)) <= 0.25 * box.width) centre.push_back(f);
    }
    const double d = MedianDisparity(centre.empty() ? feats : centre);
    const double eps = options_.segmentation.EpsilonD(d);
    std::erase_if(feats, [&](const Feature& f) { return std::abs(f.d - d) > eps; });
  }
  if (feats.empty()) {
    mode_ = Mode::kDetection;
    return;
  }
  StartTracking(std::move(feats), box);
  if (stereo_input_) LearnGeometry(box, box.y, *person_d_);
  LearnColour();
}

cv::Mat BsfsTracker::TorsoHistogram(const cv::Rect2d& b) const {
  if (left_bgr_.empty()) return {};
  const cv::Rect r = cv::Rect(cv::Rect2d(b.x + 0.25 * b.width, b.y + 0.22 * b.height, 0.5 * b.width, 0.25 * b.height)) &
                     cv::Rect(0, 0, left_bgr_.cols, left_bgr_.rows);
  if (r.area() < 20) return {};
  cv::Mat hsv;
  cv::cvtColor(left_bgr_(r), hsv, cv::COLOR_BGR2HSV);  // H 0..179, S and V 0..255
  constexpr int kHue = 16, kSat = 3, kGrey = 4, kMinSat = 40;
  cv::Mat h = cv::Mat::zeros(1, kHue * kSat + kGrey, CV_32F);
  for (int y = 0; y < hsv.rows; ++y) {
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
      const int bin = p[1] < kMinSat ? kHue * kSat + std::min(kGrey - 1, p[2] * kGrey / 256)
                                     : std::min(kHue - 1, p[0] * kHue / 180) * kSat +
                                           std::min(kSat - 1, (p[1] - kMinSat) * kSat / (256 - kMinSat));
      h.at<float>(0, bin) += 1.0f;
    }
  }
  h /= static_cast<float>(r.area());
  return h;
}

double BsfsTracker::ColourDistance(const cv::Rect2d& person_box) const {
  if (colour_model_.empty()) return -1.0;
  return HistogramDistance(colour_model_, TorsoHistogram(person_box));
}

bool BsfsTracker::ColourAgrees(const cv::Rect2d& person_box) const {
  if (!ColourKnown()) return true;
  const double dist = ColourDistance(person_box);
  return dist < 0 || dist <= options_.colour_max_distance;
}

void BsfsTracker::LearnColour() {
  if (!options_.colour_check || mode_ != Mode::kTracking) return;
  // The person's whole box (a given box may be cut off at the image's bottom).
  const bool geo = geometry_known_ && person_d_ && *person_d_ > 0;
  const cv::Rect2d body = geo ? GeometricBox(box_.x + 0.5 * box_.width, *person_d_) : box_;
  colour_model_ = TorsoHistogram(body);
  colour_misses_ = 0;
  agreed_d_ = 0.0;
  if (colour_model_.empty() || options_.colour_min_contrast <= 0) return;
  // The background beside the torso, one box width to the left and to the right: a shirt
  // coloured like it (Fig. 4.7) tells the person from nothing, so the check stays off.
  cv::Mat beside;
  for (const double side : {-1.0, 1.0}) {
    const cv::Mat h = TorsoHistogram(cv::Rect2d(body.x + side * body.width, body.y, body.width, body.height));
    if (h.empty()) continue;
    if (beside.empty()) {
      beside = h;
    } else {
      beside = 0.5 * (beside + h);
    }
  }
  const double contrast = HistogramDistance(colour_model_, beside);
  if (contrast >= 0 && contrast < options_.colour_min_contrast) colour_model_.release();
}

bool BsfsTracker::ColourLost() {
  if (!ColourKnown() || frame_ % options_.colour_interval != 0) return false;
  const cv::Mat torso = TorsoHistogram(box_);
  const double dist = HistogramDistance(colour_model_, torso);
  if (dist < 0 || dist <= options_.colour_max_distance) {
    if (dist >= 0 && dist <= options_.colour_adapt_max_distance && options_.colour_adapt_rate > 0) {
      cv::addWeighted(colour_model_, 1.0 - options_.colour_adapt_rate, torso, options_.colour_adapt_rate, 0.0,
                      colour_model_);
    }
    colour_misses_ = 0;
    agreed_d_ = person_d_.value_or(0.0);
    agreed_x_ = box_.x + 0.5 * box_.width;
    return false;
  }
  if (++colour_misses_ < options_.colour_misses) return false;
  // Another walker has the track: back to detection, looking for the person where the
  // colour last agreed.
  colour_misses_ = 0;
  mode_ = Mode::kDetection;
  person_.clear();
  lost_frame_ = frame_;
  if (agreed_d_ > 0) {
    person_d_ = agreed_d_;
    person_d_frame_ = frame_;
    person_x_ = agreed_x_;
  }
  ResetDetection();
  return true;
}

bool BsfsTracker::PlaceByColour(std::vector<Feature>* person, cv::Rect2d* box) const {
  if (!ColourKnown() || !geometry_known_ || person->empty()) return false;
  const double d = MedianDisparity(*person);
  if (!(d > 0)) return false;
  const cv::Rect2d extent = BoxOf(*person);
  double best = std::numeric_limits<double>::infinity(), best_cx = 0.0;
  for (double cx = extent.x; cx <= extent.x + extent.width; cx += 3.0) {
    const double dist = ColourDistance(GeometricBox(cx, d));
    if (dist >= 0 && dist < best) best = dist, best_cx = cx;
  }
  if (!(best <= options_.colour_max_distance)) return false;
  const cv::Rect2d placed = GeometricBox(best_cx, d);
  std::vector<Feature> inside;
  for (const Feature& f : *person) {
    if (f.pt.x >= placed.x && f.pt.x <= placed.x + placed.width) inside.push_back(f);
  }
  if (static_cast<int>(inside.size()) < options_.track_min_features) return false;
  *person = std::move(inside);
  *box = placed;
  return true;
}

void BsfsTracker::LearnGeometry(const cv::Rect2d& box, double top, double d) {
  if (!options_.box_from_geometry || !(d > 0) || box.width <= 0) return;
  const double horizon = options_.horizon_row_fraction * gray_left_.rows;
  const bool cut_off = box.y + box.height >= gray_left_.rows - 1;
  const double height = cut_off ? std::max(box.y + box.height - top, options_.box_aspect * box.width)
                                : box.y + box.height - top;
  width_per_d_ = box.width / d;
  height_per_d_ = height / d;
  top_per_d_ = (horizon - top) / d;
  geometry_known_ = true;
}

cv::Rect2d BsfsTracker::GeometricBox(double cx, double d) const {
  const double horizon = options_.horizon_row_fraction * gray_left_.rows;
  const double w = width_per_d_ * d, h = height_per_d_ * d;
  return {cx - 0.5 * w, horizon - top_per_d_ * d, w, h};
}

}  // namespace otsv::person
