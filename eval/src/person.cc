#include "otsv/eval/person.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <ostream>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/datasets/otb_sequence.h"
#include "otsv/eval/parallel.h"
#include "otsv/eval/tracking_metrics.h"
#include "otsv/image/image_io.h"
#include "otsv/io/logged_run.h"
#include "otsv/sim/person_sequence.h"
#include "person_baselines.h"

namespace otsv::eval {
namespace fs = std::filesystem;

std::vector<std::string> PersonBaselineNames() { return {"camshift", "kcf", "csrt"}; }

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool CheckBaselines(const std::vector<std::string>& names, std::string* error) {
  const std::vector<std::string> known = PersonBaselineNames();
  for (const std::string& n : names) {
    if (std::find(known.begin(), known.end(), n) == known.end()) {
      if (error) *error = "unknown baseline '" + n + "' (camshift, kcf, csrt)";
      return false;
    }
  }
  return true;
}

// One tracker's boxes over a sequence and the time its updates took.
struct TrackerRun {
  std::string name;
  std::vector<std::optional<cv::Rect2d>> boxes;
  double seconds = 0;  // 0: not timed by us (stored results)
  double fps_reported = 0;  // stored results: the authors' figure
};

TrackerRun RunBaseline(const std::string& name, const std::vector<cv::Mat>& bgr, const cv::Rect2d& init) {
  TrackerRun run{name, {}, 0, 0};
  std::unique_ptr<BaselineTracker> t = MakeBaselineTracker(name);
  const auto t0 = Clock::now();
  t->Init(bgr.front(), init);
  run.boxes.push_back(init);
  for (std::size_t i = 1; i < bgr.size(); ++i) run.boxes.push_back(t->Update(bgr[i]));
  run.seconds = Seconds(t0);
  return run;
}

std::optional<cv::Rect2d> BoxOf(const person::BsfsFrame& f) {
  if (!f.track.found || f.track.box.area() <= 0) return std::nullopt;
  return f.track.box;
}

// Scores every run against the truth, adds rows to the tables and metrics to `metrics`.
void ScoreRuns(const std::string& sequence, const std::vector<cv::Rect2d>& truth, const std::vector<TrackerRun>& runs,
               CsvTable* trackers, CsvTable* frames, nlohmann::json* metrics) {
  for (const TrackerRun& r : runs) {
    const TrackingScores s = ScoreTracking(truth, r.boxes);
    const double fps = r.seconds > 0 ? static_cast<double>(r.boxes.size()) / r.seconds : r.fps_reported;
    std::string key = r.name;
    std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return std::tolower(c); });
    (*metrics)["precision_20px_" + key] = s.precision_20px;
    (*metrics)["precision_50px_" + key] = s.precision_50px;
    (*metrics)["success_auc_" + key] = s.success_auc;
    (*metrics)["frames_until_lost_" + key] = s.frames_until_lost;
    (*metrics)["mean_centre_error_px_" + key] = s.mean_centre_error_px;
    (*metrics)["fps_" + key] = fps;
    trackers->AddRow({sequence, key, std::to_string(s.frames_scored), FormatNumber(s.precision_20px),
                      FormatNumber(s.precision_50px), FormatNumber(s.success_auc), std::to_string(s.frames_until_lost),
                      FormatNumber(s.mean_centre_error_px), FormatNumber(fps), r.seconds > 0 ? "measured" : "reported"});
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const std::optional<cv::Rect2d>& b = r.boxes[i];
      const bool gt = truth[i].area() > 0;
      frames->AddRow({sequence, std::to_string(i), key, b ? FormatNumber(b->x) : "", b ? FormatNumber(b->y) : "",
                      b ? FormatNumber(b->width) : "", b ? FormatNumber(b->height) : "",
                      b && gt ? FormatNumber(CentreError(truth[i], *b)) : "", b && gt ? FormatNumber(Iou(truth[i], *b)) : ""});
    }
  }
}

CsvTable TrackersTable() {
  return CsvTable({"sequence", "tracker", "frames", "precision_20px", "precision_50px", "success_auc",
                   "frames_until_lost", "mean_centre_error_px", "fps", "fps_source"});
}
CsvTable FramesTable() { return CsvTable({"sequence", "frame", "tracker", "x", "y", "w", "h", "centre_error_px", "iou"}); }

