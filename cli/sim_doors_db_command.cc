// otsv sim doors-db: the simulator's door database (otsv/sim/door_db.h): images, door
// labels in the model of Sec. 5.1, floor homographies and a YOLO copy of the boxes, plus
// summary.json with the render rate.

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "otsv/eval/output.h"
#include "otsv/sim/door_db.h"

namespace otsv::cli {
namespace {

struct SimDoorsDbArgs {
  sim::DoorDbOptions options;
  std::string out_dir;
  bool quiet = false;
};

int RunSimDoorsDb(const SimDoorsDbArgs& args) {
  sim::DoorDbOptions options = args.options;
  options.progress = args.quiet ? nullptr : &std::cerr;
  std::string error;
  if (!options.Check(&error)) throw UsageError(error);
  eval::EnsureOutputDir(args.out_dir);
  const sim::DoorDbResult r = sim::WriteDoorDb(options, args.out_dir);

  eval::Summary summary;
  summary.metrics = {{"images", r.images},
                     {"doors", r.doors},
                     {"doors_closed", r.closed},
                     {"doors_ajar", r.ajar},
                     {"doors_open", r.open},
                     {"doors_lintel_visible", r.lintel_visible},
                     {"images_without_doors", r.images_without_doors},
                     {"images_with_two_doors", r.images_with_two_doors},
                     {"images_reflective_floor", r.reflective_floors}};
  const std::string size = std::to_string(options.width_px) + "x" + std::to_string(options.height_px);
  summary.timing = {{"fps_render_" + size, r.render_fps},
                    {"images_per_s", r.images_per_s},
                    {"wall_s", r.wall_s}};
  summary.config = {{"n", options.n},
                    {"seed", options.seed},
                    {"width_px", options.width_px},
                    {"height_px", options.height_px},
                    {"hfov_deg", options.hfov_deg},
                    {"camera_height_m", options.camera_height_m},
                    {"p_no_door", options.p_no_door},
                    {"p_two_doors", options.p_two_doors},
                    {"p_ajar", options.p_ajar},
                    {"p_open", options.p_open},
                    {"p_reflective_floor", options.p_reflective_floor},
                    {"noise_sigma", options.noise_sigma}};
  eval::WriteSummary(args.out_dir, summary);
  std::cout << "sim doors-db: " << r.images << " images, " << r.doors << " doors (" << r.closed << " closed, "
            << r.ajar << " ajar, " << r.open << " open; " << r.lintel_visible << " with the lintel in view), "
            << r.images_without_doors << " images without doors, in " << r.wall_s << " s; rendered at "
            << r.render_fps << " images/s\n";
  return 0;
}

}  // namespace

void AddSimDoorsDbCommand(CLI::App* sim, CommandTable* table) {
  CLI::App* db = sim->add_subcommand(
      "doors-db", "Random door images from a low camera with labels (the door database of Sec. 5.9)");
  db->footer(
      "Writes images/, labels/ (YOLO boxes), doors/ (x_l x_r y_lt y_lb y_rt y_rb, box, lintel, state), "
      "floor/ (floor homographies), db.json and summary.json into --out; format in datasets/README.md.");
  auto args = std::make_shared<SimDoorsDbArgs>();
  sim::DoorDbOptions& o = args->options;
  db->add_option("--n", o.n, "Number of images")->capture_default_str()->check(CLI::Range(1, 1000000));
  db->add_option("--seed", o.seed, "Seed of styles, poses and noise")->capture_default_str();
  db->add_option("--out", args->out_dir, "Output folder")->required()->type_name("DIR");
  db->add_option("--width", o.width_px, "Image width, pixels")->capture_default_str()->check(CLI::Range(64, 4096));
  db->add_option("--height", o.height_px, "Image height, pixels")->capture_default_str()->check(CLI::Range(48, 4096));
  db->add_option("--hfov", o.hfov_deg, "Horizontal field of view, degrees")->capture_default_str();
  db->add_option("--camera-height", o.camera_height_m, "Camera height above the floor, metres")
      ->capture_default_str();
  db->add_option("--p-no-door", o.p_no_door, "Fraction of images without doors")->capture_default_str();
  db->add_option("--p-two-doors", o.p_two_doors, "Fraction of images with two doors")->capture_default_str();
  db->add_option("--p-ajar", o.p_ajar, "Fraction of doors ajar")->capture_default_str();
  db->add_option("--p-open", o.p_open, "Fraction of doors open")->capture_default_str();
  db->add_option("--p-reflective-floor", o.p_reflective_floor, "Fraction of images with a polished floor")
      ->capture_default_str();
  db->add_option("--noise", o.noise_sigma, "Sensor noise, grey levels")->capture_default_str();
  db->add_flag("--overwrite", o.overwrite, "Replace a database already in --out");
  db->add_flag("--quiet", args->quiet, "No progress lines on stderr");
  table->Add(db, [args] { return RunSimDoorsDb(*args); });
}

}  // namespace otsv::cli
