#include "otsv/eval/pathfollow.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <Eigen/Core>
#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/base/number.h"
#include "otsv/base/progress.h"
#include "otsv/eval/csv_reader.h"
#include "otsv/eval/parallel.h"
#include "otsv/io/logged_run.h"
#include "otsv/io/teach_db.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"
#include "otsv/sim/teach_run.h"

namespace otsv::eval {
namespace fs = std::filesystem;
namespace {

// Table 3.1 and Sec. 3.4.4: accuracy / repeatability / maximum error in metres.
struct Reference {
  double accuracy_m, repeatability_m, max_error_m;
};
std::optional<Reference> DissertationReference(const std::string& scenario, const std::string& group) {
  static const std::map<std::pair<std::string, std::string>, Reference> table = {
      {{"lab", "combination"}, {0.14, 0.08, 0.23}},     {{"lab", "vision_only"}, {0.30, 0.18, 0.45}},
      {{"parking", "combination"}, {0.60, 0.55, 1.20}}, {{"parking", "vision_only"}, {0.77, 0.74, 1.20}},
      {{"rough", "combination"}, {1.47, 0.66, 1.76}},   {{"rough", "vision_only"}, {3.87, 1.85, 5.68}}};
  const auto it = table.find({scenario, group});
  if (it == table.end()) return std::nullopt;
  return it->second;
}

using Path = std::vector<Eigen::Vector2d>;

// A run's positions in local metres: ground truth where every frame has it, else its GNSS
// fixes in `local` (the frame at the teach run's first fix). *gnss says which.
Path RunPositions(const io::LoggedRun& run, const std::optional<GeographicLib::LocalCartesian>& local, bool* gnss) {
  Path path;
  const bool all_gt = std::all_of(run.frames.begin(), run.frames.end(), [](const io::FrameRecord& f) { return f.gt.has_value(); });
  *gnss = !all_gt;
  if (all_gt) {
    for (const io::FrameRecord& f : run.frames) path.emplace_back(f.gt->x_m, f.gt->y_m);
    return path;
  }
  for (const io::FrameRecord& f : run.frames) {
    if (!f.gnss) continue;
    if (!local) {
      throw InputError(run.dir / io::kFramesCsvName,
                       "positions from GNSS, but the teach run has no GNSS fix to place them against");
    }
    double x, y, z;
    local->Forward(f.gnss->lat_deg, f.gnss->lon_deg, f.gnss->alt_m, x, y, z);
    path.emplace_back(x, y);
  }
  if (path.empty()) {
    throw InputError(run.dir / io::kFramesCsvName, "no ground-truth pose on every frame and no GNSS fix: "
                                                   "nothing to measure the path against");
  }
  return path;
}

// The local metric frame of a runs folder: east-north-up at the teach run's first GNSS fix.
std::optional<GeographicLib::LocalCartesian> LocalFrameOf(const io::LoggedRun& teach) {
  for (const io::FrameRecord& f : teach.frames) {
    if (f.gnss) return GeographicLib::LocalCartesian(f.gnss->lat_deg, f.gnss->lon_deg, f.gnss->alt_m);
  }
  return std::nullopt;
}

double DistanceToPolyline(const Eigen::Vector2d& p, const Path& line) {
  double best = line.empty() ? 0.0 : (p - line.front()).norm();
  for (std::size_t k = 1; k < line.size(); ++k) {
    const Eigen::Vector2d a = line[k - 1], ab = line[k] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

// What a replay's decisions.csv says per frame: its state and where along the teach run
// the replay believed it was (ReplayDecision::teach_frame). Empty when the run has none
// (a run recorded elsewhere); teach_frame empty when the file predates that column.
struct RunDecisions {
  std::vector<std::string> state;
  std::vector<double> teach_frame;
};

RunDecisions ReadRunDecisions(const fs::path& run_dir) {
  RunDecisions out;
  const fs::path path = run_dir / "decisions.csv";
  if (!fs::exists(path)) return out;
  const CsvData csv = ReadCsvFile(path);
  auto column = [&](const char* name) -> int {
    const auto it = std::find(csv.header.begin(), csv.header.end(), name);
    return it == csv.header.end() ? -1 : static_cast<int>(it - csv.header.begin());
  };
  const int state = column("state"), teach_frame = column("teach_frame");
  if (state < 0) throw InputError(path, "no 'state' column");
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    if (row.size() != csv.header.size()) {
      throw InputError(path, r + 2, fmt::format("{} cells, the header has {}", row.size(), csv.header.size()));
    }
    out.state.push_back(row[static_cast<std::size_t>(state)]);
    if (teach_frame >= 0) {
      const std::string& cell = row[static_cast<std::size_t>(teach_frame)];
      const std::optional<double> v = ParseFiniteNumber(cell);
      if (!v) throw InputError(path, r + 2, "teach_frame: '" + cell + "' is not a number");
      out.teach_frame.push_back(*v);
    }
  }
  return out;
}

// Arc length along a polyline at each of its points.
std::vector<double> ArcLengths(const Path& line) {
  std::vector<double> s(line.size(), 0.0);
  for (std::size_t k = 1; k < line.size(); ++k) s[k] = s[k - 1] + (line[k] - line[k - 1]).norm();
  return s;
}

// Where a point lies along a polyline: the arc length of its nearest point, with the first
// and last pieces extended, so that a point behind the start has a negative arc length and
// one past the end more than the length.
double AlongPolyline(const Eigen::Vector2d& p, const Path& line, const std::vector<double>& arc) {
  double best_d = std::numeric_limits<double>::infinity(), best_s = 0.0;
  for (std::size_t k = 1; k < line.size(); ++k) {
    const Eigen::Vector2d a = line[k - 1], ab = line[k] - a;
    const double len2 = ab.squaredNorm();
    if (len2 <= 0) continue;
    double t = (p - a).dot(ab) / len2;
    const double lo = k == 1 ? -std::numeric_limits<double>::infinity() : 0.0;
    const double hi = k + 1 == line.size() ? std::numeric_limits<double>::infinity() : 1.0;
    t = std::clamp(t, lo, hi);
    const double d = (a + t * ab - p).norm();
    if (d < best_d) best_d = d, best_s = arc[k - 1] + t * std::sqrt(len2);
  }
  return best_s;
}

std::string F(double v, int digits = 4) { return FormatNumber(v, digits); }

}  // namespace

bool PathfollowSimOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (trials < 1 || trials > 1000) return fail("--trials must be 1..1000");
  if (variants.empty()) return fail("no variant to replay");
  if (!(start_lateral_sigma_m >= 0 && start_along_sigma_m >= 0 && start_heading_sigma_deg >= 0)) {
    return fail("start error sigmas must be >= 0");
  }
  if (!(timeout_factor >= 1)) return fail("timeout factor must be >= 1");
  if (jobs < 1 || jobs > 256) return fail("--jobs must be 1..256");
  if (shard.count > trials * static_cast<int>(variants.size())) {
    return fail("--shard: more shards than trials x variants");
  }
  if (!sim::IsScenarioName(scenario)) {
    return fail("unknown scenario '" + scenario + "' (otsv sim list, or a scenario file NAME.json)");
  }
  sim::SimCameraSpec spec;
  spec.model = camera;
  spec.width_px = width_px;
  spec.height_px = height_px;
  if (!spec.Check(error)) return false;
  spec.model = replay_camera.empty() ? camera : replay_camera;
  if (!spec.Check(error)) return false;
  if (!std::isfinite(start_offset_lateral_m) || !std::isfinite(start_offset_along_m) ||
      !std::isfinite(start_offset_heading_deg)) {
    return fail("start offsets must be finite");
  }
  return teach.Check(error) && replay.Check(error);
}

io::TeachDatabase TeachFromLoggedRun(const fs::path& run_dir, const pathfollow::TeachOptions& options,
                                     std::size_t camera_index) {
  const io::LoggedRun run = io::ReadLoggedRun(run_dir);
  if (camera_index >= run.info.cameras.size()) {
    throw InputError(run_dir / io::kRunJsonName, fmt::format("no camera {} in the run", camera_index));
  }
  const io::CameraInfo& cam = run.info.cameras[camera_index];
  if (run.frames.size() < 2) throw InputError(run_dir / io::kFramesCsvName, "a teach run needs at least 2 frames");
  const pathfollow::TeachOptions teach = pathfollow::TeachOptionsForCamera(options, cam);
  pathfollow::TeachBuilder builder(teach, cam.width_px, cam.height_px, run.info.rate_hz, cam.cx_px, cam.cy_px);
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    const cv::Mat gray = io::LoadFrameImage(run, k, camera_index);
    try {
      builder.AddFrame(gray, static_cast<double>(run.frames[k].t_ns) * 1e-9, run.frames[k].odom);
    } catch (const InputError& e) {
      throw InputError(run_dir / io::kFramesCsvName, k + 2, e.what());  // line k + 2: the header is line 1
    }
  }
  return builder.Finish(cam.name, run_dir.string());
}

