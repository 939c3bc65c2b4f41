#include "otsv/eval/klt_bench.h"

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <random>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/progress.h"
#include "otsv/eval/parallel.h"
#include "otsv/datasets/image_files.h"
#include "otsv/image/image_io.h"
#include "otsv/image/pyramid.h"
#include "otsv/image/synthetic.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct SourceImage {
  std::string name;
  cv::Mat gray;  // options.width x options.height, CV_8UC1
};

// Brightness condition J' = gain * J + bias (saturated to 8 bits), or the vignetting and
// auto-gain ramp: a radial fall-off times a left-to-right exposure ramp.
struct Condition {
  std::string name;
  double gain = 1.0;
  double bias = 0.0;
  bool vignette = false;
};

// 0.6 -> "0_6", 1.0 -> "1_0", 40 -> "40": the flat metric keys of the issue.
std::string NumberKey(double v, bool force_decimal) {
  std::string s = fmt::format("{:g}", std::abs(v));
  if (force_decimal && s.find('.') == std::string::npos) s += ".0";
  std::replace(s.begin(), s.end(), '.', '_');
  return s;
}

std::vector<Condition> MakeConditions() {
  std::vector<Condition> out;
  for (double a : {0.5, 0.6, 0.8, 1.0, 1.25, 1.6}) {
    for (double b : {-40.0, 0.0, 40.0}) {
      std::string name = "gain_" + NumberKey(a, true);
      if (b != 0) name += (b < 0 ? "_bias_m" : "_bias_p") + NumberKey(b, false);
      out.push_back({name, a, b, false});
    }
  }
  out.push_back({"vignette", 1.0, 0.0, true});
  return out;
}

// The trackers compared; the first two are the ones the metrics name.
// Ablations of ours: the gain model (mean/std variant, none) and the pyramid kernel of
// Eq. (A.22) instead of the default 5x5 Gaussian.
enum class TrackerKind { kOurs, kOpenCv, kOursMeanStd, kOursNoGain, kOursA22Pyramid };
constexpr TrackerKind kTrackers[] = {TrackerKind::kOurs, TrackerKind::kOpenCv,
                                     TrackerKind::kOursMeanStd, TrackerKind::kOursNoGain,
                                     TrackerKind::kOursA22Pyramid};
std::string TrackerName(TrackerKind k) {
  switch (k) {
    case TrackerKind::kOurs: return "ours";
    case TrackerKind::kOpenCv: return "opencv";
    case TrackerKind::kOursMeanStd: return "ours_mean_std";
    case TrackerKind::kOursNoGain: return "ours_no_gain";
    case TrackerKind::kOursA22Pyramid: return "ours_a22_pyramid";
  }
  return "?";
}

// Scales an image to cover `size` and crops its centre.
cv::Mat FitTo(const cv::Mat& gray, cv::Size size) {
  const double s = std::max(static_cast<double>(size.width) / gray.cols,
                            static_cast<double>(size.height) / gray.rows);
  cv::Mat scaled;
  cv::resize(gray, scaled, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  const int x0 = (scaled.cols - size.width) / 2, y0 = (scaled.rows - size.height) / 2;
  return scaled(cv::Rect(x0, y0, size.width, size.height)).clone();
}

// Real images from the data root: the optical-flow and stereo pairs and a spread of GRIEF
// images (summer, winter, monthly).
std::vector<fs::path> DataImagePaths(const fs::path& root) {
  std::vector<fs::path> out;
  for (const char* rel : {"stereo_flow/stereo/left.jpg", "stereo_flow/stereo/right.jpg",
                          "stereo_flow/stereo/aloeL.jpg", "stereo_flow/stereo/aloeR.jpg",
                          "stereo_flow/stereo/left01.jpg", "stereo_flow/stereo/left07.jpg",
                          "stereo_flow/flow/basketball1.png", "stereo_flow/flow/basketball2.png",
                          "stereo_flow/flow/rubberwhale1.png",
                          "stereo_flow/flow/rubberwhale2.png"}) {
    if (fs::exists(root / rel)) out.push_back(root / rel);
  }
  auto every_kth = [&](const fs::path& dir, int k, int max_count) {
    if (!fs::is_directory(dir)) return;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".jpg") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    int taken = 0;
    for (std::size_t i = 0; i < files.size() && taken < max_count; i += static_cast<std::size_t>(k)) {
      out.push_back(files[i]);
      ++taken;
    }
  };
  every_kth(root / "pathfollow/grief_stromovka_summer_winter/season_00", 17, 6);
  every_kth(root / "pathfollow/grief_stromovka_summer_winter/season_01", 17, 6);
  every_kth(root / "pathfollow/grief_monthly_stromovka/images", 11, 6);
  return out;
}

