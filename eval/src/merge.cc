// --shard K/N and `otsv eval merge` (otsv/eval/shard.h).

#include <fmt/format.h>

#include <optional>
#include <set>

#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/eval/klt_bench.h"
#include "otsv/eval/output.h"
#include "otsv/eval/pathfollow.h"
#include "otsv/eval/shard.h"

namespace otsv::eval {
namespace fs = std::filesystem;
namespace {

// The config keys that may differ between the shards of one run.
nlohmann::json Comparable(nlohmann::json config) {
  for (const char* key : {"shard", "command", "jobs"}) config.erase(key);
  return config;
}

}  // namespace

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
  if (reference.value("mode", "") == "sim") {
    MergePathfollowShards(ordered, out_dir);
    return fmt::format("merged {} eval pathfollow --sim shards into {}", count, out_dir.string());
  }
  if (reference.contains("source") && fs::exists(ordered.front() / "shard_tallies.json")) {
    WriteKltBench(MergeKltBenchShards(ordered), out_dir);
    return fmt::format("merged {} bench klt shards into {}", count, out_dir.string());
  }
  throw InputError(ordered.front() / "summary.json",
                   "not a shard of eval pathfollow --sim or bench klt (nothing else shards yet)");
}

}  // namespace otsv::eval
