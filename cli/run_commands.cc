// otsv run ...: the robot pipelines (teach, replay, follow, doors) on a camera or a logged
// run. They come with the pipeline libraries; until then the group exists so that the
// command tree is stable.

#include "commands.h"

namespace otsv::cli {

void AddRunCommands(CLI::App* app, CommandTable* /*table*/) {
  CLI::App* run = app->add_subcommand("run", "Run a pipeline on a camera or a logged run");
  run->footer(
      "The teach, replay, follow and doors pipelines come with their libraries; none is "
      "built in this version.");
  run->require_subcommand(0, 1);
}

}  // namespace otsv::cli