std::vector<SourceImage> LoadSources(const KltBenchOptions& o, std::string* source_kind) {
  const cv::Size size(o.width, o.height);
  std::vector<SourceImage> out;
  if (!o.images_dir.empty()) {
    for (const fs::path& p : datasets::ListImageFiles(o.images_dir)) {
      out.push_back({p.filename().string(), FitTo(image::ReadImage(p, image::ColorMode::kGray), size)});
    }
    if (out.empty()) throw InputError(o.images_dir, "no images in folder");
    *source_kind = "images_dir";
    return out;
  }
  if (o.use_data && !o.data_root.empty() && fs::is_directory(o.data_root)) {
    for (const fs::path& p : DataImagePaths(o.data_root)) {
      out.push_back({fs::relative(p, o.data_root).string(),
                     FitTo(image::ReadImage(p, image::ColorMode::kGray), size)});
    }
  }
  if (!out.empty()) {
    *source_kind = "data_root";
    return out;
  }
  *source_kind = "synthetic";
  for (std::uint32_t k = 0; k < 6; ++k) {
    out.push_back({fmt::format("synthetic_{}", k), image::MakeSyntheticTexture(size, o.seed + k)});
  }
  return out;
}

struct Warp {
  cv::Matx23d m;  // J-from-I pixel map
  double tx_px, ty_px, rotation_deg, scale;
};

// A known similarity about the image centre: translation up to 20 px, rotation up to 5
// degrees, scale 0.95-1.05.
Warp RandomWarp(std::mt19937& rng, cv::Size size) {
  std::uniform_real_distribution<double> t(-20, 20), r(-5, 5), s(0.95, 1.05);
  Warp w{};
  w.tx_px = t(rng);
  w.ty_px = t(rng);
  w.rotation_deg = r(rng);
  w.scale = s(rng);
  const cv::Point2f c(static_cast<float>(size.width - 1) / 2, static_cast<float>(size.height - 1) / 2);
  const cv::Mat rot = cv::getRotationMatrix2D(c, w.rotation_deg, w.scale);
  w.m = cv::Matx23d(rot.ptr<double>(0)[0], rot.ptr<double>(0)[1], rot.ptr<double>(0)[2] + w.tx_px,
                    rot.ptr<double>(1)[0], rot.ptr<double>(1)[1], rot.ptr<double>(1)[2] + w.ty_px);
  return w;
}

cv::Point2f Apply(const cv::Matx23d& m, cv::Point2f p) {
  return {static_cast<float>(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2)),
          static_cast<float>(m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2))};
}

cv::Mat ApplyCondition(const cv::Mat& j, const Condition& c) {
  cv::Mat out;
  if (!c.vignette) {
    j.convertTo(out, CV_8U, c.gain, c.bias);
    return out;
  }
  cv::Mat f;
  j.convertTo(f, CV_32F);
  const float cx = static_cast<float>(j.cols - 1) / 2, cy = static_cast<float>(j.rows - 1) / 2;
  const float rmax2 = cx * cx + cy * cy;
  for (int y = 0; y < f.rows; ++y) {
    float* row = f.ptr<float>(y);
    for (int x = 0; x < f.cols; ++x) {
      const float r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / rmax2;
      const float ramp = 0.7f + 0.6f * static_cast<float>(x) / static_cast<float>(f.cols - 1);
      row[x] *= (1.0f - 0.5f * r2) * ramp;  // vignette down to 0.5 at the corners
    }
  }
  f.convertTo(out, CV_8U);
  return out;
}

