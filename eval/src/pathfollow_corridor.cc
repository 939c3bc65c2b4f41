#include "otsv/eval/pathfollow_corridor.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <ostream>
#include <sstream>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/datasets/vpr_corridor.h"
#include "otsv/eval/csv_reader.h"
#include "otsv/eval/parallel.h"
#include "otsv/image/image_io.h"

namespace otsv::eval {
namespace fs = std::filesystem;
namespace {

fs::path FindCorridor(const fs::path& path) {
  if (path.empty()) throw InputError("corridor: no data path given");
  for (const fs::path& dir : {path, path / "vprbench_corridor", path / "pathfollow" / "vprbench_corridor"}) {
    if (fs::is_regular_file(dir / "ground_truth.csv") && fs::is_directory(dir / "ref")) return dir;
  }
  throw InputError(path, "no VPR-Bench corridor here (ref/, query/, ground_truth.csv; or pathfollow/vprbench_corridor below)");
}

std::vector<cv::Mat> LoadGrey(const std::vector<fs::path>& paths) {
  std::vector<cv::Mat> frames;
  frames.reserve(paths.size());
  for (const fs::path& p : paths) {
    frames.push_back(frames.empty() ? image::ReadImage(p, image::ColorMode::kGray)
                                    : image::ReadImageOfSize(p, frames.front().size(), image::ColorMode::kGray));
  }
  return frames;
}

Pose2 StraightOdometry(int frame, double rate_hz, double speed_mps) {
  return Pose2{frame * speed_mps / rate_hz, 0.0, 0.0};
}

CsvTable CorridorTransitionsTable() {
  return CsvTable({"variant", "min_progress", "segment", "milestone_ref_frame", "truth_query_frames",
                   "transition_query_frame", "offset_frames", "within_truth", "taught_features"});
}
CsvTable CorridorDecisionsTable() {
  return CsvTable({"variant", "min_progress", "query_frame", "segment", "state", "reason", "features", "delta",
                   "heading_right_rad"});
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

bool CorridorTransitionOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (!(rate_hz > 0) || !(speed_mps > 0)) return fail("corridor: rate and speed must be > 0");
  if (variants.empty()) return fail("corridor: no variant to replay");
  if (jobs < 1) return fail("--jobs must be >= 1");
  for (double g : min_progress_gates) {
    if (!(g >= 0 && g <= replay.max_progress)) return fail("corridor: min_progress gates must be 0..max_progress");
  }
  return teach.Check(error) && replay.Check(error);
}

io::TeachDatabase TeachFromFrames(const std::vector<cv::Mat>& frames, const pathfollow::TeachOptions& options,
                                  double rate_hz, double speed_mps, const std::string& source) {
  if (frames.size() < 2) throw InputError(source, "fewer than two frames to teach from");
  pathfollow::TeachBuilder teach(options, frames.front().cols, frames.front().rows, rate_hz);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    teach.AddFrame(frames[i], static_cast<double>(i) / rate_hz,
                   StraightOdometry(static_cast<int>(i), rate_hz, speed_mps));
  }
  return teach.Finish("front", source);
}

std::vector<int> ReplayTransitions(const io::TeachDatabase& db, const std::vector<cv::Mat>& frames,
                                   const pathfollow::ReplayOptions& options, double rate_hz, double speed_mps,
                                   std::vector<pathfollow::ReplayDecision>* decisions) {
  pathfollow::Replayer replayer(&db, options);
  if (decisions != nullptr) decisions->clear();
  std::vector<int> entered(db.segments.size(), -1);
  entered[0] = 0;
  for (std::size_t i = 0; i < frames.size() && !replayer.finished(); ++i) {
    const pathfollow::ReplayDecision d = replayer.Step(
        frames[i], static_cast<double>(i) / rate_hz, StraightOdometry(static_cast<int>(i), rate_hz, speed_mps));
    if (decisions != nullptr) decisions->push_back(d);
    if (d.transitioned && d.segment >= 0 && d.segment < static_cast<int>(entered.size())) {
      entered[static_cast<std::size_t>(d.segment)] = static_cast<int>(i);
    }
  }
  return entered;
}

CorridorTransitionResult RunCorridorTransitionEval(const CorridorTransitionOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw std::invalid_argument(error);
  const fs::path dir = FindCorridor(o.corridor_path);
  const datasets::VprCorridor corridor = datasets::ReadVprCorridor(dir);
  EnsureOutputDir(out_dir);
  const std::vector<cv::Mat> ref = LoadGrey(corridor.ref_images);
  const std::vector<cv::Mat> query = LoadGrey(corridor.query_images);
  if (query.front().size() != ref.front().size()) {
    throw InputError(corridor.query_images.front(), "query images differ in size from the ref images");
  }
  const io::TeachDatabase db = TeachFromFrames(ref, o.teach, o.rate_hz, o.speed_mps, dir.string());

  // The run's items: each variant with each gate. --shard keeps every N-th; --jobs replays
  // them at once (each its own Replayer on the shared teach database and images).
  struct Item {
    pathfollow::Variant variant;
    double gate;
  };
  std::vector<Item> items;
  nlohmann::json item_keys = nlohmann::json::array();
  std::vector<double> gates = {o.replay.min_progress};
  gates.insert(gates.end(), o.min_progress_gates.begin(), o.min_progress_gates.end());
  for (pathfollow::Variant variant : o.variants) {
    for (double gate : gates) {
      items.push_back({variant, gate});
      item_keys.push_back({std::string(ToString(variant)), FormatNumber(gate)});
    }
  }
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (o.shard.OwnsRoundRobin(i)) mine.push_back(i);
  }
  struct Part {
    CsvTable transitions = CorridorTransitionsTable();
    CsvTable decisions = CorridorDecisionsTable();
    nlohmann::json metrics = nlohmann::json::object();
    double step_us = 0;
    std::size_t steps = 0;
  };
  std::vector<Part> parts(mine.size());
  Progress progress("pathfollow corridor", mine.size(), o.progress);
  RunTasksOrThrow(mine.size(), o.jobs, [&](std::size_t j) {
      const Item& item = items[mine[j]];
      Part& part = parts[j];
      pathfollow::ReplayOptions r = o.replay;
      r.variant = item.variant;
      r.min_progress = item.gate;
      // Open loop, a stop would not stop the recorded drive: the replay would fall behind
      // it for good. Stops for feature loss are therefore off (the loss test never fires;
      // one feature suffices), and the replay keeps going by whatever it still tracks.
      r.loss_fraction = 0.999;
      r.min_features = 1;
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<pathfollow::ReplayDecision> steps_decided;
      const std::vector<int> entered = ReplayTransitions(db, query, r, o.rate_hz, o.speed_mps, &steps_decided);
      part.step_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      part.steps = query.size();
      const std::string variant(ToString(item.variant)), gate = FormatNumber(item.gate);
      for (std::size_t i = 0; i < steps_decided.size(); ++i) {
        const pathfollow::ReplayDecision& d = steps_decided[i];
        part.decisions.AddRow({variant, gate, std::to_string(i), std::to_string(d.segment),
                               std::string(ToString(d.state)), d.reason, std::to_string(d.features),
                               FormatNumber(d.delta), FormatNumber(d.heading_right_rad)});
      }
      std::vector<double> abs_offsets;
      int found = 0, within = 0;
      const std::size_t transitions = db.segments.size() - 1;
      for (std::size_t k = 1; k < db.segments.size(); ++k) {
        // Entering segment k is reaching segment k-1's milestone, ref frame last_frame;
        // the query frames showing that place are the ground truth's matches of it.
        const int milestone = static_cast<int>(db.segments[k - 1].last_frame);
        std::vector<int> truth;
        for (std::size_t q = 0; q < corridor.matching_refs.size(); ++q) {
          const auto& refs = corridor.matching_refs[q];
          if (std::find(refs.begin(), refs.end(), milestone) != refs.end()) truth.push_back(static_cast<int>(q));
        }
        const int at = entered[k];
        const bool hit = at >= 0 && std::find(truth.begin(), truth.end(), at) != truth.end();
        std::string truth_text;
        for (int q : truth) {
          if (!truth_text.empty()) truth_text += ' ';
          truth_text += std::to_string(q);
        }
        part.transitions.AddRow({variant, gate, std::to_string(k), std::to_string(milestone), truth_text,
                                 std::to_string(at), at >= 0 ? std::to_string(at - milestone) : "", hit ? "1" : "0",
                                 std::to_string(db.segments[k - 1].features.size())});
        if (at >= 0) {
          ++found;
          abs_offsets.push_back(std::abs(at - milestone));
        }
        within += hit;
      }
      double mean = 0, max = 0;
      for (double v : abs_offsets) mean += v, max = std::max(max, v);
      part.metrics[fmt::format("{}_gate{}", variant, gate)] = {
          {"transitions_expected", transitions},
          {"transitions_found", found},
          {"within_truth", within},
          {"share_within_truth", transitions ? static_cast<double>(within) / transitions : 0.0},
          {"mean_abs_offset_frames", abs_offsets.empty() ? std::nan("") : mean / abs_offsets.size()},
          {"median_abs_offset_frames", Median(abs_offsets)},
          {"max_abs_offset_frames", abs_offsets.empty() ? std::nan("") : max}};
  }, &progress, "corridor: ");

