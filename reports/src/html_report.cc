#include "otsv/reports/html_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <system_error>
#include <utility>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/reports/csv_reader.h"

namespace otsv::reports {
namespace {

namespace fs = std::filesystem;

// Kept small and inline so that the page reads the same offline, from a file:// URL, or as
// a CI artifact.
constexpr const char* kStyle = R"(
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 2em;
       color: #222; background: #fff; line-height: 1.4; }
h1 { margin-bottom: 0.2em; }
h2 { border-bottom: 2px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
h3 { margin-bottom: 0.3em; }
.path, .note, .empty { color: #666; font-size: 0.9em; }
.scroll { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; margin: 0.3em 0 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
tr:nth-child(even) td { background: #fafafa; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.kv td:first-child { font-family: ui-monospace, monospace; }
nav ul { padding-left: 1.2em; }
.warning { background: #fff4e5; border-left: 4px solid #f0a020; padding: 0.4em 0.8em; }
.figures { display: flex; flex-wrap: wrap; gap: 1.5em; align-items: flex-start; }
figure { margin: 0.5em 0 1em 0; max-width: 100%; flex: 0 1 auto; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; }
figcaption code { font-size: 0.95em; background: #f5f5f5; padding: 0 0.2em; word-break: break-all; }
td.better { font-weight: bold; }
)";

// A cell the evals wrote as a number ("nan" and "inf" included).
bool LooksNumeric(const std::string& cell) { return ParseNumber(cell).has_value(); }

std::string ValueText(const nlohmann::json& value, int digits) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return eval::FormatNumber(value.get<double>(), digits);
  return value.dump();
}

// Nested objects become dotted keys ("klt.window_size"), so every table has two columns.
void Flatten(const nlohmann::json& value, const std::string& prefix, int digits,
             std::vector<std::pair<std::string, std::string>>* out) {
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, child] : value.items()) {
      Flatten(child, prefix.empty() ? key : prefix + "." + key, digits, out);
    }
    return;
  }
  out->emplace_back(prefix, ValueText(value, digits));
}

// A table cell; numbers align right, `bold` marks the better of a pair.
std::string Cell(const char* tag, const std::string& text, bool bold = false) {
  const bool num = std::string_view(tag) == "td" && LooksNumeric(text);
  std::string cls = num ? "num" : "";
  if (bold) cls += cls.empty() ? "better" : " better";
  return fmt::format("<{}{}>{}</{}>", tag, cls.empty() ? "" : " class=\"" + cls + "\"", EscapeHtml(text), tag);
}

void AppendKeyValueTable(const std::string& title, const nlohmann::json& object, int digits,
                         std::string* html) {
  *html += fmt::format("<h3>{}</h3>\n", EscapeHtml(title));
  if (object.empty()) {
    *html += "<p class=\"empty\">none</p>\n";
    return;
  }
  std::vector<std::pair<std::string, std::string>> rows;
  Flatten(object, "", digits, &rows);
  *html += "<table class=\"kv\">\n<tr><th>name</th><th>value</th></tr>\n";
  for (const auto& [key, value] : rows) {
    *html += "<tr>" + Cell("td", key) + Cell("td", value) + "</tr>\n";
  }
  *html += "</table>\n";
}

void AppendCsvTable(const ReportCsv& csv, std::string* html) {
  *html += fmt::format("<h3>{}</h3>\n", EscapeHtml(csv.file_name));
  if (csv.header.empty()) {
    *html += "<p class=\"empty\">empty file</p>\n";
    return;
  }
  if (csv.rows.size() < csv.total_rows) {
    *html += fmt::format("<p class=\"note\">showing the first {} of {} rows</p>\n",
                         csv.rows.size(), csv.total_rows);
  } else {
    *html += fmt::format("<p class=\"note\">{} row{}</p>\n", csv.total_rows,
                         csv.total_rows == 1 ? "" : "s");
  }
  std::size_t columns = csv.header.size();
  for (const auto& row : csv.rows) columns = std::max(columns, row.size());
  *html += "<div class=\"scroll\"><table>\n<tr>";
  for (std::size_t c = 0; c < columns; ++c) {
    *html += Cell("th", c < csv.header.size() ? csv.header[c] : std::string());
  }
  *html += "</tr>\n";
  for (const auto& row : csv.rows) {
    *html += "<tr>";
    for (std::size_t c = 0; c < columns; ++c) {
      *html += Cell("td", c < row.size() ? row[c] : std::string());
    }
    *html += "</tr>\n";
  }
  *html += "</table></div>\n";
}

const ReportCsv* FindCsv(const ReportInput& input, std::string_view name) {
  for (const ReportCsv& c : input.csv_files) {
    if (c.file_name == name) return &c;
  }
  return nullptr;
}

// Column `name` of a row, empty when the file has no such column.
std::string Column(const ReportCsv& csv, const std::vector<std::string>& row, std::string_view name) {
  for (std::size_t c = 0; c < csv.header.size() && c < row.size(); ++c) {
    if (csv.header[c] == name) return row[c];
  }
  return {};
}

// A table of rows; a cell in `better` (same shape) is shown in bold.
void AppendRows(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                const std::vector<std::vector<bool>>& better, std::string* html) {
  *html += "<div class=\"scroll\"><table>\n<tr>";
  for (const std::string& h : header) *html += Cell("th", h);
  *html += "</tr>\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    *html += "<tr>";
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      const bool bold = r < better.size() && c < better[r].size() && better[r][c];
      *html += Cell("td", rows[r][c], bold);
    }
    *html += "</tr>\n";
  }
  *html += "</table></div>\n";
}

double ToDouble(const std::string& s) { return ParseNumber(s).value_or(std::nan("")); }

// Table 3.1: ours beside the dissertation's, lower is better (the lower of a pair in bold,
// as the dissertation marks the lowest number).
void AppendTable31(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<bool>> better;
  std::size_t offset_runs = 0;
  for (const ReportInput* in : inputs) {
    const ReportCsv* t = FindCsv(*in, "table_3_1.csv");
    if (t == nullptr) continue;
    // Runs started off the path on purpose (Fig. 3.17, scripts/pathfollow_sensitivity) are
    // not Table 3.1's small random start errors.
    const nlohmann::json& c = in->summary.config;
    bool offset = false;
    for (const char* key : {"start_offset_lateral_m", "start_offset_along_m", "start_offset_heading_deg"}) {
      offset = offset || (c.contains(key) && c[key].is_number() && c[key].get<double>() != 0.0);
    }
    if (offset) {
      ++offset_runs;
      continue;
    }
    for (const auto& row : t->rows) {
      std::vector<std::string> out = {in->name, Column(*t, row, "scenario"), Column(*t, row, "variant"),
                                      Column(*t, row, "trials_completed") + "/" + Column(*t, row, "trials")};
      std::vector<bool> bold(out.size(), false);
      for (const char* m : {"accuracy_m", "repeatability_m", "max_error_m"}) {
        const std::string ours = Column(*t, row, m), ref = Column(*t, row, std::string("dissertation_") + m);
        out.push_back(ours);
        out.push_back(ref.empty() ? "-" : ref);
        const double a = ToDouble(ours), b = ToDouble(ref);
        bold.push_back(a <= b);
        bold.push_back(b < a);
      }
      rows.push_back(std::move(out));
      better.push_back(std::move(bold));
    }
  }
  *html += "<h3>Table 3.1: accuracy and repeatability, ours beside the dissertation's (m)</h3>\n";
  AppendRows({"folder", "scenario", "variant", "completed", "accuracy", "dissertation", "repeatability",
              "dissertation", "max error", "dissertation"},
             rows, better, html);
  if (offset_runs > 0) {
    *html += fmt::format("<p class=\"note\">{} folder{} with a fixed start offset (the sensitivity runs) not "
                         "in this table.</p>\n", offset_runs, offset_runs == 1 ? "" : "s");
  }
}

void AppendGriefTable(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  for (const ReportInput* in : inputs) {
    const ReportCsv* t = FindCsv(*in, "grief_sets.csv");
    if (t == nullptr) continue;
    for (const auto& row : t->rows) {
      if (Column(*t, row, "set") != "all") continue;
      rows.push_back({in->name, Column(*t, row, "method"), Column(*t, row, "turn_pairs"),
                      Column(*t, row, "turn_direction_accuracy"), Column(*t, row, "dont_turn_share"),
                      Column(*t, row, "ms_per_pair")});
    }
  }
  *html += "<h3>Turn direction over all sets (histogram: the SIFT histogram-voting baseline)</h3>\n";
  AppendRows({"folder", "method", "turn pairs", "turn direction accuracy", "don't-turn share", "ms per pair"},
             rows, {}, html);
}

void AppendKltTable(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<bool>> better;
  for (const ReportInput* in : inputs) {
    const ReportCsv* t = FindCsv(*in, "conditions.csv");
    if (t == nullptr) continue;
    std::vector<std::string> order;
    std::map<std::string, std::pair<std::string, std::string>> by_condition;  // ours, opencv
    for (const auto& row : t->rows) {
      const std::string cond = Column(*t, row, "condition"), tracker = Column(*t, row, "tracker");
      if (tracker != "ours" && tracker != "opencv") continue;
      if (!by_condition.count(cond)) order.push_back(cond);
      (tracker == "ours" ? by_condition[cond].first : by_condition[cond].second) = Column(*t, row, "survival");
    }
    for (const std::string& cond : order) {
      const auto& [ours, cv] = by_condition[cond];
      rows.push_back({in->name, cond, ours, cv});
      better.push_back({false, false, ToDouble(ours) >= ToDouble(cv), ToDouble(cv) > ToDouble(ours)});
    }
  }
  *html += "<h3>Survival within 1 px, ours beside OpenCV's calcOpticalFlowPyrLK</h3>\n";
  AppendRows({"folder", "condition", "ours", "OpenCV"}, rows, better, html);
}

// Person tracking (Sec. 4.5, issue 6): every tracker's OTB-style scores per sequence, the
// best precision at 20 px of a sequence in bold.
void AppendPersonTrackerTable(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<bool>> better;
  for (const ReportInput* in : inputs) {
    const ReportCsv* t = FindCsv(*in, "trackers.csv");
    if (t == nullptr) continue;
    std::map<std::string, double> best;  // sequence -> best precision at 20 px
    for (const auto& row : t->rows) {
      double& b = best.try_emplace(Column(*t, row, "sequence"), -1.0).first->second;
      b = std::max(b, ToDouble(Column(*t, row, "precision_20px")));
    }
    for (const auto& row : t->rows) {
      const std::string p20 = Column(*t, row, "precision_20px");
      rows.push_back({in->name, Column(*t, row, "sequence"), Column(*t, row, "tracker"), p20,
                      Column(*t, row, "precision_50px"), Column(*t, row, "success_auc"),
                      Column(*t, row, "frames_until_lost") + "/" + Column(*t, row, "frames"), Column(*t, row, "fps")});
      std::vector<bool> bold(rows.back().size(), false);
      bold[3] = ToDouble(p20) >= best[Column(*t, row, "sequence")];
      better.push_back(std::move(bold));
    }
  }
  if (rows.empty()) return;
  *html += "<h3>Trackers on each sequence, from its first true box (bsfs_auto: BSFS with no box; the best "
           "precision at 20 px in bold)</h3>\n";
  AppendRows({"folder", "sequence", "tracker", "precision 20 px", "precision 50 px", "success AUC",
              "frames until lost", "frames/s"},
             rows, better, html);
}

// The closed loop of Sec. 4.5: each trial's person and outcome (the dissertation: 9 of 10
// trials on its robot).
void AppendPersonTrialTable(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<bool>> better;
  std::string totals;
  for (const ReportInput* in : inputs) {
    const ReportCsv* t = FindCsv(*in, "trials.csv");
    if (t == nullptr || !in->summary.metrics.contains("trials_succeeded")) continue;
    int succeeded = 0;
    for (const auto& row : t->rows) {
      const bool ok = Column(*t, row, "succeeded") == "1" || Column(*t, row, "succeeded") == "true";
      succeeded += ok ? 1 : 0;
      rows.push_back({in->name, Column(*t, row, "trial"), Column(*t, row, "shirt"), Column(*t, row, "speed_mps"),
                      ok ? "yes" : "no", Column(*t, row, "time_followed_s"), Column(*t, row, "failure")});
      better.push_back({false, false, false, false, ok, false, false});
    }
    const nlohmann::json& c = in->summary.config;
    const std::string duration = c.contains("duration_s") && c["duration_s"].is_number()
                                     ? eval::FormatNumber(c["duration_s"].get<double>(), 4) + " s"
                                     : "the trial's";
    totals += fmt::format("<p>{}: <b>{} of {}</b> trials followed to the end of {} (the dissertation: 9 of 10 on "
                          "its robot).</p>\n",
                          EscapeHtml(in->name), succeeded, t->rows.size(), duration);
  }
  if (rows.empty()) return;
  *html += "<h3>Closed-loop trials in the simulator (Sec. 4.5)</h3>\n" + totals;
  AppendRows({"folder", "trial", "shirt", "speed (m/s)", "followed to the end", "time followed (s)", "failure"}, rows,
             better, html);
}

// The corridor drive of Fig. 5.25 beside the dissertation's figures (every door found,
// 0.008 false positives per metre driven).
void AppendCorridorTable(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  for (const ReportInput* in : inputs) {
    const nlohmann::json& m = in->summary.metrics;
    if (!m.contains("detection_rate_corridor")) continue;
    auto number = [&](const char* key) {
      return m.contains(key) && m[key].is_number() ? eval::FormatNumber(m[key].get<double>(), 4) : std::string("-");
    };
    rows.push_back({in->name, number("trials"), number("doors_found") + "/" + number("doors_passed"),
                    number("detection_rate_corridor"), "1", number("false_tracks"), number("distance_m"),
                    number("fp_per_m"), "0.008"});
  }
  if (rows.empty()) return;
  *html += "<h3>Corridor drive, doors detected and tracked (Fig. 5.25)</h3>\n";
  AppendRows({"folder", "trials", "doors found", "detection rate", "dissertation", "false tracks", "distance (m)",
              "false per m", "dissertation"},
             rows, {}, html);
}

// Table 5.1 of the dissertation: true and false positives of 462 labelled doors on its 477
// test images (Sec. 5.9).
struct DoorReference {
  const char* method;
  int tp, fp;
};
constexpr DoorReference kTable51[] = {{"mcmc", 430, 30}, {"ddmcmc", 407, 33}, {"adaboost", 392, 31}};
constexpr int kTable51Doors = 462, kTable51Images = 477;

std::string Rate(double v) { return std::isfinite(v) ? eval::FormatNumber(v, 3) : std::string("-"); }

// Table 5.1 ours beside the dissertation's: counts, and the rates that compare across
// data sets of different sizes (the better rate of a pair in bold).
void AppendTable51(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<bool>> better;
  for (const ReportInput* in : inputs) {
    const ReportCsv* t = FindCsv(*in, "table_5_1.csv");
    if (t == nullptr) continue;
    for (const auto& row : t->rows) {
      const std::string method = Column(*t, row, "method");
      const std::string tp = Column(*t, row, "true_positive"), fp = Column(*t, row, "false_positive");
      const double gt = ToDouble(Column(*t, row, "gt_doors")), images = ToDouble(Column(*t, row, "images"));
      const double rate = ToDouble(tp) / gt, fppi = ToDouble(fp) / images;
      const DoorReference* ref = nullptr;
      for (const DoorReference& r : kTable51) {
        if (method == r.method) ref = &r;
      }
      const double ref_rate = ref ? double(ref->tp) / kTable51Doors : std::nan("");
      const double ref_fppi = ref ? double(ref->fp) / kTable51Images : std::nan("");
      rows.push_back({in->name, method, Column(*t, row, "images"), Column(*t, row, "gt_doors"), tp,
                      ref ? std::to_string(ref->tp) : "-", fp, ref ? std::to_string(ref->fp) : "-", Rate(rate),
                      Rate(ref_rate), Rate(fppi), Rate(ref_fppi)});
      std::vector<bool> bold(rows.back().size(), false);
      bold[8] = rate >= ref_rate;
      bold[9] = ref_rate > rate;
      bold[10] = fppi <= ref_fppi;
      bold[11] = ref_fppi < fppi;
      better.push_back(std::move(bold));
    }
  }
  if (rows.empty()) return;
  *html += "<h3>Table 5.1: detections at the operating threshold, ours beside the dissertation's (its 462 "
           "labelled doors on 477 test images; IoU &ge; 0.5)</h3>\n";
  AppendRows({"folder", "method", "images", "doors", "TP", "dissertation", "FP", "dissertation", "detection rate",
              "dissertation", "FP per image", "dissertation"},
             rows, better, html);
  *html += "<p class=\"note\">The dissertation's text gives other operating points for the same methods: MCMC "
           "90% at 0.07 false positives per image, DDMCMC 86% at 0.09 (Sec. 5.9); ddmcmc_90 (the score 90% "
           "maximized) and the uncalibrated run have no row in its Table 5.1. TP, FP: true and false positives at "
           "the operating threshold (table_5_1.csv).</p>\n";
}

// The equal error rates of the cue ablation (Fig. 5.20, 5.23): each cue alone and each
// combination K1..Kn, beside the dissertation's where its text gives one (K5-K7: about 0.05).
void AppendEerTable(const std::vector<const ReportInput*>& inputs, std::string* html) {
  static const std::map<std::string, std::string> kReference = {{"K5", "0.05"}, {"K6", "0.05"}, {"K7", "0.05"}};
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<bool>> better;
  for (const ReportInput* in : inputs) {
    const ReportCsv* t = FindCsv(*in, "ablation.csv");
    if (t == nullptr) continue;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& row : t->rows) best = std::min(best, ToDouble(Column(*t, row, "eer")));
    for (const auto& row : t->rows) {
      const std::string name = Column(*t, row, "name"), eer = Column(*t, row, "eer");
      const auto ref = kReference.find(name);
      std::string cues = Column(*t, row, "cues");  // "a+b+c" as "a + b + c", so that a long list wraps
      for (std::size_t at = cues.find('+'); at != std::string::npos; at = cues.find('+', at + 3)) {
        cues.replace(at, 1, " + ");
      }
      rows.push_back({in->name, name, cues, eer, ref == kReference.end() ? "-" : ref->second});
      better.push_back({false, false, false, ToDouble(eer) <= best, false});
    }
  }
  if (rows.empty()) return;
  *html += "<h3>Equal error rates of each cue alone and of the combinations (Fig. 5.20, 5.22-5.23; the lowest "
           "of a folder in bold)</h3>\n";
  AppendRows({"folder", "name", "cues", "EER", "dissertation"}, rows, better, html);
  *html += "<p class=\"note\">The dissertation gives only \"the EERs of K5, K6, K7 are almost same (0.05)\"; its "
           "combinations are its own cue sets, ordered by its Adaboost weights (Fig. 5.21; its K5: width, color, "
           "concavity, bottom gap and edge intensity), not the same sets as ours.</p>\n";
}