std::size_t CameraIndex(const io::LoggedRun& run, const std::string& name) {
  for (std::size_t i = 0; i < run.info.cameras.size(); ++i) {
    if (run.info.cameras[i].name == name) return i;
  }
  throw InputError(run.dir / io::kRunJsonName, "no camera named '" + name + "' (a stereo sequence needs left and right)");
}

std::string Brief(const CsvTable& t) { return fmt::format("{} tracker rows", t.num_rows()); }

}  // namespace

bool PersonSeqOptions::Check(std::string* error) const { return bsfs.Check(error) && CheckBaselines(baselines, error); }
bool PersonOtbOptions::Check(std::string* error) const {
  if (jobs < 1) {
    if (error) *error = "--jobs must be >= 1";
    return false;
  }
  return bsfs.Check(error) && CheckBaselines(baselines, error);
}

std::string PersonEvalResult::BriefReport() const {
  std::string out;
  for (const auto& [k, v] : summary.metrics.items()) {
    if (v.is_number() && (k.starts_with("precision_20px_") || k.starts_with("success_auc_") || k.starts_with("trials"))) {
      out += fmt::format("{} = {}\n", k, FormatNumber(v.get<double>(), 4));
    }
  }
  return out.empty() ? Brief(table) + "\n" : out;
}

PersonEvalResult RunPersonSeqEval(const fs::path& seq_dir, const PersonSeqOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval person: " + error);
  const auto wall0 = Clock::now();
  const io::LoggedRun run = io::ReadLoggedRun(seq_dir);
  const std::size_t li = CameraIndex(run, "left"), ri = CameraIndex(run, "right");
  const fs::path csv = seq_dir / sim::kPersonCsvName;
  const std::vector<sim::PersonCsvRow> rows = sim::ReadPersonCsv(csv);
  if (rows.size() < run.frames.size()) {
    throw InputError(csv, fmt::format("{} ground-truth lines for {} frames: frame {} (t_ns {}) has none", rows.size(),
                                      run.frames.size(), rows.size(), run.frames[rows.size()].t_ns));
  }
  if (rows.size() > run.frames.size()) {
    throw InputError(csv, fmt::format("{} ground-truth lines for {} frames", rows.size(), run.frames.size()));
  }
  std::vector<cv::Rect2d> truth;
  std::vector<cv::Mat> left, right;
  Progress load("eval person: load", run.frames.size(), o.progress);
  for (std::size_t k = 0; k < run.frames.size(); ++k) {
    if (rows[k].t_ns != run.frames[k].t_ns) {
      throw InputError(csv, k + 2, fmt::format("t_ns {} differs from frame {} of frames.csv ({})", rows[k].t_ns, k,
                                               run.frames[k].t_ns));
    }
    truth.push_back(rows[k].box_left);
    left.push_back(io::LoadFrameImage(run, k, li, image::ColorMode::kBgr));
    right.push_back(io::LoadFrameImage(run, k, ri, image::ColorMode::kBgr));
    if (left.back().size() != right.back().size()) {
      throw InputError(io::FrameImagePath(run, k, ri),
                       fmt::format("frame {}: right image {}x{} differs from the left one {}x{}", k, right.back().cols,
                                   right.back().rows, left.back().cols, left.back().rows));
    }
    load.Tick();
  }
  // Start at the first frame with the person in view, as the OTB protocol does.
  const auto first = std::find_if(truth.begin(), truth.end(), [](const cv::Rect2d& b) { return b.area() > 0; });
  if (first == truth.end()) throw InputError(csv, "the person is in no frame");
  const std::size_t start = static_cast<std::size_t>(first - truth.begin());
  truth.erase(truth.begin(), truth.begin() + static_cast<std::ptrdiff_t>(start));
  left.erase(left.begin(), left.begin() + static_cast<std::ptrdiff_t>(start));
  right.erase(right.begin(), right.begin() + static_cast<std::ptrdiff_t>(start));

  std::vector<TrackerRun> runs;
  {
    // BSFS from the first box; only Process() is timed (stereo frames per second).
    TrackerRun r{"bsfs", {}, 0, 0};
    person::BsfsTracker bsfs(o.bsfs);
    r.boxes.push_back(BoxOf(bsfs.Initialize(left[0], right[0], truth[0])));
    for (std::size_t k = 1; k < left.size(); ++k) {
      const auto t0 = Clock::now();
      const person::BsfsFrame f = bsfs.Process(left[k], right[k]);
      r.seconds += Seconds(t0);
      r.boxes.push_back(BoxOf(f));
    }
    r.seconds *= static_cast<double>(left.size()) / std::max<double>(1, static_cast<double>(left.size() - 1));
    runs.push_back(std::move(r));
  }
  if (o.bsfs_auto) {
    TrackerRun r{"bsfs_auto", {}, 0, 0};
    person::BsfsTracker bsfs(o.bsfs);
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < left.size(); ++k) r.boxes.push_back(BoxOf(bsfs.Process(left[k], right[k])));
    r.seconds = Seconds(t0);
    runs.push_back(std::move(r));
  }
  Progress prog("eval person: baselines", o.baselines.size(), o.progress);
  for (const std::string& name : o.baselines) {
    runs.push_back(RunBaseline(name, left, truth[0]));
    prog.Tick();
  }

  EnsureOutputDir(out_dir);
  PersonEvalResult result;
  result.table = TrackersTable();
  CsvTable frames = FramesTable();
  const std::string seq_name = seq_dir.filename().empty() ? seq_dir.parent_path().filename().string() : seq_dir.filename().string();
  ScoreRuns(seq_name, truth, runs, &result.table, &frames, &result.summary.metrics);
  result.summary.metrics["frames"] = truth.size();
  result.summary.metrics["first_frame"] = start;
  const std::string size = fmt::format("{}x{}", left[0].cols, left[0].rows);
  result.summary.timing["fps_bsfs_" + size] = result.summary.metrics["fps_bsfs"];
  for (const TrackerRun& r : runs) result.summary.timing["fps_" + r.name] = result.summary.metrics["fps_" + r.name];
  result.summary.timing["wall_s"] = Seconds(wall0);
  result.summary.config = {{"mode", "seq"},
                           {"seq", seq_dir.string()},
                           {"baselines", o.baselines},
                           {"bsfs_auto", o.bsfs_auto},
                           {"init", "first ground-truth box (OTB one-pass evaluation)"},
                           {"epsilon_t_px", o.bsfs.stereo.epsilon_t_px},
                           {"epsilon_h", o.bsfs.segmentation.ransac.epsilon_h},
                           {"epsilon_d_px", o.bsfs.segmentation.epsilon_d_px},
                           {"use_face", o.bsfs.use_face},
                           {"top_up", o.bsfs.top_up}};
  result.table.Write(out_dir / "trackers.csv");
  frames.Write(out_dir / "frames.csv");
  WriteSummary(out_dir, result.summary);
  return result;
}

