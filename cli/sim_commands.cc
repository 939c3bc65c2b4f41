// otsv sim ...: the simulator. It comes with sim/; until then the group exists so that the
// command tree is stable.

#include "commands.h"

namespace otsv::cli {

void AddSimCommands(CLI::App* app, CommandTable* /*table*/) {
  CLI::App* sim = app->add_subcommand("sim", "Simulated runs for the pipelines");
  sim->footer("The simulator comes with sim/; no sim subcommand is built in this version.");
  sim->require_subcommand(0, 1);
}

}  // namespace otsv::cli
