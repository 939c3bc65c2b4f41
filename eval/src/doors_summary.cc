// `otsv eval doors`, the second step (doors_parts.h): from the images' parts to the ROCs,
// Table 5.1, the EERs, Fig. 5.14's curves and summary.json; and the shards' state files
// that `otsv eval merge` finishes from.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numeric>

#include "doors_parts.h"
#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/eval/doors.h"

namespace otsv::eval {
namespace door_parts {
namespace {

namespace fs = std::filesystem;

std::string Fmt(double v) { return FormatNumber(v, 6); }

struct RocPoint {
  double threshold, rate50, fppi50, rate30, fppi30;
};

// Detection rate and false positives per image as the score threshold sweeps down.
std::vector<RocPoint> DetectionRoc(std::vector<ScoredMatch> v, int gt, int images) {
  std::stable_sort(v.begin(), v.end(), [](const ScoredMatch& a, const ScoredMatch& b) { return a.score > b.score; });
  std::vector<RocPoint> out;
  int tp50 = 0, fp50 = 0, tp30 = 0, fp30 = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    tp50 += v[k].m50 == Match::kTp;
    fp50 += v[k].m50 == Match::kFp;
    tp30 += v[k].m30 == Match::kTp;
    fp30 += v[k].m30 == Match::kFp;
    if (k + 1 < v.size() && v[k + 1].score == v[k].score) continue;
    out.push_back({v[k].score, gt > 0 ? double(tp50) / gt : 0, double(fp50) / std::max(1, images),
                   gt > 0 ? double(tp30) / gt : 0, double(fp30) / std::max(1, images)});
  }
  return out;
}

// Candidate-level ROC: (threshold, FPR, TPR) as the threshold sweeps, and the equal error
// rate (Fig. 5.20-5.23).
double CandidateEer(const std::vector<Candidate>& c, const std::function<double(const doors::CueVector&)>& score,
                    std::vector<std::array<double, 3>>* roc = nullptr) {
  std::vector<std::pair<double, bool>> v;
  int pos = 0, neg = 0;
  for (const auto& x : c) {
    v.emplace_back(score(x.cues), x.door);
    (x.door ? pos : neg) += 1;
  }
  if (pos == 0 || neg == 0) return std::nan("");
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  double tp = 0, fp = 0, eer = 1.0, best_gap = 2.0;
  if (roc) roc->push_back({std::numeric_limits<double>::infinity(), 0, 0});
  for (std::size_t k = 0; k < v.size(); ++k) {
    (v[k].second ? tp : fp) += 1;
    if (k + 1 < v.size() && v[k + 1].first == v[k].first) continue;
    const double tpr = tp / pos, fpr = fp / neg;
    if (roc) roc->push_back({v[k].first, fpr, tpr});
    const double gap = std::abs(fpr - (1 - tpr));
    if (gap < best_gap) {
      best_gap = gap;
      eer = 0.5 * (fpr + 1 - tpr);
    }
  }
  return eer;
}

// Single cues and the K1..Kn combinations in the order of the trained weights
// (Fig. 5.20-5.23): ablation.csv with the EERs, ablation_roc.csv with the curves.
void WriteAblation(const DoorEvalSetup& setup, const std::vector<Candidate>& candidates, const fs::path& out_dir,
                   Summary* summary) {
  const doors::DoorWeights& weights = setup.weights;
  CsvTable ab({"name", "cues", "eer"});
  CsvTable curves({"curve", "false_positive_rate", "true_positive_rate"});
  auto add = [&](const std::string& name, const std::string& cues,
                 const std::function<double(const doors::CueVector&)>& score) {
    std::vector<std::array<double, 3>> roc;
    const double e = CandidateEer(candidates, score, &roc);
    ab.AddRow({name, cues, Fmt(e)});
    for (const auto& p : roc) curves.AddRow({name, Fmt(p[1]), Fmt(p[2])});
    return e;
  };
  for (std::size_t i = 0; i < doors::kNumCues; ++i) {
    const std::string cue(doors::CueName(i));
    summary->metrics["eer_single_" + cue] =
        add(std::string(doors::CueSymbol(i)) + "_" + cue, cue, [i](const doors::CueVector& c) { return c[i]; });
  }
  std::vector<std::size_t> order(doors::kNumCues);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return weights.weights[a] > weights.weights[b]; });
  for (std::size_t k = 1; k <= doors::kNumCues; ++k) {
    doors::DoorWeights wk = weights;
    std::string names;
    for (std::size_t j = 0; j < doors::kNumCues; ++j) {
      if (j >= k) wk.weights[order[j]] = 0;
      else names += fmt::format("{}{}", names.empty() ? "" : "+", doors::CueName(order[j]));
    }
    if (k > 1 && weights.weights[order[k - 1]] <= 0) names += " (weight 0)";
    summary->metrics[fmt::format("eer_K{}", k)] = add(fmt::format("K{}", k), names, [&](const doors::CueVector& c) {
      // With all chosen weights 0 the combination is the plain mean of the chosen cues.
      double t = 0;
      for (std::size_t j = 0; j < k; ++j) t += wk.weights[order[j]];
      if (t > 0) return wk.Score(c);
      double s = 0;
      for (std::size_t j = 0; j < k; ++j) s += c[order[j]];
      return s / k;
    });
  }
  ab.Write(out_dir / "ablation.csv");
  curves.Write(out_dir / "ablation_roc.csv");
}

