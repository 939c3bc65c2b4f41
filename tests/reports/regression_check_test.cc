// The metric regression checker (otsv/reports/regression.h) against the real
// reports/baselines.json: summaries at the baselines pass, a worse one fails, naming the
// metric; malformed baselines are errors naming the field.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "otsv/reports/regression.h"
#include "test_util.h"

namespace otsv::reports {
namespace {

namespace fs = std::filesystem;

const fs::path kBaselines = fs::path(OTSV_SOURCE_DIR) / "reports" / "baselines.json";

class RegressionCheckTest : public testing::TempDirTest {
 protected:
  // One results folder per baseline result, each metric at baseline + shift * tolerance in
  // the better direction (negative: worse), as the evals would write them; all metrics, or
  // only `only_metric`.
  void WriteResults(const Baselines& b, double shift, const std::string& only_metric = "") {
    std::map<std::string, nlohmann::json> metrics;
    for (const BaselineResult& r : b.results) metrics[r.name] = nlohmann::json::object();
    for (const BaselineMetric& m : b.metrics) {
      const double step = (only_metric.empty() || only_metric == m.metric) ? shift : 0.0;
      const double sign = m.direction == Direction::kHigher ? 1.0 : -1.0;
      std::string path = "/";
      for (char c : m.metric) path += c == '.' ? '/' : c;
      metrics[m.result][nlohmann::json::json_pointer(path)] = m.baseline + sign * step * m.tolerance;
    }
    for (const auto& [name, j] : metrics) {
      Write(name + "/summary.json",
            nlohmann::json({{"metrics", j}, {"timing", nlohmann::json::object()}, {"config", nlohmann::json::object()}})
                .dump());
    }
  }
};

TEST_F(RegressionCheckTest, TheRepositoryBaselinesAreWellFormed) {
  const Baselines b = ReadBaselines(kBaselines);
  EXPECT_GE(b.results.size(), 2u);
  EXPECT_GE(b.metrics.size(), 10u);
  for (const BaselineResult& r : b.results) EXPECT_EQ(r.command.rfind("otsv ", 0), 0u) << r.name;
}

TEST_F(RegressionCheckTest, AtTheBaselinesEverythingPasses) {
  const Baselines b = ReadBaselines(kBaselines);
  WriteResults(b, 0.0);
  const RegressionReport r = CheckRegression(b, dir_);
  EXPECT_FALSE(r.Failed()) << r.Table();
  for (const MetricCheck& c : r.checks) EXPECT_EQ(c.verdict, Verdict::kOk) << c.metric.metric;
  // Within the tolerance, worse, still passes.
  WriteResults(b, -0.5);
  EXPECT_FALSE(CheckRegression(b, dir_).Failed());
}

TEST_F(RegressionCheckTest, AWorseSummaryFailsNamingTheMetric) {
  const Baselines b = ReadBaselines(kBaselines);
  WriteResults(b, -2.0, "combination.accuracy_m");  // twice the tolerance worse
  const RegressionReport r = CheckRegression(b, dir_);
  EXPECT_TRUE(r.Failed());
  int regressed = 0;
  for (const MetricCheck& c : r.checks) {
    if (c.verdict == Verdict::kRegressed) {
      ++regressed;
      EXPECT_EQ(c.metric.metric, "combination.accuracy_m");
      EXPECT_NEAR(c.value, c.metric.baseline + 2 * c.metric.tolerance, 1e-9);  // lower is better
    }
  }
  EXPECT_EQ(regressed, 1);
  const std::string table = r.Table();
  EXPECT_NE(table.find("pathfollow_lab/combination.accuracy_m"), std::string::npos);
  EXPECT_NE(table.find("REGRESSED"), std::string::npos);
  EXPECT_NE(table.find("baseline"), std::string::npos);
  // A higher-is-better metric that dropped fails as well.
  WriteResults(b, -2.0, "survival_ours_gain_0_6");
  EXPECT_TRUE(CheckRegression(b, dir_).Failed());
}

TEST_F(RegressionCheckTest, BetterIsImprovedAndMissingFailsUnlessItNeedsData) {
  const Baselines b = ReadBaselines(kBaselines);
  WriteResults(b, 2.0);
  const RegressionReport better = CheckRegression(b, dir_);
  EXPECT_FALSE(better.Failed());
  for (const MetricCheck& c : better.checks) {
    EXPECT_EQ(c.verdict, c.metric.tolerance > 0 ? Verdict::kImproved : Verdict::kOk) << c.metric.metric;
  }

  WriteResults(b, 0.0);
  for (const BaselineResult& r : b.results) {
    if (r.needs_data) fs::remove_all(dir_ / r.name);
  }
  const RegressionReport no_data = CheckRegression(b, dir_);
  EXPECT_FALSE(no_data.Failed()) << no_data.Table();
  // A result every machine makes, missing: fails.
  fs::remove_all(dir_ / "pathfollow_lab");
  const RegressionReport missing = CheckRegression(b, dir_);
  EXPECT_TRUE(missing.Failed());
  EXPECT_NE(missing.Table().find("MISSING"), std::string::npos);
  // A metric gone from a summary: fails.
  WriteResults(b, 0.0);
  Write("klt_synthetic/summary.json", R"({"metrics": {"survival_ours_gain_0_6": "nan"}, "timing": {}, "config": {}})");
  EXPECT_TRUE(CheckRegression(b, dir_).Failed());
}

TEST_F(RegressionCheckTest, MalformedBaselinesNameTheField) {
  auto error_of = [&](const std::string& text) {
    const fs::path p = Write("b.json", text);
    return testing::InputErrorOf([&] { ReadBaselines(p); });
  };
  const std::string results = R"("results": {"r": {"command": "otsv x"}})";
  EXPECT_NE(error_of("{" + results + R"(, "metrics": [{"result": "r", "metric": "m", "baseline": 1,
             "tolerance": 0.1, "direction": "up"}]})").find("metrics[0].direction"), std::string::npos);
  EXPECT_NE(error_of("{" + results + R"(, "metrics": [{"result": "q", "metric": "m", "baseline": 1,
             "tolerance": 0.1, "direction": "higher"}]})").find("metrics[0].result"), std::string::npos);
  EXPECT_NE(error_of("{" + results + R"(, "metrics": [{"result": "r", "metric": "m", "baseline": 1,
             "tolerance": -1, "direction": "higher"}]})").find("metrics[0].tolerance"), std::string::npos);
  EXPECT_NE(error_of(R"({"metrics": []})").find("results"), std::string::npos);
  EXPECT_NE(error_of("{not json").find("not valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace otsv::reports
