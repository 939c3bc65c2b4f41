#pragma once

// What every eval and bench writes into its --out folder: CSV files with a header line and
// summary.json = {"metrics": {...}, "timing": {...}, "config": {...}}. Each file is written
// to a temporary name and renamed when complete (otsv/base/atomic_file.h).

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace otsv::eval {

// A CSV table built in memory and written in one go. Cells are quoted when they contain a
// comma, a quote or a newline.
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header);
  // Throws std::invalid_argument when the row has a different number of cells.
  void AddRow(std::vector<std::string> cells);
  // Appends the rows of a table with the same header; throws std::invalid_argument otherwise.
  void Append(const CsvTable& other);
  std::string ToString() const;
  void Write(const std::filesystem::path& path) const;

  const std::vector<std::string>& header() const { return header_; }
  std::size_t num_rows() const { return rows_.size(); }

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

// Formats a number for CSV/JSON-friendly text: up to `digits` significant digits, "nan"
// for NaN.
std::string FormatNumber(double value, int digits = 6);

struct Summary {
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json timing = nlohmann::json::object();
  nlohmann::json config = nlohmann::json::object();

  nlohmann::json ToJson() const;
};

// Creates `out_dir` (and parents) when needed; throws InputError naming it on failure.
void EnsureOutputDir(const std::filesystem::path& out_dir);

// The command line of this process ("otsv eval pathfollow --sim lab ..."), set once by the
// CLI's main(); WriteSummary records it as config.command, so that a report's figure can say
// which command made its data. Empty (the default, e.g. in tests): not recorded.
void SetCommandLine(int argc, const char* const* argv);
const std::string& CommandLine();

// The machine this process runs on, for the report's speed table: "<CPU model>, <n> logical
// CPUs, <kernel name> <release>" from /proc/cpuinfo and uname(2) (parts it cannot read are
// left out). Timings are only comparable on the same machine.
std::string MachineDescription();

// Writes out_dir/summary.json atomically, adding config.command (see SetCommandLine) and
// config.machine (MachineDescription) where the summary has none.
void WriteSummary(const std::filesystem::path& out_dir, const Summary& summary);

// Reads a summary.json back; throws InputError naming the file and the missing field.
Summary ReadSummary(const std::filesystem::path& path);

}  // namespace otsv::eval
