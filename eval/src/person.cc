#include "otsv/eval/person.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <map>
#include <chrono>
#include <cmath>
#include <optional>
#include <ostream>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/datasets/otb_sequence.h"
#include "otsv/eval/csv_reader.h"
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

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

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

// Scores every run against the truth, adds rows to the tables and metrics to `metrics` (its
// frame rate goes into trackers.csv only: it is a timing, not an outcome).
void ScoreRuns(const std::string& sequence, const std::vector<cv::Rect2d>& truth, const std::vector<TrackerRun>& runs,
               CsvTable* trackers, CsvTable* frames, nlohmann::json* metrics) {
  for (const TrackerRun& r : runs) {
    const TrackingScores s = ScoreTracking(truth, r.boxes);
    const double fps = r.seconds > 0 ? static_cast<double>(r.boxes.size()) / r.seconds : r.fps_reported;
    const std::string key = Lower(r.name);
    (*metrics)["precision_20px_" + key] = s.precision_20px;
    (*metrics)["precision_50px_" + key] = s.precision_50px;
    (*metrics)["success_auc_" + key] = s.success_auc;
    (*metrics)["frames_until_lost_" + key] = s.frames_until_lost;
    (*metrics)["mean_centre_error_px_" + key] = s.mean_centre_error_px;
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

// One tracker on one sequence, scored: the unit of --jobs and --shard of --seq and --otb.
struct ScoredPart {
  std::string sequence, tracker;  // tracker: the key in the tables (lower case)
  CsvTable trackers = TrackersTable();
  CsvTable frames = FramesTable();
  nlohmann::json metrics = nlohmann::json::object();
  double seconds = 0;  // measured update time; 0: stored results
  std::size_t frame_count = 0;
};

ScoredPart Score(const std::string& sequence, const std::vector<cv::Rect2d>& truth, const TrackerRun& run) {
  ScoredPart part{sequence, Lower(run.name), TrackersTable(), FramesTable(), nlohmann::json::object(), run.seconds,
                  run.boxes.size()};
  ScoreRuns(sequence, truth, {run}, &part.trackers, &part.frames, &part.metrics);
  return part;
}

// Sets every key of `from` in `into`, objects key by key (the metrics of a sequence's
// trackers into the sequence's).
void Union(const nlohmann::json& from, nlohmann::json* into) {
  for (const auto& [key, v] : from.items()) {
    if (v.is_object() && into->contains(key) && (*into)[key].is_object()) {
      Union(v, &(*into)[key]);
    } else {
      (*into)[key] = v;
    }
  }
}

// The parts (already in the run's order: sequences by name, each sequence's trackers in
// config.trackers order) into trackers.csv and frames.csv.
void WriteTrackerTables(const std::vector<ScoredPart>& parts, const fs::path& out_dir, CsvTable* trackers) {
  CsvTable frames = FramesTable();
  for (const ScoredPart& p : parts) {
    trackers->Append(p.trackers);
    frames.Append(p.frames);
  }
  EnsureOutputDir(out_dir);
  trackers->Write(out_dir / "trackers.csv");
  frames.Write(out_dir / "frames.csv");
}

bool CheckJobs(int jobs, std::string* error) {
  if (jobs >= 1) return true;
  if (error) *error = "--jobs must be >= 1";
  return false;
}

}  // namespace

bool PersonSeqOptions::Check(std::string* error) const {
  return CheckJobs(jobs, error) && bsfs.Check(error) && CheckBaselines(baselines, error);
}
bool PersonOtbOptions::Check(std::string* error) const {
  return CheckJobs(jobs, error) && bsfs.Check(error) && CheckBaselines(baselines, error);
}

std::vector<std::string> PersonSeqOptions::Trackers() const {
  std::vector<std::string> names = {"bsfs"};
  if (bsfs_auto) names.push_back("bsfs_auto");
  names.insert(names.end(), baselines.begin(), baselines.end());
  return names;
}

std::vector<std::string> PersonOtbOptions::Trackers() const {
  std::vector<std::string> names;
  for (const std::string& r : references) names.push_back(Lower(r));
  names.push_back("bsfs_mono");
  names.insert(names.end(), baselines.begin(), baselines.end());
  return names;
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

  // Each tracker on its own (--jobs at once; --shard: every N-th of them), all from the
  // same images; BSFS with the horizon of the left camera's tilt (run.json).
  const person::BsfsOptions bsfs_options = person::WithCameraHorizon(o.bsfs, run.info.cameras[li]);
  const std::vector<std::string> names = o.Trackers();
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (o.shard.OwnsRoundRobin(i)) mine.push_back(i);
  }
  const std::string seq_name =
      seq_dir.filename().empty() ? seq_dir.parent_path().filename().string() : seq_dir.filename().string();
  std::vector<ScoredPart> parts(mine.size());
  Progress prog("eval person: trackers", mine.size(), o.progress);
  RunTasksOrThrow(mine.size(), o.jobs, [&](std::size_t j) {
    const std::string& name = names[mine[j]];
    TrackerRun r{name, {}, 0, 0};
    if (name == "bsfs") {
      // BSFS from the first box; only Process() is timed (stereo frames per second).
      person::BsfsTracker bsfs(bsfs_options);
      r.boxes.push_back(BoxOf(bsfs.Initialize(left[0], right[0], truth[0])));
      for (std::size_t k = 1; k < left.size(); ++k) {
        const auto t0 = Clock::now();
        const person::BsfsFrame f = bsfs.Process(left[k], right[k]);
        r.seconds += Seconds(t0);
        r.boxes.push_back(BoxOf(f));
      }
      r.seconds *= static_cast<double>(left.size()) / std::max<double>(1, static_cast<double>(left.size() - 1));
    } else if (name == "bsfs_auto") {
      person::BsfsTracker bsfs(bsfs_options);
      const auto t0 = Clock::now();
      for (std::size_t k = 0; k < left.size(); ++k) r.boxes.push_back(BoxOf(bsfs.Process(left[k], right[k])));
      r.seconds = Seconds(t0);
    } else {
      r = RunBaseline(name, left, truth[0]);
    }
    parts[j] = Score(seq_name, truth, r);
  }, &prog);

  PersonEvalResult result;
  result.table = TrackersTable();
  const std::string size = fmt::format("{}x{}", left[0].cols, left[0].rows);
  for (const ScoredPart& p : parts) {
    Union(p.metrics, &result.summary.metrics);
    const double fps = static_cast<double>(p.frame_count) / p.seconds;
    result.summary.timing["fps_" + p.tracker] = fps;
    if (p.tracker == "bsfs") result.summary.timing["fps_bsfs_" + size] = fps;
  }
  result.summary.metrics["frames"] = truth.size();
  result.summary.metrics["first_frame"] = start;
  result.summary.timing["wall_s"] = Seconds(wall0);
  result.summary.config = {{"mode", "seq"},
                           {"seq", seq_dir.string()},
                           {"sequences", {seq_name}},
                           {"trackers", names},
                           {"jobs", o.jobs},
                           {"baselines", o.baselines},
                           {"bsfs_auto", o.bsfs_auto},
                           {"init", "first ground-truth box (OTB one-pass evaluation)"},
                           {"epsilon_t_px", o.bsfs.stereo.epsilon_t_px},
                           {"epsilon_h", o.bsfs.segmentation.ransac.epsilon_h},
                           {"epsilon_d_px", o.bsfs.segmentation.epsilon_d_px},
                           {"use_face", o.bsfs.use_face},
                           {"top_up", o.bsfs.top_up}};
  if (!o.shard.All()) result.summary.config["shard"] = o.shard.ToString();
  WriteTrackerTables(parts, out_dir, &result.table);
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

  // The run's items: per sequence (by name) the stored results it has, BSFS and the
  // baselines. --shard keeps every N-th item; --jobs runs them at once.
  struct Item {
    std::size_t sequence;
    std::string tracker;  // as given ("STRUCK", "bsfs_mono", "kcf")
    bool stored;
  };
  std::vector<Item> items;
  std::vector<std::string> seq_names;
  for (std::size_t s = 0; s < seq_dirs.size(); ++s) {
    seq_names.push_back(seq_dirs[s].filename().string());
    for (const std::string& ref : o.references) {
      if (fs::exists(otb_dir / "reference_results" / (ref + "_OPE_" + seq_names[s] + ".json"))) {
        items.push_back({s, ref, true});
      }
    }
    items.push_back({s, "bsfs_mono", false});
    for (const std::string& name : o.baselines) items.push_back({s, name, false});
  }
  std::vector<std::size_t> mine;
  std::vector<char> needed(seq_dirs.size(), 0);
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!o.shard.OwnsRoundRobin(i)) continue;
    mine.push_back(i);
    needed[items[i].sequence] = 1;
  }

  // The sequences these items need, read once.
  struct Loaded {
    datasets::OtbSequence seq;
    std::vector<cv::Mat> bgr;
  };
  std::vector<Loaded> loaded(seq_dirs.size());
  RunTasksOrThrow(seq_dirs.size(), o.jobs, [&](std::size_t s) {
    if (!needed[s]) return;
    loaded[s].seq = datasets::ReadOtbSequence(seq_dirs[s]);
    for (const fs::path& f : loaded[s].seq.frames) loaded[s].bgr.push_back(image::ReadImage(f, image::ColorMode::kBgr));
  }, nullptr);

  std::vector<ScoredPart> parts(mine.size());
  Progress prog("eval person --otb", mine.size(), o.progress);
  RunTasksOrThrow(mine.size(), o.jobs, [&](std::size_t j) {
    const Item& item = items[mine[j]];
    const datasets::OtbSequence& seq = loaded[item.sequence].seq;
    const std::vector<cv::Mat>& bgr = loaded[item.sequence].bgr;
    if (item.stored) {
      const fs::path file = otb_dir / "reference_results" / (item.tracker + "_OPE_" + seq.name + ".json");
      const datasets::OtbTrackerResult stored = datasets::ReadOtbResultJson(file);
      if (stored.end_frame > static_cast<int>(seq.frames.size()) || stored.start_frame < 1) {
        throw InputError(file, fmt::format("frames {}..{} outside the sequence's 1..{}", stored.start_frame,
                                           stored.end_frame, seq.frames.size()));
      }
      TrackerRun r{item.tracker, std::vector<std::optional<cv::Rect2d>>(seq.frames.size()), 0, stored.fps};
      for (std::size_t k = 0; k < stored.boxes.size(); ++k) r.boxes[static_cast<std::size_t>(stored.start_frame - 1) + k] = stored.boxes[k];
      // Scored over the frames the stored run covers, as the OTB toolkit does.
      std::vector<cv::Rect2d> truth(seq.ground_truth.begin() + (stored.start_frame - 1),
                                    seq.ground_truth.begin() + stored.end_frame);
      r.boxes.assign(r.boxes.begin() + (stored.start_frame - 1), r.boxes.begin() + stored.end_frame);
      parts[j] = Score(seq.name, truth, r);
    } else if (item.tracker == "bsfs_mono") {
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
      parts[j] = Score(seq.name, seq.ground_truth, r);
    } else {
      parts[j] = Score(seq.name, seq.ground_truth, RunBaseline(item.tracker, bgr, seq.ground_truth[0]));
    }
    parts[j].metrics["frames"] = seq.frames.size();
  }, &prog);

  PersonEvalResult result;
  result.table = TrackersTable();
  double bsfs_s = 0;
  std::size_t bsfs_frames = 0;
  for (const ScoredPart& p : parts) {
    Union(p.metrics, &result.summary.metrics[p.sequence]);
    if (p.tracker == "bsfs_mono") {
      bsfs_s += p.seconds;
      bsfs_frames += p.frame_count;
    }
  }
  result.summary.timing["fps_bsfs_mono"] = bsfs_s > 0 ? static_cast<double>(bsfs_frames) / bsfs_s : 0.0;
  result.summary.timing["bsfs_mono_seconds"] = bsfs_s;
  result.summary.timing["bsfs_mono_frames"] = bsfs_frames;
  result.summary.timing["wall_s"] = Seconds(wall0);
  result.summary.config = {{"mode", "otb"},
                           {"otb", otb_dir.string()},
                           {"sequences", seq_names},
                           {"trackers", o.Trackers()},
                           {"jobs", o.jobs},
                           {"baselines", o.baselines},
                           {"references", o.references},
                           {"bsfs", "tracking mode on one camera (motion only), from the first box"}};
  if (!o.shard.All()) result.summary.config["shard"] = o.shard.ToString();
  WriteTrackerTables(parts, out_dir, &result.table);
  WriteSummary(out_dir, result.summary);
  return result;
}