struct Tally {
  long features = 0, tracked = 0, within_1px = 0;
  // Why features were not counted: per klt::TrackStatus (OpenCV's status 0 counts as lost
  // without a reason), and tracked but more than 1 px off.
  std::map<std::string, long> lost;
  std::vector<float> epe_tracked;
  double Survival() const { return features ? static_cast<double>(within_1px) / features : 0.0; }
};

double Median(std::vector<float> v) {
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double Mean(const std::vector<float>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (float x : v) s += x;
  return s / static_cast<double>(v.size());
}

klt::TrackerOptions OursOptions(const KltBenchOptions& o, klt::GainModel model) {
  klt::TrackerOptions t;
  t.window_size = o.window_size;
  t.pyramid_levels = o.pyramid_levels;
  t.gain_model = model;
  return t;
}

const cv::TermCriteria kCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);

// The metrics and tables of a run from its tallies (per condition and tracker) and the
// per-image rows; shared by RunKltBench and MergeKltBenchShards so that both write the
// same numbers.
KltBenchResult Summarise(const std::vector<Condition>& conditions,
                         const std::vector<std::map<TrackerKind, Tally>>& tallies,
                         const std::vector<std::vector<std::string>>& image_rows, nlohmann::json timing,
                         nlohmann::json config) {
  KltBenchResult out;
  std::map<TrackerKind, Tally> all_conditions;  // only its end-point errors are reported
  for (const auto& by_tracker : tallies) {
    for (const auto& [kind, t] : by_tracker) {
      auto& all = all_conditions[kind].epe_tracked;
      all.insert(all.end(), t.epe_tracked.begin(), t.epe_tracked.end());
    }
  }
  nlohmann::json& m = out.summary.metrics;
  for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
    for (TrackerKind kind : kTrackers) {
      m["survival_" + TrackerName(kind) + "_" + conditions[ci].name] = tallies[ci].at(kind).Survival();
    }
  }
  for (TrackerKind kind : kTrackers) {
    m["median_epe_" + TrackerName(kind) + "_px"] = Median(all_conditions[kind].epe_tracked);
  }
  out.summary.timing = std::move(timing);
  out.summary.config = std::move(config);

  const std::vector<std::string> reasons = {"off_by_more_than_1px", "lost", "out_of_image",
                                            "small_eigenvalue", "no_convergence", "high_residue"};
  std::vector<std::string> header = {"condition", "gain", "bias", "tracker", "features",
                                     "tracked", "within_1px", "survival", "median_epe_px",
                                     "mean_epe_px"};
  for (const auto& r : reasons) header.push_back("n_" + r);
  out.per_condition = CsvTable(header);
  for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
    const Condition& c = conditions[ci];
    for (TrackerKind kind : kTrackers) {
      const Tally& t = tallies[ci].at(kind);
      std::vector<std::string> row = {c.name, c.vignette ? "ramp" : FormatNumber(c.gain),
                                      c.vignette ? "0" : FormatNumber(c.bias), TrackerName(kind),
                                      std::to_string(t.features), std::to_string(t.tracked),
                                      std::to_string(t.within_1px), FormatNumber(t.Survival()),
                                      FormatNumber(Median(t.epe_tracked)),
                                      FormatNumber(Mean(t.epe_tracked))};
      for (const auto& r : reasons) {
        const auto it = t.lost.find(r);
        row.push_back(std::to_string(it == t.lost.end() ? 0 : it->second));
      }
      out.per_condition.AddRow(std::move(row));
    }
  }
  out.per_image = CsvTable({"image", "tracker", "features", "survival_gain_1_0",
                            "survival_gain_0_6"});
  for (const auto& row : image_rows) out.per_image.AddRow(row);
  return out;
}


