#include "otsv/eval/doors.h"

#include <fmt/format.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <map>
#include <numeric>
#include <ostream>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/doors/default_weights.h"
#include "otsv/image/image_io.h"
#include "otsv/sim/door_db.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using doors::DoorHypothesis;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// CPU time of the calling thread: on a shared machine the wall time of one core's work
// also counts the time the scheduler gave other processes.
double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// An image of the data set, scaled to at most max_width_px, with its labels scaled too.
struct LoadedImage {
  cv::Mat image;
  std::vector<DoorLabel> doors, ignored;
  std::optional<doors::FloorCalibration> calibration;
  std::string name;
};

void ScaleLabel(double s, DoorLabel* d) {
  d->x0 *= s;
  d->y0 *= s;
  d->x1 *= s;
  d->y1 *= s;
  if (d->model) {
    // Pixel centres at integers: u' = s (u + 0.5) - 0.5.
    for (double* v : {&d->model->x_l, &d->model->x_r, &d->model->y_lt, &d->model->y_lb, &d->model->y_rt,
                      &d->model->y_rb}) {
      *v = s * (*v + 0.5) - 0.5;
    }
  }
}

LoadedImage Load(const DoorImage& item, const DoorDataset& ds, bool calibrated, int max_width_px) {
  LoadedImage out;
  out.image = image::ReadImage(item.image_path, image::ColorMode::kBgr);
  out.name = item.image_path.filename().string();
  out.doors = item.doors;
  out.ignored = item.ignored;
  double s = 1.0;
  if (out.image.cols > max_width_px) {
    s = static_cast<double>(max_width_px) / out.image.cols;
    cv::Mat small;
    cv::resize(out.image, small, cv::Size(), s, s, cv::INTER_AREA);
    out.image = small;
    for (auto& d : out.doors) ScaleLabel(s, &d);
    for (auto& d : out.ignored) ScaleLabel(s, &d);
  }
  if (calibrated && item.image_from_floor) {
    Eigen::Matrix3d S;
    S << s, 0, 0.5 * s - 0.5, 0, s, 0.5 * s - 0.5, 0, 0, 1;
    out.calibration = doors::FloorCalibration{S * *item.image_from_floor, ds.camera_height_m};
  }
  return out;
}

double LabelIou(const DoorHypothesis& h, const DoorLabel& d, int w, int ht) {
  auto cx = [&](double v) { return std::clamp(v, 0.0, static_cast<double>(w)); };
  auto cy = [&](double v) { return std::clamp(v, 0.0, static_cast<double>(ht)); };
  return doors::BoxIou(cx(h.BoxX0()), cy(h.BoxY0()), cx(h.BoxX1()), cy(h.BoxY1()), d.x0, d.y0, d.x1, d.y1);
}

enum class Match { kTp, kFp, kIgnored };

// Greedy one-to-one matching in order of score (stable under raising the threshold).
std::vector<Match> MatchDetections(const std::vector<DoorHypothesis>& dets, const LoadedImage& im, double iou) {
  std::vector<std::size_t> order(dets.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return dets[a].score > dets[b].score; });
  std::vector<bool> used(im.doors.size(), false);
  std::vector<Match> out(dets.size(), Match::kFp);
  for (std::size_t k : order) {
    double best = 0;
    int best_i = -1;
    for (std::size_t i = 0; i < im.doors.size(); ++i) {
      if (used[i]) continue;
      const double v = LabelIou(dets[k], im.doors[i], im.image.cols, im.image.rows);
      if (v > best) {
        best = v;
        best_i = static_cast<int>(i);
      }
    }
    if (best_i >= 0 && best >= iou) {
      used[best_i] = true;
      out[k] = Match::kTp;
      continue;
    }
    for (const auto& g : im.ignored) {
      if (LabelIou(dets[k], g, im.image.cols, im.image.rows) >= iou) out[k] = Match::kIgnored;
    }
  }
  return out;
}

