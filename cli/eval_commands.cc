// otsv eval ...: evaluations over data sets and the simulator, each writing summary.json
// and CSV files into --out.
//   otsv eval pathfollow --sim SCENARIO --trials N --seed S --out DIR   (Table 3.1, closed loop)
//   otsv eval pathfollow --runs DIR --out OUT                          (the same on logged runs)
//   otsv eval pathfollow --grief DIR --out OUT      (turn direction on GRIEF place pairs, Sec. 3.1)
//   otsv eval pathfollow --corridor DIR --out OUT   (segment transitions on the corridor driven twice)

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "otsv/eval/pathfollow.h"
#include "otsv/eval/pathfollow_corridor.h"
#include "otsv/eval/pathfollow_grief.h"
#include "otsv/eval/shard.h"

namespace otsv::cli {
namespace {

struct PathfollowArgs {
  eval::PathfollowSimOptions sim;
  std::string scenario;
  std::string runs_dir;
  std::string grief_dir;
  std::string corridor_dir;
  double corridor_rate_hz = 10.0;
  std::string grief_methods = "shift_klt,klt,sift_funnel,histogram";
  int grief_max_pairs = 0;
  std::string out_dir;
  std::string variants = "combination,vision_only";
  std::string klt_gain_model = "dissertation";
  std::string shard;
  bool quiet = false;
};

std::vector<pathfollow::Variant> ParseVariants(const std::string& text) {
  std::vector<pathfollow::Variant> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string name = text.substr(start, comma - start);
    if (name == "combination") {
      out.push_back(pathfollow::Variant::kCombination);
    } else if (name == "vision_only") {
      out.push_back(pathfollow::Variant::kVisionOnly);
    } else {
      throw UsageError("--variants: unknown variant '" + name + "' (combination, vision_only)");
    }
    start = comma + 1;
  }
  return out;
}

int RunPathfollow(const PathfollowArgs& args) {
  const int modes =
      !args.scenario.empty() + !args.runs_dir.empty() + !args.grief_dir.empty() + !args.corridor_dir.empty();
  if (modes != 1) {
    throw UsageError("eval pathfollow: give exactly one of --sim SCENARIO, --runs DIR, --grief DIR and --corridor DIR");
  }
  if (!args.corridor_dir.empty()) {
    eval::CorridorTransitionOptions o;
    o.corridor_path = args.corridor_dir;
    o.teach = args.sim.teach;
    o.replay = args.sim.replay;
    o.rate_hz = args.corridor_rate_hz;
    o.variants = ParseVariants(args.variants);
    o.jobs = args.sim.jobs;
    if (!args.shard.empty()) o.shard = ParseShardOption(args.shard);
    o.progress = args.quiet ? nullptr : &std::cerr;
    std::string error;
    if (!o.Check(&error)) throw UsageError(error);
    const eval::CorridorTransitionResult r = eval::RunCorridorTransitionEval(o, args.out_dir);
    std::cout << r.BriefReport() << "wrote " << args.out_dir << "/transitions.csv and summary.json\n";
    return 0;
  }
  if (!args.grief_dir.empty()) {
    eval::GriefTurnOptions o;
    o.grief_path = args.grief_dir;
    o.jobs = args.sim.jobs;
    if (!args.shard.empty()) o.shard = ParseShardOption(args.shard);
    o.max_pairs_per_set = args.grief_max_pairs;
    try {
      o.methods = eval::ParseGriefMethods(args.grief_methods);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--grief-methods: ") + e.what());
    }
    o.progress = args.quiet ? nullptr : &std::cerr;
    std::string error;
    if (!o.Check(&error)) throw UsageError(error);
    const eval::GriefTurnResult r = eval::RunGriefTurnEval(o, args.out_dir);
    std::cout << r.BriefReport() << "\nwrote " << args.out_dir << "/grief_sets.csv and summary.json\n";
    return 0;
  }
  eval::PathfollowResult result;
  if (!args.scenario.empty()) {
    eval::PathfollowSimOptions o = args.sim;
    o.scenario = args.scenario;
    o.variants = ParseVariants(args.variants);
    if (args.klt_gain_model == "dissertation") {
      o.teach.tracker.gain_model = o.replay.tracker.gain_model = klt::GainModel::kDissertation;
    } else if (args.klt_gain_model == "none") {
      o.teach.tracker.gain_model = o.replay.tracker.gain_model = klt::GainModel::kNone;
    } else if (args.klt_gain_model == "mean_std") {
      o.teach.tracker.gain_model = o.replay.tracker.gain_model = klt::GainModel::kMeanStd;
    } else {
      throw UsageError("--klt-gain-model: '" + args.klt_gain_model + "' unknown (dissertation, none, mean_std)");
    }
    o.progress = args.quiet ? nullptr : &std::cerr;
    if (!args.shard.empty()) o.shard = ParseShardOption(args.shard);
    std::string error;
    if (!o.Check(&error)) throw UsageError(error);
    result = eval::RunPathfollowSim(o, args.out_dir);
  } else {
    eval::PathfollowRunsOptions o;
    o.jobs = args.sim.jobs;
    if (!args.shard.empty()) o.shard = ParseShardOption(args.shard);
    o.progress = args.quiet ? nullptr : &std::cerr;
    std::string error;
    if (!o.Check(&error)) throw UsageError(error);
    result = eval::EvaluatePathfollowRuns(args.runs_dir, args.out_dir, o);
  }
  std::cout << result.BriefReport() << "wrote " << args.out_dir << "/table_3_1.csv and summary.json\n";
  return 0;
}

}  // namespace

