#include "otsv/eval/doors_open.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/base/progress.h"
#include "otsv/eval/csv_reader.h"
#include "otsv/eval/parallel.h"
#include "otsv/sim/door_db.h"

namespace otsv::eval {
namespace fs = std::filesystem;

bool OpenDoorEvalOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (images < 1) return fail("--sim-n must be >= 1");
  if (!(step_m > 0 && step_m <= 1)) return fail("the second view's step must be in (0, 1] m");
  if (!(p_ajar >= 0 && p_open >= 0 && p_ajar + p_open <= 1)) return fail("door state shares must add up to <= 1");
  if (jobs < 1) return fail("--jobs must be >= 1");
  return test.Check(error);
}

namespace {

constexpr const char* kOpenShardStateName = "open_shard_state.json";

CsvTable OpenDoorsTable() {
  return CsvTable({"image", "door", "state", "open_angle_deg", "valid", "post_points", "post_inliers",
                   "post_lines", "post_line_inliers", "inner_points", "inner_off_plane", "score"});
}

// A tested door with enough points: its score (exact) and its state.
struct Scored {
  double score;
  sim::DoorState state;
};

// The doors of a block of images, in image order.
struct OpenBlock {
  CsvTable doors = OpenDoorsTable();
  std::vector<Scored> scored;
  int invalid = 0, tests = 0;
  double test_s = 0;
};

std::optional<sim::DoorState> ParseDoorState(std::string_view name) {
  for (const sim::DoorState s : {sim::DoorState::kClosed, sim::DoorState::kAjar, sim::DoorState::kOpen}) {
    if (sim::ToString(s) == name) return s;
  }
  return std::nullopt;
}

// `tick` after each image.
OpenBlock TestImages(const OpenDoorEvalOptions& o, int begin, int end, const std::function<void()>& tick) {
  OpenBlock block;
  if (begin >= end) return block;
  sim::DoorDbOptions db;
  db.n = o.images;
  db.seed = o.seed;
  db.p_ajar = o.p_ajar;
  db.p_open = o.p_open;
  db.second_view_step_m = o.step_m;
  sim::DoorDbGenerator generator(db);  // its own renderer: one per thread
  for (int i = begin; i < end; ++i) {
    const sim::DoorDbSample s = generator.Generate(i);
    cv::Mat a, b;
    cv::cvtColor(s.image, a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(s.second_view, b, cv::COLOR_BGR2GRAY);
    for (std::size_t k = 0; k < s.doors.size(); ++k) {
      const sim::DoorImageLabel& l = s.doors[k];
      doors::DoorHypothesis door;
      door.x_l = l.x_l;
      door.x_r = l.x_r;
      door.y_lt = l.y_lt;
      door.y_lb = l.y_lb;
      door.y_rt = l.y_rt;
      door.y_rb = l.y_rb;
      const auto t0 = std::chrono::steady_clock::now();
      const doors::OpenDoorEvidence e = doors::PostPlaneTest(a, b, door, o.test);
      block.test_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++block.tests;
      block.doors.AddRow({fmt::format("{:06d}", i), std::to_string(k), std::string(sim::ToString(l.state)),
                          FormatNumber(l.open_angle_deg), e.valid ? "1" : "0", std::to_string(e.post_points),
                          std::to_string(e.post_inliers), std::to_string(e.post_lines),
                          std::to_string(e.post_line_inliers), std::to_string(e.inner_points),
                          std::to_string(e.inner_off_plane), e.valid ? FormatNumber(e.off_plane_fraction) : ""});
      if (e.valid) {
        block.scored.push_back({e.off_plane_fraction, l.state});
      } else {
        ++block.invalid;
      }
    }
    tick();
  }
  return block;
}

// ROC of "not in the post plane" by the score (ties step together), its EER and area;
// `positive` picks the positives, `use` the doors counted.
struct Roc {
  double eer = std::nan(""), auc = std::nan("");
  int positives = 0, negatives = 0;
};

template <typename Positive, typename Use>
Roc RocOf(const std::vector<Scored>& scored, Positive positive, Use use, CsvTable* csv) {
  std::vector<std::pair<double, bool>> v;
  Roc r;
  for (const Scored& x : scored) {
    if (!use(x)) continue;
    v.emplace_back(x.score, positive(x));
    (positive(x) ? r.positives : r.negatives) += 1;
  }
  if (r.positives == 0 || r.negatives == 0) return r;
  std::stable_sort(v.begin(), v.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  if (csv) csv->AddRow({"inf", "0", "0"});
  double tp = 0, fp = 0, best_gap = 2, last_fpr = 0, last_tpr = 0;
  r.auc = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    (v[k].second ? tp : fp) += 1;
    if (k + 1 < v.size() && v[k + 1].first == v[k].first) continue;
    const double tpr = tp / r.positives, fpr = fp / r.negatives;
    r.auc += 0.5 * (tpr + last_tpr) * (fpr - last_fpr);
    last_fpr = fpr;
    last_tpr = tpr;
    if (csv) csv->AddRow({FormatNumber(v[k].first), FormatNumber(fpr), FormatNumber(tpr)});
    const double gap = std::abs(fpr - (1 - tpr));
    if (gap < best_gap) {
      best_gap = gap;
      r.eer = 0.5 * (fpr + 1 - tpr);
    }
  }
  return r;
}

// open_doors.csv, open_roc.csv and the metrics of all the doors (one run's, or the merged
// shards'); `config` and the timing come from the caller.
Summary FinishOpenDoorEval(const OpenBlock& all, const fs::path& out_dir) {
  int closed = 0, not_closed = 0;
  for (const Scored& x : all.scored) (x.state != sim::DoorState::kClosed ? not_closed : closed) += 1;
  CsvTable roc({"threshold", "false_positive_rate", "true_positive_rate"});
  const Roc any = RocOf(all.scored, [](const Scored& x) { return x.state != sim::DoorState::kClosed; },
                        [](const Scored&) { return true; }, &roc);
  const Roc open_only = RocOf(all.scored, [](const Scored& x) { return x.state == sim::DoorState::kOpen; },
                              [](const Scored& x) { return x.state != sim::DoorState::kAjar; }, nullptr);
  EnsureOutputDir(out_dir);
  all.doors.Write(out_dir / "open_doors.csv");
  roc.Write(out_dir / "open_roc.csv");
  Summary summary;
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  summary.metrics = {{"open_door_eer", number(any.eer)},
                     {"open_door_auc", number(any.auc)},
                     {"open_door_eer_open_only", number(open_only.eer)},
                     {"open_door_auc_open_only", number(open_only.auc)},
                     {"doors_open", open_only.positives},
                     {"doors_tested", all.tests},
                     {"doors_closed", closed},
                     {"doors_open_or_ajar", not_closed},
                     {"doors_without_enough_points", all.invalid}};
  summary.timing = {{"ms_per_test", all.tests > 0 ? 1e3 * all.test_s / all.tests : 0.0},
                    {"test_s", all.test_s}};
  return summary;
}

}  // namespace

Summary RunOpenDoorEval(const OpenDoorEvalOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval doors --open: " + error);
  EnsureOutputDir(out_dir);
  const auto wall0 = std::chrono::steady_clock::now();
  // This shard's block of the images, in --jobs contiguous pieces (each with its own
  // generator and renderer); Generate(i) depends only on the seed and i.
  const int begin = static_cast<int>(o.shard.BlockBegin(static_cast<std::size_t>(o.images)));
  const int end = static_cast<int>(o.shard.BlockEnd(static_cast<std::size_t>(o.images)));
  const int pieces = std::max(1, std::min(o.jobs, end - begin));
  std::vector<OpenBlock> blocks(static_cast<std::size_t>(pieces));
  Progress progress("eval doors --open", static_cast<std::size_t>(end - begin), o.progress);
  std::mutex progress_mutex;
  RunTasksOrThrow(blocks.size(), o.jobs, [&](std::size_t p) {
    const int n = end - begin;
    const int from = begin + static_cast<int>(static_cast<long long>(n) * p / pieces);
    const int to = begin + static_cast<int>(static_cast<long long>(n) * (p + 1) / pieces);
    blocks[p] = TestImages(o, from, to, [&] {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress.Tick();
    });
  }, nullptr, "eval doors --open: ");
  OpenBlock all;
  for (const OpenBlock& b : blocks) {
    all.doors.Append(b.doors);
    all.scored.insert(all.scored.end(), b.scored.begin(), b.scored.end());
    all.invalid += b.invalid;
    all.tests += b.tests;
    all.test_s += b.test_s;
  }
  Summary summary = FinishOpenDoorEval(all, out_dir);
  summary.timing["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  summary.config = {{"eval", "doors_open"},
                    {"images", o.images},
                    {"seed", o.seed},
                    {"step_m", o.step_m},
                    {"p_ajar", o.p_ajar},
                    {"p_open", o.p_open},
                    {"post_band_px", o.test.post_band_px},
                    {"inner_margin_px", o.test.inner_margin_px},
                    {"inlier_px", o.test.inlier_px},
                    {"post_lines", o.test.post_lines == doors::PostLines::kNever      ? "never"
                                   : o.test.post_lines == doors::PostLines::kAlways ? "always"
                                                                                    : "when_points_are_few"},
                    {"positives", "doors open or ajar (not in the post plane)"},
                    {"jobs", o.jobs}};
  if (!o.shard.All()) {
    // The exact scores, for the merge's ROC.
    nlohmann::json state = {{"invalid", all.invalid}, {"tests", all.tests}, {"doors", nlohmann::json::array()}};
    for (const Scored& x : all.scored) state["doors"].push_back({x.score, std::string(sim::ToString(x.state))});
    WriteFileAtomic(out_dir / kOpenShardStateName, state.dump(1) + "\n");
    summary.config["shard"] = o.shard.ToString();
  }
  WriteSummary(out_dir, summary);
  return summary;
}

bool IsOpenDoorShard(const fs::path& dir) { return fs::exists(dir / kOpenShardStateName); }

Summary MergeOpenDoorShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  if (shard_dirs.empty()) throw InputError("eval merge: no eval doors --open shards");
  OpenBlock all;
  double wall_s = 0;
  for (const fs::path& dir : shard_dirs) {
    const fs::path state_file = dir / kOpenShardStateName;
    const nlohmann::json state = ReadJsonFile(state_file, "shard state");
    try {
      all.invalid += state.at("invalid").get<int>();
      all.tests += state.at("tests").get<int>();
      for (const nlohmann::json& d : state.at("doors")) {
        const std::string name = d.at(1).get<std::string>();
        const std::optional<sim::DoorState> st = ParseDoorState(name);
        if (!st) throw InputError(state_file, "door state '" + name + "' unknown");
        all.scored.push_back({d.at(0).get<double>(), *st});
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(state_file, std::string("not a shard state of eval doors --open: ") + e.what());
    }
    const CsvData csv = ReadCsvFile(dir / "open_doors.csv");
    if (csv.header != all.doors.header()) throw InputError(dir / "open_doors.csv", "header: not the one eval doors --open writes");
    for (const auto& row : csv.rows) all.doors.AddRow(row);
    const Summary s = ReadSummary(dir / "summary.json");
    all.test_s += s.timing.value("test_s", 0.0);
    wall_s += s.timing.value("wall_s", 0.0);
  }
  Summary summary = FinishOpenDoorEval(all, out_dir);
  summary.timing["wall_s_sum_over_shards"] = wall_s;
  summary.config = ReadSummary(shard_dirs.front() / "summary.json").config;
  summary.config.erase("shard");
  summary.config.erase("command");
  summary.config["merged_shards"] = shard_dirs.size();
  WriteSummary(out_dir, summary);
  return summary;
}

}  // namespace otsv::eval
