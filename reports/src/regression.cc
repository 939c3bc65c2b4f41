#include "otsv/reports/regression.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/eval/output.h"

namespace otsv::reports {
namespace {

namespace fs = std::filesystem;

double FiniteNumber(const nlohmann::json& j, const fs::path& path, const std::string& field, bool non_negative) {
  if (!j.is_number()) throw InputError(path, field + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v) || (non_negative && v < 0)) {
    throw InputError(path, fmt::format("{}: expected a finite number{}, got {}", field,
                                       non_negative ? " >= 0" : "", j.dump()));
  }
  return v;
}

std::string StringField(const nlohmann::json& j, const char* key, const fs::path& path, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string() || j[key].get<std::string>().empty()) {
    throw InputError(path, fmt::format("{}.{}: missing or not a string", where, key));
  }
  return j[key].get<std::string>();
}

// metrics["a"]["b"] for "a.b"; null when any part is missing.
const nlohmann::json* Lookup(const nlohmann::json& metrics, const std::string& dotted) {
  const nlohmann::json* node = &metrics;
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const std::size_t dot = std::min(dotted.find('.', start), dotted.size());
    const std::string key = dotted.substr(start, dot - start);
    if (!node->is_object() || !node->contains(key)) {
      // Keys may contain dots themselves; try the rest as one key.
      const std::string rest = dotted.substr(start);
      if (node->is_object() && node->contains(rest)) return &(*node)[rest];
      return nullptr;
    }
    node = &(*node)[key];
    start = dot + 1;
  }
  return node;
}

}  // namespace

std::string_view ToString(Verdict v) {
  switch (v) {
    case Verdict::kOk: return "ok";
    case Verdict::kImproved: return "improved (update the baseline)";
    case Verdict::kRegressed: return "REGRESSED";
    case Verdict::kMissing: return "MISSING";
    case Verdict::kSkipped: return "skipped (needs the data root; no result)";
  }
  return "?";
}

Baselines ReadBaselines(const fs::path& path) {
  const nlohmann::json j = ReadJsonFile(path, "baselines");
  if (!j.is_object() || !j.contains("results") || !j["results"].is_object()) {
    throw InputError(path, "results: missing or not an object");
  }
  if (!j.contains("metrics") || !j["metrics"].is_array()) throw InputError(path, "metrics: missing or not an array");
  Baselines b;
  for (const auto& [name, r] : j["results"].items()) {
    const std::string where = "results." + name;
    if (!r.is_object()) throw InputError(path, where + ": not an object");
    BaselineResult result{name, StringField(r, "command", path, where), false};
    if (r.contains("needs_data")) {
      if (!r["needs_data"].is_boolean()) throw InputError(path, where + ".needs_data: expected true or false");
      result.needs_data = r["needs_data"].get<bool>();
    }
    b.results.push_back(std::move(result));
  }
  for (std::size_t i = 0; i < j["metrics"].size(); ++i) {
    const nlohmann::json& m = j["metrics"][i];
    const std::string where = fmt::format("metrics[{}]", i);
    if (!m.is_object()) throw InputError(path, where + ": not an object");
    BaselineMetric metric;
    metric.result = StringField(m, "result", path, where);
    metric.metric = StringField(m, "metric", path, where);
    if (std::none_of(b.results.begin(), b.results.end(),
                     [&](const BaselineResult& r) { return r.name == metric.result; })) {
      throw InputError(path, fmt::format("{}.result: '{}' is not in results", where, metric.result));
    }
    for (const char* key : {"baseline", "tolerance"}) {
      if (!m.contains(key)) throw InputError(path, fmt::format("{}.{}: missing", where, key));
    }
    metric.baseline = FiniteNumber(m["baseline"], path, where + ".baseline", false);
    metric.tolerance = FiniteNumber(m["tolerance"], path, where + ".tolerance", true);
    const std::string dir = StringField(m, "direction", path, where);
    if (dir != "higher" && dir != "lower") {
      throw InputError(path, fmt::format("{}.direction: '{}', expected higher or lower", where, dir));
    }
    metric.direction = dir == "higher" ? Direction::kHigher : Direction::kLower;
    b.metrics.push_back(std::move(metric));
  }
  return b;
}

bool RegressionReport::Failed() const {
  return std::any_of(checks.begin(), checks.end(), [](const MetricCheck& c) {
    return c.verdict == Verdict::kRegressed || c.verdict == Verdict::kMissing;
  });
}

std::string RegressionReport::Table() const {
  std::size_t width = 6;
  for (const MetricCheck& c : checks) width = std::max(width, c.metric.result.size() + 1 + c.metric.metric.size());
  std::ostringstream out;
  out << fmt::format("{:<{}}  {:>10}  {:>10}  {:>9}  {:<9}  {}\n", "metric", width, "baseline", "value",
                     "tolerance", "better", "verdict");
  for (const MetricCheck& c : checks) {
    out << fmt::format("{:<{}}  {:>10.4g}  {:>10}  {:>9.3g}  {:<9}  {}\n", c.metric.result + "/" + c.metric.metric,
                       width, c.metric.baseline, std::isnan(c.value) ? "-" : fmt::format("{:.4g}", c.value),
                       c.metric.tolerance, c.metric.direction == Direction::kHigher ? "higher" : "lower",
                       ToString(c.verdict));
  }
  return out.str();
}

RegressionReport CheckRegression(const Baselines& baselines, const fs::path& results_root) {
  std::map<std::string, std::optional<eval::Summary>> summaries;
  for (const BaselineResult& r : baselines.results) {
    const fs::path path = results_root / r.name / "summary.json";
    if (fs::exists(path)) summaries[r.name] = eval::ReadSummary(path);
    else summaries[r.name] = std::nullopt;
  }
  RegressionReport report;
  for (const BaselineMetric& m : baselines.metrics) {
    MetricCheck c{m, std::nan(""), Verdict::kOk};
    const auto& summary = summaries[m.result];
    const auto result = std::find_if(baselines.results.begin(), baselines.results.end(),
                                     [&](const BaselineResult& r) { return r.name == m.result; });
    if (!summary) {
      c.verdict = result->needs_data ? Verdict::kSkipped : Verdict::kMissing;
    } else if (const nlohmann::json* v = Lookup(summary->metrics, m.metric);
               v == nullptr || !v->is_number() || !std::isfinite(v->get<double>())) {
      c.verdict = Verdict::kMissing;
    } else {
      c.value = v->get<double>();
      // Positive: better than the baseline by that much.
      const double gain = m.direction == Direction::kHigher ? c.value - m.baseline : m.baseline - c.value;
      if (gain < -m.tolerance) c.verdict = Verdict::kRegressed;
      else if (gain > m.tolerance) c.verdict = Verdict::kImproved;
    }
    report.checks.push_back(std::move(c));
  }
  return report;
}

}  // namespace otsv::reports
