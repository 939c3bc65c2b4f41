// otsv eval doors / otsv train doors: door detection (Ch. 5), otsv/eval/doors.h.
//   otsv eval doors [--db DIR] [--door-classes 0] [--method adaboost|mcmc|ddmcmc|ddmcmc_90|all]
//                   [--weights W.json] [--split test] [--ablation] [--convergence]
//                   [--calibration calibrated|uncalibrated|both] --out OUT
//   otsv eval doors --sim corridor_doors [--trials 5] [--seed S] [--max-distance M] --out OUT
//   otsv train doors [--db DIR] --out W.json [--split train] [--calibration ...]

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "otsv/base/number.h"
#include "otsv/eval/doors.h"
#include "otsv/eval/doors_corridor.h"
#include "otsv/eval/doors_open.h"

namespace otsv::cli {
namespace {

std::vector<std::string> SplitComma(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<int> ParseClasses(const std::string& text) {
  std::vector<int> out;
  for (const auto& item : SplitComma(text)) {
    const std::optional<int> v = ParseInteger<int>(item);
    if (!v || *v < 0) {
      throw UsageError("--door-classes: '" + item + "' is not a class id (non-negative integer)");
    }
    out.push_back(*v);
  }
  if (out.empty()) throw UsageError("--door-classes: no class given");
  return out;
}

struct EvalDoorsArgs {
  eval::DoorEvalOptions options;
  eval::DoorCorridorOptions corridor;
  std::string db, weights, out_dir, methods = "all", classes = "0", sim, shard, confidence = "score";
  int jobs = 1;
  bool open = false;
  std::string open_post_lines = "few";
  double open_step_m = 0.10;
  bool quiet = false;
};

// --open: the post-plane test of Sec. 5.7 on two views of generated door images (Fig. 5.28).
int RunEvalOpenDoors(const EvalDoorsArgs& a) {
  if (!a.db.empty() || !a.sim.empty()) {
    throw UsageError("eval doors --open: generates its own two-view images; not with --db or --sim");
  }
  eval::OpenDoorEvalOptions o;
  o.images = a.options.sim_n;
  o.seed = a.options.sim_seed;
  o.step_m = a.open_step_m;
  if (a.open_post_lines == "never") {
    o.test.post_lines = doors::PostLines::kNever;
  } else if (a.open_post_lines == "always") {
    o.test.post_lines = doors::PostLines::kAlways;
  } else if (a.open_post_lines == "few") {
    o.test.post_lines = doors::PostLines::kWhenPointsAreFew;
  } else {
    throw UsageError("--open-post-lines: '" + a.open_post_lines + "' unknown (never, few, always)");
  }
  o.jobs = a.jobs;
  if (!a.shard.empty()) o.shard = ParseShardOption(a.shard);
  o.progress = a.quiet ? nullptr : &std::cerr;
  std::string error;
  if (!o.Check(&error)) throw UsageError(error);
  const eval::Summary s = eval::RunOpenDoorEval(o, a.out_dir);
  const auto& m = s.metrics;
  std::cout << fmt::format("open doors: {} closed and {} open or ajar doors tested ({} without enough points); "
                           "EER {}, AUC {}\nwrote {}/summary.json\n",
                           m.at("doors_closed").get<int>(), m.at("doors_open_or_ajar").get<int>(),
                           m.at("doors_without_enough_points").get<int>(), m.at("open_door_eer").dump(),
                           m.at("open_door_auc").dump(), a.out_dir);
  return 0;
}

// --sim corridor_doors: the corridor drive (Fig. 5.25).
// The detector options of both evals, with --confidence and --min-vote checked.
doors::DetectorOptions DetectorOptionsOf(const EvalDoorsArgs& a) {
  doors::DetectorOptions d = a.options.detector;
  SetDoorConfidence(a.confidence, &d);
  return d;
}

int RunEvalDoorsCorridor(const EvalDoorsArgs& a) {
  if (!a.db.empty()) throw UsageError("eval doors: give --db or --sim, not both");
  eval::DoorCorridorOptions o = a.corridor;
  o.jobs = a.jobs;
  if (!a.shard.empty()) o.shard = ParseShardOption(a.shard);
  o.scenario = a.sim;
  o.weights = a.weights;
  o.method = a.methods == "all" ? "ddmcmc_90" : a.methods;
  o.scene = a.options.scene;
  o.detector = DetectorOptionsOf(a);
  o.progress = a.quiet ? nullptr : &std::cerr;
  std::string error;
  if (!o.Check(&error)) throw UsageError(error);
  const eval::DoorCorridorResult r = eval::RunDoorCorridorEval(o, a.out_dir);
  std::cout << r.BriefReport() << "\nwrote " << a.out_dir << "/summary.json\n";
  return 0;
}

int RunEvalDoors(const EvalDoorsArgs& a) {
  if (a.open) return RunEvalOpenDoors(a);
  if (!a.sim.empty()) return RunEvalDoorsCorridor(a);
  eval::DoorEvalOptions o = a.options;
  o.detector = DetectorOptionsOf(a);
  o.db = a.db;
  o.weights = a.weights;
  o.methods = a.methods == "all" ? std::vector<std::string>{"adaboost", "mcmc", "ddmcmc", "ddmcmc_90"}
                                 : SplitComma(a.methods);
  o.dataset.door_classes = ParseClasses(a.classes);
  o.jobs = a.jobs;
  if (!a.shard.empty()) o.shard = ParseShardOption(a.shard);
  o.progress = a.quiet ? nullptr : &std::cerr;
  std::string error;
  if (!o.Check(&error)) throw UsageError(error);
  const eval::DoorEvalResult r = eval::RunDoorEval(o, a.out_dir);
  std::cout << r.BriefReport() << "\nwrote " << a.out_dir << "/summary.json\n";
  return 0;
}

struct TrainDoorsArgs {
  eval::DoorTrainOptions options;
  std::string db, out, classes = "0", calibration = "calibrated", base_weights;
  bool quiet = false;
};

int RunTrainDoors(const TrainDoorsArgs& a, const std::string& command_line) {
  eval::DoorTrainOptions o = a.options;
  o.db = a.db;
  o.dataset.door_classes = ParseClasses(a.classes);
  if (a.calibration != "calibrated" && a.calibration != "uncalibrated") {
    throw UsageError("--calibration: calibrated or uncalibrated");
  }
  if (o.split != "train" && o.split != "test" && o.split != "all") throw UsageError("--split: train, test or all");
  o.calibrated = a.calibration == "calibrated";
  o.command_line = command_line;
  o.progress = a.quiet ? nullptr : &std::cerr;
  o.base_weights = a.base_weights;
  const eval::DoorTrainResult r = eval::TrainDoorWeights(o, a.out);
  std::cout << "train doors: " << r.images << " images";
  if (o.base_weights.empty()) {
    std::cout << ", " << r.positives << " door and " << r.negatives << " non-door samples; weights";
    for (std::size_t i = 0; i < doors::kNumCues; ++i) {
      std::cout << " " << doors::CueName(i) << "=" << r.weights.weights[i];
    }
    std::cout << "; threshold " << r.weights.threshold;
  } else {
    std::cout << ", the weights of " << o.base_weights.string();
  }
  if (!r.weights.verifier.empty()) {
    std::cout << "; verifier of " << r.weights.verifier.trees.size() << " trees from " << r.verifier_doors << " door and "
              << r.verifier_non_doors << " non-door detections";
  }
  std::cout << "\nwrote " << a.out << "\n";
  return 0;
}

}  // namespace

void AddDoorsCommands(CLI::App* app, CommandTable* table) {
  CLI::App* eval = app->get_subcommand("eval");
  CLI::App* ed = eval->add_subcommand("doors", "Door detection: Table 5.1, ROCs, EERs, Fig. 5.14 (Ch. 5)");
  ed->footer("Without --db, generates the simulator's door database into OUT/db (--sim-n images, --sim-seed).");
  auto ea = std::make_shared<EvalDoorsArgs>();
  eval::DoorEvalOptions& eo = ea->options;
  ed->add_option("--db", ea->db, "Simulator door database or YOLO folder")->type_name("DIR");
  ed->add_option("--out", ea->out_dir, "Output folder")->required()->type_name("DIR");
  ed->add_option("--door-classes", ea->classes, "YOLO class ids counted as doors, comma separated")
      ->capture_default_str();
  ed->add_option("--states", eo.dataset.states, "Simulator door states counted: closed, ajar, open or all")
      ->capture_default_str();
  ed->add_option("--method", ea->methods, "adaboost, mcmc, ddmcmc, ddmcmc_90 (comma separated) or all")
      ->capture_default_str();
  ed->add_option("--weights", ea->weights, "Weights file (otsv train doors); default: the shipped ones")
      ->type_name("W.json");
  ed->add_option("--split", eo.split, "train, test or all (image i trains when i % 5 == 0)")->capture_default_str();
  ed->add_option("--calibration", eo.calibration, "calibrated, uncalibrated or both")->capture_default_str();
  ed->add_flag("--ablation", eo.ablation, "Single-cue and K1..K8 EERs (Fig. 5.20-5.23)");
  ed->add_flag("--convergence", eo.convergence, "Score against iteration for MCMC and DDMCMC (Fig. 5.14)");
  ed->add_option("--convergence-images", eo.convergence_images, "Images averaged for --convergence")
      ->capture_default_str();
  ed->add_option("--convergence-iterations", eo.convergence_iterations, "Iterations per chain for --convergence")
      ->capture_default_str();
  ed->add_option("--max-images", eo.max_images, "At most this many images of the split (0: all)")
      ->capture_default_str();
  ed->add_option("--max-width", eo.max_width_px, "Scale larger images down to this width")->capture_default_str();
  ed->add_option("--sim-n", eo.sim_n, "Images of the generated database")->capture_default_str();
  ed->add_option("--sim-seed", eo.sim_seed, "Seed of the generated database")->capture_default_str();
  ed->add_option("--seed", eo.detector.seed, "Seed of the chains")->capture_default_str();
  ed->add_option("--max-doors", eo.detector.max_doors, "Doors searched per image")->capture_default_str();
  ed->add_option("--confidence", ea->confidence,
                 "What MCMC and DDMCMC detections score: score (E, Eq. 5.8, which the chain maximises), vote "
                 "(the trained stumps' Eq. 5.21 on the found door's cues) or verify (the weights' verifier, "
                 "boosted trees trained on DDMCMC's detections)")
      ->capture_default_str();
  ed->add_option("--min-vote", eo.detector.min_vote, "With --confidence vote or verify: drop detections voting below this")
      ->capture_default_str();
  ed->add_flag("--colour-edges", eo.scene.colour_edges,
               "Canny on the colour image, not the grey one (ours; more door edges, and more false ones)");
  ed->add_option("--max-iterations", eo.detector.mcmc.max_iterations, "Iterations per chain")->capture_default_str();
  ed->add_option("--rejections", eo.detector.mcmc.max_consecutive_rejections,
                 "Stop a chain after this many consecutive rejections")
      ->capture_default_str();
  ed->add_flag("--skip-bad", eo.dataset.skip_bad, "Skip bad items with a warning instead of failing");
  ed->add_flag("--quiet", ea->quiet, "No progress lines on stderr");
  ed->add_flag("--open", ea->open,
               "Open-door test (Sec. 5.7, Fig. 5.28) on --sim-n generated images, each seen from two camera "
               "positions");
  ed->add_option("--open-post-lines", ea->open_post_lines,
                 "--open: the posts as line correspondences of the post-plane homography: never, few (where the "
                 "points are too few), always")
      ->capture_default_str();
  ed->add_option("--open-step", ea->open_step_m, "--open: the second view's sideways camera move, m")
      ->capture_default_str();
  ed->add_option("--sim", ea->sim,
                 "Drive this scenario (corridor_doors) and track doors on its cameras (Fig. 5.25); --method: one "
                 "method, default ddmcmc_90");
  ed->add_option("--trials", ea->corridor.trials, "--sim: drives (trial t: seed + t)")->capture_default_str();
  ed->add_option("--corridor-seed", ea->corridor.seed, "--sim: seed of trial 0")->capture_default_str();
  ed->add_option("--max-distance", ea->corridor.max_distance_m, "--sim: stop each drive after this many metres (0: all)")
      ->capture_default_str();
  ed->add_option("--start-offset-along", ea->corridor.start_along_m, "--sim: start this far ahead, m")
      ->capture_default_str();
  ed->add_option("--jobs", ea->jobs, "Images (--sim: trials) in parallel; results do not depend on it")
      ->capture_default_str();
  ed->add_option("--shard", ea->shard,
                 "K/N: only the K-th of N blocks of the images (--sim: every N-th trial); combine with otsv eval merge")
      ->type_name("K/N");
  table->Add(ed, [ea] { return RunEvalDoors(*ea); });

  CLI::App* train = app->add_subcommand("train", "Training of weights");
  train->require_subcommand(0, 1);
  CLI::App* td = train->add_subcommand("doors", "Adaboost weights of the door cues (Sec. 5.4)");
  td->footer("Without --db, generates a simulator door database (--sim-n, --sim-seed) in a temporary folder.");
  auto ta = std::make_shared<TrainDoorsArgs>();
  eval::DoorTrainOptions& to = ta->options;
  td->add_option("--db", ta->db, "Simulator door database or YOLO folder")->type_name("DIR");
  td->add_option("--out", ta->out, "Weights file to write")->required()->type_name("W.json");
  td->add_option("--split", to.split, "train, test or all")->capture_default_str();
  td->add_option("--calibration", ta->calibration, "calibrated or uncalibrated")->capture_default_str();
  td->add_option("--door-classes", ta->classes, "YOLO class ids counted as doors")->capture_default_str();
  td->add_option("--states", to.dataset.states, "Simulator door states counted")->capture_default_str();
  td->add_option("--rounds", to.adaboost.rounds, "Adaboost rounds")->capture_default_str();
  td->add_option("--mining-rounds", to.mining_rounds, "Rounds of hard-negative mining")->capture_default_str();
  td->add_option("--weights", ta->base_weights,
                 "Keep these weights (cue weights, stumps) and train only their verifier")
      ->type_name("W.json");
  td->add_flag("--colour-edges", to.scene.colour_edges, "Canny on the colour image, not the grey one (ours)");
  td->add_option("--verifier-rounds", to.verifier.rounds,
                 "Boosting rounds (trees) of the verifier (trained on DDMCMC's detections; 0: none)")
      ->capture_default_str();
  td->add_option("--sim-n", to.sim_n, "Images of the generated database")->capture_default_str();
  td->add_option("--sim-seed", to.sim_seed, "Seed of the generated database")->capture_default_str();
  td->add_flag("--skip-bad", to.dataset.skip_bad, "Skip bad items with a warning instead of failing");
  td->add_flag("--quiet", ta->quiet, "No progress lines on stderr");
  table->Add(td, [ta] {
    std::string cmd = "otsv train doors";
    if (!ta->db.empty()) cmd += " --db " + ta->db;
    if (!ta->base_weights.empty()) cmd += " --weights " + ta->base_weights;
    cmd += " --split " + ta->options.split + " --calibration " + ta->calibration;
    // With --weights the cue weights are kept, so their rounds are not part of the command.
    if (ta->base_weights.empty()) {
      cmd += " --rounds " + std::to_string(ta->options.adaboost.rounds) + " --mining-rounds " +
             std::to_string(ta->options.mining_rounds);
    }
    cmd += " --verifier-rounds " + std::to_string(ta->options.verifier.rounds);
    if (ta->options.scene.colour_edges) cmd += " --colour-edges";
    if (ta->db.empty()) {
      cmd += " --sim-n " + std::to_string(ta->options.sim_n) + " --sim-seed " + std::to_string(ta->options.sim_seed);
    }
    cmd += " --out " + ta->out;
    return RunTrainDoors(*ta, cmd);
  });
}

void SetDoorConfidence(const std::string& confidence, doors::DetectorOptions* d) {
  try {
    d->confidence = doors::ParseDoorConfidence(confidence);
  } catch (const std::invalid_argument&) {
    throw UsageError("--confidence: '" + confidence + "' unknown (score, vote or verify)");
  }
  if (!(d->min_vote >= 0 && d->min_vote <= 1)) throw UsageError("--min-vote: must be in [0, 1]");
  if (d->min_vote > 0 && d->confidence == doors::DoorConfidence::kScore) {
    throw UsageError("--min-vote: needs --confidence vote or verify");
  }
}

}  // namespace otsv::cli