namespace {

constexpr const char* kRunsShardStateName = "runs_shard_state.json";

CsvTable Table31() {
  return CsvTable({"scenario", "variant", "trials", "trials_completed", "accuracy_m", "repeatability_m",
                   "max_error_m", "dissertation_accuracy_m", "dissertation_repeatability_m",
                   "dissertation_max_error_m"});
}
CsvTable TrialsTable() {
  return CsvTable({"variant", "run", "completed", "end_state", "frames", "distance_m", "final_x_m", "final_y_m",
                   "final_error_m", "max_path_error_m", "mean_path_error_m"});
}
// along_error_m (Fig. 3.17b): where the robot is along the taught path minus where the
// replay believed it was (decisions.csv's teach_frame); positive: ahead of its belief.
CsvTable ErrorVsDistanceTable() { return CsvTable({"variant", "run", "distance_m", "path_error_m", "along_error_m"}); }
CsvTable PathsTable() { return CsvTable({"variant", "run", "x_m", "y_m"}); }

// One replay run measured against the taught path: the unit of --jobs and --shard of --runs.
struct RunMeasure {
  std::string group;
  CsvTable trials = TrialsTable(), error_vs_distance = ErrorVsDistanceTable(), paths = PathsTable();
  Eigen::Vector2d final = Eigen::Vector2d::Zero();
  double final_error = 0;
  bool done = false;
  bool gnss = false;
};

struct TaughtPath {
  Path points;
  std::vector<double> arc;
  std::optional<GeographicLib::LocalCartesian> local;
};

RunMeasure MeasureRun(const fs::path& run_dir, const std::string& group, const TaughtPath& taught) {
  io::ReadLoggedRunOptions read_options;
  read_options.check_image_files = false;
  const io::LoggedRun run = io::ReadLoggedRun(run_dir, read_options);
  RunMeasure m;
  m.group = group;
  const Path path = RunPositions(run, taught.local, &m.gnss);
  const std::string name = run_dir.filename().string();
  const RunDecisions decided = ReadRunDecisions(run_dir);
  const std::string state = decided.state.empty() ? "" : decided.state.back();
  // One decision per frame, where the run has them.
  const bool have_belief = decided.teach_frame.size() == path.size();
  m.done = state.empty() || state == "finished";
  const Path& line = taught.points;
  double travelled = 0, next_sample = 0, max_path_error = 0, sum_path_error = 0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (k > 0) travelled += (path[k] - path[k - 1]).norm();
    const double e = DistanceToPolyline(path[k], line);
    max_path_error = std::max(max_path_error, e);
    sum_path_error += e;
    if (travelled >= next_sample) {
      std::string along;
      if (have_belief) {
        const double believed = std::clamp(decided.teach_frame[k], 0.0, static_cast<double>(line.size() - 1));
        const std::size_t i0 = static_cast<std::size_t>(std::floor(believed));
        const std::size_t i1 = std::min(i0 + 1, line.size() - 1);
        const double believed_s = taught.arc[i0] + (believed - i0) * (taught.arc[i1] - taught.arc[i0]);
        along = F(AlongPolyline(path[k], line, taught.arc) - believed_s);
      }
      m.error_vs_distance.AddRow({group, name, F(travelled), F(e), along});
      next_sample += 0.5;
    }
    if (k % 3 == 0) m.paths.AddRow({group, name, F(path[k].x(), 6), F(path[k].y(), 6)});
  }
  m.final = path.back();
  m.final_error = (path.back() - line.back()).norm();
  m.trials.AddRow({group, name, m.done ? "1" : "0", state.empty() ? "unknown" : state,
                   std::to_string(run.frames.size()), F(travelled), F(path.back().x(), 6), F(path.back().y(), 6),
                   F(m.final_error), F(max_path_error), F(sum_path_error / path.size())});
  return m;
}