// Fig. 5.14: the best score against iteration averaged over the images, per variant.
void WriteConvergence(const DoorEvalSetup& setup, const std::vector<ConvergenceTrace>& traces, const fs::path& out_dir,
                      Summary* summary) {
  const int n_it = setup.convergence_iterations;
  const std::size_t n_var = std::size(kConvergenceVariants);
  const double n = static_cast<double>(traces.size());
  std::vector<std::vector<double>> mean(n_var, std::vector<double>(static_cast<std::size_t>(n_it), 0.0));
  std::vector<double> ms_per_it(n_var, 0.0);
  for (const ConvergenceTrace& t : traces) {
    for (std::size_t v = 0; v < n_var; ++v) {
      ms_per_it[v] += 1000.0 * t.seconds[v] / n_it / n;
      for (int k = 0; k < n_it; ++k) mean[v][k] += t.best[v][k] / n;
    }
  }
  std::vector<std::string> header = {"iteration"};
  for (const auto& v : kConvergenceVariants) header.push_back(v.name);
  CsvTable csv(header);
  for (int k = 0; k < n_it; ++k) {
    std::vector<std::string> row = {std::to_string(k + 1)};
    for (std::size_t v = 0; v < n_var; ++v) row.push_back(Fmt(mean[v][k]));
    csv.AddRow(row);
  }
  csv.Write(out_dir / "convergence.csv");
  auto first_reaching = [&](const std::vector<double>& t, double level) {
    for (int k = 0; k < n_it; ++k) {
      if (t[k] >= level) return k + 1;
    }
    return n_it + 1;
  };
  for (std::size_t vi = 0; vi < n_var; ++vi) {
    const auto& v = kConvergenceVariants[vi];
    const auto& t = mean[vi];
    const std::string name = v.name;
    const std::string suffix = v.weighted ? name.substr(0, name.find('_')) : name;
    summary->metrics["iters_to_90pct_" + suffix] = first_reaching(t, 0.9 * t.back());
    summary->metrics["iters_to_100pct_" + suffix] = first_reaching(t, t.back() - 1e-12);
    summary->metrics["final_score_" + name] = t.back();
    summary->timing["ms_to_90pct_" + suffix] = first_reaching(t, 0.9 * t.back()) * ms_per_it[vi];
    summary->timing["ms_to_100pct_" + suffix] = first_reaching(t, t.back() - 1e-12) * ms_per_it[vi];
    summary->timing["ms_per_iteration_" + name] = ms_per_it[vi];
  }
  summary->metrics["iters_ddmcmc_to_mcmc_final"] = first_reaching(mean[1], mean[0].back());
  summary->metrics["convergence_images"] = traces.size();
}

nlohmann::json ScoredJson(const std::vector<ScoredMatch>& v) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : v) out.push_back({s.score, static_cast<int>(s.m50), static_cast<int>(s.m30)});
  return out;
}

}  // namespace

void DoorEvalParts::Append(DoorEvalParts later) {
  if (methods.empty()) methods.resize(later.methods.size());
  if (later.methods.size() != methods.size()) throw std::logic_error("DoorEvalParts::Append: other methods");
  for (std::size_t mi = 0; mi < methods.size(); ++mi) {
    MethodPart& to = methods[mi];
    MethodPart& from = later.methods[mi];
    to.images += from.images;
    to.cpu_s += from.cpu_s;
    to.wall_s += from.wall_s;
    to.scored.insert(to.scored.end(), from.scored.begin(), from.scored.end());
    for (auto& r : from.rows) to.rows.push_back(std::move(r));
  }
  candidates.insert(candidates.end(), later.candidates.begin(), later.candidates.end());
  for (auto& c : later.convergence) convergence.push_back(std::move(c));
  for (auto& e : later.examples) examples.push_back(std::move(e));
  gt_doors += later.gt_doors;
  skipped_images += later.skipped_images;
}

