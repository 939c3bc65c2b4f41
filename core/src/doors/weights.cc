#include "otsv/doors/weights.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/json_file.h"

namespace otsv::doors {
namespace {

constexpr const char* kFormat = "otsv-door-weights";
constexpr int kVersion = 1;

int CueIndex(const std::string& name) {
  for (std::size_t i = 0; i < kNumCues; ++i) {
    if (CueName(i) == name) return static_cast<int>(i);
  }
  return -1;
}

double FiniteNumber(const nlohmann::json& j, const std::filesystem::path& path, const std::string& field) {
  if (!j.is_number()) throw InputError(path, field + ": not a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(path, field + ": not finite");
  return v;
}

// The array `key` of {"cue", "threshold", "alpha"} objects, if present.
std::vector<Stump> ParseStumps(const nlohmann::json& j, const std::string& key, const std::filesystem::path& path) {
  std::vector<Stump> out;
  if (!j.contains(key)) return out;
  if (!j[key].is_array()) throw InputError(path, key + ": not an array");
  for (std::size_t k = 0; k < j[key].size(); ++k) {
    const auto& s = j[key][k];
    const std::string field = key + "[" + std::to_string(k) + "]";
    if (!s.is_object() || !s.contains("cue") || !s["cue"].is_string() || !s.contains("threshold") ||
        !s.contains("alpha")) {
      throw InputError(path, field + ": needs cue, threshold and alpha");
    }
    Stump st;
    st.cue = CueIndex(s["cue"].get<std::string>());
    if (st.cue < 0) throw InputError(path, field + ".cue: unknown cue '" + s["cue"].get<std::string>() + "'");
    st.threshold = FiniteNumber(s["threshold"], path, field + ".threshold");
    st.alpha = FiniteNumber(s["alpha"], path, field + ".alpha");
    out.push_back(st);
  }
  return out;
}

constexpr const char* kVerifierModel = "gradient-boosted trees";

// The "verifier" object (weights.h), if present.
BoostedTrees ParseVerifier(const nlohmann::json& j, const std::filesystem::path& path) {
  BoostedTrees out;
  if (!j.contains("verifier")) return out;
  const auto& v = j["verifier"];
  if (v.is_array()) {
    throw InputError(path, "verifier: Adaboost stumps, the verifier of an earlier build; delete the file's "
                           "\"verifier\" entry, then train a new one with otsv train doors --weights FILE --out FILE");
  }
  if (!v.is_object() || !v.contains("model") || v["model"] != kVerifierModel) {
    throw InputError(path, std::string("verifier.model: must be \"") + kVerifierModel + "\"");
  }
  if (!v.contains("bias") || !v.contains("trees") || !v["trees"].is_array()) {
    throw InputError(path, "verifier: needs bias and an array of trees");
  }
  out.bias = FiniteNumber(v["bias"], path, "verifier.bias");
  for (std::size_t t = 0; t < v["trees"].size(); ++t) {
    const auto& nodes = v["trees"][t];
    const std::string tree_field = "verifier.trees[" + std::to_string(t) + "]";
    if (!nodes.is_array() || nodes.empty()) throw InputError(path, tree_field + ": not a non-empty array of nodes");
    RegressionTree tree;
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const auto& e = nodes[k];
      const std::string field = tree_field + "[" + std::to_string(k) + "]";
      TreeNode node;
      if (e.is_object() && e.contains("value") && !e.contains("cue")) {
        node.value = FiniteNumber(e["value"], path, field + ".value");
      } else if (e.is_object() && e.contains("cue") && e["cue"].is_string() && e.contains("threshold") &&
                 e.contains("left") && e.contains("right")) {
        node.cue = CueIndex(e["cue"].get<std::string>());
        if (node.cue < 0) throw InputError(path, field + ".cue: unknown cue '" + e["cue"].get<std::string>() + "'");
        node.threshold = FiniteNumber(e["threshold"], path, field + ".threshold");
        for (auto [key, child] : {std::pair{"left", &node.left}, std::pair{"right", &node.right}}) {
          // Children after their parent: the walk from the root ends at a leaf.
          if (!e[key].is_number_integer() || e[key].get<std::int64_t>() <= static_cast<std::int64_t>(k) ||
              e[key].get<std::int64_t>() >= static_cast<std::int64_t>(nodes.size())) {
            throw InputError(path, field + "." + key + ": must be the index of a later node of the tree");
          }
          *child = e[key].get<int>();
        }
      } else {
        throw InputError(path, field + ": needs a value (a leaf) or cue, threshold, left and right (a split)");
      }
      tree.nodes.push_back(node);
    }
    out.trees.push_back(std::move(tree));
  }
  return out;
}

nlohmann::ordered_json VerifierJson(const BoostedTrees& model) {
  nlohmann::ordered_json trees = nlohmann::ordered_json::array();
  for (const RegressionTree& t : model.trees) {
    nlohmann::ordered_json nodes = nlohmann::ordered_json::array();
    for (const TreeNode& n : t.nodes) {
      if (n.cue < 0) {
        nodes.push_back({{"value", n.value}});
      } else {
        nodes.push_back(
            {{"cue", std::string(CueName(n.cue))}, {"threshold", n.threshold}, {"left", n.left}, {"right", n.right}});
      }
    }
    trees.push_back(nodes);
  }
  return {{"model", kVerifierModel}, {"bias", model.bias}, {"trees", trees}};
}

nlohmann::ordered_json StumpsJson(const std::vector<Stump>& stumps) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const Stump& s : stumps) {
    out.push_back({{"cue", std::string(CueName(s.cue))}, {"threshold", s.threshold}, {"alpha", s.alpha}});
  }
  return out;
}

}  // namespace