// Table 3.1 and the metrics from every run's final position, by group (in name order).
void AddGroupMetrics(const std::vector<RunMeasure>& runs, const Eigen::Vector2d& goal, const std::string& scenario,
                     PathfollowResult* result) {
  std::map<std::string, std::vector<const RunMeasure*>> groups;
  for (const RunMeasure& r : runs) groups[r.group].push_back(&r);
  for (const auto& [group, members] : groups) {
    Eigen::Vector2d mu = Eigen::Vector2d::Zero();
    int completed = 0;
    double max_error = 0;
    for (const RunMeasure* r : members) {
      mu += r->final;
      completed += r->done;
      max_error = std::max(max_error, r->final_error);
    }
    mu /= static_cast<double>(members.size());
    double acc = 0, rep = 0;
    for (const RunMeasure* r : members) {
      acc += (r->final - goal).squaredNorm();
      rep += (r->final - mu).squaredNorm();
    }
    acc = std::sqrt(acc / members.size());
    rep = std::sqrt(rep / members.size());
    const auto ref = DissertationReference(scenario, group);
    result->table.AddRow({scenario, group, std::to_string(members.size()), std::to_string(completed), F(acc), F(rep),
                          F(max_error), ref ? F(ref->accuracy_m) : "", ref ? F(ref->repeatability_m) : "",
                          ref ? F(ref->max_error_m) : ""});
    nlohmann::json m = {{"accuracy_m", acc},
                        {"repeatability_m", rep},
                        {"max_error_m", max_error},
                        {"trials", members.size()},
                        {"trials_completed", completed}};
    if (ref) {
      m["dissertation"] = {{"accuracy_m", ref->accuracy_m},
                           {"repeatability_m", ref->repeatability_m},
                           {"max_error_m", ref->max_error_m}};
    }
    result->summary.metrics[group] = m;
  }
}

