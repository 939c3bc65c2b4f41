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

#include "doors_parts.h"
#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/doors/default_weights.h"
#include "otsv/eval/parallel.h"
#include "otsv/image/image_io.h"
#include "otsv/sim/door_db.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using doors::DoorHypothesis;
using door_parts::Candidate;
using door_parts::ConvergenceTrace;
using door_parts::DoorEvalParts;
using door_parts::DoorEvalSetup;
using door_parts::Example;
using door_parts::Match;
using door_parts::ScoredMatch;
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

// Greedy one-to-one matching in order of score (stable under raising the threshold).
// `matched` (optional) receives which labelled doors a detection took.
std::vector<Match> MatchDetections(const std::vector<DoorHypothesis>& dets, const LoadedImage& im, double iou,
                                   std::vector<bool>* matched = nullptr) {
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
  if (matched) *matched = used;
  return out;
}

const char* ToString(Match m) { return m == Match::kTp ? "tp" : m == Match::kFp ? "fp" : "ignored"; }

doors::DoorWeights LoadWeights(const fs::path& path, bool calibrated) {
  if (path.empty()) return doors::DefaultDoorWeights(calibrated);
  return doors::ReadDoorWeights(path);
}

std::string Fmt(double v) { return FormatNumber(v, 6); }

// The detections above the operating threshold on one image, for examples/.
struct ExampleDraft {
  std::vector<DoorHypothesis> found;  // above the threshold
  std::vector<Match> matches;
  std::vector<bool> matched;          // per labelled door
  int tp = 0, fp = 0, missed = 0;
};

ExampleDraft MakeDraft(const std::vector<DoorHypothesis>& found, const LoadedImage& im, double threshold) {
  ExampleDraft d;
  for (const auto& h : found) {
    if (h.score >= threshold) d.found.push_back(h);
  }
  d.matches = MatchDetections(d.found, im, 0.5, &d.matched);
  for (Match m : d.matches) {
    d.tp += m == Match::kTp;
    d.fp += m == Match::kFp;
  }
  d.missed = static_cast<int>(std::count(d.matched.begin(), d.matched.end(), false));
  return d;
}

// The image at twice its size: true positives green, false positives red, detections of
// doors that count neither way grey, labelled doors that no detection found blue (BGR).
cv::Mat DrawExample(const LoadedImage& im, const ExampleDraft& d) {
  constexpr double kScale = 2.0;
  cv::Mat out;
  cv::resize(im.image, out, cv::Size(), kScale, kScale, cv::INTER_NEAREST);
  auto p = [&](double x, double y) { return cv::Point(cvRound(kScale * (x + 0.5)), cvRound(kScale * (y + 0.5))); };
  for (std::size_t i = 0; i < im.doors.size(); ++i) {
    if (d.matched[i]) continue;
    const DoorLabel& g = im.doors[i];
    cv::rectangle(out, cv::Point(cvRound(kScale * g.x0), cvRound(kScale * g.y0)),
                  cv::Point(cvRound(kScale * g.x1), cvRound(kScale * g.y1)), cv::Scalar(255, 80, 0), 2);
  }
  for (std::size_t k = 0; k < d.found.size(); ++k) {
    const DoorHypothesis& h = d.found[k];
    const cv::Scalar c = d.matches[k] == Match::kTp   ? cv::Scalar(0, 200, 0)
                         : d.matches[k] == Match::kFp ? cv::Scalar(0, 0, 255)
                                                      : cv::Scalar(160, 160, 160);
    // The door model of Sec. 5.1: two vertical lines and the top and bottom edges.
    const std::vector<cv::Point> quad = {p(h.x_l, h.y_lt), p(h.x_r, h.y_rt), p(h.x_r, h.y_rb), p(h.x_l, h.y_lb)};
    cv::polylines(out, quad, true, c, 2);
    cv::putText(out, FormatNumber(h.score, 2), p(h.x_l, h.y_lt) + cv::Point(3, 14), cv::FONT_HERSHEY_SIMPLEX, 0.45, c,
                1);
  }
  return out;
}

