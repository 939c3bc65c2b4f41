#include "otsv/eval/output.h"

#include <fmt/format.h>

#include <sys/utsname.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/json_file.h"

namespace otsv::eval {
namespace {

std::string QuoteCell(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string out = "\"";
  for (char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void AppendRow(const std::vector<std::string>& cells, std::string* out) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) *out += ',';
    *out += QuoteCell(cells[i]);
  }
  *out += '\n';
}

}  // namespace

CsvTable::CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}

void CsvTable::AddRow(std::vector<std::string> cells) {
  if (cells.size() != header_.size()) {
    throw std::invalid_argument(fmt::format("CSV row has {} cells, header has {}",
                                            cells.size(), header_.size()));
  }
  rows_.push_back(std::move(cells));
}

void CsvTable::Append(const CsvTable& other) {
  if (other.header_ != header_) throw std::invalid_argument("CSV tables with different headers");
  rows_.insert(rows_.end(), other.rows_.begin(), other.rows_.end());
}

std::string CsvTable::ToString() const {
  std::string out;
  AppendRow(header_, &out);
  for (const auto& row : rows_) AppendRow(row, &out);
  return out;
}

void CsvTable::Write(const std::filesystem::path& path) const {
  WriteFileAtomic(path, ToString());
}

std::string FormatNumber(double value, int digits) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return fmt::format("{:.{}g}", value, digits);
}

nlohmann::json Summary::ToJson() const {
  return {{"metrics", metrics}, {"timing", timing}, {"config", config}};
}

void EnsureOutputDir(const std::filesystem::path& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir)) {
    throw InputError(out_dir, "cannot create output folder" +
                                  (ec ? ": " + ec.message() : std::string()));
  }
}

namespace {
std::string& CommandLineStorage() {
  static std::string command;
  return command;
}
}  // namespace

void SetCommandLine(int argc, const char* const* argv) {
  std::string line = "otsv";  // argv[0] is wherever the binary sits; the command is what matters
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool plain = !arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?;&|<>()") == std::string::npos;
    std::string quoted = "'";
    for (char c : arg) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    line += " " + (plain ? arg : quoted + "'");
  }
  CommandLineStorage() = line;
}

const std::string& CommandLine() { return CommandLineStorage(); }

std::string MachineDescription() {
  std::vector<std::string> parts;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    std::string model = line.substr(colon + 1);
    const std::size_t begin = model.find_first_not_of(" \t");
    if (begin != std::string::npos) parts.push_back(model.substr(begin));
    break;
  }
  if (const unsigned n = std::thread::hardware_concurrency(); n > 0) parts.push_back(fmt::format("{} logical CPUs", n));
  utsname u{};
  if (uname(&u) == 0) parts.push_back(fmt::format("{} {}", u.sysname, u.release));
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

void WriteSummary(const std::filesystem::path& out_dir, const Summary& summary) {
  nlohmann::json j = summary.ToJson();
  if (!CommandLine().empty() && !j["config"].contains("command")) j["config"]["command"] = CommandLine();
  if (!j["config"].contains("machine")) {
    static const std::string machine = MachineDescription();
    if (!machine.empty()) j["config"]["machine"] = machine;
  }
  WriteFileAtomic(out_dir / "summary.json", j.dump(2) + "\n");
}

Summary ReadSummary(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path, "summary");
  Summary s;
  for (const char* key : {"metrics", "timing", "config"}) {
    if (!j.contains(key) || !j[key].is_object()) {
      throw InputError(path, fmt::format("field '{}' missing or not an object", key));
    }
  }
  s.metrics = j["metrics"];
  s.timing = j["timing"];
  s.config = j["config"];
  return s;
}

}  // namespace otsv::eval
