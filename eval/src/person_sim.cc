// `otsv eval person --sim person_follow`: closed loop (Sec. 4.5). Each trial builds the
// person_follow scenario for one person and speed, drives the simulated P3-AT by the BSFS
// command of Eq. (4.5) from the stereo rig's images, and checks against the simulator's
// ground truth that the person stays in view and within following distance. With
// Follower::kPerfect the ground truth drives instead (no vision): what the robot's limits
// allow on the same trials.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/eval/person.h"
#include "otsv/eval/parallel.h"
#include "otsv/eval/tracking_metrics.h"
#include "otsv/sim/person.h"
#include "otsv/sim/person_sequence.h"
#include "otsv/sim/session.h"

namespace otsv::eval {
namespace fs = std::filesystem;

bool PersonSimOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (scenario != "person_follow") return fail("--sim: only person_follow has a person to follow");
  if (trials < 1) return fail("--trials must be >= 1");
  if (!(duration_s > 0)) return fail("--duration-s must be > 0");
  if (jobs < 1) return fail("--jobs must be >= 1");
  if (width_px < 64 || height_px < 48) return fail("image size too small");
  if (!criterion.Check(error)) return false;
  if (follower == Follower::kPerfect &&
      !(perfect_distance_m >= 0.8 && perfect_distance_m <= criterion.follow_distance_m)) {
    return fail("--perfect-distance must be 0.8 m to the following distance");
  }
  if (log_every < 1) return fail("log_every must be >= 1");
  return bsfs.Check(error);
}