DoorEvalResult FinishDoorEval(const DoorEvalSetup& setup, const DoorEvalParts& parts, const fs::path& out_dir) {
  DoorEvalResult result;
  Summary& summary = result.summary;
  std::vector<std::string> det_header = {"image", "x_l", "x_r", "y_lt", "y_lb", "y_rt", "y_rb", "box_x0", "box_y0",
                                         "box_x1", "box_y1", "score", "match_iou50", "match_iou30"};
  for (std::size_t i = 0; i < doors::kNumCues; ++i) det_header.push_back(std::string(doors::CueName(i)));
  CsvTable table51({"method", "true_positive", "false_positive", "gt_doors", "images", "threshold"});
  const int gt_total = parts.gt_doors;
  for (std::size_t mi = 0; mi < setup.methods.size(); ++mi) {
    const std::string& method = setup.methods[mi];
    const MethodPart& part = parts.methods[mi];
    CsvTable dets(det_header);
    for (const auto& row : part.rows) dets.AddRow(row);
    dets.Write(out_dir / ("detections_" + method + ".csv"));
    const auto roc = DetectionRoc(part.scored, gt_total, part.images);
    CsvTable roc_csv({"threshold", "detection_rate_iou50", "fp_per_image_iou50", "detection_rate_iou30",
                      "fp_per_image_iou30"});
    for (const auto& p : roc) {
      roc_csv.AddRow({Fmt(p.threshold), Fmt(p.rate50), Fmt(p.fppi50), Fmt(p.rate30), Fmt(p.fppi30)});
    }
    roc_csv.Write(out_dir / ("roc_" + method + ".csv"));

    DoorMethodResult r;
    r.method = method;
    r.images = part.images;
    r.gt_doors = gt_total;
    r.operating_threshold = setup.thresholds[mi];
    int tp30 = 0, fp30 = 0;
    for (const auto& s : part.scored) {
      if (s.score < r.operating_threshold) continue;
      r.tp += s.m50 == Match::kTp;
      r.fp += s.m50 == Match::kFp;
      tp30 += s.m30 == Match::kTp;
      fp30 += s.m30 == Match::kFp;
    }
    r.detection_rate = gt_total > 0 ? double(r.tp) / gt_total : 0;
    r.fp_per_image = double(r.fp) / std::max(1, part.images);
    r.detection_rate_iou30 = gt_total > 0 ? double(tp30) / gt_total : 0;
    r.fp_per_image_iou30 = double(fp30) / std::max(1, part.images);
    for (const auto& p : roc) {
      if (p.fppi50 <= 0.05) r.detection_rate_at_005_fppi = std::max(r.detection_rate_at_005_fppi, p.rate50);
    }
    r.fps = part.cpu_s > 0 ? part.images / part.cpu_s : 0;
    r.fps_wall = part.wall_s > 0 ? part.images / part.wall_s : 0;
    table51.AddRow({method, std::to_string(r.tp), std::to_string(r.fp), std::to_string(gt_total),
                    std::to_string(part.images), Fmt(r.operating_threshold)});
    result.methods.push_back(r);
  }
  table51.Write(out_dir / "table_5_1.csv");

  std::vector<std::array<double, 3>> roc;
  result.candidate_eer =
      CandidateEer(parts.candidates, [&](const doors::CueVector& c) { return setup.weights.Score(c); }, &roc);
  CsvTable cand({"threshold", "false_positive_rate", "true_positive_rate"});
  for (const auto& p : roc) cand.AddRow({Fmt(p[0]), Fmt(p[1]), Fmt(p[2])});
  cand.Write(out_dir / "candidates_roc.csv");
  int cand_pos = 0;
  for (const auto& c : parts.candidates) cand_pos += c.door;

  for (const auto& r : result.methods) {
    summary.metrics[r.method] = {{"images", r.images},
                                 {"gt_doors", r.gt_doors},
                                 {"tp", r.tp},
                                 {"fp", r.fp},
                                 {"detection_rate", r.detection_rate},
                                 {"fp_per_image", r.fp_per_image},
                                 {"detection_rate_iou30", r.detection_rate_iou30},
                                 {"fp_per_image_iou30", r.fp_per_image_iou30},
                                 {"detection_rate_at_0.05_fppi", r.detection_rate_at_005_fppi},
                                 {"operating_threshold", r.operating_threshold},
                                 {"eer", result.candidate_eer}};
  }
  summary.metrics["eer"] = result.candidate_eer;
  summary.metrics["candidates"] = parts.candidates.size();
  summary.metrics["candidates_doors"] = cand_pos;
  if (setup.ablation) WriteAblation(setup, parts.candidates, out_dir, &summary);
  // A shard holds only its own convergence images: their mean comes with the merge.
  if (setup.convergence && static_cast<int>(parts.convergence.size()) == setup.convergence_images &&
      !parts.convergence.empty()) {
    WriteConvergence(setup, parts.convergence, out_dir, &summary);
  }

  if (!setup.example_method.empty()) {
    CsvTable ex({"file", "method", "image", "category", "tp", "fp", "missed"});
    std::map<std::string, int> per_category;
    for (const Example& e : parts.examples) {
      if (per_category[e.category]++ >= kExamplesPerCategory) continue;
      ex.AddRow({e.file, setup.example_method, e.image, e.category, std::to_string(e.tp), std::to_string(e.fp),
                 std::to_string(e.missed)});
    }
    ex.Write(out_dir / "examples.csv");
  }

  for (const auto& r : result.methods) {
    summary.timing[fmt::format("fps_{}_{}x{}", r.method, setup.image_size.width, setup.image_size.height)] = r.fps;
    summary.timing[fmt::format("fps_wall_{}_{}x{}", r.method, setup.image_size.width, setup.image_size.height)] =
        r.fps_wall;
  }
  summary.config = setup.config;
  summary.config["skipped_images"] = parts.skipped_images;
  return result;
}

