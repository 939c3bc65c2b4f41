#include "otsv/doors/color_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "otsv/base/error.h"

namespace otsv::doors {
namespace {

// The floor point of an image pixel (pixel-centre convention) through the scene's floor
// calibration.
Eigen::Vector2d OnFloor(const DoorScene& s, double x, double y) {
  const Eigen::Vector3d p = s.floor_from_image * Eigen::Vector3d(x, y, 1.0);
  return p.head<2>() / p.z();
}

double Untextured(const DoorScene& s, const DoorHypothesis& h) {
  return ComputeCues(s, h)[static_cast<std::size_t>(Cue::kTexture)];
}

// The regions between door-candidate lines (LinePairHypotheses), and those between the
// image's left and right borders and the nearest line (ours: with only a door's two lines in
// view, the wall lies outside them), each border region as tall as its line.
std::vector<DoorHypothesis> CandidateRegions(const DoorScene& s, double min_width_px) {
  LinePairOptions lp;
  lp.min_width_px = min_width_px;
  std::vector<DoorHypothesis> out = LinePairHypotheses(s, lp);
  if (s.candidates.empty()) return out;
  const auto [first, last] = std::minmax_element(s.candidates.begin(), s.candidates.end(),
                                                 [](const LineSegment& a, const LineSegment& b) { return a.MeanX() < b.MeanX(); });
  if (first->MeanX() - 1.0 >= min_width_px) {
    DoorHypothesis d;
    d.x_l = 1.0;
    d.x_r = first->MeanX();
    d.y_lt = d.y_rt = first->TopY();
    d.y_lb = d.y_rb = first->BottomY();
    out.push_back(d);
  }
  if (s.width - 2.0 - last->MeanX() >= min_width_px) {
    DoorHypothesis d;
    d.x_l = last->MeanX();
    d.x_r = s.width - 2.0;
    d.y_lt = d.y_rt = last->TopY();
    d.y_lb = d.y_rb = last->BottomY();
    out.push_back(d);
  }
  return out;
}

}  // namespace

bool ColorModelOptions::Check(std::string* error) const {
  if (min_door_width_m > 0 && max_door_width_m > min_door_width_m && untextured_min >= 0 && untextured_min <= 1 &&
      min_region_width_px > 0) {
    return true;
  }
  if (error != nullptr) *error = "colour model: need 0 < min width < max width, untextured_min in [0, 1]";
  return false;
}

ColorModelBuilder::ColorModelBuilder(const ColorModelOptions& options, const DoorWeights& weights)
    : options_(options), weights_(weights) {
  std::string error;
  if (!options.Check(&error)) throw InputError(error);
  weights_.weights[static_cast<std::size_t>(Cue::kColor)] = 0.0;  // Method 3: no colour cue
}

void ColorModelBuilder::AddWall(const DoorScene& s, const DoorHypothesis& h) {
  const ColorHistogram c = DoorColorHistogram(s, h);
  for (std::size_t i = 0; i < c.size(); ++i) wall_sum_[i] += c[i];
  ++wall_n_;
}

void ColorModelBuilder::AddDoor(const DoorScene& s, const DoorHypothesis& h) {
  const ColorHistogram c = DoorColorHistogram(s, h);
  for (std::size_t i = 0; i < c.size(); ++i) door_sum_[i] += c[i];
  ++door_n_;
}

void ColorModelBuilder::AddFrame(const DoorScene& s) {
  ++frames_;
  std::vector<DoorHypothesis> pairs = CandidateRegions(s, options_.min_region_width_px);
  if (options_.method == ColorModelMethod::kAbsoluteWidth) {
    if (!s.calibration) throw InputError("colour model, absolute width: the scene has no floor calibration");
    // Neighbouring candidate lines only: a region between two lines with another line
    // between them is two regions.
    std::vector<double> xs;
    for (const LineSegment& l : s.candidates) xs.push_back(l.MeanX());
    for (const DoorHypothesis& h : pairs) {
      const bool neighbours = std::none_of(xs.begin(), xs.end(), [&](double x) { return x > h.x_l + 1 && x < h.x_r - 1; });
      if (!neighbours) continue;
      const double width_m = (OnFloor(s, h.x_r, h.y_rb) - OnFloor(s, h.x_l, h.y_lb)).norm();
      if (width_m >= options_.min_door_width_m && width_m <= options_.max_door_width_m) {
        AddDoor(s, h);
      } else if (Untextured(s, h) >= options_.untextured_min) {
        AddWall(s, h);
      }
    }
    return;
  }
  // Method 3.
  DetectorOptions d = options_.detector;
  d.max_doors = 1;
  d.seed = options_.detector.seed * 1000003u + static_cast<std::uint32_t>(frames_);
  const std::vector<DoorHypothesis> found = DetectDoors(s, weights_, d);
  if (!found.empty()) AddDoor(s, found.front());
  const DoorHypothesis* wall = nullptr;
  double lowest = std::numeric_limits<double>::infinity();
  for (DoorHypothesis& h : pairs) {
    if (!found.empty() && HypothesisIou(h, found.front(), s.width, s.height) > 0) continue;
    h.cues = ComputeCues(s, h);
    if (h.cues[static_cast<std::size_t>(Cue::kTexture)] < options_.untextured_min) continue;
    h.score = weights_.Score(h.cues);
    if (h.score < lowest) {
      lowest = h.score;
      wall = &h;
    }
  }
  if (wall != nullptr) AddWall(s, *wall);
}

ColorModel ColorModelBuilder::Model() const {
  ColorModel m;
  m.wall_regions = wall_n_;
  m.door_regions = door_n_;
  auto average = [](const std::array<double, kColorBins>& sum, int n) {
    ColorHistogram h{};
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = static_cast<float>(sum[i] / n);
    return h;
  };
  if (wall_n_ > 0) m.wall = average(wall_sum_, wall_n_);
  if (door_n_ > 0) m.door = average(door_sum_, door_n_);
  return m;
}

}  // namespace otsv::doors
