#pragma once

// `otsv report`: one static, offline-readable HTML page (inline CSS, no scripts, no external
// resources; figures are PNG files next to it) over one or more eval/bench output folders.
// First a section per eval kind found in the inputs (otsv/reports/plots.h): its headline
// table (Table 3.1 ours beside the dissertation's, KLT survival ours beside OpenCV's, ...)
// and its figures, each with the command and data that made it. Then per folder: its
// metrics, timing and config from summary.json as tables, and each *.csv in it as a table.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/eval/output.h"
#include "otsv/reports/plots.h"

namespace otsv::reports {

struct ReportCsv {
  std::string file_name;  // e.g. "conditions.csv"
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // at most max_csv_rows of them
  std::size_t total_rows = 0;                  // rows in the file, shown or not
};

struct ReportInput {
  std::string name;          // the folder's name, the section heading
  std::filesystem::path dir;  // as given on the command line
  eval::Summary summary;
  std::vector<ReportCsv> csv_files;  // sorted by file name
};

struct ReportOptions {
  // Rows of each CSV rendered; the rest are counted and noted, so that a long per-frame
  // table does not make the page unreadable (or huge).
  std::size_t max_csv_rows = 200;
  // Significant digits of floating-point values from summary.json.
  int digits = 6;

  bool Check(std::string* error) const;
};

// Reads `dir`/summary.json (eval::ReadSummary) and every `dir`/*.csv. Throws InputError
// naming the folder or the file that is missing or malformed.
ReportInput ReadReportInput(const std::filesystem::path& dir,
                            const ReportOptions& options = {});

// The whole page as one string. All text from the inputs is HTML-escaped. `plots` gives the
// figures (paths relative to the page) and warnings to show; empty: tables only.
std::string RenderHtmlReport(const std::vector<ReportInput>& inputs,
                             const ReportOptions& options = {}, const PlotResult& plots = {});

// Creates `out_dir` when needed and writes `out_dir`/index.html atomically; returns its path.
std::filesystem::path WriteHtmlReport(const std::vector<ReportInput>& inputs,
                                      const std::filesystem::path& out_dir,
                                      const ReportOptions& options = {},
                                      const PlotResult& plots = {});

// Escapes &, <, >, " and ' for HTML text and attribute values.
std::string EscapeHtml(std::string_view text);

}  // namespace otsv::reports
