// otsv report: one static HTML page over eval/bench output folders (otsv/reports).

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "otsv/eval/output.h"
#include "otsv/reports/html_report.h"
#include "otsv/reports/plots.h"
#include "otsv/reports/regression.h"

namespace otsv::cli {
namespace {

// scripts/plots.py of the source tree this binary was built from; OTSV_PLOTS_SCRIPT or
// --plots-script override it (an installed binary, a moved tree).
std::string DefaultPlotsScript() {
  if (const char* env = std::getenv("OTSV_PLOTS_SCRIPT"); env != nullptr && *env != '\0') return env;
  return OTSV_SOURCE_DIR "/scripts/plots.py";
}

// Debian's interpreter first: python3-matplotlib is installed for /usr/bin/python3, and a
// python3 earlier on PATH (pyenv, a venv) may not have it. OTSV_PYTHON overrides.
std::string DefaultPython() {
  if (const char* env = std::getenv("OTSV_PYTHON"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  if (std::filesystem::exists("/usr/bin/python3", ec)) return "/usr/bin/python3";
  return "python3";
}

struct ReportArgs {
  std::vector<std::string> in_dirs;
  std::string out_dir;
  reports::ReportOptions options;
  reports::PlotOptions plots;
  bool no_plots = false;
};

int RunReport(const ReportArgs& args) {
  std::string error;
  if (!args.options.Check(&error)) throw UsageError(error);
  std::vector<reports::ReportInput> inputs;
  for (const std::string& dir : args.in_dirs) {
    inputs.push_back(reports::ReadReportInput(dir, args.options));
  }
  eval::EnsureOutputDir(args.out_dir);
  reports::PlotOptions plot_options = args.plots;
  plot_options.enabled = !args.no_plots;
  const reports::PlotResult plots = reports::RunPlots(inputs, args.out_dir, plot_options);
  for (const std::string& w : plots.warnings) std::cerr << "otsv: warning: " << w << "\n";
  const auto path = reports::WriteHtmlReport(inputs, args.out_dir, args.options, plots);
  std::cout << "wrote " << path.string() << " (" << plots.figures.size() << " figures)\n";
  return 0;
}

int RunRegression(const std::string& baselines_path, const std::string& results_root) {
  const reports::Baselines baselines = reports::ReadBaselines(baselines_path);
  const reports::RegressionReport report = reports::CheckRegression(baselines, results_root);
  std::cout << report.Table();
  std::size_t bad = 0, skipped = 0;
  for (const auto& c : report.checks) {
    bad += c.verdict == reports::Verdict::kRegressed || c.verdict == reports::Verdict::kMissing;
    skipped += c.verdict == reports::Verdict::kSkipped;
  }
  std::cout << fmt::format("{} metrics: {} worse than baseline or missing, {} skipped\n", report.checks.size(), bad,
                           skipped);
  if (report.Failed()) {
    std::cerr << "otsv: error: metric regression: " << bad << " metric" << (bad == 1 ? "" : "s")
              << " worse than baseline beyond tolerance, or missing (table on stdout)\n";
    return 1;
  }
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App* app, CommandTable* table) {
  CLI::App* report = app->add_subcommand("report", "One HTML page over result folders");
  report->footer(
      "Writes --out/index.html: a static page, readable offline, with a section per eval kind "
      "found (headline table and figures, drawn by scripts/plots.py with python3-matplotlib "
      "into --out/figures/; without matplotlib the page has the tables and says the plots "
      "were skipped), then the metrics, timing and config (summary.json) and the CSV tables "
      "of each --in folder, an eval's or bench's --out.");
  auto args = std::make_shared<ReportArgs>();
  report->add_option("--in", args->in_dirs, "Result folders, each with a summary.json")
      ->required()
      ->expected(1, CLI::detail::expected_max_vector_size)
      ->type_name("DIR");
  report->add_option("--out", args->out_dir, "Output folder (created when missing)")
      ->required()
      ->type_name("DIR");
  report->add_option("--max-csv-rows", args->options.max_csv_rows,
                     "Rows of each CSV shown; the rest are counted")
      ->capture_default_str();
  args->plots.script = DefaultPlotsScript();
  args->plots.python = DefaultPython();
  report->add_option("--plots-script", args->plots.script,
                     "The matplotlib script that draws the figures (env OTSV_PLOTS_SCRIPT)")
      ->capture_default_str()
      ->type_name("FILE");
  report->add_option("--python", args->plots.python, "Python 3 interpreter for the plot script (env OTSV_PYTHON)")
      ->capture_default_str();
  report->add_flag("--no-plots", args->no_plots, "Tables only, no figures");
  table->Add(report, [args] { return RunReport(*args); });

  // The metric regression check of CI (scripts/regression runs the quick evals first).
  CLI::App* regression = app->add_subcommand("regression", "Check quick-run metrics against baselines");
  regression->footer(
      "Reads --baselines (reports/baselines.json: per metric a baseline, tolerance and direction) "
      "and --results/<result>/summary.json for each result named there; prints metric, baseline, "
      "value, tolerance, direction and verdict, and exits 1 when any metric is worse than its "
      "baseline beyond its tolerance or missing. Results made from ../shared/data are skipped when "
      "their folder is absent.");
  auto baselines = std::make_shared<std::string>();
  auto results = std::make_shared<std::string>();
  regression->add_option("--baselines", *baselines, "Baselines file")->required()->type_name("FILE");
  regression->add_option("--results", *results, "Folder holding one sub-folder per result")
      ->required()
      ->type_name("DIR");
  table->Add(regression, [baselines, results] { return RunRegression(*baselines, *results); });
}

}  // namespace otsv::cli
