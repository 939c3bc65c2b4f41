// otsv eval merge --in SHARD_DIRS... --out DIR: one run's results from --shard K/N parts.

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "otsv/base/error.h"
#include "otsv/eval/shard.h"

namespace otsv::cli {

eval::Shard ParseShardOption(const std::string& text) {
  try {
    return eval::ParseShard(text);
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
}

void AddEvalMergeCommand(CLI::App* eval, CommandTable* table) {
  CLI::App* merge = eval->add_subcommand("merge", "Combine --shard K/N output folders into one run's");
  merge->footer(
      "Each --in folder is the --out of one shard (any eval, or bench klt, run with --shard K/N), "
      "all K of the same N and otherwise the same options. "
      "Writes into --out the CSV files and metrics one unsharded run writes (identical; measured "
      "speeds aside); timing comes from the shards, and config.machine names their machines. Spread the shards with GNU parallel or a Slurm array "
      "(README, 'Scale').");
  struct Args {
    std::vector<std::string> in_dirs;
    std::string out_dir;
  };
  auto args = std::make_shared<Args>();
  merge->add_option("--in", args->in_dirs, "Shard output folders, in any order")
      ->required()
      ->expected(1, CLI::detail::expected_max_vector_size)
      ->type_name("DIR");
  merge->add_option("--out", args->out_dir, "Output folder")->required()->type_name("DIR");
  table->Add(merge, [args] {
    std::vector<std::filesystem::path> dirs(args->in_dirs.begin(), args->in_dirs.end());
    std::cout << eval::MergeShards(dirs, args->out_dir) << "\n";
    return 0;
  });
}

}  // namespace otsv::cli
