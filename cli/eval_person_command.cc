// otsv eval person: BSFS stereo person following (Ch. 4, issue 6).
//   otsv eval person --seq DIR --out OUT [--jobs N] [--shard K/N]   open loop on a stereo sequence with truth
//   otsv eval person --otb DIR --out OUT [--jobs N] [--shard K/N]   OTB mono sequences and stored results
//   otsv eval person --sim person_follow --trials 10 --seed S --out DIR [--jobs N]   closed loop
//     [--follower bsfs|perfect]   perfect: driven from the ground truth (the robot's limits alone)

#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "otsv/eval/person.h"

namespace otsv::cli {
namespace {

struct PersonArgs {
  std::string seq_dir, otb_dir, scenario, out_dir;
  eval::PersonSimOptions sim;
  std::string cascade = person::DefaultFaceCascadePath().string();
  std::string baselines = "camshift,kcf,csrt";
  std::string shard;
  bool no_face = false;
  bool colour_check = person::BsfsOptions{}.colour_check;
  person::ControlOptions control;
  std::string follower = "bsfs";
  bool quiet = false;
};

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    if (comma > start) out.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

int RunPerson(const PersonArgs& a) {
  const int modes = !a.seq_dir.empty() + !a.otb_dir.empty() + !a.scenario.empty();
  if (modes != 1) throw UsageError("eval person: give exactly one of --seq DIR, --otb DIR and --sim person_follow");
  std::ostream* progress = a.quiet ? nullptr : &std::cerr;
  eval::PersonEvalResult r;
  std::string error;
  if (!a.otb_dir.empty()) {
    eval::PersonOtbOptions o;
    o.baselines = SplitList(a.baselines);
    o.jobs = a.sim.jobs;
    if (!a.shard.empty()) o.shard = ParseShardOption(a.shard);
    o.progress = progress;
    if (!o.Check(&error)) throw UsageError(error);
    r = eval::RunPersonOtbEval(a.otb_dir, o, a.out_dir);
  } else {
    if (!(a.control.k1 >= 0)) throw UsageError("--k1 must be >= 0");
    if (!(a.control.k2 >= 0)) throw UsageError("--k2 must be >= 0");
    if (!(a.control.stop_disparity_px > 0)) throw UsageError("--stop-disparity must be > 0");
    person::BsfsOptions bsfs;
    bsfs.use_face = !a.no_face;
    bsfs.colour_check = a.colour_check;
    bsfs.control = a.control;
    bsfs.face.cascade_path = a.cascade;
    if (bsfs.use_face && a.cascade.empty()) throw UsageError("--cascade: the face cascade path is empty");
    if (!a.seq_dir.empty()) {
      eval::PersonSeqOptions o;
      o.bsfs = bsfs;
      o.baselines = SplitList(a.baselines);
      o.jobs = a.sim.jobs;
      if (!a.shard.empty()) o.shard = ParseShardOption(a.shard);
      o.progress = progress;
      if (!o.Check(&error)) throw UsageError(error);
      r = eval::RunPersonSeqEval(a.seq_dir, o, a.out_dir);
    } else {
      eval::PersonSimOptions o = a.sim;
      o.scenario = a.scenario;
      if (a.follower == "perfect") {
        o.follower = eval::PersonSimOptions::Follower::kPerfect;
      } else if (a.follower != "bsfs") {
        throw UsageError("--follower must be bsfs or perfect, not '" + a.follower + "'");
      }
      o.bsfs = bsfs;
      o.progress = progress;
      if (!a.shard.empty()) o.shard = ParseShardOption(a.shard);
      if (!o.Check(&error)) throw UsageError(error);
      r = eval::RunPersonSimEval(o, a.out_dir);
    }
  }
  std::cout << r.BriefReport() << "wrote " << a.out_dir << "/summary.json\n";
  return 0;
}

}  // namespace

void AddEvalPersonCommand(CLI::App* app, CommandTable* table) {
  CLI::App* eval = app->get_subcommand("eval");
  CLI::App* cmd = eval->add_subcommand("person", "BSFS stereo person following (Ch. 4)");
  cmd->footer(
      "--seq: open loop on a stereo sequence with ground truth (otsv sim person output): BSFS beside OpenCV "
      "CamShift, KCF and CSRT from the first ground-truth box; trackers.csv, frames.csv, summary.json. "
      "--otb: the same on OTB mono sequences (BSFS tracking mode, motion only) with the stored STRUCK, MEEM "
      "and MUSTer results. --sim person_follow: closed loop, the robot driven by BSFS; trials.csv, "
      "trial_NN.csv, summary.json.");
  auto a = std::make_shared<PersonArgs>();
  cmd->add_option("--seq", a->seq_dir, "Stereo sequence folder (run.json, frames.csv, person.csv)")->type_name("DIR");
  cmd->add_option("--otb", a->otb_dir, "OTB folder: sequences and reference_results/ (DATA/person/otb)")
      ->type_name("DIR");
  cmd->add_option("--sim", a->scenario, "Closed loop in this scenario (person_follow)");
  cmd->add_option("--out", a->out_dir, "Output folder")->required()->type_name("DIR");
  cmd->add_option("--trials", a->sim.trials, "--sim: trials")->capture_default_str();
  cmd->add_option("--seed", a->sim.seed, "--sim: seed of trial 0 (trial t uses seed + t)")->capture_default_str();
  cmd->add_option("--duration-s", a->sim.duration_s, "--sim: simulated seconds per trial")->capture_default_str();
  cmd->add_option("--walkers", a->sim.other_walkers, "--sim: other people walking around")->capture_default_str();
  cmd->add_option("--follow-distance", a->sim.criterion.follow_distance_m, "--sim: success needs the person within this, m")
      ->capture_default_str();
  cmd->add_option("--jobs", a->sim.jobs,
                  "--sim: trials, --seq: trackers, --otb: trackers on sequences in parallel (results do not depend "
                  "on it; measured speeds do)")
      ->capture_default_str();
  cmd->add_option("--shard", a->shard,
                  "K/N: only the K-th of N parts (round-robin) of the trials (--sim), the trackers (--seq) or the "
                  "trackers on sequences (--otb); combine with otsv eval merge")
      ->type_name("K/N");
  cmd->add_option("--cascade", a->cascade, "Haar face cascade (Debian opencv-data)")->capture_default_str();
  cmd->add_option("--baselines", a->baselines, "--seq, --otb: comma-separated OpenCV trackers (empty: none)")
      ->capture_default_str();
  cmd->add_flag("--no-face", a->no_face, "BSFS without the face detector");
  cmd->add_flag("--colour-check,!--no-colour-check", a->colour_check,
                "BSFS with (the default) or without the shirt's colour as a check of identity "
                "(BsfsOptions::colour_check)");
  cmd->add_option("--k1", a->control.k1,
                  fmt::format("--sim: Eq. (4.5)'s K1: driving speed K1 (1/d - 1/d_stop) in units of {:g} m/s, d the "
                              "person's disparity, px",
                              a->control.drive_unit_mps))
      ->capture_default_str();
  cmd->add_option("--k2", a->control.k2, "--sim: Eq. (4.5)'s K2, turning speed K2 p d (p px from the centre)")
      ->capture_default_str();
  cmd->add_option("--stop-disparity", a->control.stop_disparity_px,
                  "--sim: no forward speed at or above this disparity of the person, px (ours)")
      ->capture_default_str();
  cmd->add_option("--follower", a->follower,
                  "--sim: who drives the robot: bsfs (from the images), or perfect (from the ground truth, no "
                  "vision: what the robot's limits allow)")
      ->capture_default_str();
  cmd->add_option("--perfect-distance", a->sim.perfect_distance_m,
                  "--sim --follower perfect: the distance it keeps from the person, m")
      ->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "No progress lines on stderr");
  table->Add(cmd, [a] { return RunPerson(*a); });
}

}  // namespace otsv::cli
