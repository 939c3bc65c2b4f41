// otsv report: one static HTML page over eval/bench output folders (otsv/reports).

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "otsv/reports/html_report.h"

namespace otsv::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> in_dirs;
  std::string out_dir;
  reports::ReportOptions options;
};

int RunReport(const ReportArgs& args) {
  std::string error;
  if (!args.options.Check(&error)) throw UsageError(error);
  std::vector<reports::ReportInput> inputs;
  for (const std::string& dir : args.in_dirs) {
    inputs.push_back(reports::ReadReportInput(dir, args.options));
  }
  const auto path = reports::WriteHtmlReport(inputs, args.out_dir, args.options);
  std::cout << "wrote " << path.string() << "\n";
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App* app, CommandTable* table) {
  CLI::App* report = app->add_subcommand("report", "One HTML page over result folders");
  report->footer(
      "Writes --out/index.html: a static page, readable offline, with the metrics, timing "
      "and config (summary.json) and the CSV tables of each --in folder, an eval's or "
      "bench's --out.");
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
  table->Add(report, [args] { return RunReport(*args); });
}

}  // namespace otsv::cli
