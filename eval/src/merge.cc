// --shard K/N and `otsv eval merge` (otsv/eval/shard.h).

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <set>

#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/eval/csv_reader.h"
#include "otsv/eval/doors.h"
#include "otsv/eval/doors_corridor.h"
#include "otsv/eval/doors_open.h"
#include "otsv/eval/klt_bench.h"
#include "otsv/eval/output.h"
#include "otsv/eval/pathfollow.h"
#include "otsv/eval/pathfollow_corridor.h"
#include "otsv/eval/pathfollow_grief.h"
#include "otsv/eval/person.h"
#include "otsv/eval/shard.h"

namespace otsv::eval {
namespace fs = std::filesystem;
namespace {

// The config keys that may differ between the shards of one run.
nlohmann::json Comparable(nlohmann::json config) {
  for (const char* key : {"shard", "command", "jobs", "machine"}) config.erase(key);
  return config;
}

// The merged summary's config.machine: the machines the shards ran on (their timing is
// what the merge reports), each once, in shard order; "" when none says.
std::string ShardMachines(const std::vector<fs::path>& ordered) {
  std::vector<std::string> machines;
  for (const fs::path& dir : ordered) {
    const std::string m = ReadSummary(dir / "summary.json").config.value("machine", "");
    if (!m.empty() && std::find(machines.begin(), machines.end(), m) == machines.end()) machines.push_back(m);
  }
  std::string out;
  for (const std::string& m : machines) out += (out.empty() ? "" : "; ") + m;
  return out;
}

// Routes the shards to their eval's merge; returns what was merged.
std::string MergeByEval(const std::vector<fs::path>& ordered, const nlohmann::json& reference, int count,
                        const fs::path& out_dir);

}  // namespace

std::map<int, std::vector<std::vector<std::string>>> ReadShardRowsByTrial(const std::vector<fs::path>& shard_dirs,
                                                                          const std::string& file,
                                                                          const std::vector<std::string>& header) {
  std::map<int, std::vector<std::vector<std::string>>> out;
  std::map<int, fs::path> owner;
  for (const fs::path& dir : shard_dirs) {
    const CsvData csv = ReadCsvFile(dir / file);
    if (csv.header != header) throw InputError(dir / file, "header: not the one this eval writes");
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
      const std::optional<int> t = ParseInteger<int>(csv.rows[r].at(0));
      if (!t) throw InputError(dir / file, r + 2, "trial: not a number");
      const auto [it, fresh] = owner.emplace(*t, dir);
      if (!fresh && it->second != dir) {
        throw InputError(dir / file, r + 2, fmt::format("trial {} is in {} too", *t, it->second.string()));
      }
      out[*t].push_back(csv.rows[r]);
    }
  }
  return out;
}

std::map<int, nlohmann::json> ReadShardPerTrial(const std::vector<fs::path>& shard_dirs) {
  std::map<int, nlohmann::json> out;
  for (const fs::path& dir : shard_dirs) {
    const Summary s = ReadSummary(dir / "summary.json");
    const nlohmann::json per_trial = s.metrics.value("per_trial", nlohmann::json());
    if (!per_trial.is_array()) throw InputError(dir / "summary.json", "metrics.per_trial: missing or not a list");
    for (const nlohmann::json& t : per_trial) {
      if (!t.is_object() || !t.contains("trial") || !t["trial"].is_number_integer() ||
          !out.emplace(t["trial"].get<int>(), t).second) {
        throw InputError(dir / "summary.json", "metrics.per_trial: an entry without its trial, or one given twice");
      }
    }
  }
  return out;
}

std::string Shard::ToString() const { return fmt::format("{}/{}", index + 1, count); }

Shard ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  int k = 0, n = 0;
  auto parse = [](std::string_view part, int* out) {
    const std::optional<int> v = ParseInteger<int>(part);
    if (v) *out = *v;
    return v.has_value();
  };
  if (slash == std::string::npos || !parse(std::string_view(text).substr(0, slash), &k) ||
      !parse(std::string_view(text).substr(slash + 1), &n) || n < 1 || n > 100000 || k < 1 || k > n) {
    throw InputError(fmt::format("--shard: expected K/N with 1 <= K <= N, got '{}'", text));
  }
  return {k - 1, n};
}

