// otsv: the one binary. `otsv <group> [<subcommand>] [flags]`; see `otsv --help`.
//
// Exit codes: 0 success (and --help); 2 usage error (unknown flag, missing required option,
// bad value, missing subcommand); 1 runtime error, with one "otsv: error: ..." line on
// stderr.

#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "otsv/base/error.h"
#include "otsv/base/memory.h"
#include "otsv/eval/output.h"

namespace otsv::cli {
namespace {

constexpr int kExitRuntimeError = 1;
constexpr int kExitUsageError = 2;

// The deepest subcommand given on the command line (the app itself when none).
const CLI::App* SelectedCommand(const CLI::App& app) {
  const CLI::App* command = &app;
  for (auto subs = command->get_subcommands(); !subs.empty(); subs = command->get_subcommands()) {
    command = subs.front();
  }
  return command;
}

// "otsv bench klt".
std::string CommandPath(const CLI::App* command) {
  std::string path = command->get_name();
  for (const CLI::App* p = command->get_parent(); p != nullptr; p = p->get_parent()) {
    path = p->get_name() + " " + path;
  }
  return path;
}

int UsageErrorExit(const std::string& message, const CLI::App* command) {
  std::cerr << "otsv: error: " << message << "\n"
            << "Run '" << CommandPath(command) << " --help' for usage.\n";
  return kExitUsageError;
}

// A group or the bare binary, given without a subcommand: its help, then what exists.
int MissingSubcommandExit(const CLI::App& app, const CLI::App* command) {
  std::cerr << app.help();
  std::vector<std::string> names;
  for (const CLI::App* sub : command->get_subcommands(std::function<bool(const CLI::App*)>())) {
    names.push_back(sub->get_name());
  }
  if (names.empty()) {
    std::cerr << "otsv: error: no " << command->get_name()
              << " subcommands are built in this version\n";
  } else {
    std::cerr << "otsv: error: '" << CommandPath(command) << "' needs a subcommand: "
              << CLI::detail::join(names, ", ") << "\n";
  }
  return kExitUsageError;
}

int RunCommand(const std::function<int()>& run, const CLI::App* command) {
  try {
    const int code = run();
    // A full disk or a closed pipe on stdout would otherwise pass unnoticed.
    if (!std::cout.flush()) {
      std::cerr << "otsv: error: cannot write to standard output\n";
      return kExitRuntimeError;
    }
    return code;
  } catch (const UsageError& e) {
    return UsageErrorExit(e.what(), command);
  } catch (const InputError& e) {
    std::cerr << "otsv: error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "otsv: error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "otsv: error: unknown failure\n";
  }
  return kExitRuntimeError;
}

int Main(int argc, char** argv) {
  CLI::App app{
      "otsv: off-the-shelf vision. KLT tracking, funnel-lane path following, person "
      "following and door detection, with the evals and benches that measure them.",
      "otsv"};
  app.set_version_flag("--version", VersionLine(), "Print the version and exit");
  app.require_subcommand(0, 1);

  eval::SetCommandLine(argc, argv);  // recorded in every summary.json as config.command
  CommandTable table;
  AddEvalCommands(&app, &table);
  AddEvalPersonCommand(&app, &table);
  AddDoorsCommands(&app, &table);
  AddRunCommands(&app, &table);
  AddSimCommands(&app, &table);
  AddBenchCommands(&app, &table);
  AddCalibCommands(&app, &table);
  AddReportCommand(&app, &table);
  AddVersionCommand(&app, &table);
  // After the subcommands, which would otherwise inherit it.
  app.footer("Run 'otsv <subcommand> --help' for the flags of each subcommand.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0: print to stdout and succeed.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    // CLI11's own codes differ per error kind; every usage error is 2 here.
    return UsageErrorExit(e.what(), SelectedCommand(app));
  }

  const CLI::App* command = SelectedCommand(app);
  if (const auto* run = table.Find(command)) return RunCommand(*run, command);
  return MissingSubcommandExit(app, command);
}

}  // namespace

void CommandTable::Add(const CLI::App* command, std::function<int()> run) {
  runs_[command] = std::move(run);
}

const std::function<int()>* CommandTable::Find(const CLI::App* command) const {
  const auto it = runs_.find(command);
  return it == runs_.end() ? nullptr : &it->second;
}

}  // namespace otsv::cli

int main(int argc, char** argv) {
  otsv::RetainFreedMemory();  // no page faults in the per-frame loops (otsv/base/memory.h)
  return otsv::cli::Main(argc, argv);
}