  CorridorTransitionResult result;
  result.transitions = CorridorTransitionsTable();
  result.decisions = CorridorDecisionsTable();
  double step_us_sum = 0;
  std::size_t steps = 0;
  for (const Part& p : parts) {
    result.transitions.Append(p.transitions);
    result.decisions.Append(p.decisions);
    for (const auto& [key, m] : p.metrics.items()) result.summary.metrics[key] = m;
    step_us_sum += p.step_us;
    steps += p.steps;
  }
  result.summary.timing["us_per_replay_step"] = steps ? step_us_sum / steps : 0.0;
  result.summary.timing["replay_steps"] = steps;
  result.summary.config = {{"corridor", dir.string()},
                           {"ref_frames", ref.size()},
                           {"query_frames", query.size()},
                           {"segments", db.segments.size()},
                           {"assumed_rate_hz", o.rate_hz},
                           {"assumed_speed_mps", o.speed_mps},
                           {"segment_s", o.teach.segment_s},
                           {"max_progress", o.replay.max_progress},
                           {"items", item_keys},
                           {"jobs", o.jobs}};
  if (!o.shard.All()) result.summary.config["shard"] = o.shard.ToString();
  result.transitions.Write(out_dir / "transitions.csv");
  result.decisions.Write(out_dir / "decisions.csv");
  WriteSummary(out_dir, result.summary);
  return result;
}

