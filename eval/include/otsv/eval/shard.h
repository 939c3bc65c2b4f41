#pragma once

// Spreading an eval over a batch cluster: `--shard K/N` runs the K-th of N parts of the work
// (trials, images, place pairs, trackers, replay runs: README, 'Scale'), and `otsv eval merge --in
// SHARD_DIRS... --out DIR` combines the parts into what one run writes: the same metrics and
// the same CSV files, byte for byte. Timing is the shards' (summed or taken from shard 1, as
// MergeShards says per eval); it is measured, not reproduced.

#include <nlohmann/json.hpp>

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace otsv::eval {

struct Shard {
  int index = 0;  // 0-based; "K/N" on the command line is 1-based
  int count = 1;

  bool All() const { return count == 1; }
  // "K/N", 1-based.
  std::string ToString() const;
  // Round-robin: item i of a list belongs to shard i mod N.
  bool OwnsRoundRobin(std::size_t i) const { return static_cast<int>(i % count) == index; }
  // Contiguous blocks (so that concatenating the shards in order gives one run's order):
  // [floor(K n / N), floor((K + 1) n / N)).
  std::size_t BlockBegin(std::size_t n) const { return n * index / count; }
  std::size_t BlockEnd(std::size_t n) const { return n * (index + 1) / count; }
};

// Parses "K/N" (1 <= K <= N <= 100000). Throws InputError "--shard: ..." otherwise.
Shard ParseShard(const std::string& text);

// Combines shard output folders (each written with --shard K/N, all K of one N, the same
// config otherwise; config.shard, command, jobs and machine may differ) into out_dir. The
// eval is recognised from the shards' state files (door_shard_state.json,
// open_shard_state.json, runs_shard_state.json, grief_shard_state.json, shard_tallies.json)
// or their summary.json's config. The merged config.machine names the shards' machines.
// Throws InputError naming the folder that is missing, duplicated or does not match.
// Returns a one-line description of what was merged.
std::string MergeShards(const std::vector<std::filesystem::path>& shard_dirs,
                        const std::filesystem::path& out_dir);

// For the merges of trial-based evals: the rows of `file` (a CSV whose first column is the
// trial number) from every shard folder, by trial. Throws InputError naming the file when its
// header is not `header`, a trial cell is not a number, or two shards hold the same trial.
std::map<int, std::vector<std::vector<std::string>>> ReadShardRowsByTrial(
    const std::vector<std::filesystem::path>& shard_dirs, const std::string& file,
    const std::vector<std::string>& header);

// The summaries' metrics.per_trial entries, by their "trial" field; throws InputError as above.
std::map<int, nlohmann::json> ReadShardPerTrial(const std::vector<std::filesystem::path>& shard_dirs);

}  // namespace otsv::eval