// eval pathfollow --corridor: the metrics "<variant>_gate<g>" per variant and min-progress gate.
void AppendCorridorTransitionTable(const std::vector<const ReportInput*>& inputs, std::string* html) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<bool>> better;
  for (const ReportInput* in : inputs) {
    const nlohmann::json& m = in->summary.metrics;
    if (!m.is_object()) continue;
    for (const auto& [key, v] : m.items()) {
      const std::size_t at = key.rfind("_gate");
      if (at == std::string::npos || !v.is_object()) continue;
      auto number = [&](const char* k) {
        return v.contains(k) && v[k].is_number() ? eval::FormatNumber(v[k].get<double>(), 4) : std::string("-");
      };
      rows.push_back({in->name, key.substr(0, at), key.substr(at + 5),
                      number("transitions_found") + "/" + number("transitions_expected"),
                      number("within_truth"), number("share_within_truth"), number("mean_abs_offset_frames"),
                      number("median_abs_offset_frames"), number("max_abs_offset_frames")});
      better.push_back({});
    }
  }
  if (rows.empty()) return;
  *html += "<h3>Segment transitions against the frame-aligned ground truth (query frame q is the place of "
           "reference frame q, &plusmn;2 frames)</h3>\n";
  AppendRows({"folder", "variant", "min progress", "transitions found", "within truth", "share within truth",
              "mean |offset| (frames)", "median |offset|", "max |offset|"},
             rows, better, html);
}