namespace {

using Clock = std::chrono::steady_clock;

const std::vector<std::string> kTrialsHeader = {
    "trial",  "person",         "shirt",         "speed_mps",  "succeeded",      "time_followed_s", "failure",
    "frames", "tracking_share", "in_view_share", "detections", "precision_20px", "mean_distance_m", "path_length_m"};

// Trial t: person t % 6 (white, white, yellow, blue, textured, background-coloured shirt,
// Sec. 4.5 and Fig. 4.7), at 0.5 or 0.8 m/s, alternating so that ten trials give the first
// four people both speeds and the last two one each.
struct TrialSpec {
  int person;
  double speed_mps;
};
TrialSpec SpecOf(int t) {
  const bool slow = ((t / sim::kPersonFollowPeople) % 2 == 0) == (t % 2 == 0);
  return {t % sim::kPersonFollowPeople, slow ? 0.5 : 0.8};
}

struct TrialOutcome {
  bool succeeded = false;
  double time_followed_s = 0;
  std::string failure;
  int frames = 0;
  int frames_tracking = 0;
  int frames_in_view = 0;
  double bsfs_s = 0;
  double mean_distance_m = 0;
  double path_length_m = 0;
  int detections = 0;  // entries into tracking mode
  std::vector<std::optional<cv::Rect2d>> boxes;
  std::vector<cv::Rect2d> truth;
};

TrialOutcome RunTrial(const PersonSimOptions& o, int t, const fs::path& csv_path) {
  const TrialSpec spec = SpecOf(t);
  sim::PersonFollowOptions f;
  f.person = spec.person;
  f.speed_mps = spec.speed_mps;
  f.duration_s = o.duration_s;
  f.other_walkers = o.other_walkers;
  f.walkers_yield = o.walkers_yield;
  const std::uint32_t seed = o.seed + static_cast<std::uint32_t>(t);
  sim::PersonFollowScenario scene = sim::MakePersonFollowScenario(f, seed);
  sim::SessionOptions so;
  so.seed = seed;
  so.stereo = true;
  so.width_px = o.width_px;
  so.height_px = o.height_px;  // so.robot: the P3-AT's limits (0.75 m/s, 30 deg/s)
  const std::shared_ptr<const sim::Person> person = scene.person;
  sim::SimSession session(std::move(scene.scenario), so);
  const bool perfect = o.follower == PersonSimOptions::Follower::kPerfect;
  std::optional<person::BsfsTracker> bsfs;  // not built (nor its face cascade loaded) for the perfect follower
  if (!perfect) bsfs.emplace(person::WithCameraHorizon(o.bsfs, session.cameras()[0]));
  CsvTable log({"t_s", "mode", "features", "disparity_px", "true_disparity_px", "centre_error_px", "v_mps",
                "omega_radps", "distance_m", "in_view", "disparity_offset_px", "true_disparity_offset_px"});
  TrialOutcome out;
  const int frames = static_cast<int>(std::lround(o.duration_s / session.dt_s()));
  sim::FollowJudge judge(o.criterion);
  person::Mode last_mode = person::Mode::kDetection;
  for (int k = 0; k <= frames; ++k) {
    const sim::SimFrame& frame = session.frame();
    const sim::PersonTruth truth =
        sim::PersonTruthAt(*person, frame.t_s, session.camera(0), session.WorldFromCamera(0), session.camera(1),
                           session.WorldFromCamera(1), so.stereo_baseline_m);
    person::BsfsFrame r;
    if (perfect) {
      const Eigen::Vector2d c =
          sim::PerfectFollowCommand(*person, frame.t_s, session.dt_s(), frame.truth, o.perfect_distance_m, so.robot);
      r.command = {c.x(), c.y()};
    } else {
      const auto t0 = Clock::now();
      r = k == 0 && o.init_from_truth ? bsfs->Initialize(frame.images[0], frame.images[1], truth.left.box)
                                      : bsfs->Process(frame.images[0], frame.images[1]);
      out.bsfs_s += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    ++out.frames;
    const bool in_view = truth.left.torso_in_image;
    out.frames_in_view += in_view;
    out.frames_tracking += r.track.found;
    if (r.track.found && last_mode != person::Mode::kTracking) ++out.detections;
    last_mode = r.track.mode;
    out.boxes.push_back(r.track.found ? std::optional<cv::Rect2d>(r.track.box) : std::nullopt);
    out.truth.push_back(truth.left.box);
    judge.Add(truth, session.dt_s());
    if (k % o.log_every == 0) {
      const bool both = r.track.found && truth.left.box.area() > 0;
      log.AddRow({FormatNumber(frame.t_s), perfect ? "none" : std::string(person::ToString(r.track.mode)),
                  std::to_string(r.track.features_kept), FormatNumber(r.track.disparity_px),
                  FormatNumber(truth.rig_disparity_px), both ? FormatNumber(CentreError(truth.left.box, r.track.box)) : "",
                  FormatNumber(r.command.v_mps), FormatNumber(r.command.omega_radps),
                  FormatNumber(truth.left.distance_m), in_view ? "1" : "0",
                  FormatNumber(r.track.disparity_offset_px),
                  FormatNumber(truth.rig_disparity_px - truth.disparity_px)});
    }
    if (judge.failed()) break;
    if (k < frames) session.Step(r.command.v_mps, r.command.omega_radps);
  }
  out.failure = judge.failure();
  out.succeeded = !judge.failed();
  out.time_followed_s = judge.time_followed_s();
  out.mean_distance_m = judge.mean_distance_m();
  out.path_length_m = session.path_length_m();
  log.Write(csv_path);
  return out;
}

}  // namespace

PersonEvalResult RunPersonSimEval(const PersonSimOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval person: " + error);
  EnsureOutputDir(out_dir);
  const auto wall0 = Clock::now();
  std::vector<std::size_t> owned;  // this shard's trials
  for (std::size_t i = 0; i < static_cast<std::size_t>(o.trials); ++i) {
    if (o.shard.OwnsRoundRobin(i)) owned.push_back(i);
  }
  std::vector<TrialOutcome> outcomes(owned.size());
  Progress progress("eval person --sim trials", outcomes.size(), o.progress);
  const std::vector<std::string> errors = RunTasks(
      outcomes.size(), o.jobs,
      [&](std::size_t k) {
        const std::size_t i = owned[k];
        outcomes[k] = RunTrial(o, static_cast<int>(i), out_dir / fmt::format("trial_{:02d}.csv", i));
      },
      &progress);
  for (std::size_t k = 0; k < errors.size(); ++k) {
    if (!errors[k].empty()) throw InputError(fmt::format("eval person: trial {}: {}", owned[k], errors[k]));
  }

  PersonEvalResult result;
  result.table = CsvTable(kTrialsHeader);
  int succeeded = 0;
  double bsfs_s = 0;
  std::size_t frames = 0;
  nlohmann::json per_trial = nlohmann::json::array();
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    const std::size_t i = owned[k];
    const TrialOutcome& t = outcomes[k];
    const TrialSpec spec = SpecOf(static_cast<int>(i));
    const TrackingScores s = ScoreTracking(t.truth, t.boxes);
    succeeded += t.succeeded;
    bsfs_s += t.bsfs_s;
    frames += static_cast<std::size_t>(t.frames);
    const std::string shirt(sim::ToString(sim::PersonFollowShirt(spec.person)));
    per_trial.push_back({{"trial", i},
                         {"person", spec.person},
                         {"shirt", shirt},
                         {"speed_mps", spec.speed_mps},
                         {"succeeded", t.succeeded},
                         {"time_followed_s", t.time_followed_s},
                         {"failure", t.failure}});
    result.table.AddRow({std::to_string(i), std::to_string(spec.person), shirt, FormatNumber(spec.speed_mps),
                         t.succeeded ? "1" : "0", FormatNumber(t.time_followed_s), t.failure, std::to_string(t.frames),
                         FormatNumber(static_cast<double>(t.frames_tracking) / std::max(1, t.frames)),
                         FormatNumber(static_cast<double>(t.frames_in_view) / std::max(1, t.frames)),
                         std::to_string(t.detections), FormatNumber(s.precision_20px), FormatNumber(t.mean_distance_m),
                         FormatNumber(t.path_length_m)});
  }
  result.summary.metrics["trials"] = owned.size();
  result.summary.metrics["trials_succeeded"] = succeeded;
  result.summary.metrics["per_trial"] = per_trial;
  const bool perfect = o.follower == PersonSimOptions::Follower::kPerfect;
  if (!perfect) {
    result.summary.timing[fmt::format("fps_bsfs_{}x{}", o.width_px, o.height_px)] =
        bsfs_s > 0 ? static_cast<double>(frames) / bsfs_s : 0.0;
  }
  result.summary.timing["frames"] = frames;
  result.summary.timing["wall_s"] = std::chrono::duration<double>(Clock::now() - wall0).count();
  result.summary.config = {{"mode", "sim"},
                           {"scenario", o.scenario},
                           {"trials", o.trials},
                           {"seed", o.seed},
                           {"duration_s", o.duration_s},
                           {"other_walkers", o.other_walkers},
                           {"walkers_yield", o.walkers_yield},
                           {"follow_distance_m", o.criterion.follow_distance_m},
                           {"lost_timeout_s", o.criterion.lost_timeout_s},
                           {"init_from_truth", o.init_from_truth},
                           {"jobs", o.jobs},
                           {"k1", o.bsfs.control.k1},
                           {"k2", o.bsfs.control.k2},
                           {"drive_unit_mps", o.bsfs.control.drive_unit_mps},
                           {"stop_disparity_px", o.bsfs.control.stop_disparity_px},
                           {"robot", "P3-AT limits 0.75 m/s, 30 deg/s"},
                           {"follower", perfect ? "perfect" : "bsfs"}};
  if (perfect) result.summary.config["perfect_distance_m"] = o.perfect_distance_m;
  if (!o.shard.All()) result.summary.config["shard"] = o.shard.ToString();
  result.table.Write(out_dir / "trials.csv");
  WriteSummary(out_dir, result.summary);
  return result;
}

void MergePersonSimShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  const auto rows = ReadShardRowsByTrial(shard_dirs, "trials.csv", kTrialsHeader);
  const auto per_trial = ReadShardPerTrial(shard_dirs);
  EnsureOutputDir(out_dir);
  Summary merged;
  CsvTable table(kTrialsHeader);
  int succeeded = 0;
  for (const auto& [t, trial_rows] : rows) {
    if (trial_rows.size() != 1 || !per_trial.count(t)) {
      throw InputError(fmt::format("eval merge: trial {}: not one row in trials.csv and one per_trial entry", t));
    }
    table.AddRow(trial_rows[0]);
    merged.metrics["per_trial"].push_back(per_trial.at(t));
    succeeded += trial_rows[0][4] == "1";
  }
  double frames = 0, bsfs_s = 0, wall_s = 0;
  std::string fps_key;
  for (const fs::path& dir : shard_dirs) {
    const Summary s = ReadSummary(dir / "summary.json");
    for (const auto& [key, v] : s.timing.items()) {
      if (key.rfind("fps_bsfs_", 0) == 0) fps_key = key;
    }
    const double f = s.timing.value("frames", 0.0), fps = fps_key.empty() ? 0.0 : s.timing.value(fps_key, 0.0);
    frames += f;
    if (fps > 0) bsfs_s += f / fps;
    wall_s += s.timing.value("wall_s", 0.0);
    if (merged.config.empty()) merged.config = s.config;
  }
  // Copied after every check, so that a bad shard leaves nothing half-merged behind.
  for (const auto& [t, trial_rows] : rows) {
    const std::string name = fmt::format("trial_{:02d}.csv", t);
    for (const fs::path& dir : shard_dirs) {
      if (fs::exists(dir / name)) fs::copy_file(dir / name, out_dir / name, fs::copy_options::overwrite_existing);
    }
  }
  merged.metrics["trials"] = rows.size();
  merged.metrics["trials_succeeded"] = succeeded;
  if (!fps_key.empty()) merged.timing[fps_key] = bsfs_s > 0 ? frames / bsfs_s : 0.0;
  merged.timing["frames"] = static_cast<std::size_t>(frames);
  merged.timing["wall_s_sum_over_shards"] = wall_s;
  merged.config.erase("shard");
  merged.config.erase("command");
  merged.config["merged_shards"] = shard_dirs.size();
  table.Write(out_dir / "trials.csv");
  WriteSummary(out_dir, merged);
}

}  // namespace otsv::eval
