// otsv report: one static HTML page over eval/bench output folders (otsv/reports).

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
}

}  // namespace otsv::cli
