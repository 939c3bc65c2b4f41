#include "otsv/eval/doors_corridor.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/doors/default_weights.h"
#include "otsv/doors/weights.h"
#include "otsv/eval/parallel.h"
#include "otsv/sim/door.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"

namespace otsv::eval {
namespace fs = std::filesystem;

bool DoorCorridorOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (scenario != "corridor_doors") return fail("--sim: only corridor_doors has the doors' truth");
  if (trials < 1) return fail("--trials must be >= 1");
  if (!(max_distance_m >= 0) || !std::isfinite(max_distance_m)) return fail("--max-distance must be >= 0");
  if (!std::isfinite(start_along_m)) return fail("--start-offset-along must be finite");
  if (!(match_iou > 0 && match_iou <= 1)) return fail("the match IoU must be in (0, 1]");
  if (jobs < 1) return fail("--jobs must be >= 1");
  try {
    doors::DetectorOptionsFor(method, detector);
  } catch (const std::invalid_argument& e) {
    return fail(std::string("--method: ") + e.what());
  }
  return tracker.Check(error);
}

namespace {

using Clock = std::chrono::steady_clock;

struct TrackRecord {
  int camera = 0, id = 0;
  int frames = 0;                 // frames it was tracked in
  std::map<int, int> matches;     // true door -> frames matched
};

const std::vector<std::string> kTrialsHeader = {"trial",        "seed",        "frames",         "distance_m",
                                                "doors_passed", "doors_found", "detection_rate", "tracks",
                                                "false_tracks", "fp_per_m"};
const std::vector<std::string> kTracksHeader = {"trial",          "camera",    "track",
                                                "frames_tracked", "true_door", "frames_matched"};

// The corridor's metrics from the trials' per_trial entries, summed in trial order (one
// run and a merge of its shards sum the same numbers in the same order).
nlohmann::json CorridorMetrics(const nlohmann::json& per_trial) {
  int passed = 0, found = 0, false_tracks = 0;
  double distance = 0;
  for (const nlohmann::json& t : per_trial) {
    passed += t.at("doors_passed").get<int>();
    found += t.at("doors_found").get<int>();
    false_tracks += t.at("false_tracks").get<int>();
    distance += t.at("distance_m").get<double>();
  }
  return {{"trials", per_trial.size()},
          {"doors_passed", passed},
          {"doors_found", found},
          {"detection_rate_corridor", passed > 0 ? static_cast<double>(found) / passed : 0.0},
          {"false_tracks", false_tracks},
          {"distance_m", distance},
          {"fp_per_m", distance > 0 ? false_tracks / distance : 0.0},
          {"per_trial", per_trial}};
}

struct TrialOutcome {
  int frames = 0;
  double distance_m = 0;
  int doors_passed = 0, doors_found = 0, false_tracks = 0, tracks = 0;
  double seconds = 0;     // scene + detection + tracking, all cameras
  int camera_frames = 0;  // frames x cameras
  std::vector<TrackRecord> records;
};

TrialOutcome RunTrial(const DoorCorridorOptions& o, const doors::DoorWeights& weights, int t) {
  const std::uint32_t seed = o.seed + static_cast<std::uint32_t>(t);
  sim::Scenario scenario = sim::MakeScenario(o.scenario, seed);
  const std::vector<sim::BuiltDoor> truth = sim::CorridorDoors(seed);
  sim::TeleopDriver driver(scenario.teleop);
  sim::SessionOptions so;
  so.seed = seed;
  const Pose2 start = scenario.start;
  so.start = Pose2{start.x_m + o.start_along_m * std::cos(start.theta_rad),
                   start.y_m + o.start_along_m * std::sin(start.theta_rad), start.theta_rad};
  sim::SimSession session(std::move(scenario), so);
  const std::size_t cameras = session.cameras().size();
  std::vector<doors::FloorCalibration> calibrations;
  std::vector<sim::PinholeCamera> pinholes;
  for (const io::CameraInfo& c : session.cameras()) {
    calibrations.push_back({sim::ImageFromRobotFloor(c), c.mount.z_m});
    pinholes.push_back(sim::PinholeFromCameraInfo(c));
  }
  std::vector<doors::DoorTracker> trackers(cameras, doors::DoorTracker(o.tracker));
  const doors::DetectorOptions base = doors::DetectorOptionsFor(o.method, o.detector);
  // (camera, door) pairs fully in view in some frame, and those a track matched.
  std::set<std::pair<std::size_t, std::size_t>> passed, found;
  std::map<std::pair<std::size_t, int>, TrackRecord> records;
  TrialOutcome out;
  for (int k = 0;; ++k) {
    const sim::SimFrame& frame = session.frame();
    for (std::size_t c = 0; c < cameras; ++c) {
      std::vector<std::optional<sim::DoorImageLabel>> labels;
      for (const sim::BuiltDoor& door : truth) {
        labels.push_back(sim::LabelDoor(door, session.WorldFromCamera(c), pinholes[c]));
        if (labels.back() && labels.back()->fully_visible) passed.insert({c, labels.size() - 1});
      }
      const auto t0 = Clock::now();
      const doors::DoorScene scene = doors::BuildDoorScene(frame.images[c], calibrations[c], o.scene);
      doors::DetectorOptions d = base;
      d.seed = base.seed * 1000003u + static_cast<std::uint32_t>(2 * k + static_cast<int>(c));
      const std::vector<doors::DoorHypothesis> detections = doors::DetectDoors(scene, weights, d);
      const std::vector<doors::TrackedDoor>& tracked = trackers[c].Update(scene, detections);
      out.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      ++out.camera_frames;
      for (const doors::TrackedDoor& td : tracked) {
        if (!td.tracked) continue;
        TrackRecord& r = records[{c, td.id}];
        r.camera = static_cast<int>(c);
        r.id = td.id;
        ++r.frames;
        const doors::DoorHypothesis& h = td.door;
        double best = 0;
        int best_door = -1;
        for (std::size_t j = 0; j < labels.size(); ++j) {
          if (!labels[j]) continue;
          const double iou = doors::BoxIou(std::max(0.0, h.BoxX0()), std::max(0.0, h.BoxY0()),
                                           std::min<double>(scene.width, h.BoxX1()),
                                           std::min<double>(scene.height, h.BoxY1()), labels[j]->box_x0,
                                           labels[j]->box_y0, labels[j]->box_x1, labels[j]->box_y1);
          if (iou > best) {
            best = iou;
            best_door = static_cast<int>(j);
          }
        }
        if (best >= o.match_iou) {
          ++r.matches[best_door];
          found.insert({c, static_cast<std::size_t>(best_door)});
        }
      }
    }
    ++out.frames;
    const Eigen::Vector2d cmd = driver.Command(frame.truth, so.robot);
    if (driver.done() || (o.max_distance_m > 0 && session.path_length_m() >= o.max_distance_m)) break;
    session.Step(cmd.x(), cmd.y());
  }
  out.distance_m = session.path_length_m();
  // A door counts once per camera that passed it; found only when a camera that passed it
  // matched it (a door glimpsed, never fully in view, that a track matched still counts as
  // a true track, not as found).
  for (const auto& p : passed) out.doors_found += found.count(p);
  out.doors_passed = static_cast<int>(passed.size());
  for (auto& [key, r] : records) {
    out.false_tracks += r.matches.empty();
    out.records.push_back(r);
  }
  out.tracks = static_cast<int>(out.records.size());
  return out;
}

std::string F(double v) { return FormatNumber(v, 6); }

}  // namespace