nlohmann::json TalliesToJson(const std::vector<Condition>& conditions,
                             const std::vector<std::map<TrackerKind, Tally>>& tallies,
                             const std::vector<std::vector<std::string>>& image_rows) {
  nlohmann::json j = {{"conditions", nlohmann::json::object()}, {"image_rows", image_rows}};
  for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
    nlohmann::json& c = j["conditions"][conditions[ci].name];
    for (const auto& [kind, t] : tallies[ci]) {
      // Floats go through double exactly and come back exactly: the merge sees the same
      // end-point errors, so the same medians and means.
      c[TrackerName(kind)] = {{"features", t.features}, {"tracked", t.tracked}, {"within_1px", t.within_1px},
                              {"lost", t.lost}, {"epe_tracked", t.epe_tracked}};
    }
  }
  return j;
}

}  // namespace

bool KltBenchOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (num_features < 1) return fail("--features must be >= 1");
  if (width < 64 || height < 64) return fail("--width and --height must be >= 64");
  if (window_size < 3 || window_size % 2 == 0) return fail("--window must be odd and >= 3");
  if (pyramid_levels < 0 || pyramid_levels > 6) return fail("--levels must be 0..6");
  if (warps_per_image < 1) return fail("--warps-per-image must be >= 1");
  if (timing_frames < 1) return fail("--timing-frames must be >= 1");
  if (jobs < 1) return fail("--jobs must be >= 1");
  return true;
}

