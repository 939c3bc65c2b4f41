// otsv eval ...: evaluations over data sets, each writing summary.json and CSV files into
// --out. The evals themselves (doors, path following, person following) come with the
// libraries they measure; until then the group exists so that the command tree is stable.

#include "commands.h"

namespace otsv::cli {

void AddEvalCommands(CLI::App* app, CommandTable* /*table*/) {
  CLI::App* eval = app->add_subcommand("eval", "Evaluations over data sets");
  eval->footer(
      "Door detection, path following and person following evals come with their "
      "libraries; none is built in this version.");
  eval->require_subcommand(0, 1);
}

}  // namespace otsv::cli
