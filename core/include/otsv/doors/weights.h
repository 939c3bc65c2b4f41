#pragma once

// The cue weights alpha_i, beta_j of Eq. (5.4) and (5.8), found by Adaboost (Sec. 5.4),
// and the weights file that carries them (`otsv train doors` writes it; the detectors and
// `otsv eval doors --weights` read it). Format "otsv-door-weights", version 1, JSON:
//
//   {"format": "otsv-door-weights", "version": 1,
//    "cues": ["width", "ratio", ...],        // the cue set, in order (door_model.h)
//    "calibration": "calibrated" | "uncalibrated",
//    "weights": [11 numbers >= 0],            // per cue, the sum of its rounds' alpha_n
//    "threshold": t,                          // operating score threshold, in [0, 1]
//    "typical_door_score": s,                 // median score of the training doors
//    "stumps": [{"cue": "width", "threshold": x, "alpha": a}, ...],  // Eq. (5.21)
//    "verifier": {"model": "gradient-boosted trees", "bias": F_0,      // optional, below
//                 "trees": [[{"cue": "width", "threshold": x, "left": 1, "right": 2},
//                            {"value": v}, {"value": v}], ...]},
//    "training": {...}}                       // how they were made (free-form)
//
// The verifier (ours) is a classifier of the hypotheses the chains end on: gradient-boosted
// trees (boosted_trees.h; a tree's nodes in order, children after their parent), trained on
// the detections that DDMCMC makes on the training images with these weights (a detection
// matching a labelled door is a door, one matching none is not). The stumps learn doors
// against line pairs and random hypotheses; the verifier learns them against the
// hypotheses that maximise E, the hard negatives. (The verifier of 2026-12-24 morning was
// an array of Adaboost stumps; such a file is refused with a message saying how to train
// a new one: without its "verifier" entry it reads, and otsv train doors --weights adds one.)
//
// A file whose cue list differs from this build's (weights from another cue set) is
// refused with a message naming the file and the first differing cue.

#include <nlohmann/json_fwd.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "otsv/doors/boosted_trees.h"
#include "otsv/doors/door_model.h"

namespace otsv::doors {

// One weak classifier of Eq. (5.21): h(x) = +1 when cue >= threshold, else -1.
struct Stump {
  int cue = 0;
  double threshold = 0;
  double alpha = 0;
};

// sum_n alpha_n h_n(x) / sum_n |alpha_n| over `stumps`, in [-1, 1] (Eq. 5.21 without the
// sign); 0 for none.
double StumpVoteMargin(const std::vector<Stump>& stumps, const CueVector& cues);

struct DoorWeights {
  CueVector weights{};  // alpha_i (prior) and beta_j (data), Eq. (5.4), (5.8)
  bool calibrated = true;
  double threshold = 0.5;
  double typical_door_score = 0.8;
  std::vector<Stump> stumps;
  BoostedTrees verifier;  // empty: none
  std::string training_json = "{}";  // the "training" object, serialised

  // All weights 1: the unweighted score of Fig. 5.14.
  static DoorWeights Uniform(bool calibrated);
  // E(d) = sum_i w_i c_i / sum_i w_i (Eq. 5.3 with the weights normalised to sum 1).
  double Score(const CueVector& cues) const;
  // The strong classifier's margin sum_n alpha_n h_n(x) / sum_n alpha_n, in [-1, 1]
  // (Eq. 5.21 without the sign).
  double StumpMargin(const CueVector& cues) const;
  // The verifier's probability of a door, in [0, 1]; 0.5 without a verifier.
  double VerifierProbability(const CueVector& cues) const;
};

// Throws InputError naming the file (and the field) for a missing or unreadable file,
// malformed JSON, a wrong format or version, another cue set, or bad values.
DoorWeights ReadDoorWeights(const std::filesystem::path& path);
// The same for the text of a weights file; `path` names it in messages.
DoorWeights ParseDoorWeights(const std::string& text, const std::filesystem::path& path);
// Written atomically.
void WriteDoorWeights(const std::filesystem::path& path, const DoorWeights& weights);

}  // namespace otsv::doors