void WriteRunsTables(const PathfollowResult& result, const CsvTable& trials, const CsvTable& error_vs_distance,
                     const CsvTable& paths, const fs::path& out_dir) {
  EnsureOutputDir(out_dir);
  result.table.Write(out_dir / "table_3_1.csv");
  trials.Write(out_dir / "trials.csv");
  error_vs_distance.Write(out_dir / "error_vs_distance.csv");
  paths.Write(out_dir / "paths.csv");
}

}  // namespace

bool PathfollowRunsOptions::Check(std::string* error) const {
  if (jobs >= 1) return true;
  if (error != nullptr) *error = "--jobs must be >= 1";
  return false;
}

PathfollowResult EvaluatePathfollowRuns(const fs::path& runs_dir, const fs::path& out_dir, const std::string& scenario) {
  PathfollowRunsOptions o;
  o.scenario = scenario;
  return EvaluatePathfollowRuns(runs_dir, out_dir, o);
}

PathfollowResult EvaluatePathfollowRuns(const fs::path& runs_dir, const fs::path& out_dir,
                                        const PathfollowRunsOptions& o) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval pathfollow --runs: " + error);
  const fs::path teach_dir = runs_dir / "teach";
  if (!fs::exists(teach_dir / io::kRunJsonName)) {
    throw InputError(runs_dir, "no teach run: expected " + (teach_dir / io::kRunJsonName).string());
  }
  io::ReadLoggedRunOptions read_options;
  read_options.check_image_files = false;
  const io::LoggedRun teach = io::ReadLoggedRun(teach_dir, read_options);
  TaughtPath taught;
  taught.local = LocalFrameOf(teach);
  bool teach_gnss = false;
  taught.points = RunPositions(teach, taught.local, &teach_gnss);
  taught.arc = ArcLengths(taught.points);

  // Replay runs, grouped by the folder they sit in; groups by name, runs by path.
  std::map<std::string, std::vector<fs::path>> groups;
  for (const auto& entry : fs::recursive_directory_iterator(runs_dir)) {
    if (entry.path().filename() != io::kRunJsonName) continue;
    const fs::path run = entry.path().parent_path();
    if (fs::equivalent(run, teach_dir)) continue;
    const fs::path rel = fs::relative(run.parent_path(), runs_dir);
    groups[rel.empty() || rel == "." ? "replay" : rel.filename().string()].push_back(run);
  }
  if (groups.empty()) throw InputError(runs_dir, "no replay runs (folders with a run.json besides teach/)");
  std::vector<std::pair<std::string, fs::path>> items;
  for (auto& [group, runs] : groups) {
    std::sort(runs.begin(), runs.end());
    for (const fs::path& r : runs) items.emplace_back(group, r);
  }
  // --shard: a contiguous block of the runs, so that the shards' rows in shard order are one
  // run's rows.
  const std::size_t begin = o.shard.BlockBegin(items.size()), end = o.shard.BlockEnd(items.size());
  std::vector<RunMeasure> measured(end - begin);
  Progress progress("eval pathfollow --runs", measured.size(), o.progress);
  RunTasksOrThrow(measured.size(), o.jobs, [&](std::size_t j) {
    measured[j] = MeasureRun(items[begin + j].second, items[begin + j].first, taught);
  }, &progress);

  PathfollowResult result;
  result.table = Table31();
  CsvTable trials = TrialsTable(), error_vs_distance = ErrorVsDistanceTable(), paths = PathsTable();
  for (std::size_t k = 0; k < taught.points.size(); k += 3) {
    paths.AddRow({"teach", "teach", F(taught.points[k].x(), 6), F(taught.points[k].y(), 6)});
  }
  bool any_gnss = teach_gnss;
  for (const RunMeasure& m : measured) {
    trials.Append(m.trials);
    error_vs_distance.Append(m.error_vs_distance);
    paths.Append(m.paths);
    any_gnss = any_gnss || m.gnss;
  }
  AddGroupMetrics(measured, taught.points.back(), o.scenario, &result);
  double taught_length = 0;
  for (std::size_t k = 1; k < taught.points.size(); ++k) taught_length += (taught.points[k] - taught.points[k - 1]).norm();
  result.summary.metrics["taught_path_length_m"] = taught_length;
  result.summary.config["mode"] = "runs";
  result.summary.config["runs_dir"] = runs_dir.string();
  result.summary.config["scenario"] = o.scenario;
  result.summary.config["runs"] = items.size();
  result.summary.config["positions_from"] = any_gnss ? "gnss" : "ground truth";
  if (!o.shard.All()) {
    // What the merge needs to finish Table 3.1 exactly: each run's final position.
    nlohmann::json state = {{"teach_gnss", teach_gnss}, {"goal", {taught.points.back().x(), taught.points.back().y()}},
                            {"runs", nlohmann::json::array()}};
    for (const RunMeasure& m : measured) {
      state["runs"].push_back({{"group", m.group}, {"final", {m.final.x(), m.final.y()}},
                               {"final_error", m.final_error}, {"done", m.done}, {"gnss", m.gnss}});
    }
    EnsureOutputDir(out_dir);
    WriteFileAtomic(out_dir / kRunsShardStateName, state.dump(1) + "\n");
    result.summary.config["shard"] = o.shard.ToString();
    result.summary.config["positions_from"] = nullptr;  // known after the merge
  }
  WriteRunsTables(result, trials, error_vs_distance, paths, out_dir);
  WriteSummary(out_dir, result.summary);
  return result;
}