void WriteShardState(const DoorEvalSetup& setup, const DoorEvalParts& parts, const fs::path& shard_dir) {
  nlohmann::json methods = nlohmann::json::array();
  for (std::size_t mi = 0; mi < setup.methods.size(); ++mi) {
    const MethodPart& p = parts.methods[mi];
    methods.push_back({{"name", setup.methods[mi]},
                       {"threshold", setup.thresholds[mi]},
                       {"images", p.images},
                       {"cpu_s", p.cpu_s},
                       {"wall_s", p.wall_s},
                       {"scored", ScoredJson(p.scored)},
                       {"rows", p.rows}});
  }
  nlohmann::json candidates = nlohmann::json::array();
  for (const Candidate& c : parts.candidates) {
    nlohmann::json cues = nlohmann::json::array();
    for (double v : c.cues) cues.push_back(v);
    candidates.push_back({{"door", c.door}, {"cues", cues}});
  }
  nlohmann::json convergence = nlohmann::json::array();
  for (const ConvergenceTrace& t : parts.convergence) convergence.push_back({{"best", t.best}, {"seconds", t.seconds}});
  nlohmann::json examples = nlohmann::json::array();
  for (const Example& e : parts.examples) {
    examples.push_back({{"file", e.file},
                        {"image", e.image},
                        {"category", e.category},
                        {"tp", e.tp},
                        {"fp", e.fp},
                        {"missed", e.missed}});
  }
  const nlohmann::json state = {{"format", "otsv-door-shard-state"},
                                {"version", 1},
                                {"methods", methods},
                                {"example_method", setup.example_method},
                                {"ablation", setup.ablation},
                                {"convergence", setup.convergence},
                                {"convergence_images", setup.convergence_images},
                                {"convergence_iterations", setup.convergence_iterations},
                                {"image_size", {setup.image_size.width, setup.image_size.height}},
                                {"config", setup.config},
                                {"gt_doors", parts.gt_doors},
                                {"skipped_images", parts.skipped_images},
                                {"candidates", candidates},
                                {"convergence_traces", convergence},
                                {"examples", examples}};
  doors::WriteDoorWeights(shard_dir / kShardWeightsFile, setup.weights);
  WriteFileAtomic(shard_dir / kShardStateFile, state.dump() + "\n");
}

