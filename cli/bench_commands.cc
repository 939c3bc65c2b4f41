// otsv bench ...: benches that time and score one component against a reference
// implementation. Each writes summary.json and CSV files into --out.

#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "otsv/datasets/data_root.h"
#include "otsv/eval/klt_bench.h"
#include "otsv/eval/output.h"
#include "otsv/eval/shard.h"

namespace otsv::cli {
namespace {

struct BenchKltArgs {
  eval::KltBenchOptions options;
  std::string out_dir;
  std::string data_root;  // empty: OTSV_DATA, else ../shared/data
  std::string images_dir;
  std::string shard;
  bool synthetic = false;
  bool quiet = false;
};

int RunBenchKlt(const BenchKltArgs& args) {
  eval::KltBenchOptions options = args.options;
  options.data_root = datasets::ResolveDataRoot(args.data_root);
  options.use_data = !args.synthetic;
  options.images_dir = args.images_dir;
  options.progress = args.quiet ? nullptr : &std::cerr;
  if (!args.shard.empty()) options.shard = ParseShardOption(args.shard);
  std::string error;
  if (!options.Check(&error)) throw UsageError(error);

  // Before the run, so that a bad --out fails now rather than after minutes of work.
  eval::EnsureOutputDir(args.out_dir);
  const eval::KltBenchResult result = eval::RunKltBench(options);
  eval::WriteKltBench(result, args.out_dir);

  const std::string brief = result.BriefReport();
  std::cout << brief << (brief.empty() || brief.back() != '\n' ? "\n" : "") << std::flush;
  return 0;
}

void AddBenchKlt(CLI::App* bench, CommandTable* table) {
  CLI::App* klt =
      bench->add_subcommand("klt", "Our KLT tracker against OpenCV's pyramidal LK");
  klt->footer(
      "Both trackers run with matched settings (window, pyramid levels) on images warped by "
      "known motions and brightness changes, so the true displacement of every feature is "
      "known. Writes summary.json, conditions.csv and images.csv into --out.");
  auto args = std::make_shared<BenchKltArgs>();
  eval::KltBenchOptions& o = args->options;
  klt->add_option("--out", args->out_dir, "Output folder (created when missing)")
      ->required()
      ->type_name("DIR");
  klt->add_option("--data-root", args->data_root,
                  "Data root with stereo_flow/ and pathfollow/ (default: $OTSV_DATA, else "
                  "../shared/data next to the repository)")
      ->type_name("DIR");
  klt->add_flag("--synthetic", args->synthetic,
                "Use the built-in synthetic textured image instead of the data sets");
  klt->add_option("--images", args->images_dir,
                  "Use every image in this folder instead (a held-out set, your own frames)")
      ->type_name("DIR");
  klt->add_option("--features", o.num_features, "Features per frame")->capture_default_str();
  klt->add_option("--width", o.width, "Frame width; images are scaled and cropped to it, pixels")
      ->capture_default_str();
  klt->add_option("--height", o.height, "Frame height; images are scaled and cropped to it, pixels")
      ->capture_default_str();
  klt->add_option("--window", o.window_size, "Tracking window size (both trackers), pixels")
      ->capture_default_str();
  klt->add_option("--levels", o.pyramid_levels, "Pyramid levels (both trackers)")
      ->capture_default_str();
  klt->add_option("--warps-per-image", o.warps_per_image,
                  "Known warps per source image and brightness condition")
      ->capture_default_str();
  klt->add_option("--timing-frames", o.timing_frames, "Repeats of the per-frame timing loop")
      ->capture_default_str();
  klt->add_option("--seed", o.seed, "Seed of the random warps")->capture_default_str();
  klt->add_option("--jobs", o.jobs,
                  "Source images tracked in parallel (results do not depend on it); the timing loop runs alone "
                  "after them")
      ->capture_default_str();
  klt->add_option("--shard", args->shard,
                  "K/N: only the K-th of N contiguous blocks of the images; combine with otsv eval merge")
      ->type_name("K/N");
  klt->add_flag("--quiet", args->quiet, "No progress lines on stderr");
  table->Add(klt, [args] { return RunBenchKlt(*args); });
}

}  // namespace

void AddBenchCommands(CLI::App* app, CommandTable* table) {
  CLI::App* bench =
      app->add_subcommand("bench", "Time and score a component against a reference");
  bench->require_subcommand(0, 1);
  AddBenchKlt(bench, table);
}

}  // namespace otsv::cli
