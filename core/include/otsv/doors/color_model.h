#pragma once

// The wall and door colour models of Sec. 5.6, learnt from an image sequence in an unknown
// building, for cue g4 (DoorScene::wall_model). Each frame contributes door-coloured and
// wall-coloured regions; the models are the averages of their HSV histograms (8 x 8 x 8,
// the bins of g4) over the sequence ("averaging the major color").
//   - Method 1, absolute width (needs the floor calibration of Sec. 5.2): the region
//     between two door-candidate lines whose feet on the floor are 0.7 to 1.1 m apart is a
//     door; an untextured region between lines at another spacing is wall.
//   - Method 3, pre-detection without colour: the detector runs with g4's weight set to 0;
//     its best door is a door, and the untextured line-pair region that scores lowest is
//     wall.
// Method 2 (relative widths from the vanishing point, verified by the cross ratio as the
// robot moves) is not built. Ours: "untextured" is texture cue g5 at least untextured_min
// (g5 is 1 minus the normalised entropy of the gradient histogram); the regions between the
// image borders and the outermost lines count as regions too (with only one door's two
// lines in view, the wall lies outside them).

#include <optional>
#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/detector.h"
#include "otsv/doors/weights.h"

namespace otsv::doors {

enum class ColorModelMethod { kAbsoluteWidth, kPreDetection };

struct ColorModelOptions {
  ColorModelMethod method = ColorModelMethod::kAbsoluteWidth;
  double min_door_width_m = 0.7, max_door_width_m = 1.1;  // Method 1
  double untextured_min = 0.5;                             // g5, for wall regions
  double min_region_width_px = 8.0;
  DetectorOptions detector;  // Method 3

  bool Check(std::string* error) const;
};

struct ColorModel {
  std::optional<ColorHistogram> wall, door;  // none until a region of the kind was seen
  int wall_regions = 0, door_regions = 0;
};

class ColorModelBuilder {
 public:
  // Method 3 needs `weights` (its colour weight is ignored); Method 1 does not.
  explicit ColorModelBuilder(const ColorModelOptions& options, const DoorWeights& weights = DoorWeights::Uniform(true));
  // One frame. Throws InputError for Method 1 on a scene without a floor calibration.
  void AddFrame(const DoorScene& scene);
  ColorModel Model() const;

 private:
  void AddWall(const DoorScene& scene, const DoorHypothesis& h);
  void AddDoor(const DoorScene& scene, const DoorHypothesis& h);

  ColorModelOptions options_;
  DoorWeights weights_;
  int frames_ = 0;
  std::array<double, kColorBins> wall_sum_{}, door_sum_{};
  int wall_n_ = 0, door_n_ = 0;
};

}  // namespace otsv::doors
