#pragma once

// The subcommand table of the otsv binary. Each group file registers its subcommands on the
// CLI11 app, binding flags to an options struct, and adds the function that runs them to
// the CommandTable. main() parses, looks up the one subcommand given and runs it; the
// library does the work, these files only parse and print.

#include <CLI/CLI.hpp>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>

namespace otsv::eval {
struct Shard;
}  // namespace otsv::eval
namespace otsv::doors {
struct DetectorOptions;
}  // namespace otsv::doors

namespace otsv::cli {

// A bad option value that CLI11 cannot see (an Options::Check that fails). main() turns it
// into exit code 2, like the parse errors CLI11 throws.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Maps each runnable (leaf) subcommand to the function that runs it and returns the exit
// code. Groups (eval, run, sim, bench) have no entry: given alone they print their help.
class CommandTable {
 public:
  void Add(const CLI::App* command, std::function<int()> run);
  // Null when `command` has no entry.
  const std::function<int()>* Find(const CLI::App* command) const;

 private:
  std::map<const CLI::App*, std::function<int()>> runs_;
};

// One per group, in the order `otsv --help` lists them.
void AddEvalCommands(CLI::App* app, CommandTable* table);
void AddRunCommands(CLI::App* app, CommandTable* table);
void AddSimCommands(CLI::App* app, CommandTable* table);
void AddBenchCommands(CLI::App* app, CommandTable* table);
void AddReportCommand(CLI::App* app, CommandTable* table);
void AddCalibCommands(CLI::App* app, CommandTable* table);
void AddVersionCommand(CLI::App* app, CommandTable* table);
void AddSimDoorsDbCommand(CLI::App* sim, CommandTable* table);
void AddSimPersonCommand(CLI::App* sim, CommandTable* table);
void AddEvalMergeCommand(CLI::App* eval, CommandTable* table);
// --shard K/N of the evals and benches; a bad value is a UsageError (merge_command.cc).
eval::Shard ParseShardOption(const std::string& text);
void AddEvalPersonCommand(CLI::App* app, CommandTable* table);  // after AddEvalCommands
// `eval doors` (under the eval group, so after AddEvalCommands) and the `train` group.
void AddDoorsCommands(CLI::App* app, CommandTable* table);
// --confidence NAME into `detector`, and its --min-vote (already in it) checked against it:
// a UsageError for an unknown name, a vote outside [0, 1], or a vote with "score"
// (doors_commands.cc; `eval doors` and `run doors`).
void SetDoorConfidence(const std::string& confidence, doors::DetectorOptions* detector);

// "otsv 0.1.0", for `otsv --version`.
std::string VersionLine();

}  // namespace otsv::cli