bool IsPathfollowRunsShard(const fs::path& dir) { return fs::exists(dir / kRunsShardStateName); }

PathfollowResult MergePathfollowRunsShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  if (shard_dirs.empty()) throw InputError("eval merge: no eval pathfollow --runs shards");
  const Summary first = ReadSummary(shard_dirs.front() / "summary.json");
  std::vector<RunMeasure> measured;
  CsvTable trials = TrialsTable(), error_vs_distance = ErrorVsDistanceTable(), paths = PathsTable();
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  bool any_gnss = false;
  auto append = [](const fs::path& file, CsvTable* table, bool skip_teach) {
    const CsvData csv = ReadCsvFile(file);
    if (csv.header != table->header()) throw InputError(file, "header: not the one eval pathfollow --runs writes");
    for (const auto& row : csv.rows) {
      if (!skip_teach || row.at(0) != "teach") table->AddRow(row);
    }
  };
  for (std::size_t i = 0; i < shard_dirs.size(); ++i) {
    const fs::path& dir = shard_dirs[i];
    const fs::path state_file = dir / kRunsShardStateName;
    const nlohmann::json state = ReadJsonFile(state_file, "shard state");
    try {
      goal = {state.at("goal").at(0).get<double>(), state.at("goal").at(1).get<double>()};
      any_gnss = any_gnss || state.at("teach_gnss").get<bool>();
      for (const nlohmann::json& r : state.at("runs")) {
        RunMeasure m;
        m.group = r.at("group").get<std::string>();
        m.final = {r.at("final").at(0).get<double>(), r.at("final").at(1).get<double>()};
        m.final_error = r.at("final_error").get<double>();
        m.done = r.at("done").get<bool>();
        m.gnss = r.at("gnss").get<bool>();
        any_gnss = any_gnss || m.gnss;
        measured.push_back(std::move(m));
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(state_file, std::string("not a shard state of eval pathfollow --runs: ") + e.what());
    }
    append(dir / "trials.csv", &trials, false);
    append(dir / "error_vs_distance.csv", &error_vs_distance, false);
    append(dir / "paths.csv", &paths, i > 0);  // the taught path once
  }
  if (measured.size() != first.config.value("runs", std::size_t{0})) {
    throw InputError(shard_dirs.front() / "summary.json",
                     fmt::format("config.runs is {}, but the shards hold {} runs", first.config.value("runs", 0),
                                 measured.size()));
  }
  PathfollowResult result;
  result.table = Table31();
  const std::string scenario = first.config.value("scenario", "");
  AddGroupMetrics(measured, goal, scenario, &result);
  result.summary.metrics["taught_path_length_m"] = first.metrics.value("taught_path_length_m", 0.0);
  result.summary.config = first.config;
  result.summary.config.erase("shard");
  result.summary.config.erase("command");
  result.summary.config["positions_from"] = any_gnss ? "gnss" : "ground truth";
  result.summary.config["merged_shards"] = shard_dirs.size();
  WriteRunsTables(result, trials, error_vs_distance, paths, out_dir);
  WriteSummary(out_dir, result.summary);
  return result;
}

