#include "otsv/reports/plots.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/reports/html_report.h"

extern char** environ;

namespace otsv::reports {
namespace {

namespace fs = std::filesystem;

bool HasCsv(const ReportInput& input, std::string_view name) {
  return std::any_of(input.csv_files.begin(), input.csv_files.end(),
                     [&](const ReportCsv& c) { return c.file_name == name; });
}

bool HasMetricPrefix(const nlohmann::json& metrics, std::string_view prefix) {
  if (!metrics.is_object()) return false;
  for (const auto& [key, value] : metrics.items()) {
    if (std::string_view(key).substr(0, prefix.size()) == prefix) return true;
  }
  return false;
}

// Runs argv without a shell; returns the exit status, 127 when it could not be started.
int Spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::vector<std::string> StringList(const nlohmann::json& j) {
  std::vector<std::string> out;
  if (j.is_array()) {
    for (const auto& v : j) {
      if (v.is_string()) out.push_back(v.get<std::string>());
    }
  }
  return out;
}

}  // namespace

std::string_view ToString(EvalKind kind) {
  switch (kind) {
    case EvalKind::kKltBench: return "klt_bench";
    case EvalKind::kPathfollowSim: return "pathfollow_sim";
    case EvalKind::kPathfollowGrief: return "pathfollow_grief";
    case EvalKind::kPathfollowCorridor: return "pathfollow_corridor";
    case EvalKind::kDoors: return "doors";
    case EvalKind::kPerson: return "person";
    case EvalKind::kOther: return "other";
  }
  return "other";
}

std::string_view KindTitle(EvalKind kind) {
  switch (kind) {
    case EvalKind::kKltBench: return "KLT tracking under brightness change (Sec. 3.2, App. A)";
    case EvalKind::kPathfollowSim: return "Path following in closed loop (Table 3.1, Fig. 3.8, 3.11, 3.17)";
    case EvalKind::kPathfollowGrief: return "Turn direction on GRIEF place pairs (Sec. 3.1)";
    case EvalKind::kPathfollowCorridor: return "Segment transitions on a corridor driven twice (Sec. 3.3)";
    case EvalKind::kDoors: return "Door detection (Ch. 5)";
    case EvalKind::kPerson: return "Person following (Ch. 4)";
    case EvalKind::kOther: return "Other results";
  }
  return "Other results";
}

const std::vector<EvalKind>& AllKinds() {
  static const std::vector<EvalKind> kinds = {EvalKind::kPathfollowSim, EvalKind::kPathfollowGrief,
                                              EvalKind::kPathfollowCorridor, EvalKind::kKltBench,
                                              EvalKind::kDoors,         EvalKind::kPerson,
                                              EvalKind::kOther};
  return kinds;
}

EvalKind DetectKind(const ReportInput& input) {
  if (HasCsv(input, "conditions.csv") && HasCsv(input, "images.csv")) return EvalKind::kKltBench;
  if (HasCsv(input, "table_3_1.csv")) return EvalKind::kPathfollowSim;
  if (HasCsv(input, "grief_sets.csv")) return EvalKind::kPathfollowGrief;
  if (HasCsv(input, "transitions.csv") && HasCsv(input, "decisions.csv")) return EvalKind::kPathfollowCorridor;
  const bool roc = std::any_of(input.csv_files.begin(), input.csv_files.end(), [](const ReportCsv& c) {
    return c.file_name.rfind("roc_", 0) == 0;
  });
  const nlohmann::json& m = input.summary.metrics;
  const bool corridor = HasCsv(input, "tracks.csv") && m.is_object() && m.contains("detection_rate_corridor");
  if (roc || HasCsv(input, "table_5_1.csv") || HasCsv(input, "open_roc.csv") || corridor) return EvalKind::kDoors;
  const bool person_trials = HasCsv(input, "trials.csv") && m.is_object() && m.contains("trials_succeeded");
  // trackers.csv: eval person --seq or --otb (whose metrics are nested per sequence).
  if (HasMetricPrefix(m, "precision_20px_") || HasMetricPrefix(m, "success_auc_") || person_trials ||
      HasCsv(input, "trackers.csv")) {
    return EvalKind::kPerson;
  }
  return EvalKind::kOther;
}

PlotResult ReadFigureManifest(const fs::path& path) {
  const nlohmann::json j = ReadJsonFile(path, "the figure manifest");
  if (!j.is_object() || !j.contains("figures") || !j["figures"].is_array()) {
    throw InputError(path, "missing field 'figures' (an array)");
  }
  PlotResult out;
  for (std::size_t i = 0; i < j["figures"].size(); ++i) {
    const nlohmann::json& f = j["figures"][i];
    if (!f.is_object() || !f.contains("file") || !f["file"].is_string() || !f.contains("kind") ||
        !f["kind"].is_string()) {
      throw InputError(path, fmt::format("figures[{}]: missing field 'file' or 'kind'", i));
    }
    Figure fig;
    fig.file = f["file"].get<std::string>();
    const std::string kind = f["kind"].get<std::string>();
    for (EvalKind k : AllKinds()) {
      if (ToString(k) == kind) fig.kind = k;
    }
    fig.title = f.value("title", fig.file);
    fig.caption = f.value("caption", "");
    fig.commands = StringList(f.value("command", nlohmann::json::array()));
    fig.sources = StringList(f.value("sources", nlohmann::json::array()));
    if (f.contains("width_px") && f["width_px"].is_number_integer()) fig.width_px = f["width_px"].get<int>();
    out.figures.push_back(std::move(fig));
  }
  out.warnings = StringList(j.value("warnings", nlohmann::json::array()));
  return out;
}

PlotResult RunPlots(const std::vector<ReportInput>& inputs, const fs::path& out_dir, const PlotOptions& options) {
  PlotResult result;
  if (!options.enabled) {
    result.skipped = true;
    result.warnings.push_back("plots skipped: --no-plots");
    return result;
  }
  std::error_code ec;
  if (!fs::is_regular_file(options.script, ec)) {
    result.skipped = true;
    result.warnings.push_back("plots skipped: no plot script at " + options.script.string());
    return result;
  }
  const fs::path manifest = out_dir / "figures.json";
  fs::remove(manifest, ec);  // a stale one from an earlier report must not be read back
  std::vector<std::string> args = {options.python, options.script.string(), "--out", out_dir.string()};
  for (const ReportInput& input : inputs) {
    args.insert(args.end(), {"--input", std::string(ToString(DetectKind(input))), input.dir.string()});
  }
  const int code = Spawn(args);
  if (code == 3 || code == 127) {
    result.skipped = true;
    result.warnings.push_back(code == 3 ? "plots skipped: matplotlib is not installed (Debian's python3-matplotlib; "
                                          "scripts/setup installs it); the tables are complete"
                                        : "plots skipped: cannot run '" + options.python + "'; the tables are complete");
    return result;
  }
  if (code != 0) {
    throw std::runtime_error(fmt::format("plot script {} failed with exit status {}", options.script.string(), code));
  }
  return ReadFigureManifest(manifest);
}

}  // namespace otsv::reports