PersonEvalResult MergePersonTrackerShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  if (shard_dirs.empty()) throw InputError("eval merge: no eval person shards");
  const Summary first = ReadSummary(shard_dirs.front() / "summary.json");
  const nlohmann::json& config = first.config;
  if (!config.contains("sequences") || !config["sequences"].is_array() || !config.contains("trackers") ||
      !config["trackers"].is_array()) {
    throw InputError(shard_dirs.front() / "summary.json", "config.sequences or config.trackers missing");
  }
  const auto sequences = config["sequences"].get<std::vector<std::string>>();
  const auto trackers = config["trackers"].get<std::vector<std::string>>();
  const bool otb = config.value("mode", "") == "otb";
  // Every shard's rows by (sequence, tracker); each pair from one shard only.
  std::map<std::pair<std::string, std::string>, ScoredPart> by_key;
  std::map<std::pair<std::string, std::string>, fs::path> owner;
  PersonEvalResult result;
  double wall_s = 0, bsfs_s = 0;
  std::size_t bsfs_frames = 0;
  for (const fs::path& dir : shard_dirs) {
    for (const auto& [file, tracker_column] : {std::pair<const char*, std::size_t>{"trackers.csv", 1}, {"frames.csv", 2}}) {
      const CsvData csv = ReadCsvFile(dir / file);
      const std::vector<std::string> header =
          std::string(file) == "trackers.csv" ? TrackersTable().header() : FramesTable().header();
      if (csv.header != header) throw InputError(dir / file, "header: not the one eval person writes");
      for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        const auto key = std::make_pair(csv.rows[r].at(0), csv.rows[r].at(tracker_column));
        if (std::find(sequences.begin(), sequences.end(), key.first) == sequences.end() ||
            std::find(trackers.begin(), trackers.end(), key.second) == trackers.end()) {
          throw InputError(dir / file, r + 2, "sequence or tracker not in the run's config");
        }
        const auto [it, fresh] = owner.emplace(key, dir);
        if (!fresh && it->second != dir) {
          throw InputError(dir / file, r + 2,
                           fmt::format("{} on {} is in {} too", key.second, key.first, it->second.string()));
        }
        ScoredPart& part = by_key[key];
        (std::string(file) == "trackers.csv" ? part.trackers : part.frames).AddRow(csv.rows[r]);
      }
    }
    const Summary s = ReadSummary(dir / "summary.json");
    Union(s.metrics, &result.summary.metrics);
    for (const auto& [key, v] : s.timing.items()) {
      if (key.rfind("fps_", 0) == 0 && !otb) result.summary.timing[key] = v;
    }
    wall_s += s.timing.value("wall_s", 0.0);
    bsfs_s += s.timing.value("bsfs_mono_seconds", 0.0);
    bsfs_frames += s.timing.value("bsfs_mono_frames", std::size_t{0});
  }
  std::vector<ScoredPart> parts;
  for (const std::string& seq : sequences) {
    for (const std::string& t : trackers) {
      if (auto it = by_key.find({seq, t}); it != by_key.end()) parts.push_back(std::move(it->second));
    }
  }
  if (otb) {
    result.summary.timing["fps_bsfs_mono"] = bsfs_s > 0 ? static_cast<double>(bsfs_frames) / bsfs_s : 0.0;
    result.summary.timing["bsfs_mono_seconds"] = bsfs_s;
    result.summary.timing["bsfs_mono_frames"] = bsfs_frames;
  }
  result.summary.timing["wall_s_sum_over_shards"] = wall_s;
  result.summary.config = config;
  result.summary.config.erase("shard");
  result.summary.config.erase("command");
  result.summary.config["merged_shards"] = shard_dirs.size();
  result.table = TrackersTable();
  WriteTrackerTables(parts, out_dir, &result.table);
  WriteSummary(out_dir, result.summary);
  return result;
}

}  // namespace otsv::eval