namespace {

struct TrialTask {
  pathfollow::Variant variant;
  int trial;
};

struct TrialOutcome {
  bool completed = false;
  int frames = 0;
  int stops = 0;
  double replay_step_us = 0;  // mean time of Replayer::Step
  double render_s = 0;
};

Pose2 PerturbedStart(const sim::Scenario& s, const PathfollowSimOptions& o, int trial) {
  std::mt19937 rng(o.seed * 7919u + static_cast<std::uint32_t>(trial) * 104729u + 17u);
  std::normal_distribution<double> n(0.0, 1.0);
  const double along = o.start_offset_along_m + o.start_along_sigma_m * n(rng);
  const double lateral = o.start_offset_lateral_m + o.start_lateral_sigma_m * n(rng);
  const double heading = (o.start_offset_heading_deg + o.start_heading_sigma_deg * n(rng)) * std::numbers::pi / 180.0;
  const double c = std::cos(s.start.theta_rad), sn = std::sin(s.start.theta_rad);
  return {s.start.x_m + c * along - sn * lateral, s.start.y_m + sn * along + c * lateral, s.start.theta_rad + heading};
}

TrialOutcome RunTrial(const PathfollowSimOptions& o, const io::TeachDatabase& db, int teach_frames,
                      const TrialTask& task, const fs::path& dir) {
  sim::Scenario scenario = sim::MakeScenario(o.scenario, o.seed);
  sim::SessionOptions so;
  so.seed = o.seed + 1000u * static_cast<std::uint32_t>(task.trial + 1);
  so.camera = o.replay_camera.empty() ? o.camera : o.replay_camera;
  so.width_px = o.width_px;
  so.height_px = o.height_px;
  so.replay = true;
  so.start = PerturbedStart(scenario, o, task.trial);
  sim::SimSession session(std::move(scenario), so);
  io::LoggedRunWriterOptions wo;
  wo.overwrite = true;
  wo.image_extension = o.image_extension;
  io::LoggedRunWriter writer = io::LoggedRunWriter::Create(dir, session.RunInfo(), wo);
  pathfollow::ReplayOptions ro = o.replay;
  ro.variant = task.variant;
  ro.seed = so.seed;
  pathfollow::Replayer replayer(&db, ro);
  CsvTable decisions({"t_s", "segment", "state", "v_mps", "omega_radps", "features", "votes_left", "votes_right",
                      "delta", "heading_right_rad", "vision_heading_right_rad", "odometry_heading_right_rad",
                      "roll_rad", "teach_frame", "reason"});
  TrialOutcome out;
  const int limit = static_cast<int>(o.timeout_factor * teach_frames + 10.0 * session.scenario().rate_hz);
  double step_s = 0;
  bool was_stopped = false;
  cv::Mat gray;
  for (int k = 0; k < limit; ++k) {
    const sim::SimFrame& f = session.frame();
    writer.AppendFrame(session.Record(), f.images);
    ++out.frames;
    cv::cvtColor(f.images[0], gray, cv::COLOR_BGR2GRAY);
    const auto t0 = std::chrono::steady_clock::now();
    const pathfollow::ReplayDecision d = replayer.Step(gray, f.t_s, f.odometry);
    step_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool stopped = d.state == pathfollow::ReplayState::kStopped;
    out.stops += stopped && !was_stopped;
    was_stopped = stopped;
    decisions.AddRow({F(f.t_s, 6), std::to_string(d.segment), std::string(pathfollow::ToString(d.state)), F(d.v_mps),
                      F(d.omega_radps), std::to_string(d.features), std::to_string(d.votes_left),
                      std::to_string(d.votes_right), F(d.delta), F(d.heading_right_rad), F(d.vision_heading_right_rad),
                      F(d.odometry_heading_right_rad), F(d.roll_rad), F(d.teach_frame, 6), d.reason});
    if (d.state == pathfollow::ReplayState::kFinished) {
      out.completed = true;
      break;
    }
    session.Step(d.v_mps, d.omega_radps);
  }
  writer.Close();
  decisions.Write(dir / "decisions.csv");
  out.replay_step_us = out.frames > 0 ? 1e6 * step_s / out.frames : 0;
  out.render_s = session.render_seconds();
  return out;
}

void AddTeachMetrics(const io::TeachDatabase& db, int teach_frames, Summary* summary) {
  std::size_t taught_features = 0;
  for (const auto& s : db.segments) taught_features += s.features.size();
  summary->metrics["teach_segments"] = db.segments.size();
  summary->metrics["teach_frames"] = teach_frames;
  summary->metrics["taught_features_per_segment"] =
      static_cast<double>(taught_features) / static_cast<double>(db.segments.size());
}

// Hard links where the file system allows (a shard's frames can be hundreds of MB), else
// copies.
void LinkOrCopyTree(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::create_hard_links |
                         fs::copy_options::overwrite_existing, ec);
  if (!ec) return;
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
  if (ec) throw InputError(from, "cannot copy into " + to.string() + ": " + ec.message());
}

}  // namespace