// The kind's headline table; kinds without one show their CSVs in the folder sections only.
void AppendHeadlineTable(EvalKind kind, const std::vector<const ReportInput*>& inputs, std::string* html) {
  switch (kind) {
    case EvalKind::kPathfollowSim: AppendTable31(inputs, html); break;
    case EvalKind::kPathfollowGrief: AppendGriefTable(inputs, html); break;
    case EvalKind::kKltBench: AppendKltTable(inputs, html); break;
    case EvalKind::kPathfollowCorridor: AppendCorridorTransitionTable(inputs, html); break;
    case EvalKind::kDoors:
      AppendTable51(inputs, html);
      AppendEerTable(inputs, html);
      AppendCorridorTable(inputs, html);
      break;
    case EvalKind::kPerson:
      AppendPersonTrackerTable(inputs, html);
      AppendPersonTrialTable(inputs, html);
      break;
    case EvalKind::kOther: break;
  }
}

// ---- Speed: every stage's rate per second, beside the dissertation's figure for the same stage.

struct SpeedRow {
  std::string stage, key, unit;
  double per_second = 0;
  double wall_per_second = 0;               // fps_wall_X beside fps_X (CPU time); 0: none
  std::string reference, reference_source;  // the dissertation's, empty when it gives none
};

bool StartsWith(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

// "ddmcmc_90_320x240" -> {"ddmcmc_90", "320x240"}; no size suffix: {text, ""}.
std::pair<std::string, std::string> SplitSize(const std::string& text) {
  const std::size_t at = text.rfind('_');
  if (at == std::string::npos) return {text, ""};
  const std::string size = text.substr(at + 1);
  const std::size_t x = size.find('x');
  const bool digits = x != std::string::npos && x > 0 && x + 1 < size.size() &&
                      std::all_of(size.begin(), size.end(), [](char c) { return c == 'x' || (c >= '0' && c <= '9'); });
  return digits ? std::make_pair(text.substr(0, at), size) : std::make_pair(text, std::string());
}

// The dissertation's speed of the stage a timing key measures (Sec. 3.4, 4.5, 5.9).
void SetReference(EvalKind kind, const std::string& what, SpeedRow* row) {
  auto set = [&](const char* value, const char* source) {
    row->reference = value;
    row->reference_source = source;
  };
  if (kind == EvalKind::kDoors && what == "ddmcmc_90") {
    set("4.2", "Sec. 5.9: DDMCMC with the score 90% maximized");
  } else if (kind == EvalKind::kDoors && what == "ddmcmc") {
    set("0.16", "Sec. 5.9: DDMCMC with the score completely maximized");
  } else if (kind == EvalKind::kDoors && what == "detect_track") {
    set("5", "Sec. 5.9: the door detector, 5 frame/s");
  } else if (kind == EvalKind::kPerson && StartsWith(what, "bsfs") && what != "bsfs_mono") {
    set("16", "Sec. 4.5: the whole person follower (stereo BSFS, face detection, control) on average");
  } else if (what == "klt_ours" || what == "replay_step") {
    set("30", "Sec. 3.4: 320x240 images acquired at 30 Hz and tracked by KLT (at most 60 features)");
  }
}

std::vector<SpeedRow> SpeedRows(const ReportInput& in, EvalKind kind) {
  std::vector<SpeedRow> rows;
  const nlohmann::json& t = in.summary.timing;
  if (!t.is_object()) return rows;
  auto add = [&](std::string stage, const std::string& key, std::string unit, double per_second,
                 const std::string& what) {
    if (!std::isfinite(per_second) || per_second <= 0) return;
    SpeedRow r{std::move(stage), key, std::move(unit), per_second, 0, {}, {}};
    const std::string wall_key = StartsWith(key, "fps_") ? "fps_wall_" + key.substr(4) : std::string();
    if (!wall_key.empty() && t.contains(wall_key) && t[wall_key].is_number()) {
      r.wall_per_second = t[wall_key].get<double>();
    }
    SetReference(kind, what, &r);
    rows.push_back(std::move(r));
  };
  for (const auto& [key, v] : t.items()) {
    if (!v.is_number()) continue;
    const double x = v.get<double>();
    if (StartsWith(key, "fps_")) {
      const bool wall = StartsWith(key, "fps_wall_");
      if (wall && t.contains("fps_" + key.substr(9))) continue;  // beside its CPU-time rate
      const auto [what, size] = SplitSize(key.substr(wall ? 9 : 4));
      // eval person --seq writes fps_bsfs and fps_bsfs_WxH, the same number: shown once, with the size.
      bool sized_twin = false;
      for (const auto& [other, w] : t.items()) {
        sized_twin = sized_twin || (size.empty() && other != key && SplitSize(other).first == key && w == v);
      }
      if (sized_twin) continue;
      std::string stage;
      if (what == "render") {
        stage = "simulator rendering (not a stage of the method)";
      } else if (kind == EvalKind::kDoors && what == "detect_track") {
        stage = "door detection and tracking on the corridor drive, per camera frame";
      } else if (kind == EvalKind::kDoors) {
        stage = "door detection, " + what;
      } else if (kind == EvalKind::kPerson) {
        stage = "person tracking, " + what + (StartsWith(what, "bsfs") ? "" : " (baseline)");
      } else {
        stage = what;
      }
      if (!size.empty()) stage += ", " + size;
      add(stage, key, "frames/s", x, what);
    } else if (StartsWith(key, "us_per_frame_")) {
      const std::string tracker = key.substr(13);
      const std::string size = t.value("timing_size", std::string()), features =
          t.contains("timing_features") ? t["timing_features"].dump() : std::string("?");
      add("KLT tracking, " + tracker + (tracker == "opencv" ? " (baseline)" : "") + ", " + features +
              " features" + (size.empty() ? "" : ", " + size) + " (median frame)",
          key, "frames/s", 1e6 / x, "klt_" + tracker);
    } else if (key == "us_per_replay_step") {
      add("path following, one replay step", key, "steps/s", 1e6 / x, "replay_step");
    } else if (StartsWith(key, "ms_per_pair_")) {
      const std::string method = key.substr(12);
      add("GRIEF turn direction, " + method + (method == "histogram" ? " (baseline)" : ""), key, "pairs/s",
          1e3 / x, method);
    } else if (StartsWith(key, "ms_per_iteration_")) {
      add("door search, one iteration, " + key.substr(17), key, "iterations/s", 1e3 / x, key.substr(17));
    }
  }
  // eval person --otb: the trackers' speeds are in trackers.csv only, per sequence (the stored
  // baselines' as their authors reported them): frames over seconds summed over the sequences.
  if (const ReportCsv* c = FindCsv(in, "trackers.csv")) {
    struct Sum {
      double frames = 0, seconds = 0;
      int sequences = 0;
      std::string source;
    };
    std::vector<std::pair<std::string, Sum>> sums;
    for (const auto& row : c->rows) {
      const std::string tracker = Column(*c, row, "tracker");
      const double frames = ToDouble(Column(*c, row, "frames")), fps = ToDouble(Column(*c, row, "fps"));
      bool timed = false;  // already a timing key
      for (const auto& [key, v] : t.items()) timed = timed || SplitSize(key).first == "fps_" + tracker;
      if (timed || !(frames > 0) || !(fps > 0)) continue;
      auto it = std::find_if(sums.begin(), sums.end(), [&](const auto& p) { return p.first == tracker; });
      if (it == sums.end()) it = sums.insert(sums.end(), {tracker, Sum{0, 0, 0, Column(*c, row, "fps_source")}});
      it->second.frames += frames;
      it->second.seconds += frames / fps;
      ++it->second.sequences;
    }
    for (const auto& [tracker, sum] : sums) {
      const bool reported = !sum.source.empty() && sum.source != "measured";
      add(fmt::format("person tracking, {} ({}), over {} sequence{}", tracker,
                      reported ? "baseline; " + sum.source + " by its authors, not measured here"
                               : StartsWith(tracker, "bsfs") ? "measured" : "baseline",
                      sum.sequences, sum.sequences == 1 ? "" : "s"),
          "trackers.csv fps", "frames/s", sum.frames / sum.seconds, tracker);
    }
  }
  return rows;
}

// A rate: whole numbers from 1000 up (no exponent), else three significant digits.
std::string PerSecondText(double v) { return v >= 1000 ? fmt::format("{:.0f}", v) : eval::FormatNumber(v, 3); }

// The machine a summary names (config or timing "machine", "host" or "cpu"); empty: none.
std::string MachineOf(const eval::Summary& s) {
  for (const nlohmann::json* j : {&s.config, &s.timing}) {
    for (const char* key : {"machine", "host", "cpu"}) {
      if (j->is_object() && j->contains(key) && (*j)[key].is_string()) return (*j)[key].get<std::string>();
    }
  }
  return {};
}

// Returns false (and writes nothing) when no input has a timing the table knows.
bool AppendSpeedSection(const std::vector<ReportInput>& inputs, const std::vector<EvalKind>& kinds,
                        std::string* html) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> machines;  // each distinct one, "" for a folder that names none
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string machine = MachineOf(inputs[i].summary);
    for (const SpeedRow& r : SpeedRows(inputs[i], kinds[i])) {
      if (std::find(machines.begin(), machines.end(), machine) == machines.end()) machines.push_back(machine);
      rows.push_back({inputs[i].name, r.stage, PerSecondText(r.per_second),
                      r.wall_per_second > 0 ? PerSecondText(r.wall_per_second) : "-", r.unit,
                      r.reference.empty() ? "-" : r.reference, r.reference_source.empty() ? "-" : r.reference_source,
                      r.key, machine.empty() ? "not recorded" : machine});
    }
  }
  if (rows.empty()) return false;
  std::vector<std::string> header = {"folder", "stage", "rate", "wall clock", "unit", "dissertation",
                                     "the dissertation's figure", "timing key", "machine"};
  // One machine for every row: named once, above the table, not in a column.
  const bool one_machine = machines.size() == 1;
  if (one_machine) {
    header.pop_back();
    for (auto& row : rows) row.pop_back();
  }
  *html += "<section id=\"speed\">\n<h2>Speed</h2>\n";
  *html += "<p>Every stage's rate from the timing of each folder's summary.json (per second; microseconds or "
           "milliseconds per item inverted), the baselines measured in the same run beside ours, and the "
           "dissertation's figure for the same stage where it gives one. Its figures are from Visual C++ on a "
           "1.6 GHz Dell Inspiron 700m laptop; ours from the machine that ran each eval";
  if (!one_machine) {
    *html += " (the last column).</p>\n";
  } else if (machines.front().empty()) {
    *html += " (summary.json does not name it).</p>\n";
  } else {
    *html += ": " + EscapeHtml(machines.front()) + ".</p>\n";
  }
  AppendRows(header, rows, {}, html);
  *html += "<p class=\"note\">rate: per second as each eval times it (the door eval's "
           "<code>fps_METHOD_WxH</code>: CPU time of one thread; KLT, GRIEF and the replay step: wall-clock time); "
           "wall clock: the door eval's <code>fps_wall_METHOD_WxH</code>. The 30 Hz of Sec. 3.4 is the rate at "
           "which the dissertation's camera delivered the images that KLT processed, not a timed stage.</p>\n"
           "</section>\n";
  return true;
}