KltBenchResult RunKltBench(const KltBenchOptions& o) {
  const int saved_threads = cv::getNumThreads();
  cv::setNumThreads(1);  // one core, for OpenCV and for us

  std::string source_kind;
  const std::vector<SourceImage> sources = LoadSources(o, &source_kind);
  const std::vector<Condition> conditions = MakeConditions();
  const cv::Size size(o.width, o.height);

  klt::SelectorOptions sel;
  sel.max_features = o.num_features;
  sel.window_size = o.window_size;
  // Keep features far enough from the border that the true position stays in J.
  sel.border_px = 30;

  // tallies[condition][tracker], per_image[image][tracker] at gain 1.0 and 0.6 (bias 0).
  std::vector<std::map<TrackerKind, Tally>> tallies(conditions.size());
  std::vector<std::map<TrackerKind, std::pair<Tally, Tally>>> per_image(sources.size());
  for (auto& by_tracker : tallies) {
    for (TrackerKind kind : kTrackers) by_tracker[kind];
  }

  // Every image's warps, drawn in image order from one generator, so that an image sees the
  // warps of an unsharded run whichever shard or thread takes it.
  std::mt19937 rng(o.seed);
  std::vector<std::vector<Warp>> warps(sources.size());
  for (auto& w : warps) {
    for (int wi = 0; wi < o.warps_per_image; ++wi) w.push_back(RandomWarp(rng, size));
  }
  const std::size_t first = o.shard.BlockBegin(sources.size()), last = o.shard.BlockEnd(sources.size());
  // Each image on its own (--jobs at once) into its own tallies, added up in image order
  // below, so that every end-point error list is in one run's order.
  std::vector<std::vector<std::map<TrackerKind, Tally>>> image_tallies(last - first);
  Progress progress("klt bench accuracy", last - first, o.progress);
  const std::vector<std::string> failures = RunTasks(last - first, o.jobs, [&](std::size_t j) {
    const std::size_t si = first + j;
    std::vector<std::map<TrackerKind, Tally>>& mine = image_tallies[j];
    mine.resize(conditions.size());
    const cv::Mat& I = sources[si].gray;
    // A fresh tracker per image: klt::Tracker's scratch windows carry state from one Track
    // call to the next that can change a result (measured: 2 of 715 features at gain 0.5,
    // bias -40 on the synthetic images), so without this an image's numbers would depend on
    // the images before it, and --shard would not reproduce one run.
    std::map<TrackerKind, klt::Tracker> ours;
    ours.emplace(TrackerKind::kOurs, klt::Tracker(OursOptions(o, klt::GainModel::kDissertation)));
    ours.emplace(TrackerKind::kOursMeanStd, klt::Tracker(OursOptions(o, klt::GainModel::kMeanStd)));
    ours.emplace(TrackerKind::kOursNoGain, klt::Tracker(OursOptions(o, klt::GainModel::kNone)));
    ours.emplace(TrackerKind::kOursA22Pyramid, klt::Tracker(OursOptions(o, klt::GainModel::kDissertation)));
    image::Pyramid prev_pyr, next_pyr;
    image::Pyramid prev_a22(image::PyramidKernel::kA22), next_a22(image::PyramidKernel::kA22);
    std::vector<cv::Point2f> pts, truth, cv_out;
    std::vector<klt::TrackResult> results;
    std::vector<unsigned char> cv_status;
    std::vector<float> cv_err;
    prev_pyr.Build(I, o.pyramid_levels);
    prev_a22.Build(I, o.pyramid_levels);
    const std::vector<klt::SelectedFeature> selected = klt::SelectFeatures(I, sel);
    for (const Warp& warp : warps[si]) {
      cv::Mat J;
      cv::warpAffine(I, J, cv::Mat(warp.m), size, cv::INTER_CUBIC, cv::BORDER_REFLECT101);
      // Features in I whose true position stays well inside J.
      pts.clear();
      truth.clear();
      for (const auto& f : selected) {
        const cv::Point2f t = Apply(warp.m, f.pt);
        if (t.x >= 10 && t.y >= 10 && t.x < size.width - 10 && t.y < size.height - 10) {
          pts.push_back(f.pt);
          truth.push_back(t);
        }
      }
      if (pts.empty()) continue;
      results.resize(pts.size());
      for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
        const cv::Mat Jc = ApplyCondition(J, conditions[ci]);
        next_pyr.Build(Jc, o.pyramid_levels);
        next_a22.Build(Jc, o.pyramid_levels);
        for (TrackerKind kind : kTrackers) {
          Tally& t = mine[ci][kind];
          auto record = [&](std::size_t k, bool ok, cv::Point2f got, std::string_view why) {
            const float epe = static_cast<float>(cv::norm(got - truth[k]));
            ++t.features;
            if (ok) {
              ++t.tracked;
              t.epe_tracked.push_back(epe);
              if (epe <= 1.0f) ++t.within_1px;
              else ++t.lost["off_by_more_than_1px"];
            } else {
              ++t.lost[std::string(why)];
            }
            const Condition& c = conditions[ci];
            if (c.bias == 0 && !c.vignette && (c.gain == 1.0 || c.gain == 0.6)) {
              Tally& pi = c.gain == 1.0 ? per_image[si][kind].first : per_image[si][kind].second;
              ++pi.features;
              if (ok) {
                ++pi.tracked;
                if (epe <= 1.0f) ++pi.within_1px;
              }
            }
          };
          if (kind == TrackerKind::kOpenCv) {
            cv::calcOpticalFlowPyrLK(I, Jc, pts, cv_out, cv_status, cv_err,
                                     cv::Size(o.window_size, o.window_size), o.pyramid_levels,
                                     kCriteria);
            for (std::size_t k = 0; k < pts.size(); ++k) {
              record(k, cv_status[k] != 0, cv_out[k], "lost");
            }
          } else {
            const bool a22 = kind == TrackerKind::kOursA22Pyramid;
            ours.at(kind).Track(a22 ? prev_a22 : prev_pyr, a22 ? next_a22 : next_pyr, pts, results);
            for (std::size_t k = 0; k < pts.size(); ++k) {
              record(k, results[k].status == klt::TrackStatus::kTracked, results[k].pt,
                     klt::ToString(results[k].status));
            }
          }
        }
      }
    }
  }, &progress);
  for (std::size_t j = 0; j < failures.size(); ++j) {
    if (!failures[j].empty()) throw InputError(sources[first + j].name + ": " + failures[j]);
  }
  for (const auto& image : image_tallies) {
    for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
      for (const auto& [kind, t] : image[ci]) {
        Tally& sum = tallies[ci][kind];
        sum.features += t.features;
        sum.tracked += t.tracked;
        sum.within_1px += t.within_1px;
        for (const auto& [why, n] : t.lost) sum.lost[why] += n;
        sum.epe_tracked.insert(sum.epe_tracked.end(), t.epe_tracked.begin(), t.epe_tracked.end());
      }
    }
  }

  // Timing: one frame = both pyramids (or OpenCV's internal ones) + tracking 60 features at
  // 320x240 on one core. Interleaved so that machine noise hits both alike.
  std::vector<float> us_ours, us_cv;
  int timing_features = 0;
  {
    const cv::Mat I = sources.front().gray;
    std::mt19937 trng(o.seed + 99);
    const Warp warp = RandomWarp(trng, size);
    cv::Mat J;
    cv::warpAffine(I, J, cv::Mat(warp.m), size, cv::INTER_CUBIC, cv::BORDER_REFLECT101);
    std::vector<cv::Point2f> pts, cv_out;
    for (const auto& f : klt::SelectFeatures(I, sel)) pts.push_back(f.pt);
    timing_features = static_cast<int>(pts.size());
    std::vector<klt::TrackResult> results(pts.size());
    std::vector<unsigned char> cv_status;
    std::vector<float> cv_err;
    image::Pyramid prev_pyr, next_pyr;
    klt::Tracker tracker(OursOptions(o, klt::GainModel::kDissertation));
    Progress tprogress("klt bench timing", static_cast<std::size_t>(o.timing_frames), o.progress);
    for (int f = -5; f < o.timing_frames; ++f) {  // 5 warm-up frames
      const auto t0 = Clock::now();
      prev_pyr.Build(I, o.pyramid_levels);
      next_pyr.Build(J, o.pyramid_levels);
      tracker.Track(prev_pyr, next_pyr, pts, results);
      const auto t1 = Clock::now();
      cv::calcOpticalFlowPyrLK(I, J, pts, cv_out, cv_status, cv_err,
                               cv::Size(o.window_size, o.window_size), o.pyramid_levels, kCriteria);
      const auto t2 = Clock::now();
      if (f < 0) continue;
      us_ours.push_back(std::chrono::duration<float, std::micro>(t1 - t0).count());
      us_cv.push_back(std::chrono::duration<float, std::micro>(t2 - t1).count());
      tprogress.Tick();
    }
  }
  cv::setNumThreads(saved_threads);

  const double med_ours = Median(us_ours), med_cv = Median(us_cv);
  nlohmann::json timing = {{"us_per_frame_ours", med_ours},
                           {"us_per_frame_opencv", med_cv},
                           {"ratio_ours_over_opencv", med_ours / med_cv},
                           {"mean_us_per_frame_ours", Mean(us_ours)},
                           {"mean_us_per_frame_opencv", Mean(us_cv)},
                           {"timing_frames", o.timing_frames},
                           {"timing_features", timing_features},
                           {"timing_size", fmt::format("{}x{}", o.width, o.height)},
                           {"threads", 1}};
  nlohmann::json names = nlohmann::json::array();
  for (const auto& s : sources) names.push_back(s.name);
  nlohmann::json config = {
      {"source", source_kind},
      {"data_root", o.data_root.string()},
      {"images_dir", o.images_dir.string()},
      {"images", names},
      {"num_features", o.num_features},
      {"width", o.width},
      {"height", o.height},
      {"window_size", o.window_size},
      {"pyramid_levels", o.pyramid_levels},
      {"warps_per_image", o.warps_per_image},
      {"seed", o.seed},
      {"jobs", o.jobs},
      {"opencv_criteria", "COUNT+EPS, 30 iterations, 0.01 px"},
      {"warps", "similarity about the centre: |t| <= 20 px, |rotation| <= 5 deg, scale 0.95-1.05"},
      {"definitions",
       {{"survival", "fraction of selected features reported tracked and within 1 px of the "
                     "true position"},
        {"gain_A", "J' = A J (bias 0); gain_A_bias_pB / _mB adds +B / -B; saturated to 8 bits"},
        {"vignette", "J' = J (1 - 0.5 r^2)(0.7 + 0.6 x / width), r = radius / corner radius"},
        {"median_epe", "median end-point error of the features reported tracked, all conditions"},
        {"us_per_frame", "median wall time of one frame: both pyramids + tracking, one core"}}}};
  if (!o.shard.All()) config["shard"] = o.shard.ToString();

  std::vector<std::vector<std::string>> image_rows;
  for (std::size_t si = first; si < last; ++si) {
    for (TrackerKind kind : kTrackers) {
      const auto& [g10, g06] = per_image[si][kind];
      image_rows.push_back({sources[si].name, TrackerName(kind), std::to_string(g10.features),
                            FormatNumber(g10.Survival()), FormatNumber(g06.Survival())});
    }
  }
  KltBenchResult out = Summarise(conditions, tallies, image_rows, std::move(timing), std::move(config));
  if (!o.shard.All()) out.shard_tallies = TalliesToJson(conditions, tallies, image_rows);
  return out;
}