PathfollowResult MergePathfollowShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  std::vector<Summary> shards;
  for (const fs::path& dir : shard_dirs) shards.push_back(ReadSummary(dir / "summary.json"));
  EnsureOutputDir(out_dir);
  // One run's layout: the teach run (the same in every shard) and every shard's replays.
  fs::remove_all(out_dir / "teach");
  fs::remove_all(out_dir / "replays");
  LinkOrCopyTree(shard_dirs.front() / "teach", out_dir / "teach");
  fs::copy_file(shard_dirs.front() / "teach.db", out_dir / "teach.db", fs::copy_options::overwrite_existing);
  for (const fs::path& dir : shard_dirs) {
    if (!fs::is_directory(dir / "replays")) throw InputError(dir, "no replays/ folder");
    LinkOrCopyTree(dir / "replays", out_dir / "replays");
  }
  const Summary& first = shards.front();
  const std::string scenario = first.config.value("scenario", "");
  PathfollowResult result = EvaluatePathfollowRuns(out_dir, out_dir, scenario);
  std::map<std::string, int> stops;
  double step_us = 0, render_s = 0, wall_s = 0;
  std::size_t replay_frames = 0;
  std::string fps_key;
  for (const Summary& s : shards) {
    for (const auto& [key, m] : s.metrics.items()) {
      if (m.is_object() && m.contains("stop_events")) stops[key] += m["stop_events"].get<int>();
    }
    for (const auto& [key, v] : s.timing.items()) {
      if (key.rfind("fps_render_", 0) == 0) fps_key = key;
    }
    const auto frames = s.timing.value("replay_frames", std::size_t{0});
    replay_frames += frames;
    step_us += s.timing.value("us_per_replay_step", 0.0) * static_cast<double>(frames);
    const double fps = fps_key.empty() ? 0.0 : s.timing.value(fps_key, 0.0);
    if (fps > 0) render_s += static_cast<double>(frames) / fps;
    wall_s += s.timing.value("wall_s", 0.0);
  }
  for (const auto& [variant, n] : stops) result.summary.metrics[variant]["stop_events"] = n;
  AddTeachMetrics(io::ReadTeachDatabase(out_dir / "teach.db"), first.metrics.value("teach_frames", 0),
                  &result.summary);
  result.summary.timing = {{"us_per_replay_step", replay_frames > 0 ? step_us / static_cast<double>(replay_frames) : 0.0},
                           {"replay_frames", replay_frames},
                           {"teach_build_s", first.timing.value("teach_build_s", 0.0)},
                           {"wall_s_sum_over_shards", wall_s}};
  if (!fps_key.empty()) result.summary.timing[fps_key] = render_s > 0 ? static_cast<double>(replay_frames) / render_s : 0.0;
  result.summary.config = first.config;
  result.summary.config.erase("shard");
  result.summary.config.erase("command");
  result.summary.config["merged_shards"] = shard_dirs.size();
  WriteSummary(out_dir, result.summary);
  return result;
}