CorridorTransitionResult MergeCorridorTransitionShards(const std::vector<fs::path>& shard_dirs,
                                                       const fs::path& out_dir) {
  if (shard_dirs.empty()) throw InputError("eval merge: no eval pathfollow --corridor shards");
  const Summary first = ReadSummary(shard_dirs.front() / "summary.json");
  if (!first.config.contains("items") || !first.config["items"].is_array()) {
    throw InputError(shard_dirs.front() / "summary.json", "config.items missing: not eval pathfollow --corridor");
  }
  const auto items = first.config["items"].get<std::vector<std::pair<std::string, std::string>>>();
  // Each shard's rows by (variant, gate); each item from one shard only.
  std::map<std::pair<std::string, std::string>, std::pair<CsvTable, CsvTable>> rows;
  std::map<std::pair<std::string, std::string>, fs::path> owner;
  CorridorTransitionResult result;
  double step_us_sum = 0, wall_s = 0;
  std::size_t steps = 0;
  for (const fs::path& dir : shard_dirs) {
    for (const bool transitions : {true, false}) {
      const fs::path file = dir / (transitions ? "transitions.csv" : "decisions.csv");
      const CsvData csv = ReadCsvFile(file);
      const CsvTable empty = transitions ? CorridorTransitionsTable() : CorridorDecisionsTable();
      if (csv.header != empty.header()) throw InputError(file, "header: not the one eval pathfollow --corridor writes");
      for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        const auto key = std::make_pair(csv.rows[r].at(0), csv.rows[r].at(1));
        if (std::find(items.begin(), items.end(), key) == items.end()) {
          throw InputError(file, r + 2, "variant and min_progress not in the run's config.items");
        }
        const auto [it, fresh] = owner.emplace(key, dir);
        if (!fresh && it->second != dir) {
          throw InputError(file, r + 2, fmt::format("{} at {} is in {} too", key.first, key.second, it->second.string()));
        }
        auto [at, added] = rows.try_emplace(key, CorridorTransitionsTable(), CorridorDecisionsTable());
        (transitions ? at->second.first : at->second.second).AddRow(csv.rows[r]);
      }
    }
    const Summary s = ReadSummary(dir / "summary.json");
    for (const auto& [key, m] : s.metrics.items()) result.summary.metrics[key] = m;
    const std::size_t n = s.timing.value("replay_steps", std::size_t{0});
    step_us_sum += s.timing.value("us_per_replay_step", 0.0) * static_cast<double>(n);
    steps += n;
    wall_s += s.timing.value("wall_s", 0.0);
  }
  result.transitions = CorridorTransitionsTable();
  result.decisions = CorridorDecisionsTable();
  for (const auto& key : items) {
    if (auto it = rows.find(key); it != rows.end()) {
      result.transitions.Append(it->second.first);
      result.decisions.Append(it->second.second);
    }
  }
  result.summary.timing["us_per_replay_step"] = steps ? step_us_sum / static_cast<double>(steps) : 0.0;
  result.summary.timing["replay_steps"] = steps;
  result.summary.config = first.config;
  result.summary.config.erase("shard");
  result.summary.config.erase("command");
  result.summary.config["merged_shards"] = shard_dirs.size();
  EnsureOutputDir(out_dir);
  result.transitions.Write(out_dir / "transitions.csv");
  result.decisions.Write(out_dir / "decisions.csv");
  WriteSummary(out_dir, result.summary);
  return result;
}

std::string CorridorTransitionResult::BriefReport() const {
  std::ostringstream out;
  out << "segment transitions on the corridor (offset = query frame - milestone's ref frame):\n";
  for (const auto& [key, m] : summary.metrics.items()) {
    out << fmt::format("  {:<28} {}/{} found, {} within the truth, median |offset| {} frames, max {}\n", key,
                       m["transitions_found"].get<int>(), m["transitions_expected"].get<int>(),
                       m["within_truth"].get<int>(), m["median_abs_offset_frames"].dump(),
                       m["max_abs_offset_frames"].dump());
  }
  return out.str();
}

}  // namespace otsv::eval
