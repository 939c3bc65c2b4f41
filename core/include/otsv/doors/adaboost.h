#pragma once

// Adaboost (Sec. 5.4 of the dissertation, Eq. 5.21-5.23) over decision stumps, one per
// cue: h(x) = +1 when cue >= theta. Each round picks the stump of least weighted error
// eps_n, gives it alpha_n = 1/2 ln((1 - eps_n) / eps_n) (Eq. 5.22) and reweights the
// samples. The cue weights of the linear score (Eq. 5.4, 5.8) are the sums of the alphas
// of each cue's rounds, so the order of the weights is the order of importance that
// Fig. 5.21 uses for the combinations K1..K8.

#include <cstdint>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/door_model.h"
#include "otsv/doors/weights.h"

namespace otsv::doors {

struct TrainingSample {
  CueVector cues{};
  bool door = false;
};

struct AdaboostOptions {
  int rounds = 40;
  // Start with half of the sample weight on the doors and half on the non-doors (the
  // non-doors outnumber the doors many times over).
  bool balance_classes = true;
};

// Throws std::invalid_argument without at least one door and one non-door.
// The operating threshold is the score at which the training samples' true positive rate
// minus false positive rate is largest; typical_door_score the median score of the doors.
DoorWeights TrainAdaboost(const std::vector<TrainingSample>& samples, const AdaboostOptions& options,
                          bool calibrated);

struct SampleOptions {
  int max_negatives_per_image = 20;  // line-pair candidates far from every door
  int random_negatives_per_image = 5;
  double positive_iou = 0.5;         // a candidate this close to a door is a door sample
  double negative_iou = 0.3;         // below this with every door it is a non-door sample
  std::uint32_t seed = 1;
};

// Training samples of one image: the labelled doors and the line-pair candidates that
// match them are doors; candidates away from every door and random hypotheses are not.
std::vector<TrainingSample> CollectTrainingSamples(const DoorScene& scene, const std::vector<DoorHypothesis>& doors,
                                                   const SampleOptions& options, std::uint32_t image_seed);

}  // namespace otsv::doors
