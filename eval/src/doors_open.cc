#include "otsv/eval/doors_open.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "otsv/base/error.h"
#include "otsv/base/progress.h"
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
  return test.Check(error);
}

Summary RunOpenDoorEval(const OpenDoorEvalOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError("eval doors --open: " + error);
  EnsureOutputDir(out_dir);
  sim::DoorDbOptions db;
  db.n = o.images;
  db.seed = o.seed;
  db.p_ajar = o.p_ajar;
  db.p_open = o.p_open;
  db.second_view_step_m = o.step_m;
  sim::DoorDbGenerator generator(db);

  CsvTable doors_csv({"image", "door", "state", "open_angle_deg", "valid", "post_points", "post_inliers",
                      "inner_points", "inner_off_plane", "score"});
  struct Scored {
    double score;
    sim::DoorState state;
  };
  std::vector<Scored> scored;
  int closed = 0, not_closed = 0, invalid = 0;
  double test_s = 0;
  int tests = 0;
  Progress progress("eval doors --open", static_cast<std::size_t>(o.images), o.progress);
  for (int i = 0; i < o.images; ++i) {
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
      test_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ++tests;
      const bool open = l.state != sim::DoorState::kClosed;
      doors_csv.AddRow({fmt::format("{:06d}", i), std::to_string(k), std::string(sim::ToString(l.state)),
                        FormatNumber(l.open_angle_deg), e.valid ? "1" : "0", std::to_string(e.post_points),
                        std::to_string(e.post_inliers), std::to_string(e.inner_points),
                        std::to_string(e.inner_off_plane), e.valid ? FormatNumber(e.off_plane_fraction) : ""});
      if (!e.valid) {
        ++invalid;
        continue;
      }
      scored.push_back({e.off_plane_fraction, l.state});
      (open ? not_closed : closed) += 1;
    }
    progress.Tick();
  }

  // ROC of "not in the post plane" by the score (ties step together), its EER and area;
  // `positive` picks the positives, `use` the doors counted.
  struct Roc {
    double eer = std::nan(""), auc = std::nan("");
    int positives = 0, negatives = 0;
  };
  auto roc_of = [&](auto positive, auto use, CsvTable* csv) {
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
  };
  CsvTable roc({"threshold", "false_positive_rate", "true_positive_rate"});
  const Roc all = roc_of([](const Scored& x) { return x.state != sim::DoorState::kClosed; },
                         [](const Scored&) { return true; }, &roc);
  const Roc open_only = roc_of([](const Scored& x) { return x.state == sim::DoorState::kOpen; },
                               [](const Scored& x) { return x.state != sim::DoorState::kAjar; }, nullptr);
  doors_csv.Write(out_dir / "open_doors.csv");
  roc.Write(out_dir / "open_roc.csv");
  Summary summary;
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  summary.metrics = {{"open_door_eer", number(all.eer)},
                     {"open_door_auc", number(all.auc)},
                     {"open_door_eer_open_only", number(open_only.eer)},
                     {"open_door_auc_open_only", number(open_only.auc)},
                     {"doors_open", open_only.positives},
                     {"doors_tested", tests},
                     {"doors_closed", closed},
                     {"doors_open_or_ajar", not_closed},
                     {"doors_without_enough_points", invalid}};
  summary.timing = {{"ms_per_test", tests > 0 ? 1e3 * test_s / tests : 0.0}};
  summary.config = {{"eval", "doors_open"},
                    {"images", o.images},
                    {"seed", o.seed},
                    {"step_m", o.step_m},
                    {"p_ajar", o.p_ajar},
                    {"p_open", o.p_open},
                    {"post_band_px", o.test.post_band_px},
                    {"inner_margin_px", o.test.inner_margin_px},
                    {"inlier_px", o.test.inlier_px},
                    {"positives", "doors open or ajar (not in the post plane)"}};
  WriteSummary(out_dir, summary);
  return summary;
}

}  // namespace otsv::eval