std::string MergeShards(const std::vector<fs::path>& shard_dirs, const fs::path& out_dir) {
  if (shard_dirs.empty()) throw InputError("eval merge: no shard folders");
  std::vector<fs::path> ordered(shard_dirs.size());
  nlohmann::json reference;
  int count = 0;
  for (const fs::path& dir : shard_dirs) {
    const Summary s = ReadSummary(dir / "summary.json");
    if (!s.config.contains("shard") || !s.config["shard"].is_string()) {
      throw InputError(dir / "summary.json", "config.shard missing: not written with --shard K/N");
    }
    const Shard shard = ParseShard(s.config["shard"].get<std::string>());
    if (count == 0) {
      count = shard.count;
      reference = Comparable(s.config);
      if (static_cast<int>(shard_dirs.size()) != count) {
        throw InputError(dir, fmt::format("shard {} of {}, but {} folders given", shard.ToString(), count,
                                          shard_dirs.size()));
      }
    } else if (shard.count != count) {
      throw InputError(dir, fmt::format("shard {} is not one of {}", shard.ToString(), count));
    } else if (Comparable(s.config) != reference) {
      throw InputError(dir / "summary.json", "config differs from the first shard's (other options or data)");
    }
    if (!ordered[static_cast<std::size_t>(shard.index)].empty()) {
      throw InputError(dir, fmt::format("shard {} given twice (also {})", shard.ToString(),
                                        ordered[static_cast<std::size_t>(shard.index)].string()));
    }
    ordered[static_cast<std::size_t>(shard.index)] = dir;
  }
  const std::string merged = MergeByEval(ordered, reference, count, out_dir);
  const std::string machines = ShardMachines(ordered);
  Summary summary = ReadSummary(out_dir / "summary.json");
  if (machines.empty()) {
    summary.config.erase("machine");
  } else {
    summary.config["machine"] = machines;
  }
  WriteSummary(out_dir, summary);
  return merged;
}

namespace {

std::string MergeByEval(const std::vector<fs::path>& ordered, const nlohmann::json& reference, int count,
                        const fs::path& out_dir) {
  if (fs::exists(ordered.front() / "door_shard_state.json")) {
    MergeDoorShards(ordered, out_dir);
    return fmt::format("merged {} eval doors shards into {}", count, out_dir.string());
  }
  if (IsOpenDoorShard(ordered.front())) {
    MergeOpenDoorShards(ordered, out_dir);
    return fmt::format("merged {} eval doors --open shards into {}", count, out_dir.string());
  }
  if (IsPathfollowRunsShard(ordered.front())) {
    MergePathfollowRunsShards(ordered, out_dir);
    return fmt::format("merged {} eval pathfollow --runs shards into {}", count, out_dir.string());
  }
  if (fs::exists(ordered.front() / "grief_shard_state.json")) {
    MergeGriefShards(ordered, out_dir);
    return fmt::format("merged {} eval pathfollow --grief shards into {}", count, out_dir.string());
  }
  if (reference.contains("corridor") && reference.contains("items")) {
    MergeCorridorTransitionShards(ordered, out_dir);
    return fmt::format("merged {} eval pathfollow --corridor shards into {}", count, out_dir.string());
  }
  if (reference.value("eval", "") == "doors_corridor") {
    MergeDoorCorridorShards(ordered, out_dir);
    return fmt::format("merged {} eval doors --sim shards into {}", count, out_dir.string());
  }
  if (reference.value("mode", "") == "seq" || reference.value("mode", "") == "otb") {
    MergePersonTrackerShards(ordered, out_dir);
    return fmt::format("merged {} eval person --{} shards into {}", count, reference.value("mode", ""),
                       out_dir.string());
  }
  if (reference.value("mode", "") == "sim" && reference.value("scenario", "") == "person_follow") {
    MergePersonSimShards(ordered, out_dir);
    return fmt::format("merged {} eval person --sim shards into {}", count, out_dir.string());
  }
  if (reference.value("mode", "") == "sim") {
    MergePathfollowShards(ordered, out_dir);
    return fmt::format("merged {} eval pathfollow --sim shards into {}", count, out_dir.string());
  }
  if (reference.contains("source") && fs::exists(ordered.front() / "shard_tallies.json")) {
    WriteKltBench(MergeKltBenchShards(ordered), out_dir);
    return fmt::format("merged {} bench klt shards into {}", count, out_dir.string());
  }
  throw InputError(ordered.front() / "summary.json",
                   "not a shard of eval pathfollow, eval doors, eval person or bench klt");
}

}  // namespace

}  // namespace otsv::eval