void ReadShardState(const fs::path& shard_dir, DoorEvalSetup* setup, DoorEvalParts* parts) {
  const fs::path path = shard_dir / kShardStateFile;
  const nlohmann::json s = ReadJsonFile(path, "the shard state (not an eval doors --shard output?)");
  try {
    if (s.at("format") != "otsv-door-shard-state" || s.at("version") != 1) {
      throw InputError(path, "not an otsv-door-shard-state version 1 file");
    }
    *setup = DoorEvalSetup{};
    *parts = DoorEvalParts{};
    for (const auto& m : s.at("methods")) {
      setup->methods.push_back(m.at("name").get<std::string>());
      setup->thresholds.push_back(m.at("threshold").get<double>());
      MethodPart p;
      p.images = m.at("images").get<int>();
      p.cpu_s = m.at("cpu_s").get<double>();
      p.wall_s = m.at("wall_s").get<double>();
      for (const auto& x : m.at("scored")) {
        const int a = x.at(1).get<int>(), b = x.at(2).get<int>();
        if (a < 0 || a > 2 || b < 0 || b > 2) throw InputError(path, "methods.scored: match not 0, 1 or 2");
        p.scored.push_back({x.at(0).get<double>(), static_cast<Match>(a), static_cast<Match>(b)});
      }
      p.rows = m.at("rows").get<std::vector<std::vector<std::string>>>();
      parts->methods.push_back(std::move(p));
    }
    setup->example_method = s.at("example_method").get<std::string>();
    setup->ablation = s.at("ablation").get<bool>();
    setup->convergence = s.at("convergence").get<bool>();
    setup->convergence_images = s.at("convergence_images").get<int>();
    setup->convergence_iterations = s.at("convergence_iterations").get<int>();
    setup->image_size = cv::Size(s.at("image_size").at(0).get<int>(), s.at("image_size").at(1).get<int>());
    setup->config = s.at("config");
    parts->gt_doors = s.at("gt_doors").get<int>();
    parts->skipped_images = s.at("skipped_images").get<int>();
    for (const auto& c : s.at("candidates")) {
      Candidate cand;
      cand.door = c.at("door").get<bool>();
      const auto& cues = c.at("cues");
      if (cues.size() != doors::kNumCues) throw InputError(path, "candidates.cues: not one value per cue");
      for (std::size_t i = 0; i < doors::kNumCues; ++i) cand.cues[i] = cues.at(i).get<double>();
      parts->candidates.push_back(cand);
    }
    for (const auto& t : s.at("convergence_traces")) {
      ConvergenceTrace trace;
      trace.best = t.at("best").get<std::vector<std::vector<double>>>();
      trace.seconds = t.at("seconds").get<std::vector<double>>();
      if (trace.best.size() != std::size(kConvergenceVariants) || trace.seconds.size() != trace.best.size()) {
        throw InputError(path, "convergence_traces: not one trace per variant");
      }
      for (const auto& b : trace.best) {
        if (static_cast<int>(b.size()) != setup->convergence_iterations) {
          throw InputError(path, "convergence_traces: not convergence_iterations values");
        }
      }
      parts->convergence.push_back(std::move(trace));
    }
    for (const auto& e : s.at("examples")) {
      parts->examples.push_back({e.at("file").get<std::string>(), e.at("image").get<std::string>(),
                                 e.at("category").get<std::string>(), e.at("tp").get<int>(), e.at("fp").get<int>(),
                                 e.at("missed").get<int>()});
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("malformed shard state: ") + e.what());
  }
  setup->weights = doors::ReadDoorWeights(shard_dir / kShardWeightsFile);
}

}  // namespace door_parts

void MergeDoorShards(const std::vector<std::filesystem::path>& shard_dirs, const std::filesystem::path& out_dir) {
  namespace fs = std::filesystem;
  door_parts::DoorEvalSetup setup;
  door_parts::DoorEvalParts all;
  std::map<std::string, fs::path> example_source;
  for (const fs::path& dir : shard_dirs) {
    door_parts::DoorEvalSetup s;
    door_parts::DoorEvalParts p;
    door_parts::ReadShardState(dir, &s, &p);
    if (setup.methods.empty()) {
      setup = s;
    } else if (s.methods != setup.methods || s.thresholds != setup.thresholds) {
      throw InputError(dir / door_parts::kShardStateFile, "methods or thresholds differ from the first shard's");
    }
    for (const auto& e : p.examples) example_source.emplace(e.file, dir);
    all.Append(std::move(p));
  }
  EnsureOutputDir(out_dir);
  fs::remove_all(out_dir / "examples");
  setup.config.erase("shard");
  setup.config.erase("command");
  setup.config["merged_shards"] = shard_dirs.size();
  DoorEvalResult result = door_parts::FinishDoorEval(setup, all, out_dir);
  // The example images that one run draws: the first of each category over all shards.
  std::map<std::string, int> per_category;
  for (const auto& e : all.examples) {
    if (per_category[e.category]++ >= door_parts::kExamplesPerCategory) continue;
    fs::create_directories((out_dir / e.file).parent_path());
    fs::copy_file(example_source.at(e.file) / e.file, out_dir / e.file, fs::copy_options::overwrite_existing);
  }
  WriteSummary(out_dir, result.summary);
}

}  // namespace otsv::eval