// Everything one image gives, for every method.
struct ImageResult {
  bool skipped = false;
  std::string error;        // the InputError's message when skipped
  DoorEvalParts part;       // this image's; no examples
  std::optional<ExampleDraft> draft;  // of the example method
};

// The chains of Fig. 5.14 on one image: no early stop, no rejection stop.
ConvergenceTrace TraceConvergence(const doors::DoorScene& scene, const doors::DoorWeights& weights, bool calibrated,
                                  const DoorEvalOptions& o, int index) {
  ConvergenceTrace trace;
  const int n_it = o.convergence_iterations;
  for (const auto& v : door_parts::kConvergenceVariants) {
    doors::McmcOptions mo = o.detector.mcmc;
    mo.max_iterations = n_it;
    mo.max_consecutive_rejections = n_it + 1;
    mo.early_stop_fraction = 0;
    std::mt19937 rng(o.detector.seed * 7u + static_cast<std::uint32_t>(index));
    doors::ChainTrace chain;
    const doors::DoorWeights wv = v.weighted ? weights : doors::DoorWeights::Uniform(calibrated);
    const auto t0 = Clock::now();
    doors::RunChain(scene, wv, v.ddmcmc ? doors::DetectorMethod::kDdmcmc : doors::DetectorMethod::kMcmc, mo, {},
                    &rng, &chain);
    trace.seconds.push_back(Seconds(t0, Clock::now()));
    std::vector<double> best(static_cast<std::size_t>(n_it));
    for (int k = 0; k < n_it; ++k) {
      best[k] = k < static_cast<int>(chain.best_score.size()) ? chain.best_score[k] : chain.best_score.back();
    }
    trace.best.push_back(std::move(best));
  }
  return trace;
}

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
  if (jobs < 1) return fail("--jobs must be >= 1");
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
  std::vector<const DoorImage*> all_items;
  for (const auto& im : ds.images) {
    if (InSplit(im.index, o.split)) all_items.push_back(&im);
    if (o.max_images > 0 && static_cast<int>(all_items.size()) >= o.max_images) break;
  }
  if (all_items.empty()) throw InputError(db, "no images in the '" + o.split + "' split");
  const bool calibrated = o.calibration != "uncalibrated" && ds.simulator;
  const doors::DoorWeights weights = LoadWeights(o.weights, calibrated);
  if (weights.calibrated != calibrated) {
    throw InputError(o.weights, std::string("weights trained ") + (weights.calibrated ? "with" : "without") +
                                    " the floor calibration, but this run is " +
                                    (calibrated ? "calibrated" : "uncalibrated"));
  }
  doors::RequireVerifier(o.detector, weights, o.weights.empty() ? fs::path("the built-in weights") : o.weights);

  DoorEvalSetup setup;
  setup.methods = o.methods;
  if (o.calibration == "both") setup.methods.push_back("ddmcmc_uncalibrated");
  const doors::DoorWeights uncal_weights = o.calibration == "both" ? doors::DefaultDoorWeights(false) : weights;
  std::vector<doors::DetectorOptions> detector_options;
  for (const std::string& method : setup.methods) {
    const bool uncal = method == "ddmcmc_uncalibrated";
    const doors::DoorWeights& w = uncal ? uncal_weights : weights;
    detector_options.push_back(doors::DetectorOptionsFor(uncal ? "ddmcmc" : method, o.detector));
    setup.thresholds.push_back(doors::OperatingThreshold(detector_options.back(), w));
  }
  for (const char* m : {"ddmcmc_90", "ddmcmc", "mcmc", "adaboost"}) {
    if (std::find(setup.methods.begin(), setup.methods.end(), m) != setup.methods.end()) {
      setup.example_method = m;
      break;
    }
  }
  const std::size_t example_index =
      std::find(setup.methods.begin(), setup.methods.end(), setup.example_method) - setup.methods.begin();
  setup.weights = weights;
  setup.ablation = o.ablation;
  setup.convergence = o.convergence;
  setup.convergence_iterations = o.convergence_iterations;
  // Fig. 5.14's images: the first with a door, of the whole run (shards included).
  std::vector<bool> convergence_item(all_items.size(), false);
  if (o.convergence) {
    for (std::size_t i = 0; i < all_items.size() && setup.convergence_images < o.convergence_images; ++i) {
      if (all_items[i]->doors.empty()) continue;
      convergence_item[i] = true;
      ++setup.convergence_images;
    }
  }
  setup.image_size = Load(*all_items.front(), ds, false, o.max_width_px).image.size();

  // examples/ holds this run's drawings only (not those of an earlier run into --out).
  fs::remove_all(out_dir / "examples");
  fs::create_directories(out_dir / "examples");

  // This run's block of the images.
  const std::size_t begin = o.shard.BlockBegin(all_items.size()), end = o.shard.BlockEnd(all_items.size());
  std::vector<ImageResult> results(end - begin);
  Progress progress("eval doors", results.size(), o.progress);
  const std::vector<std::string> failures = RunTasks(
      results.size(), o.jobs,
      [&](std::size_t k) {
        const std::size_t i = begin + k;
        const DoorImage& item = *all_items[i];
        ImageResult& res = results[k];
        // One scene per calibration (ddmcmc_uncalibrated uses the uncalibrated one), timed
        // once and counted in every method that uses it.
        struct Built {
          LoadedImage im;
          doors::DoorScene scene;
          double cpu_s = 0, wall_s = 0;
        };
        std::map<bool, Built> built;
        auto scene_for = [&](bool use_calibration) -> const Built& {
          auto it = built.find(use_calibration);
          if (it != built.end()) return it->second;
          Built b;
          const auto t0 = Clock::now();
          const double c0 = ThreadCpuSeconds();
          b.im = Load(item, ds, use_calibration, o.max_width_px);
          b.scene = doors::BuildDoorScene(b.im.image, b.im.calibration, o.scene);
          b.cpu_s = ThreadCpuSeconds() - c0;
          b.wall_s = Seconds(t0, Clock::now());
          return built.emplace(use_calibration, std::move(b)).first->second;
        };
        try {
          scene_for(calibrated);
          if (o.calibration == "both") scene_for(false);
        } catch (const InputError& e) {
          // A corrupt image or one too small for the line detector: fatal, or with
          // --skip-bad one warning and a count.
          res.skipped = true;
          res.error = InputError(item.image_path, e.what()).what();
          return;
        }
        for (std::size_t mi = 0; mi < setup.methods.size(); ++mi) {
          const bool uncal = setup.methods[mi] == "ddmcmc_uncalibrated";
          const Built& b = scene_for(calibrated && !uncal);
          const LoadedImage& im = b.im;
          doors::DetectorOptions per_image = detector_options[mi];
          per_image.seed = detector_options[mi].seed * 1000003u + static_cast<std::uint32_t>(item.index);
          const auto t0 = Clock::now();
          const double c0 = ThreadCpuSeconds();
          const std::vector<DoorHypothesis> found = doors::DetectDoors(b.scene, uncal ? uncal_weights : weights, per_image);
          door_parts::MethodPart part;
          part.images = 1;
          part.cpu_s = b.cpu_s + ThreadCpuSeconds() - c0;
          part.wall_s = b.wall_s + Seconds(t0, Clock::now());
          const auto m50 = MatchDetections(found, im, 0.5);
          const auto m30 = MatchDetections(found, im, 0.3);
          for (std::size_t k2 = 0; k2 < found.size(); ++k2) {
            const auto& d = found[k2];
            std::vector<std::string> row = {im.name,          Fmt(d.x_l),       Fmt(d.x_r),     Fmt(d.y_lt),
                                            Fmt(d.y_lb),      Fmt(d.y_rt),      Fmt(d.y_rb),    Fmt(d.BoxX0()),
                                            Fmt(d.BoxY0()),   Fmt(d.BoxX1()),   Fmt(d.BoxY1()), Fmt(d.score),
                                            ToString(m50[k2]), ToString(m30[k2])};
            for (double c : d.cues) row.push_back(FormatNumber(c, 3));
            part.rows.push_back(std::move(row));
            part.scored.push_back({d.score, m50[k2], m30[k2]});
          }
          res.part.methods.push_back(std::move(part));
          if (mi == example_index) res.draft = MakeDraft(found, im, setup.thresholds[mi]);
        }
        // Candidate level (Fig. 5.20-5.23): every line pair, labelled by IoU with a door.
        const Built& b = scene_for(calibrated);
        for (DoorHypothesis c : doors::LinePairHypotheses(b.scene, {})) {
          double best = 0, best_ignored = 0;
          for (const auto& g : b.im.doors) best = std::max(best, LabelIou(c, g, b.im.image.cols, b.im.image.rows));
          for (const auto& g : b.im.ignored) {
            best_ignored = std::max(best_ignored, LabelIou(c, g, b.im.image.cols, b.im.image.rows));
          }
          if (best < 0.5 && best_ignored >= 0.5) continue;
          res.part.candidates.push_back({doors::ComputeCues(b.scene, c), best >= 0.5});
        }
        if (convergence_item[i]) res.part.convergence.push_back(TraceConvergence(b.scene, weights, calibrated, o, item.index));
        res.part.gt_doors = static_cast<int>(item.doors.size());
      },
      &progress);

  // In image order: the first fatal error, the skipped images' warnings, the parts.
  DoorEvalParts parts;
  parts.methods.resize(setup.methods.size());
  std::map<std::string, int> per_category;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const DoorImage& item = *all_items[begin + k];
    if (!failures[k].empty()) throw std::runtime_error(fmt::format("{}: {}", item.image_path.string(), failures[k]));
    ImageResult& res = results[k];
    if (res.skipped) {
      if (!o.dataset.skip_bad) throw InputError(res.error);
      if (convergence_item[begin + k]) throw InputError(res.error + " (an image of --convergence)");
      ++parts.skipped_images;
      if (o.progress) *o.progress << "otsv: warning: " << res.error << " (skipped)\n";
      continue;
    }
    parts.Append(std::move(res.part));
    if (res.draft) {
      const ExampleDraft& d = *res.draft;
      const std::string file = "examples/" + setup.example_method + "_" + item.image_path.stem().string() + ".png";
      const std::pair<const char*, bool> categories[] = {
          {"false_positive", d.fp > 0}, {"missed", d.missed > 0}, {"hit", d.tp > 0 && d.fp == 0 && d.missed == 0}};
      bool drawn = false;
      for (const auto& [category, in] : categories) {
        if (!in || per_category[category] >= door_parts::kExamplesPerCategory) continue;
        ++per_category[category];
        parts.examples.push_back({file, item.image_path.filename().string(), category, d.tp, d.fp, d.missed});
        if (!drawn) {
          const bool uncal = setup.example_method == "ddmcmc_uncalibrated";
          image::WriteImage(out_dir / file, DrawExample(Load(item, ds, calibrated && !uncal, o.max_width_px), d));
          drawn = true;
        }
      }
    }
  }

  setup.config = {{"db", o.db.empty() ? std::string("generated") : db.string()},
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
                  {"confidence", doors::ToString(o.detector.confidence)},
                  {"min_vote", o.detector.min_vote},
                  {"colour_edges", o.scene.colour_edges},
                  {"seed", o.detector.seed},
                  {"max_width_px", o.max_width_px},
                  {"max_images", o.max_images},
                  {"ablation", o.ablation},
                  {"convergence", o.convergence},
                  {"convergence_images", o.convergence_images},
                  {"convergence_iterations", o.convergence_iterations},
                  {"skipped_items", ds.skipped},
                  {"jobs", o.jobs},
                  {"threads_per_image", 1}};
  if (o.db.empty()) setup.config["generated_db"] = {{"n", o.sim_n}, {"seed", o.sim_seed}, {"folder", "db"}};
  if (!o.shard.All()) setup.config["shard"] = o.shard.ToString();
  DoorEvalResult result = door_parts::FinishDoorEval(setup, parts, out_dir);
  if (!o.shard.All()) door_parts::WriteShardState(setup, parts, out_dir);
  WriteSummary(out_dir, result.summary);
  return result;
}