PersonEvalResult RunPersonOtbEval(const fs::path& otb_dir, const PersonOtbOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval person: " + error);
  const auto wall0 = Clock::now();
  std::error_code ec;
  if (!fs::is_directory(otb_dir, ec)) throw InputError(otb_dir, "not a folder (expected OTB sequences)");
  std::vector<fs::path> seq_dirs;
  for (const fs::directory_entry& e : fs::directory_iterator(otb_dir)) {
    if (e.is_directory() && fs::exists(e.path() / "groundtruth_rect.txt")) seq_dirs.push_back(e.path());
  }
  std::sort(seq_dirs.begin(), seq_dirs.end());
  if (seq_dirs.empty()) throw InputError(otb_dir, "holds no OTB sequence (a folder with groundtruth_rect.txt)");

  // Each sequence on its own (--jobs at once), then put together in name order.
  struct SequenceResult {
    CsvTable table = TrackersTable();
    CsvTable frames = FramesTable();
    std::string name;
    nlohmann::json metrics;
    double bsfs_s = 0;
    std::size_t bsfs_frames = 0;
  };
  std::vector<SequenceResult> parts(seq_dirs.size());
  Progress prog("eval person --otb", seq_dirs.size(), o.progress);
  const std::vector<std::string> failures = RunTasks(seq_dirs.size(), o.jobs, [&](std::size_t i) {
    const fs::path& dir = seq_dirs[i];
    SequenceResult& part = parts[i];
    const datasets::OtbSequence seq = datasets::ReadOtbSequence(dir);
    std::vector<cv::Mat> bgr;
    for (const fs::path& f : seq.frames) bgr.push_back(image::ReadImage(f, image::ColorMode::kBgr));
    std::vector<TrackerRun> runs;
    {
      TrackerRun r{"bsfs_mono", {}, 0, 0};
      person::BsfsTracker bsfs(o.bsfs);
      cv::Mat gray;
      cv::cvtColor(bgr[0], gray, cv::COLOR_BGR2GRAY);
      const auto t0 = Clock::now();
      r.boxes.push_back(BoxOf(bsfs.InitializeMono(gray, seq.ground_truth[0])));
      for (std::size_t k = 1; k < bgr.size(); ++k) {
        cv::cvtColor(bgr[k], gray, cv::COLOR_BGR2GRAY);
        r.boxes.push_back(BoxOf(bsfs.ProcessMono(gray)));
      }
      r.seconds = Seconds(t0);
      part.bsfs_s += r.seconds;
      part.bsfs_frames += bgr.size();
      runs.push_back(std::move(r));
    }
    for (const std::string& name : o.baselines) runs.push_back(RunBaseline(name, bgr, seq.ground_truth[0]));
    for (const std::string& ref : o.references) {
      const fs::path file = otb_dir / "reference_results" / (ref + "_OPE_" + seq.name + ".json");
      if (!fs::exists(file)) continue;
      const datasets::OtbTrackerResult stored = datasets::ReadOtbResultJson(file);
      if (stored.end_frame > static_cast<int>(seq.frames.size()) || stored.start_frame < 1) {
        throw InputError(file, fmt::format("frames {}..{} outside the sequence's 1..{}", stored.start_frame,
                                           stored.end_frame, seq.frames.size()));
      }
      TrackerRun r{ref, std::vector<std::optional<cv::Rect2d>>(seq.frames.size()), 0, stored.fps};
      for (std::size_t k = 0; k < stored.boxes.size(); ++k) r.boxes[static_cast<std::size_t>(stored.start_frame - 1) + k] = stored.boxes[k];
      // Scored over the frames the stored run covers, as the OTB toolkit does.
      std::vector<cv::Rect2d> truth(seq.ground_truth.begin() + (stored.start_frame - 1),
                                    seq.ground_truth.begin() + stored.end_frame);
      r.boxes.assign(r.boxes.begin() + (stored.start_frame - 1), r.boxes.begin() + stored.end_frame);
      ScoreRuns(seq.name, truth, {r}, &part.table, &part.frames, &part.metrics);
    }
    ScoreRuns(seq.name, seq.ground_truth, runs, &part.table, &part.frames, &part.metrics);
    part.metrics["frames"] = seq.frames.size();
    part.name = seq.name;
  }, &prog);
  for (std::size_t i = 0; i < failures.size(); ++i) {
    if (!failures[i].empty()) throw InputError(failures[i]);  // the first failing sequence, by name
  }
  PersonEvalResult result;
  result.table = TrackersTable();
  CsvTable frames = FramesTable();
  double bsfs_s = 0;
  std::size_t bsfs_frames = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    result.table.Append(parts[i].table);
    frames.Append(parts[i].frames);
    result.summary.metrics[parts[i].name] = parts[i].metrics;
    bsfs_s += parts[i].bsfs_s;
    bsfs_frames += parts[i].bsfs_frames;
  }
  result.summary.timing["fps_bsfs_mono"] = bsfs_s > 0 ? static_cast<double>(bsfs_frames) / bsfs_s : 0.0;
  result.summary.timing["wall_s"] = Seconds(wall0);
  result.summary.config = {{"mode", "otb"},
                           {"otb", otb_dir.string()},
                           {"jobs", o.jobs},
                           {"baselines", o.baselines},
                           {"references", o.references},
                           {"bsfs", "tracking mode on one camera (motion only), from the first box"}};
  EnsureOutputDir(out_dir);
  result.table.Write(out_dir / "trackers.csv");
  frames.Write(out_dir / "frames.csv");
  WriteSummary(out_dir, result.summary);
  return result;
}

}  // namespace otsv::eval