void AddEvalCommands(CLI::App* app, CommandTable* table) {
  CLI::App* eval = app->add_subcommand("eval", "Evaluations over data sets and the simulator");
  eval->require_subcommand(0, 1);

  CLI::App* pf = eval->add_subcommand("pathfollow", "Funnel-lane teach and replay: Table 3.1 (Ch. 3)");
  pf->footer(
      "--grief: the funnel-lane turn decision on GRIEF place pairs (summer/winter and monthly), beside a "
      "SIFT histogram-voting baseline; writes grief_pairs.csv, grief_sets.csv, summary.json. "
      "--corridor: teach on the corridor's first drive, replay open loop on its second, and report how "
      "many frames each segment transition falls from the frame-aligned truth (transitions.csv). "
      "--sim: teach once by the scenario's teleop script, replay --trials times per variant from small "
      "random start errors, write every run (logged-run format) and evaluate them. --runs: evaluate "
      "DIR/teach/ against the replay runs in DIR's other sub-folders. Writes table_3_1.csv, trials.csv, "
      "error_vs_distance.csv, paths.csv and summary.json into --out.");
  auto args = std::make_shared<PathfollowArgs>();
  pf->add_option("--sim", args->scenario, "Scenario to teach and replay in (otsv sim list), or a scenario file NAME.json");
  pf->add_option("--runs", args->runs_dir, "Folder of logged runs: teach/ and replays")->type_name("DIR");
  pf->add_option("--grief", args->grief_dir,
                 "GRIEF place pairs: a data root (e.g. ../shared/data) or one GRIEF folder")
      ->type_name("DIR");
  pf->add_option("--corridor", args->corridor_dir,
                 "The corridor driven twice (VPR-Bench): a data root or its vprbench_corridor folder; "
                 "teach on ref/, replay open loop on query/, score the segment transitions")
      ->type_name("DIR");
  pf->add_option("--corridor-rate", args->corridor_rate_hz,
                 "Frame rate assumed for both corridor drives (the data gives none), Hz")
      ->capture_default_str();
  pf->add_option("--grief-methods", args->grief_methods, "Comma-separated correspondence methods")
      ->capture_default_str();
  pf->add_option("--grief-max-pairs", args->grief_max_pairs, "Only the first N pairs of each set (0: all)")
      ->capture_default_str();
  pf->add_option("--out", args->out_dir, "Output folder")->required()->type_name("DIR");
  pf->add_option("--trials", args->sim.trials, "Replays per variant")->capture_default_str();
  pf->add_option("--seed", args->sim.seed, "Seed of the world, the noise and the start errors")->capture_default_str();
  pf->add_option("--variants", args->variants, "Comma-separated: combination, vision_only")->capture_default_str();
  pf->add_option("--camera", args->sim.camera, "Simulated camera model (pinhole, wide, ...)")->capture_default_str();
  pf->add_option("--replay-camera", args->sim.replay_camera, "The replays' camera model, when not --camera")
      ->capture_default_str();
  pf->add_option("--start-offset-lateral", args->sim.start_offset_lateral_m,
                 "Fixed start offset to the left of the taught start, m (Fig. 3.17)")
      ->capture_default_str();
  pf->add_option("--start-offset-along", args->sim.start_offset_along_m, "Fixed start offset ahead, m (behind: < 0)")
      ->capture_default_str();
  pf->add_option("--start-offset-heading", args->sim.start_offset_heading_deg,
                 "Fixed start heading offset, degrees counter-clockwise")
      ->capture_default_str();
  pf->add_option("--klt-gain-model", args->klt_gain_model,
                 "KLT lighting model of teach and replay: dissertation (Sec. 3.2), none (the original KLT), mean_std")
      ->capture_default_str();
  pf->add_option("--jobs", args->sim.jobs,
                 "In parallel (results do not depend on it): --sim trials, --grief pairs, --corridor items (variant "
                 "and gate), --runs replay runs")
      ->capture_default_str();
  pf->add_option("--start-lateral-sigma", args->sim.start_lateral_sigma_m, "Start error across the path, m")
      ->capture_default_str();
  pf->add_option("--start-along-sigma", args->sim.start_along_sigma_m, "Start error along the path, m")
      ->capture_default_str();
  pf->add_option("--start-heading-sigma", args->sim.start_heading_sigma_deg, "Start heading error, degrees")
      ->capture_default_str();
  pf->add_option("--beta", args->sim.replay.beta, "Eq. (3.1): weight of vision against odometry")->capture_default_str();
  pf->add_option("--gamma", args->sim.replay.gamma_rad_per_px, "Sec. 3.1.2: radians per pixel")->capture_default_str();
  pf->add_option("--segment-s", args->sim.teach.segment_s, "Teach segment length, seconds")->capture_default_str();
  pf->add_option("--turn-gain", args->sim.replay.turn_gain_per_s, "Turn rate per radian of desired heading, 1/s")
      ->capture_default_str();
  pf->add_option("--odometry-sigma", args->sim.replay.odometry_sigma_fraction,
                 "sigma_o of Eq. (3.2) as a fraction of the segment's taught length")
      ->capture_default_str();
  pf->add_option("--min-progress", args->sim.replay.min_progress,
                 "Share of a segment's taught time before its milestone may be declared")
      ->capture_default_str();
  pf->add_option("--end-by-vision", args->sim.replay.end_by_vision,
                 "End the path where the view matches the last milestone (on) or where its taught odometry ends")
      ->capture_default_str();
  pf->add_option("--end-min-progress", args->sim.replay.end_min_progress,
                 "With --end-by-vision: share of the last segment's taught time before the path may end")
      ->capture_default_str();
  pf->add_option("--shard", args->shard,
                 "K/N: only the K-th of N parts: --sim the trials and --corridor the items (round-robin), --grief "
                 "the pairs and --runs the replay runs (contiguous blocks); combine with otsv eval merge")
      ->type_name("K/N");
  pf->add_flag("--quiet", args->quiet, "No progress lines on stderr");
  table->Add(pf, [args] { return RunPathfollow(*args); });
  AddEvalMergeCommand(eval, table);
}

}  // namespace otsv::cli
