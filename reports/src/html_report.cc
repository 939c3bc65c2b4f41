#include "otsv/reports/html_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <system_error>
#include <utility>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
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
)";

bool LooksNumeric(const std::string& cell) {
  if (cell.empty()) return false;
  if (cell == "nan" || cell == "inf" || cell == "-inf") return true;
  char* end = nullptr;
  std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size();
}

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

std::string Cell(const char* tag, const std::string& text) {
  const bool num = std::string_view(tag) == "td" && LooksNumeric(text);
  return fmt::format("<{}{}>{}</{}>", tag, num ? " class=\"num\"" : "", EscapeHtml(text), tag);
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

std::string RenderHtmlReport(const std::vector<ReportInput>& inputs,
                             const ReportOptions& options) {
  std::string html;
  html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>otsv report</title>\n<style>";
  html += kStyle;
  html += "</style>\n</head>\n<body>\n<h1>otsv report</h1>\n";
  html += fmt::format("<p class=\"note\">{} result folder{}</p>\n", inputs.size(),
                      inputs.size() == 1 ? "" : "s");
  if (inputs.size() > 1) {
    html += "<nav><ul>\n";
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      html += fmt::format("<li><a href=\"#result-{}\">{}</a></li>\n", i + 1,
                          EscapeHtml(inputs[i].name));
    }
    html += "</ul></nav>\n";
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const ReportInput& input = inputs[i];
    html += fmt::format("<section id=\"result-{}\">\n<h2>{}</h2>\n", i + 1,
                        EscapeHtml(input.name));
    html += fmt::format("<p class=\"path\">{}</p>\n", EscapeHtml(input.dir.string()));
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
                         const ReportOptions& options) {
  eval::EnsureOutputDir(out_dir);
  const fs::path path = out_dir / "index.html";
  WriteFileAtomic(path, RenderHtmlReport(inputs, options));
  return path;
}

}  // namespace otsv::reports