void AppendFigure(const Figure& f, std::string* html) {
  // The figure as wide as its image, so that its caption wraps under it and two figures
  // fit side by side on a wide screen.
  const std::string width = f.width_px > 0 ? fmt::format(" style=\"width: {}px\"", f.width_px) : "";
  *html += fmt::format("<figure{}>\n<h3>{}</h3>\n<img src=\"{}\" alt=\"{}\">\n<figcaption>{}", width,
                       EscapeHtml(f.title), EscapeHtml(f.file), EscapeHtml(f.title), EscapeHtml(f.caption));
  for (std::size_t i = 0; i < f.commands.size(); ++i) {
    *html += fmt::format("<br>Made by <code>{}</code>", EscapeHtml(f.commands[i]));
    if (i < f.sources.size()) *html += fmt::format(" into <code>{}</code>", EscapeHtml(f.sources[i]));
  }
  *html += "</figcaption>\n</figure>\n";
}

std::string FolderName(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec);
  if (ec) p = dir;
  p = p.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  return name.empty() ? p.string() : name;
}

}  // namespace

bool ReportOptions::Check(std::string* error) const {
  if (digits < 1 || digits > 17) {
    if (error != nullptr) *error = fmt::format("digits must be in [1, 17], got {}", digits);
    return false;
  }
  return true;
}

