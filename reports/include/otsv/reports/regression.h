#pragma once

// Metric regression: reports/baselines.json holds, per quick-run result folder, the command
// that makes it, and per metric a baseline value (from a run someone made), a tolerance and
// a direction (higher or lower is better). CheckRegression compares a results root (one
// folder per result, each with summary.json) against it; `otsv regression` prints the table
// and fails when a metric is worse than its baseline beyond its tolerance.
//
// baselines.json:
//   {"results": {"NAME": {"command": "...", "needs_data": false}, ...},
//    "metrics": [{"result": "NAME", "metric": "a.b.c", "baseline": 0.18,
//                 "tolerance": 0.05, "direction": "lower"}, ...]}
// "metric" is a dotted path into summary.json's metrics ("combination.accuracy_m").

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::reports {

enum class Direction { kHigher, kLower };

struct BaselineMetric {
  std::string result;
  std::string metric;
  double baseline = 0;
  double tolerance = 0;
  Direction direction = Direction::kHigher;
};

struct BaselineResult {
  std::string name;
  std::string command;
  bool needs_data = false;  // made from ../shared/data: skipped, not failed, when absent
};

struct Baselines {
  std::vector<BaselineResult> results;
  std::vector<BaselineMetric> metrics;
};

// Throws InputError naming the file and the field ("metrics[3].tolerance") when malformed:
// unknown result, direction not higher/lower, negative or non-finite numbers.
Baselines ReadBaselines(const std::filesystem::path& path);

enum class Verdict { kOk, kImproved, kRegressed, kMissing, kSkipped };
std::string_view ToString(Verdict v);

struct MetricCheck {
  BaselineMetric metric;
  double value = 0;  // NaN when missing
  Verdict verdict = Verdict::kOk;
};

struct RegressionReport {
  std::vector<MetricCheck> checks;
  // Regressed or missing metrics: the check fails.
  bool Failed() const;
  // metric, baseline, value, tolerance, direction, verdict; one line per metric.
  std::string Table() const;
};

// Reads results_root/<result>/summary.json for every result. A missing folder is
// kSkipped for a needs_data result, kMissing otherwise; a metric absent from the summary
// or not a finite number is kMissing. Worse than baseline by more than the tolerance:
// kRegressed; better by more: kImproved (update the baseline in the same commit).
RegressionReport CheckRegression(const Baselines& baselines, const std::filesystem::path& results_root);

}  // namespace otsv::reports