PathfollowResult RunPathfollowSim(const PathfollowSimOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval pathfollow: " + error);
  EnsureOutputDir(out_dir);
  const auto wall0 = std::chrono::steady_clock::now();

  // Teach once, by the scenario's teleoperation script.
  const fs::path teach_dir = out_dir / "teach";
  sim::TeachRunOptions teach_run;
  teach_run.scenario = o.scenario;
  teach_run.seed = o.seed;
  teach_run.camera = o.camera;
  teach_run.width_px = o.width_px;
  teach_run.height_px = o.height_px;
  teach_run.overwrite = true;
  teach_run.image_extension = o.image_extension;
  const int teach_frames = sim::RenderTeachRun(teach_run, teach_dir).frames;
  const auto teach_t0 = std::chrono::steady_clock::now();
  const io::TeachDatabase built = TeachFromLoggedRun(teach_dir, o.teach);
  const double teach_build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - teach_t0).count();
  io::WriteTeachDatabase(out_dir / "teach.db", built);
  const io::TeachDatabase db = io::ReadTeachDatabase(out_dir / "teach.db");

  std::vector<TrialTask> tasks;
  std::size_t index = 0;
  for (const pathfollow::Variant v : o.variants) {
    for (int t = 0; t < o.trials; ++t) {
      if (o.shard.OwnsRoundRobin(index++)) tasks.push_back({v, t});
    }
  }
  std::vector<TrialOutcome> outcomes(tasks.size());
  Progress progress("eval pathfollow " + o.scenario + " trials", tasks.size(), o.progress);
  const std::vector<std::string> errors = RunTasks(
      tasks.size(), o.jobs,
      [&](std::size_t i) {
        const fs::path dir = out_dir / "replays" / std::string(pathfollow::ToString(tasks[i].variant)) /
                             fmt::format("trial_{:02d}", tasks[i].trial);
        outcomes[i] = RunTrial(o, db, teach_frames, tasks[i], dir);
      },
      &progress);
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (!errors[i].empty()) throw InputError(fmt::format("eval pathfollow: trial {} ({}): {}", tasks[i].trial,
                                                         pathfollow::ToString(tasks[i].variant), errors[i]));
  }

  PathfollowRunsOptions evaluate;
  evaluate.scenario = o.scenario;
  evaluate.jobs = o.jobs;
  PathfollowResult result = EvaluatePathfollowRuns(out_dir, out_dir, evaluate);
  double step_us = 0, render_s = 0;
  std::size_t frames = 0;
  std::map<std::string, int> stops;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    step_us += outcomes[i].replay_step_us * outcomes[i].frames;
    frames += static_cast<std::size_t>(outcomes[i].frames);
    render_s += outcomes[i].render_s;
    stops[std::string(pathfollow::ToString(tasks[i].variant))] += outcomes[i].stops;
  }
  for (const auto& [variant, n] : stops) result.summary.metrics[variant]["stop_events"] = n;
  AddTeachMetrics(db, teach_frames, &result.summary);
  result.summary.timing["us_per_replay_step"] = frames > 0 ? step_us / frames : 0.0;
  result.summary.timing["replay_frames"] = frames;
  result.summary.timing["fps_render_" + std::to_string(o.width_px) + "x" + std::to_string(o.height_px)] =
      render_s > 0 ? frames / render_s : 0.0;
  result.summary.timing["teach_build_s"] = teach_build_s;
  result.summary.timing["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.summary.config = {{"mode", "sim"},
                           {"scenario", o.scenario},
                           {"trials", o.trials},
                           {"seed", o.seed},
                           {"camera", o.camera},
                           {"replay_camera", o.replay_camera.empty() ? o.camera : o.replay_camera},
                           {"start_offset_lateral_m", o.start_offset_lateral_m},
                           {"start_offset_along_m", o.start_offset_along_m},
                           {"start_offset_heading_deg", o.start_offset_heading_deg},
                           {"klt_gain_model", std::string(klt::ToString(o.replay.tracker.gain_model))},
                           {"width_px", o.width_px},
                           {"height_px", o.height_px},
                           {"start_lateral_sigma_m", o.start_lateral_sigma_m},
                           {"start_along_sigma_m", o.start_along_sigma_m},
                           {"start_heading_sigma_deg", o.start_heading_sigma_deg},
                           {"segment_s", o.teach.segment_s},
                           {"gamma_rad_per_px", o.replay.gamma_rad_per_px},
                           {"beta", o.replay.beta},
                           {"jobs", o.jobs}};
  if (!o.shard.All()) result.summary.config["shard"] = o.shard.ToString();
  WriteSummary(out_dir, result.summary);
  return result;
}

std::string PathfollowResult::BriefReport() const {
  std::ostringstream out;
  out << "variant        trials done  accuracy_m  repeatability_m  max_error_m\n";
  for (const auto& [key, m] : summary.metrics.items()) {
    if (!m.is_object() || !m.contains("accuracy_m")) continue;
    out << fmt::format("{:<14} {:>6} {:>4}  {:>10.3f}  {:>15.3f}  {:>11.3f}\n", key, m["trials"].get<int>(),
                       m["trials_completed"].get<int>(), m["accuracy_m"].get<double>(),
                       m["repeatability_m"].get<double>(), m["max_error_m"].get<double>());
  }
  return out.str();
}

}  // namespace otsv::eval