const char* ToString(Match m) { return m == Match::kTp ? "tp" : m == Match::kFp ? "fp" : "ignored"; }

struct ScoredMatch {
  double score;
  Match m50, m30;
};

struct RocPoint {
  double threshold, rate50, fppi50, rate30, fppi30;
};

std::vector<RocPoint> DetectionRoc(std::vector<ScoredMatch> v, int gt, int images) {
  std::sort(v.begin(), v.end(), [](const ScoredMatch& a, const ScoredMatch& b) { return a.score > b.score; });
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

struct Candidate {
  doors::CueVector cues;
  bool door;
};

// Candidate-level ROC: (FPR, TPR) pairs as the threshold sweeps, and the equal error rate.
double CandidateEer(const std::vector<Candidate>& c, const std::function<double(const doors::CueVector&)>& score,
                    std::vector<std::array<double, 3>>* roc = nullptr) {
  std::vector<std::pair<double, bool>> v;
  int pos = 0, neg = 0;
  for (const auto& x : c) {
    v.emplace_back(score(x.cues), x.door);
    (x.door ? pos : neg) += 1;
  }
  if (pos == 0 || neg == 0) return std::nan("");
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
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

doors::DoorWeights LoadWeights(const fs::path& path, bool calibrated) {
  if (path.empty()) return doors::DefaultDoorWeights(calibrated);
  return doors::ReadDoorWeights(path);
}


std::string Fmt(double v) { return FormatNumber(v, 6); }

}  // namespace

bool DoorEvalOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& e) {
    if (error) *error = e;
    return false;
  };
  if (split != "train" && split != "test" && split != "all") return fail("--split: train, test or all");
  if (calibration != "calibrated" && calibration != "uncalibrated" && calibration != "both") {
    return fail("--calibration: calibrated, uncalibrated or both");
  }
  if (methods.empty()) return fail("--method: no method");
  for (const auto& m : methods) {
    if (m != "adaboost" && m != "mcmc" && m != "ddmcmc" && m != "ddmcmc_90") {
      return fail("--method: unknown method '" + m + "' (adaboost, mcmc, ddmcmc, ddmcmc_90, all)");
    }
  }
  if (sim_n < 1) return fail("--sim-n must be >= 1");
  if (max_width_px < 64) return fail("--max-width must be >= 64");
  if (convergence_images < 1 || convergence_iterations < 10) return fail("convergence: images >= 1, iterations >= 10");
  return true;
}

std::string DoorEvalResult::BriefReport() const {
  std::string s;
  for (const auto& m : methods) {
    s += fmt::format("{}: {} of {} doors (rate {:.3f}, IoU 0.3: {:.3f}), {:.3f} false positives per image, {:.1f} images/s\n",
                     m.method, m.tp, m.gt_doors, m.detection_rate, m.detection_rate_iou30, m.fp_per_image, m.fps);
  }
  s += fmt::format("candidate-level EER {:.3f}", candidate_eer);
  return s;
}