DoorCorridorResult RunDoorCorridorEval(const DoorCorridorOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval doors --sim: " + error);
  EnsureOutputDir(out_dir);
  const doors::DoorWeights weights =
      o.weights.empty() ? doors::DefaultDoorWeights(true) : doors::ReadDoorWeights(o.weights);
  if (!weights.calibrated) {
    throw InputError(o.weights, "eval doors --sim: the corridor's cameras are calibrated; these weights are not");
  }
  doors::RequireVerifier(o.detector, weights, o.weights.empty() ? fs::path("the built-in weights") : o.weights);
  const auto wall0 = Clock::now();
  std::vector<std::size_t> owned;  // this shard's trials
  for (std::size_t i = 0; i < static_cast<std::size_t>(o.trials); ++i) {
    if (o.shard.OwnsRoundRobin(i)) owned.push_back(i);
  }
  std::vector<TrialOutcome> outcomes(owned.size());
  Progress progress("eval doors --sim " + o.scenario + " trials", outcomes.size(), o.progress);
  const std::vector<std::string> errors = RunTasks(
      outcomes.size(), o.jobs,
      [&](std::size_t k) { outcomes[k] = RunTrial(o, weights, static_cast<int>(owned[k])); }, &progress);
  for (std::size_t k = 0; k < errors.size(); ++k) {
    if (!errors[k].empty()) throw InputError(fmt::format("eval doors --sim: trial {}: {}", owned[k], errors[k]));
  }

  DoorCorridorResult result;
  result.trials = CsvTable(kTrialsHeader);
  CsvTable tracks(kTracksHeader);
  int frames = 0, camera_frames = 0;
  double seconds = 0;
  nlohmann::json per_trial = nlohmann::json::array();
  for (std::size_t k = 0; k < outcomes.size(); ++k) {
    const std::size_t i = owned[k];
    const TrialOutcome& t = outcomes[k];
    const double rate = t.doors_passed > 0 ? static_cast<double>(t.doors_found) / t.doors_passed : 0.0;
    const double fp_m = t.distance_m > 0 ? t.false_tracks / t.distance_m : 0.0;
    result.trials.AddRow({std::to_string(i), std::to_string(o.seed + i), std::to_string(t.frames), F(t.distance_m),
                          std::to_string(t.doors_passed), std::to_string(t.doors_found), F(rate),
                          std::to_string(t.tracks), std::to_string(t.false_tracks), F(fp_m)});
    for (const TrackRecord& r : t.records) {
      int best_door = -1, best_frames = 0;
      for (const auto& [door, n] : r.matches) {
        if (n > best_frames) {
          best_door = door;
          best_frames = n;
        }
      }
      tracks.AddRow({std::to_string(i), std::to_string(r.camera), std::to_string(r.id), std::to_string(r.frames),
                     best_door >= 0 ? std::to_string(best_door) : "", std::to_string(best_frames)});
    }
    per_trial.push_back({{"trial", i},
                         {"doors_passed", t.doors_passed},
                         {"doors_found", t.doors_found},
                         {"false_tracks", t.false_tracks},
                         {"distance_m", t.distance_m}});
    frames += t.frames;
    camera_frames += t.camera_frames;
    seconds += t.seconds;
  }
  result.trials.Write(out_dir / "trials.csv");
  tracks.Write(out_dir / "tracks.csv");
  Summary& s = result.summary;
  s.metrics = CorridorMetrics(per_trial);
  s.timing = {{"frames", frames},
              {"camera_frames", camera_frames},
              {"fps_detect_track_320x240", seconds > 0 ? camera_frames / seconds : 0.0},
              {"wall_s", std::chrono::duration<double>(Clock::now() - wall0).count()}};
  s.config = {{"eval", "doors_corridor"},
              {"scenario", o.scenario},
              {"trials", o.trials},
              {"seed", o.seed},
              {"start_along_m", o.start_along_m},
              {"max_distance_m", o.max_distance_m},
              {"method", o.method},
              {"confidence", doors::ToString(o.detector.confidence)},
              {"min_vote", o.detector.min_vote},
              {"colour_edges", o.scene.colour_edges},
              {"weights", o.weights.empty() ? "shipped (calibrated)" : o.weights.string()},
              {"confirm_frames", o.tracker.confirm_frames},
              {"max_missed_frames", o.tracker.max_missed_frames},
              {"match_iou", o.match_iou},
              {"jobs", o.jobs}};
  if (!o.shard.All()) s.config["shard"] = o.shard.ToString();
  WriteSummary(out_dir, s);
  return result;
}

void MergeDoorCorridorShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  const auto trial_rows = ReadShardRowsByTrial(shard_dirs, "trials.csv", kTrialsHeader);
  const auto track_rows = ReadShardRowsByTrial(shard_dirs, "tracks.csv", kTracksHeader);
  const auto per_trial = ReadShardPerTrial(shard_dirs);
  Summary merged;
  CsvTable trials(kTrialsHeader), tracks(kTracksHeader);
  nlohmann::json entries = nlohmann::json::array();
  for (const auto& [t, rows] : trial_rows) {
    if (rows.size() != 1 || !per_trial.count(t)) {
      throw InputError(fmt::format("eval merge: trial {}: not one row in trials.csv and one per_trial entry", t));
    }
    trials.AddRow(rows[0]);
    entries.push_back(per_trial.at(t));
    if (track_rows.count(t)) {
      for (const auto& r : track_rows.at(t)) tracks.AddRow(r);
    }
  }
  try {
    merged.metrics = CorridorMetrics(entries);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("eval merge: metrics.per_trial: a trial without its counts: ") + e.what());
  }
  double camera_frames = 0, seconds = 0, frames = 0, wall_s = 0;
  for (const fs::path& dir : shard_dirs) {
    const Summary s = ReadSummary(dir / "summary.json");
    const double cf = s.timing.value("camera_frames", 0.0), fps = s.timing.value("fps_detect_track_320x240", 0.0);
    camera_frames += cf;
    if (fps > 0) seconds += cf / fps;
    frames += s.timing.value("frames", 0.0);
    wall_s += s.timing.value("wall_s", 0.0);
    if (merged.config.empty()) merged.config = s.config;
  }
  merged.timing = {{"frames", static_cast<int>(frames)},
                   {"camera_frames", static_cast<int>(camera_frames)},
                   {"fps_detect_track_320x240", seconds > 0 ? camera_frames / seconds : 0.0},
                   {"wall_s_sum_over_shards", wall_s}};
  merged.config.erase("shard");
  merged.config.erase("command");
  merged.config["merged_shards"] = shard_dirs.size();
  EnsureOutputDir(out_dir);
  trials.Write(out_dir / "trials.csv");
  tracks.Write(out_dir / "tracks.csv");
  WriteSummary(out_dir, merged);
}

std::string DoorCorridorResult::BriefReport() const {
  const auto& m = summary.metrics;
  return fmt::format("corridor: {} of {} doors found ({:.3f}), {} false tracks over {:.1f} m ({:.4f} per m); {:.1f} "
                     "camera frames/s",
                     m.at("doors_found").get<int>(), m.at("doors_passed").get<int>(),
                     m.at("detection_rate_corridor").get<double>(), m.at("false_tracks").get<int>(),
                     m.at("distance_m").get<double>(), m.at("fp_per_m").get<double>(),
                     summary.timing.at("fps_detect_track_320x240").get<double>());
}

}  // namespace otsv::eval
