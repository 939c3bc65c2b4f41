// otsv sim person: a stereo sequence of the person_follow scenario (Sec. 4.5) with the
// person's ground truth per frame (otsv/sim/person_sequence.h), plus summary.json.

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "otsv/eval/output.h"
#include "otsv/sim/person.h"
#include "otsv/sim/person_sequence.h"

namespace otsv::cli {
namespace {

struct SimPersonArgs {
  sim::PersonSequenceOptions options;
  std::string shirt = "white";
  std::string out_dir;
  bool quiet = false;
};

int RunSimPerson(const SimPersonArgs& args) {
  sim::PersonSequenceOptions options = args.options;
  const std::optional<sim::Shirt> shirt = sim::ShirtFromString(args.shirt);
  if (!shirt) throw UsageError("--shirt: '" + args.shirt + "' unknown (white, yellow, blue, textured, background)");
  options.shirt = *shirt;
  options.progress = args.quiet ? nullptr : &std::cerr;
  std::string error;
  if (!options.Check(&error)) throw UsageError(error);
  const sim::PersonSequenceResult r = sim::WritePersonSequence(options, args.out_dir);

  eval::Summary summary;
  summary.metrics = {{"frames", r.frames},
                     {"duration_s", r.duration_s},
                     {"frames_person_visible", r.frames_visible},
                     {"frames_facing_camera", r.frames_facing},
                     {"mean_distance_m", r.mean_distance_m},
                     {"max_distance_m", r.max_distance_m},
                     {"mean_disparity_px", r.mean_disparity_px},
                     {"path_length_m", r.path_length_m}};
  const std::string size = std::to_string(options.width_px) + "x" + std::to_string(options.height_px);
  summary.timing = {{"fps_render_" + size, r.render_fps}};
  summary.config = {{"scenario", "person_follow"},
                    {"seed", options.seed},
                    {"shirt", args.shirt},
                    {"person", sim::PersonFollowIndex(options.shirt)},
                    {"speed_mps", options.speed_mps},
                    {"walkers", options.other_walkers},
                    {"follow_distance_m", options.follow_distance_m},
                    {"stereo_lag_frames", options.stereo_lag_frames},
                    {"width_px", options.width_px},
                    {"height_px", options.height_px},
                    {"max_frames", options.frames}};
  eval::WriteSummary(args.out_dir, summary);
  std::cout << "sim person: " << r.frames << " stereo frames (" << r.duration_s << " s), person in view in "
            << r.frames_visible << ", facing the camera in " << r.frames_facing << ", mean distance "
            << r.mean_distance_m << " m; rendered at " << r.render_fps << " images/s\n";
  return 0;
}

}  // namespace

void AddSimPersonCommand(CLI::App* sim, CommandTable* table) {
  CLI::App* person = sim->add_subcommand(
      "person", "A stereo sequence following a walking person, with per-frame person truth");
  person->footer(
      "Writes run.json, frames.csv, frames/left, frames/right (the logged-run format), "
      "person.csv (boxes, distance, disparity per frame) and summary.json into --out; "
      "datasets/README.md, 'Person sequences'.");
  auto args = std::make_shared<SimPersonArgs>();
  sim::PersonSequenceOptions& o = args->options;
  person->add_option("--seed", o.seed, "Seed of the scenario (textures, walkers) and noise")->capture_default_str();
  person->add_option("--out", args->out_dir, "Output folder")->required()->type_name("DIR");
  person->add_option("--frames", o.frames, "Number of stereo frames (30 per second)")->capture_default_str();
  person->add_option("--shirt", args->shirt, "The person of Sec. 4.5: white, yellow, blue, textured, background")
      ->capture_default_str();
  person->add_option("--speed", o.speed_mps, "Walking speed, m/s (Sec. 4.5: 0.5 or 0.8)")->capture_default_str();
  person->add_option("--walkers", o.other_walkers, "Other people walking around")->capture_default_str();
  person->add_option("--distance", o.follow_distance_m, "Distance the recording robot keeps, m")
      ->capture_default_str();
  person->add_option("--stereo-lag", o.stereo_lag_frames, "Right camera exposed this many frames early (0..1)")
      ->capture_default_str();
  person->add_option("--width", o.width_px, "Image width, pixels")->capture_default_str();
  person->add_option("--height", o.height_px, "Image height, pixels")->capture_default_str();
  person->add_flag("--overwrite", o.overwrite, "Replace a sequence already in --out");
  person->add_flag("--quiet", args->quiet, "No progress lines on stderr");
  table->Add(person, [args] { return RunSimPerson(*args); });
}

}  // namespace otsv::cli