DoorEvalResult RunDoorEval(const DoorEvalOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw std::invalid_argument(error);
  EnsureOutputDir(out_dir);
  cv::setNumThreads(1);  // timings are for one core
  fs::path db = o.db;
  if (db.empty()) {
    db = out_dir / "db";
    sim::DoorDbOptions so;
    so.n = o.sim_n;
    so.seed = o.sim_seed;
    so.overwrite = true;
    so.progress = o.progress;
    sim::WriteDoorDb(so, db);
  }
  const DoorDataset ds = ReadDoorDataset(db, o.dataset);
  if (o.progress) {
    for (const auto& w : ds.warnings) *o.progress << "otsv: warning: " << w << "\n";
  }
  std::vector<const DoorImage*> items;
  for (const auto& im : ds.images) {
    if (InSplit(im.index, o.split)) items.push_back(&im);
    if (o.max_images > 0 && static_cast<int>(items.size()) >= o.max_images) break;
  }
  if (items.empty()) throw InputError(db, "no images in the '" + o.split + "' split");
  const bool calibrated = o.calibration != "uncalibrated" && ds.simulator;
  const doors::DoorWeights weights = LoadWeights(o.weights, calibrated);
  if (weights.calibrated != calibrated) {
    throw InputError(o.weights, std::string("weights trained ") + (weights.calibrated ? "with" : "without") +
                                    " the floor calibration, but this run is " +
                                    (calibrated ? "calibrated" : "uncalibrated"));
  }

  DoorEvalResult result;
  std::vector<std::string> method_names = o.methods;
  if (o.calibration == "both") method_names.push_back("ddmcmc_uncalibrated");
  const doors::DoorWeights uncal_weights =
      o.calibration == "both" ? doors::DefaultDoorWeights(false) : weights;

  CsvTable table51({"method", "true_positive", "false_positive", "gt_doors", "images", "threshold"});
  int skipped_images = 0;
  std::vector<Candidate> candidates;
  int gt_total = 0;
  for (const auto& im : items) gt_total += static_cast<int>(im->doors.size());

  for (std::size_t mi = 0; mi < method_names.size(); ++mi) {
    const std::string& method = method_names[mi];
    const bool uncal = method == "ddmcmc_uncalibrated";
    const doors::DoorWeights& w = uncal ? uncal_weights : weights;
    const doors::DetectorOptions dopt = doors::DetectorOptionsFor(uncal ? "ddmcmc" : method, o.detector);
    std::vector<std::string> det_header = {"image", "x_l", "x_r", "y_lt", "y_lb", "y_rt", "y_rb", "box_x0", "box_y0",
                                           "box_x1", "box_y1", "score", "match_iou50", "match_iou30"};
    for (std::size_t i = 0; i < doors::kNumCues; ++i) det_header.push_back(std::string(doors::CueName(i)));
    CsvTable dets(det_header);
    std::vector<ScoredMatch> scored;
    double seconds = 0, cpu_seconds = 0;
    Progress progress("eval doors " + method, items.size(), o.progress);
    int images = 0;
    for (const DoorImage* item : items) {
      LoadedImage im;
      doors::DoorScene scene;
      const auto t0 = Clock::now();
      const double c0 = ThreadCpuSeconds();
      try {
        im = Load(*item, ds, calibrated && !uncal, o.max_width_px);
        scene = doors::BuildDoorScene(im.image, im.calibration);
      } catch (const InputError& e) {
        // A corrupt image or one too small for the line detector: fatal, or with
        // --skip-bad one warning and a count.
        if (!o.dataset.skip_bad) throw InputError(item->image_path, e.what());
        if (mi == 0) {
          ++skipped_images;
          gt_total -= static_cast<int>(item->doors.size());  // a skipped image counts neither way
          if (o.progress) *o.progress << "otsv: warning: " << item->image_path.string() << ": " << e.what() << " (skipped)\n";
        }
        progress.Tick();
        continue;
      }
      doors::DetectorOptions per_image = dopt;
      per_image.seed = dopt.seed * 1000003u + static_cast<std::uint32_t>(item->index);
      const std::vector<DoorHypothesis> found = doors::DetectDoors(scene, w, per_image);
      seconds += Seconds(t0, Clock::now());
      cpu_seconds += ThreadCpuSeconds() - c0;
      ++images;
      const auto m50 = MatchDetections(found, im, 0.5);
      const auto m30 = MatchDetections(found, im, 0.3);
      for (std::size_t k = 0; k < found.size(); ++k) {
        const auto& d = found[k];
        std::vector<std::string> row = {im.name,         Fmt(d.x_l),      Fmt(d.x_r),      Fmt(d.y_lt),
                                        Fmt(d.y_lb),     Fmt(d.y_rt),     Fmt(d.y_rb),     Fmt(d.BoxX0()),
                                        Fmt(d.BoxY0()),  Fmt(d.BoxX1()),  Fmt(d.BoxY1()),  Fmt(d.score),
                                        ToString(m50[k]), ToString(m30[k])};
        for (double c : d.cues) row.push_back(FormatNumber(c, 3));
        dets.AddRow(row);
        scored.push_back({d.score, m50[k], m30[k]});
      }
      if (mi == 0) {
        // Candidate level (Fig. 5.20-5.23): every line pair, labelled by IoU with a door.
        for (DoorHypothesis c : doors::LinePairHypotheses(scene, {})) {
          double best = 0, best_ignored = 0;
          for (const auto& g : im.doors) best = std::max(best, LabelIou(c, g, im.image.cols, im.image.rows));
          for (const auto& g : im.ignored) best_ignored = std::max(best_ignored, LabelIou(c, g, im.image.cols, im.image.rows));
          if (best < 0.5 && best_ignored >= 0.5) continue;
          candidates.push_back({doors::ComputeCues(scene, c), best >= 0.5});
        }
      }
      progress.Tick();
    }
    dets.Write(out_dir / ("detections_" + method + ".csv"));
    const auto roc = DetectionRoc(scored, gt_total, images);
    CsvTable roc_csv({"threshold", "detection_rate_iou50", "fp_per_image_iou50", "detection_rate_iou30",
                      "fp_per_image_iou30"});
    for (const auto& p : roc) {
      roc_csv.AddRow({Fmt(p.threshold), Fmt(p.rate50), Fmt(p.fppi50), Fmt(p.rate30), Fmt(p.fppi30)});
    }
    roc_csv.Write(out_dir / ("roc_" + method + ".csv"));

    DoorMethodResult r;
    r.method = method;
    r.images = images;
    r.gt_doors = gt_total;
    r.operating_threshold = dopt.method == doors::DetectorMethod::kAdaboost && !w.stumps.empty() ? 0.5 : w.threshold;
    int tp30 = 0, fp30 = 0;
    for (const auto& s : scored) {
      if (s.score < r.operating_threshold) continue;
      r.tp += s.m50 == Match::kTp;
      r.fp += s.m50 == Match::kFp;
      tp30 += s.m30 == Match::kTp;
      fp30 += s.m30 == Match::kFp;
    }
    r.detection_rate = gt_total > 0 ? double(r.tp) / gt_total : 0;
    r.fp_per_image = double(r.fp) / std::max(1, images);
    r.detection_rate_iou30 = gt_total > 0 ? double(tp30) / gt_total : 0;
    r.fp_per_image_iou30 = double(fp30) / std::max(1, images);
    for (const auto& p : roc) {
      if (p.fppi50 <= 0.05) r.detection_rate_at_005_fppi = std::max(r.detection_rate_at_005_fppi, p.rate50);
    }
    r.fps = cpu_seconds > 0 ? images / cpu_seconds : 0;
    r.fps_wall = seconds > 0 ? images / seconds : 0;
    table51.AddRow({method, std::to_string(r.tp), std::to_string(r.fp), std::to_string(gt_total),
                    std::to_string(images), Fmt(r.operating_threshold)});
    result.methods.push_back(r);
  }
  table51.Write(out_dir / "table_5_1.csv");

  Summary& summary = result.summary;
  const std::string size = items.empty() ? "" : "";
  std::vector<std::array<double, 3>> roc;
  result.candidate_eer = CandidateEer(candidates, [&](const doors::CueVector& c) { return weights.Score(c); }, &roc);
  CsvTable cand({"threshold", "false_positive_rate", "true_positive_rate"});
  for (const auto& p : roc) cand.AddRow({Fmt(p[0]), Fmt(p[1]), Fmt(p[2])});
  cand.Write(out_dir / "candidates_roc.csv");
  int cand_pos = 0;
  for (const auto& c : candidates) cand_pos += c.door;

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
  summary.metrics["candidates"] = candidates.size();
  summary.metrics["candidates_doors"] = cand_pos;

  if (o.ablation) {
    CsvTable ab({"name", "cues", "eer"});
    for (std::size_t i = 0; i < doors::kNumCues; ++i) {
      const double e = CandidateEer(candidates, [&](const doors::CueVector& c) { return c[i]; });
      ab.AddRow({std::string(doors::CueSymbol(i)) + "_" + std::string(doors::CueName(i)),
                 std::string(doors::CueName(i)), Fmt(e)});
      summary.metrics["eer_single_" + std::string(doors::CueName(i))] = e;
    }
    // K1..K11: the cues in the order of their trained weights (Fig. 5.21-5.23).
    std::vector<std::size_t> order(doors::kNumCues);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return weights.weights[a] > weights.weights[b]; });
    for (std::size_t k = 1; k <= doors::kNumCues; ++k) {
      doors::DoorWeights wk = weights;
      std::string names;
      for (std::size_t j = 0; j < doors::kNumCues; ++j) {
        if (j >= k) wk.weights[order[j]] = 0;
        else names += (names.empty() ? "" : "+") + std::string(doors::CueName(order[j]));
      }
      if (k > 1 && weights.weights[order[k - 1]] <= 0) names += " (weight 0)";
      const double e = CandidateEer(candidates, [&](const doors::CueVector& c) {
        // With all chosen weights 0 the combination is the plain mean of the chosen cues.
        double t = 0;
        for (std::size_t j = 0; j < k; ++j) t += wk.weights[order[j]];
        if (t > 0) return wk.Score(c);
        double s = 0;
        for (std::size_t j = 0; j < k; ++j) s += c[order[j]];
        return s / k;
      });
      ab.AddRow({"K" + std::to_string(k), names, Fmt(e)});
      summary.metrics["eer_K" + std::to_string(k)] = e;
    }
    ab.Write(out_dir / "ablation.csv");
  }

  if (o.convergence) {
    // Fig. 5.14: best score against iteration, averaged over images with a door, for MCMC
    // and DDMCMC, weighted and unweighted; no early stop, no rejection stop.
    std::vector<const DoorImage*> conv;
    for (const DoorImage* it : items) {
      if (!it->doors.empty()) conv.push_back(it);
      if (static_cast<int>(conv.size()) >= o.convergence_images) break;
    }
    struct Variant {
      std::string name;
      doors::DetectorMethod method;
      bool weighted;
    };
    const std::vector<Variant> variants = {{"mcmc_weighted", doors::DetectorMethod::kMcmc, true},
                                           {"ddmcmc_weighted", doors::DetectorMethod::kDdmcmc, true},
                                           {"mcmc_unweighted", doors::DetectorMethod::kMcmc, false},
                                           {"ddmcmc_unweighted", doors::DetectorMethod::kDdmcmc, false}};
    const int n_it = o.convergence_iterations;
    std::map<std::string, std::vector<double>> mean;
    std::map<std::string, double> ms_per_it;
    for (const auto& v : variants) mean[v.name].assign(n_it, 0.0);
    for (const DoorImage* it : conv) {
      const LoadedImage im = Load(*it, ds, calibrated, o.max_width_px);
      const doors::DoorScene scene = doors::BuildDoorScene(im.image, im.calibration);
      for (const auto& v : variants) {
        doors::McmcOptions mo = o.detector.mcmc;
        mo.max_iterations = n_it;
        mo.max_consecutive_rejections = n_it + 1;
        mo.early_stop_fraction = 0;
        std::mt19937 rng(o.detector.seed * 7u + static_cast<std::uint32_t>(it->index));
        doors::ChainTrace trace;
        const doors::DoorWeights wv = v.weighted ? weights : doors::DoorWeights::Uniform(calibrated);
        const auto t0 = Clock::now();
        doors::RunChain(scene, wv, v.method, mo, {}, &rng, &trace);
        ms_per_it[v.name] += 1000.0 * Seconds(t0, Clock::now()) / n_it / conv.size();
        for (int k = 0; k < n_it; ++k) {
          const double b = k < static_cast<int>(trace.best_score.size()) ? trace.best_score[k] : trace.best_score.back();
          mean[v.name][k] += b / conv.size();
        }
      }
    }
    std::vector<std::string> header = {"iteration"};
    for (const auto& v : variants) header.push_back(v.name);
    CsvTable cv_csv(header);
    for (int k = 0; k < n_it; ++k) {
      std::vector<std::string> row = {std::to_string(k + 1)};
      for (const auto& v : variants) row.push_back(Fmt(mean[v.name][k]));
      cv_csv.AddRow(row);
    }
    cv_csv.Write(out_dir / "convergence.csv");
    auto first_reaching = [&](const std::vector<double>& t, double level) {
      for (int k = 0; k < n_it; ++k) {
        if (t[k] >= level) return k + 1;
      }
      return n_it + 1;
    };
    for (const auto& v : variants) {
      const auto& t = mean[v.name];
      const std::string short_name = v.name.substr(0, v.name.find('_'));
      const std::string suffix = v.weighted ? short_name : v.name;
      summary.metrics["iters_to_90pct_" + suffix] = first_reaching(t, 0.9 * t.back());
      summary.metrics["iters_to_100pct_" + suffix] = first_reaching(t, t.back() - 1e-12);
      summary.metrics["final_score_" + v.name] = t.back();
      summary.metrics["ms_to_90pct_" + suffix] = first_reaching(t, 0.9 * t.back()) * ms_per_it[v.name];
      summary.metrics["ms_to_100pct_" + suffix] = first_reaching(t, t.back() - 1e-12) * ms_per_it[v.name];
      summary.timing["ms_per_iteration_" + v.name] = ms_per_it[v.name];
    }
    summary.metrics["iters_ddmcmc_to_mcmc_final"] =
        first_reaching(mean["ddmcmc_weighted"], mean["mcmc_weighted"].back());
    summary.metrics["convergence_images"] = conv.size();
  }

  const cv::Size sz = Load(*items.front(), ds, false, o.max_width_px).image.size();
  for (const auto& r : result.methods) {
    summary.timing[fmt::format("fps_{}_{}x{}", r.method, sz.width, sz.height)] = r.fps;
    summary.timing[fmt::format("fps_wall_{}_{}x{}", r.method, sz.width, sz.height)] = r.fps_wall;
  }
  summary.config = {{"db", db.string()},
                    {"simulator", ds.simulator},
                    {"split", o.split},
                    {"states", o.dataset.states},
                    {"door_classes", o.dataset.door_classes},
                    {"calibration", o.calibration},
                    {"calibrated", calibrated},
                    {"weights", o.weights.empty() ? std::string("default (shipped)") : o.weights.string()},
                    {"weights_threshold", weights.threshold},
                    {"max_doors", o.detector.max_doors},
                    {"max_iterations", o.detector.mcmc.max_iterations},
                    {"max_consecutive_rejections", o.detector.mcmc.max_consecutive_rejections},
                    {"temperature", o.detector.mcmc.temperature},
                    {"seed", o.detector.seed},
                    {"max_width_px", o.max_width_px},
                    {"skipped_items", ds.skipped},
                    {"skipped_images", skipped_images},
                    {"threads", 1}};
  if (o.db.empty()) summary.config["generated_db"] = {{"n", o.sim_n}, {"seed", o.sim_seed}};
  WriteSummary(out_dir, summary);
  return result;
}