std::string EscapeHtml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

ReportInput ReadReportInput(const fs::path& dir, const ReportOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(dir, fs::exists(dir, ec) ? "not a folder" : "no such folder");
  }
  ReportInput input;
  input.name = FolderName(dir);
  input.dir = dir;
  input.summary = eval::ReadSummary(dir / "summary.json");

  std::vector<fs::path> csv_paths;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".csv") {
      csv_paths.push_back(entry.path());
    }
  }
  if (ec) throw InputError(dir, "cannot list folder: " + ec.message());
  std::sort(csv_paths.begin(), csv_paths.end());
  for (const auto& path : csv_paths) {
    CsvData data = ReadCsvFile(path);
    ReportCsv csv;
    csv.file_name = path.filename().string();
    csv.header = std::move(data.header);
    csv.total_rows = data.rows.size();
    if (data.rows.size() > options.max_csv_rows) data.rows.resize(options.max_csv_rows);
    csv.rows = std::move(data.rows);
    input.csv_files.push_back(std::move(csv));
  }
  return input;
}

std::string RenderHtmlReport(const std::vector<ReportInput>& inputs, const ReportOptions& options,
                             const PlotResult& plots) {
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>otsv report</title>\n<style>";
  html += kStyle;
  html += "</style>\n</head>\n<body>\n<h1>otsv report</h1>\n";
  html += fmt::format("<p class=\"note\">{} result folder{}, {} figure{}</p>\n", inputs.size(),
                      inputs.size() == 1 ? "" : "s", plots.figures.size(), plots.figures.size() == 1 ? "" : "s");
  for (const std::string& w : plots.warnings) {
    html += fmt::format("<p class=\"warning\">{}</p>\n", EscapeHtml(w));
  }
  std::vector<EvalKind> kinds(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) kinds[i] = DetectKind(inputs[i]);
  std::vector<EvalKind> present;
  for (EvalKind k : AllKinds()) {
    if (std::find(kinds.begin(), kinds.end(), k) != kinds.end()) present.push_back(k);
  }
  html += "<nav><ul>\n";
  for (EvalKind k : present) {
    html += fmt::format("<li><a href=\"#kind-{}\">{}</a></li>\n", ToString(k), EscapeHtml(KindTitle(k)));
  }
  std::string speed;
  const bool has_speed = AppendSpeedSection(inputs, kinds, &speed);
  if (has_speed) html += "<li><a href=\"#speed\">Speed</a></li>\n";
  html += "<li>Result folders<ul>\n";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    html += fmt::format("<li><a href=\"#result-{}\">{}</a></li>\n", i + 1, EscapeHtml(inputs[i].name));
  }
  html += "</ul></li>\n</ul></nav>\n";

  for (EvalKind k : present) {
    html += fmt::format("<section id=\"kind-{}\">\n<h2>{}</h2>\n", ToString(k), EscapeHtml(KindTitle(k)));
    std::vector<const ReportInput*> of_kind;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      if (kinds[i] == k) of_kind.push_back(&inputs[i]);
    }
    AppendHeadlineTable(k, of_kind, &html);
    html += "<div class=\"figures\">\n";
    for (const Figure& f : plots.figures) {
      if (f.kind == k) AppendFigure(f, &html);
    }
    html += "</div>\n";
    html += "<p class=\"note\">Folders:";
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      if (kinds[i] == k) html += fmt::format(" <a href=\"#result-{}\">{}</a>", i + 1, EscapeHtml(inputs[i].name));
    }
    html += "</p>\n</section>\n";
  }

  html += speed;
  html += "<h2>Result folders</h2>\n";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const ReportInput& input = inputs[i];
    html += fmt::format("<section id=\"result-{}\">\n<h2>{}</h2>\n", i + 1,
                        EscapeHtml(input.name));
    html += fmt::format("<p class=\"path\">{} ({})</p>\n", EscapeHtml(input.dir.string()), ToString(kinds[i]));
    AppendKeyValueTable("Metrics", input.summary.metrics, options.digits, &html);
    AppendKeyValueTable("Timing", input.summary.timing, options.digits, &html);
    AppendKeyValueTable("Config", input.summary.config, options.digits, &html);
    for (const ReportCsv& csv : input.csv_files) AppendCsvTable(csv, &html);
    html += "</section>\n";
  }
  html += "</body>\n</html>\n";
  return html;
}

fs::path WriteHtmlReport(const std::vector<ReportInput>& inputs, const fs::path& out_dir,
                         const ReportOptions& options, const PlotResult& plots) {
  eval::EnsureOutputDir(out_dir);
  const fs::path path = out_dir / "index.html";
  WriteFileAtomic(path, RenderHtmlReport(inputs, options, plots));
  return path;
}

}  // namespace otsv::reports