std::string KltBenchResult::BriefReport() const {
  const auto& m = summary.metrics;
  const auto& t = summary.timing;
  auto num = [](const nlohmann::json& j, const char* k) {
    return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan("");
  };
  return fmt::format(
      "KLT bench ({} images): survival within 1 px at gain 0.6: ours {:.3f}, OpenCV {:.3f}; "
      "at gain 1.0: ours {:.3f}, OpenCV {:.3f}; median EPE ours {:.3f} px, OpenCV {:.3f} px; "
      "per frame ours {:.0f} us, OpenCV {:.0f} us (ratio {:.2f})",
      summary.config.value("images", nlohmann::json::array()).size(),
      num(m, "survival_ours_gain_0_6"), num(m, "survival_opencv_gain_0_6"),
      num(m, "survival_ours_gain_1_0"), num(m, "survival_opencv_gain_1_0"),
      num(m, "median_epe_ours_px"), num(m, "median_epe_opencv_px"),
      num(t, "us_per_frame_ours"), num(t, "us_per_frame_opencv"),
      num(t, "ratio_ours_over_opencv"));
}

KltBenchResult MergeKltBenchShards(const std::vector<fs::path>& shard_dirs) {
  const std::vector<Condition> conditions = MakeConditions();
  std::vector<std::map<TrackerKind, Tally>> tallies(conditions.size());
  std::vector<std::vector<std::string>> image_rows;
  Summary first;
  for (std::size_t k = 0; k < shard_dirs.size(); ++k) {
    const fs::path path = shard_dirs[k] / "shard_tallies.json";
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot open (not a bench klt --shard output?)");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
      for (const auto& row : j.at("image_rows")) image_rows.push_back(row.get<std::vector<std::string>>());
      for (std::size_t ci = 0; ci < conditions.size(); ++ci) {
        const nlohmann::json& c = j.at("conditions").at(conditions[ci].name);
        for (TrackerKind kind : kTrackers) {
          const nlohmann::json& t = c.at(TrackerName(kind));
          Tally& sum = tallies[ci][kind];
          sum.features += t.at("features").get<long>();
          sum.tracked += t.at("tracked").get<long>();
          sum.within_1px += t.at("within_1px").get<long>();
          for (const auto& [why, n] : t.at("lost").items()) sum.lost[why] += n.get<long>();
          const auto epe = t.at("epe_tracked").get<std::vector<float>>();
          sum.epe_tracked.insert(sum.epe_tracked.end(), epe.begin(), epe.end());
        }
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path, std::string("malformed shard tallies: ") + e.what());
    }
    if (k == 0) first = ReadSummary(shard_dirs[k] / "summary.json");
  }
  nlohmann::json config = first.config;
  config.erase("shard");
  config.erase("command");
  return Summarise(conditions, tallies, image_rows, first.timing, std::move(config));
}

void WriteKltBench(const KltBenchResult& result, const std::filesystem::path& out_dir) {
  EnsureOutputDir(out_dir);
  result.per_condition.Write(out_dir / "conditions.csv");
  result.per_image.Write(out_dir / "images.csv");
  if (!result.shard_tallies.is_null()) {
    WriteFileAtomic(out_dir / "shard_tallies.json", result.shard_tallies.dump() + "\n");
  }
  WriteSummary(out_dir, result.summary);  // last: its presence marks a complete output
}

}  // namespace otsv::eval
