// otsv sim ...: the simulator (datasets/sim). `list` prints the built scenarios; `render`
// drives a scenario's teleoperation script and writes a logged run, plus summary.json with
// the render rate.

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "otsv/eval/output.h"
#include "otsv/image/image_io.h"
#include "otsv/sim/contact_sheet.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/teach_run.h"

namespace otsv::cli {
namespace {

struct SimRenderArgs {
  sim::TeachRunOptions options;
  std::string out_dir;
  bool quiet = false;
};

int RunSimList() {
  for (const std::string& name : sim::ScenarioNames()) {
    std::cout << name << "  " << sim::MakeScenario(name, 1).description << "\n";
  }
  // Not a drive but single images, so not a scenario to render or replay.
  std::cout << "door_db  random single images of doors in many styles and poses from a low camera "
               "(Sec. 5.9): otsv sim doors-db --n 600 --out DIR\n";
  return 0;
}

int RunSimRender(const SimRenderArgs& args) {
  sim::TeachRunOptions options = args.options;
  options.progress = args.quiet ? nullptr : &std::cerr;
  std::string error;
  if (!options.Check(&error)) throw UsageError(error);
  const sim::TeachRunResult r = sim::RenderTeachRun(options, args.out_dir);

  eval::Summary summary;
  summary.metrics = {{"frames", r.frames},
                     {"duration_s", r.duration_s},
                     {"path_length_m", r.path_length_m}};
  const std::string size = std::to_string(options.width_px) + "x" + std::to_string(options.height_px);
  summary.timing = {{"fps_render_" + size, r.render_fps}};
  summary.config = {{"scenario", options.scenario}, {"seed", options.seed},
                    {"camera", options.camera},     {"stereo", options.stereo},
                    {"stereo_lag_frames", options.stereo_lag_frames}, {"width_px", options.width_px},
                    {"height_px", options.height_px}, {"max_frames", options.max_frames}};
  eval::WriteSummary(args.out_dir, summary);
  std::cout << "sim render " << options.scenario << ": " << r.frames << " frames, "
            << r.path_length_m << " m driven in " << r.duration_s << " s; rendered at "
            << r.render_fps << " frames/s\n";
  return 0;
}

struct SimSheetArgs {
  std::string out_path;
  std::uint32_t seed = 1;
};

int RunSimSheet(const SimSheetArgs& args) {
  image::WriteImage(args.out_path, sim::MakeContactSheet(sim::ScenarioNames(), args.seed));
  std::cout << "wrote " << args.out_path << "\n";
  return 0;
}

}  // namespace

void AddSimCommands(CLI::App* app, CommandTable* table) {
  CLI::App* sim = app->add_subcommand("sim", "Simulated runs for the pipelines");
  sim->require_subcommand(0, 1);

  CLI::App* list = sim->add_subcommand("list", "The built scenarios, one a line");
  table->Add(list, [] { return RunSimList(); });

  CLI::App* render = sim->add_subcommand(
      "render", "Drive a scenario's teleoperation script and write a logged run");
  render->footer(
      "Writes run.json, frames.csv and frames/ (the logged-run format of datasets/README.md) "
      "and summary.json into --out.");
  auto args = std::make_shared<SimRenderArgs>();
  sim::TeachRunOptions& o = args->options;
  render->add_option("--scenario", o.scenario, "Scenario name (otsv sim list), or a scenario file NAME.json")
      ->capture_default_str();
  render->add_option("--seed", o.seed, "Seed of textures, placements and odometry noise")
      ->capture_default_str();
  render->add_option("--out", args->out_dir, "Output folder of the logged run")
      ->required()
      ->type_name("DIR");
  render->add_option("--frames", o.max_frames, "Stop after N frames (0: end of the script)")
      ->capture_default_str();
  render->add_option("--camera", o.camera, "pinhole, wide (110 degrees) or omni (360-degree donut)")->capture_default_str();
  render->add_option("--textures", o.textures_dir,
                     "Folder of photo textures NAME.png|jpg replacing the procedural texture NAME")
      ->type_name("DIR");
  render->add_flag("--stereo", o.stereo, "A stereo pair, 5.5 cm apart (cameras left and right)");
  render->add_option("--stereo-lag", o.stereo_lag_frames,
                     "Right camera exposed this many frames early (0..1)")
      ->capture_default_str();
  render->add_option("--width", o.width_px, "Image width, pixels")->capture_default_str();
  render->add_option("--height", o.height_px, "Image height, pixels")->capture_default_str();
  render->add_flag("--overwrite", o.overwrite, "Replace a run already in --out");
  render->add_flag("--quiet", args->quiet, "No progress lines on stderr");
  table->Add(render, [args] { return RunSimRender(*args); });

  CLI::App* sheet = sim->add_subcommand(
      "sheet", "A contact sheet (PNG) of every scenario, views along its path");
  auto sheet_args = std::make_shared<SimSheetArgs>();
  sheet->add_option("--out", sheet_args->out_path, "Output image (.png)")
      ->required()
      ->type_name("FILE");
  sheet->add_option("--seed", sheet_args->seed, "Scenario seed")->capture_default_str();
  table->Add(sheet, [sheet_args] { return RunSimSheet(*sheet_args); });
  AddSimDoorsDbCommand(sim, table);
  AddSimPersonCommand(sim, table);
}

}  // namespace otsv::cli