double StumpVoteMargin(const std::vector<Stump>& stumps, const CueVector& cues) {
  double sum = 0, total = 0;
  for (const Stump& s : stumps) {
    sum += s.alpha * (cues[s.cue] >= s.threshold ? 1.0 : -1.0);
    total += std::abs(s.alpha);
  }
  return total > 0 ? sum / total : 0.0;
}

DoorWeights DoorWeights::Uniform(bool calibrated) {
  DoorWeights w;
  w.weights.fill(1.0);
  w.calibrated = calibrated;
  return w;
}

double DoorWeights::Score(const CueVector& cues) const {
  double sum = 0, total = 0;
  for (std::size_t i = 0; i < kNumCues; ++i) {
    sum += weights[i] * cues[i];
    total += weights[i];
  }
  return total > 0 ? sum / total : 0.0;
}

double DoorWeights::StumpMargin(const CueVector& cues) const { return StumpVoteMargin(stumps, cues); }

double DoorWeights::VerifierProbability(const CueVector& cues) const {
  return verifier.empty() ? 0.5 : verifier.Probability(cues);
}

DoorWeights ReadDoorWeights(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the weights file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseDoorWeights(text.str(), path);
}

DoorWeights ParseDoorWeights(const std::string& text, const std::filesystem::path& path) {
  const nlohmann::json j = ParseJson(text, path);
  if (!j.is_object()) throw InputError(path, "not a JSON object");
  if (!j.contains("format") || j["format"] != kFormat) {
    throw InputError(path, std::string("format: not an ") + kFormat + " file");
  }
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<std::int64_t>() != kVersion) {
    throw InputError(path, "version: only version " + std::to_string(kVersion) + " is supported");
  }
  for (const char* field : {"cues", "weights", "calibration", "threshold"}) {
    if (!j.contains(field)) throw InputError(path, std::string(field) + ": missing");
  }
  const auto& cues = j["cues"];
  if (!cues.is_array()) throw InputError(path, "cues: not an array");
  for (std::size_t i = 0; i < std::max(cues.size(), kNumCues); ++i) {
    const std::string expected = i < kNumCues ? std::string(CueName(i)) : "(none)";
    const std::string got = i < cues.size() && cues[i].is_string() ? cues[i].get<std::string>() : "(none)";
    if (got != expected) {
      throw InputError(path, "cues[" + std::to_string(i) + "]: '" + got + "' where this build has '" + expected +
                                 "': weights from another cue set");
    }
  }
  DoorWeights w;
  const auto& weights = j["weights"];
  if (!weights.is_array() || weights.size() != kNumCues) {
    throw InputError(path, "weights: needs " + std::to_string(kNumCues) + " numbers");
  }
  double total = 0;
  for (std::size_t i = 0; i < kNumCues; ++i) {
    w.weights[i] = FiniteNumber(weights[i], path, "weights[" + std::to_string(i) + "]");
    if (w.weights[i] < 0) throw InputError(path, "weights[" + std::to_string(i) + "]: negative");
    total += w.weights[i];
  }
  if (!(total > 0)) throw InputError(path, "weights: all zero");
  const std::string calibration = j["calibration"].is_string() ? j["calibration"].get<std::string>() : "";
  if (calibration != "calibrated" && calibration != "uncalibrated") {
    throw InputError(path, "calibration: must be \"calibrated\" or \"uncalibrated\"");
  }
  w.calibrated = calibration == "calibrated";
  w.threshold = FiniteNumber(j["threshold"], path, "threshold");
  if (w.threshold < 0 || w.threshold > 1) throw InputError(path, "threshold: outside [0, 1]");
  if (j.contains("typical_door_score")) {
    w.typical_door_score = FiniteNumber(j["typical_door_score"], path, "typical_door_score");
  }
  w.stumps = ParseStumps(j, "stumps", path);
  w.verifier = ParseVerifier(j, path);
  if (j.contains("training")) w.training_json = j["training"].dump();
  return w;
}

void WriteDoorWeights(const std::filesystem::path& path, const DoorWeights& w) {
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  nlohmann::ordered_json cues = nlohmann::ordered_json::array();
  nlohmann::ordered_json weights = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < kNumCues; ++i) {
    cues.push_back(std::string(CueName(i)));
    weights.push_back(w.weights[i]);
  }
  j["cues"] = cues;
  j["calibration"] = w.calibrated ? "calibrated" : "uncalibrated";
  j["weights"] = weights;
  j["threshold"] = w.threshold;
  j["typical_door_score"] = w.typical_door_score;
  j["stumps"] = StumpsJson(w.stumps);
  // Only where there is one, so that a file without it reads back and writes the same.
  if (!w.verifier.empty()) j["verifier"] = VerifierJson(w.verifier);
  j["training"] = nlohmann::ordered_json::parse(w.training_json);
  WriteFileAtomic(path, j.dump(2) + "\n");
}

}  // namespace otsv::doors