DoorTrainResult TrainDoorWeights(const DoorTrainOptions& o, const fs::path& out_weights) {
  fs::path db = o.db;
  // The generated database goes when training ends, also by an error.
  struct RemoveOnExit {
    fs::path dir;
    ~RemoveOnExit() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } temp;
  if (db.empty()) {
    temp.dir = fs::temp_directory_path() / fmt::format("otsv_train_doors_{}_{}", o.sim_seed, ::getpid());
    sim::DoorDbOptions so;
    so.n = o.sim_n;
    so.seed = o.sim_seed;
    so.overwrite = true;
    so.progress = o.progress;
    sim::WriteDoorDb(so, temp.dir);
    db = temp.dir;
  }
  const DoorDataset ds = ReadDoorDataset(db, o.dataset);
  const bool calibrated = o.calibrated && ds.simulator;
  std::vector<const DoorImage*> items;
  for (const auto& im : ds.images) {
    if (InSplit(im.index, o.split)) items.push_back(&im);
  }
  DoorTrainResult r;
  r.images = static_cast<int>(items.size());
  // DDMCMC with the current weights on every stride-th training image, one scene per image
  // and a run per early stop (seeded by round_seed and the image; min_score and each of
  // early_stops as DetectorOptions' min_score and early_stop_fraction); `take` sees each
  // run's detections with the index of its early stop.
  auto detect_all = [&](const std::string& what, std::size_t stride, std::uint32_t round_seed, double min_score,
                        const std::vector<double>& early_stops, const auto& take) {
    Progress p("train doors: " + what, (items.size() + stride - 1) / stride, o.progress);
    for (std::size_t k = 0; k < items.size(); k += stride) {
      const LoadedImage im = Load(*items[k], ds, calibrated, o.max_width_px);
      const doors::DoorScene scene = doors::BuildDoorScene(im.image, im.calibration, o.scene);
      for (std::size_t e = 0; e < early_stops.size(); ++e) {
        doors::DetectorOptions d;
        d.method = doors::DetectorMethod::kDdmcmc;
        d.min_score = min_score;
        d.mcmc.early_stop_fraction = early_stops[e];
        d.seed = 7919u * round_seed + static_cast<std::uint32_t>(items[k]->index);
        take(im, doors::DetectDoors(scene, r.weights, d), e);
      }
      p.Tick();
    }
  };
  // A training record's fields that say what it was trained on and how.
  auto record = [&](nlohmann::json fields) {
    fields["db"] = o.db.empty() ? std::string("generated") : o.db.string();
    fields["split"] = o.split;
    fields["images"] = r.images;
    fields["command"] = o.command_line;
    fields["colour_edges"] = o.scene.colour_edges;
    if (o.db.empty()) fields["generated_db"] = {{"n", o.sim_n}, {"seed", o.sim_seed}};
    return fields;
  };

  nlohmann::json training;
  if (!o.base_weights.empty()) {
    // Only the verifier: the cue weights, stumps and their record are the base file's.
    r.weights = doors::ReadDoorWeights(o.base_weights);
    if (r.weights.calibrated != calibrated) {
      throw InputError(o.base_weights, std::string("trained ") + (r.weights.calibrated ? "with" : "without") +
                                           " the floor calibration, but this training is " +
                                           (calibrated ? "calibrated" : "uncalibrated"));
    }
    training = nlohmann::json::parse(r.weights.training_json);
  } else {
    std::vector<doors::TrainingSample> samples;
    Progress progress("train doors", items.size(), o.progress);
    for (const DoorImage* item : items) {
      const LoadedImage im = Load(*item, ds, calibrated, o.max_width_px);
      const doors::DoorScene scene = doors::BuildDoorScene(im.image, im.calibration, o.scene);
      std::vector<DoorHypothesis> gt;
      for (const auto& d : im.doors) {
        if (d.model) gt.push_back(*d.model);
      }
      auto s = doors::CollectTrainingSamples(scene, gt, o.samples, static_cast<std::uint32_t>(item->index));
      samples.insert(samples.end(), s.begin(), s.end());
      progress.Tick();
    }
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
      detect_all("hard negatives", o.mining_stride, static_cast<std::uint32_t>(round + 1), 0.0, {0.0},
                 [&](const LoadedImage& im, const std::vector<DoorHypothesis>& found, std::size_t) {
                   for (const auto& h : found) {
                     double best = 0;
                     for (const auto& g : im.doors) best = std::max(best, LabelIou(h, g, im.image.cols, im.image.rows));
                     for (const auto& g : im.ignored) {
                       best = std::max(best, LabelIou(h, g, im.image.cols, im.image.rows));
                     }
                     if (best < o.samples.negative_iou) {
                       samples.push_back({h.cues, false});
                       ++mined;
                     }
                   }
                 });
      count();
      r.weights = doors::TrainAdaboost(samples, o.adaboost, calibrated);
    }
    training = record({{"positives", r.positives},
                       {"negatives", r.negatives},
                       {"rounds", o.adaboost.rounds},
                       {"mining_rounds", o.mining_rounds},
                       {"mining_stride", o.mining_stride},
                       {"mined_negatives", mined}});
  }

  // The verifier (weights.h): the final weights' own detections, with the detector's
  // defaults (the eval's), by full maximisation and with the 90%-maximised stop (which it
  // ranks too: its chains end on less converged hypotheses), labelled as the eval matches
  // them at IoU 0.5 (one-to-one, in order of E); those on doors that count neither way are
  // left out.
  r.weights.verifier = {};
  if (o.verifier.rounds > 0) {
    const double ninety = doors::DetectorOptionsFor("ddmcmc_90", {}).mcmc.early_stop_fraction;
    // Per early stop, so that the samples keep the order of one stop's images after the other's.
    std::vector<std::vector<doors::CueVector>> cues_by_stop(2);
    std::vector<std::vector<bool>> door_by_stop(2);
    detect_all("verifier", 1, 0, -1.0, {0.0, ninety},
               [&](const LoadedImage& im, const std::vector<DoorHypothesis>& found, std::size_t stop) {
                 const auto matches = MatchDetections(found, im, 0.5);
                 for (std::size_t k = 0; k < found.size(); ++k) {
                   if (matches[k] == Match::kIgnored) continue;
                   cues_by_stop[stop].push_back(found[k].cues);
                   door_by_stop[stop].push_back(matches[k] == Match::kTp);
                 }
               });
    std::vector<doors::CueVector> cues = std::move(cues_by_stop[0]);
    cues.insert(cues.end(), cues_by_stop[1].begin(), cues_by_stop[1].end());
    std::vector<bool> door = std::move(door_by_stop[0]);
    door.insert(door.end(), door_by_stop[1].begin(), door_by_stop[1].end());
    r.verifier_doors = static_cast<int>(std::count(door.begin(), door.end(), true));
    r.verifier_non_doors = static_cast<int>(door.size()) - r.verifier_doors;
    if (r.verifier_doors == 0 || r.verifier_non_doors == 0) {
      throw InputError(db, "the verifier needs detections on doors and off them; DDMCMC made " +
                               std::to_string(r.verifier_doors) + " and " + std::to_string(r.verifier_non_doors) +
                               " on the '" + o.split + "' split (--verifier-rounds 0 trains none)");
    }
    r.weights.verifier = doors::TrainBoostedTrees(cues, door, o.verifier);
    const nlohmann::json verifier = record({{"model", "gradient-boosted trees"},
                                            {"rounds", o.verifier.rounds},
                                            {"depth", o.verifier.depth},
                                            {"learning_rate", o.verifier.learning_rate},
                                            {"min_samples_leaf", o.verifier.min_samples_leaf},
                                            {"doors", r.verifier_doors},
                                            {"non_doors", r.verifier_non_doors}});
    training["verifier"] = verifier;
  } else {
    training.erase("verifier");
  }
  r.weights.training_json = training.dump();
  doors::WriteDoorWeights(out_weights, r.weights);
  return r;
}

}  // namespace otsv::eval