DoorTrainResult TrainDoorWeights(const DoorTrainOptions& o, const fs::path& out_weights) {
  fs::path db = o.db;
  std::optional<fs::path> temp;
  if (db.empty()) {
    temp = fs::temp_directory_path() / fmt::format("otsv_train_doors_{}_{}", o.sim_seed, ::getpid());
    sim::DoorDbOptions so;
    so.n = o.sim_n;
    so.seed = o.sim_seed;
    so.overwrite = true;
    so.progress = o.progress;
    sim::WriteDoorDb(so, *temp);
    db = *temp;
  }
  const DoorDataset ds = ReadDoorDataset(db, o.dataset);
  const bool calibrated = o.calibrated && ds.simulator;
  std::vector<doors::TrainingSample> samples;
  int images = 0;
  std::vector<const DoorImage*> items;
  for (const auto& im : ds.images) {
    if (InSplit(im.index, o.split)) items.push_back(&im);
  }
  Progress progress("train doors", items.size(), o.progress);
  for (const DoorImage* item : items) {
    const LoadedImage im = Load(*item, ds, calibrated, o.max_width_px);
    const doors::DoorScene scene = doors::BuildDoorScene(im.image, im.calibration);
    std::vector<DoorHypothesis> gt;
    for (const auto& d : im.doors) {
      if (d.model) gt.push_back(*d.model);
    }
    auto s = doors::CollectTrainingSamples(scene, gt, o.samples, static_cast<std::uint32_t>(item->index));
    samples.insert(samples.end(), s.begin(), s.end());
    ++images;
    progress.Tick();
  }
  DoorTrainResult r;
  r.images = images;
  auto count = [&] {
    r.positives = r.negatives = 0;
    for (const auto& s : samples) (s.door ? r.positives : r.negatives) += 1;
    if (r.positives == 0 || r.negatives == 0) {
      throw InputError(db, "training needs doors and non-doors; the '" + o.split + "' split has " +
                               std::to_string(r.positives) + " door and " + std::to_string(r.negatives) +
                               " non-door samples");
    }
  };
  count();
  r.weights = doors::TrainAdaboost(samples, o.adaboost, calibrated);
  int mined = 0;
  for (int round = 0; round < o.mining_rounds; ++round) {
    Progress mining("train doors: hard negatives", (items.size() + o.mining_stride - 1) / o.mining_stride, o.progress);
    for (std::size_t k = 0; k < items.size(); k += o.mining_stride) {
      const LoadedImage im = Load(*items[k], ds, calibrated, o.max_width_px);
      const doors::DoorScene scene = doors::BuildDoorScene(im.image, im.calibration);
      doors::DetectorOptions d;
      d.method = doors::DetectorMethod::kDdmcmc;
      d.min_score = 0;
      d.seed = 7919u * (round + 1) + static_cast<std::uint32_t>(items[k]->index);
      for (const auto& h : doors::DetectDoors(scene, r.weights, d)) {
        double best = 0;
        for (const auto& g : im.doors) best = std::max(best, LabelIou(h, g, im.image.cols, im.image.rows));
        for (const auto& g : im.ignored) best = std::max(best, LabelIou(h, g, im.image.cols, im.image.rows));
        if (best < o.samples.negative_iou) {
          samples.push_back({h.cues, false});
          ++mined;
        }
      }
      mining.Tick();
    }
    count();
    r.weights = doors::TrainAdaboost(samples, o.adaboost, calibrated);
  }
  if (temp) fs::remove_all(*temp);
  nlohmann::json training = {{"db", o.db.empty() ? std::string("generated") : o.db.string()},
                             {"split", o.split},
                             {"images", images},
                             {"positives", r.positives},
                             {"negatives", r.negatives},
                             {"rounds", o.adaboost.rounds},
                             {"mining_rounds", o.mining_rounds},
                             {"mining_stride", o.mining_stride},
                             {"mined_negatives", mined},
                             {"command", o.command_line}};
  if (o.db.empty()) training["generated_db"] = {{"n", o.sim_n}, {"seed", o.sim_seed}};
  r.weights.training_json = training.dump();
  doors::WriteDoorWeights(out_weights, r.weights);
  return r;
}

}  // namespace otsv::eval
