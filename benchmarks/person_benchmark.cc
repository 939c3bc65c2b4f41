// Google Benchmark of BSFS (Ch. 4) per stereo frame at 320x240 on one thread, on the
// simulated person_follow sequence of `otsv sim person --seed 1` (white shirt, 0.8 m/s,
// 300 frames), rendered once into a temporary folder by sim::WritePersonSequence. The
// figure `otsv eval person --seq` reports in summary.json (fps_bsfs_320x240), without the
// image loading, in a process that has warmed up (see the README on the difference):
//   taskset -c 0 build/benchmarks/person_benchmark --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "otsv/image/image_io.h"
#include "otsv/io/logged_run.h"
#include "otsv/person/bsfs.h"
#include "otsv/sim/person_sequence.h"

namespace {

namespace fs = std::filesystem;

struct Sequence {
  std::vector<cv::Mat> left, right;
  std::vector<cv::Rect2d> truth;
  Sequence() {
    cv::setNumThreads(1);
    const fs::path dir = fs::temp_directory_path() / ("otsv_person_benchmark_" + std::to_string(::getpid()));
    otsv::sim::PersonSequenceOptions o;
    o.frames = 300;
    o.overwrite = true;
    otsv::sim::WritePersonSequence(o, dir);
    const otsv::io::LoggedRun run = otsv::io::ReadLoggedRun(dir);
    std::size_t li = 0, ri = 1;
    for (std::size_t i = 0; i < run.info.cameras.size(); ++i) {
      if (run.info.cameras[i].name == "left") li = i;
      if (run.info.cameras[i].name == "right") ri = i;
    }
    const std::vector<otsv::sim::PersonCsvRow> rows = otsv::sim::ReadPersonCsv(dir / otsv::sim::kPersonCsvName);
    for (std::size_t k = 0; k < run.frames.size(); ++k) {
      if (rows[k].box_left.area() <= 0 && truth.empty()) continue;  // from the first frame with the person
      left.push_back(otsv::io::LoadFrameImage(run, k, li, otsv::image::ColorMode::kBgr));
      right.push_back(otsv::io::LoadFrameImage(run, k, ri, otsv::image::ColorMode::kBgr));
      truth.push_back(rows[k].box_left);
    }
    fs::remove_all(dir);
  }
};

const Sequence& GetSequence() {
  static const Sequence s;
  return s;
}

// Tracking mode (first arg 1: started from the first true box, as the eval does) or
// detection from nothing (0); second arg 0: without the rig's disparity offset estimate
// (BsfsOptions::estimate_disparity_offset, its cost in the same run). The sequence
// restarts, untimed, when it runs out.
void BM_BsfsFrame320x240(benchmark::State& state) {
  const Sequence& s = GetSequence();
  if (s.left.size() < 2) {
    state.SkipWithError("the rendered sequence has no frame with the person");
    return;
  }
  const bool from_box = state.range(0) != 0;
  otsv::person::BsfsOptions options;
  options.estimate_disparity_offset = state.range(1) != 0;
  std::unique_ptr<otsv::person::BsfsTracker> bsfs;
  std::size_t k = s.left.size();
  int tracked = 0;
  for (auto _ : state) {
    if (k == s.left.size()) {
      state.PauseTiming();
      bsfs = std::make_unique<otsv::person::BsfsTracker>(options);
      if (from_box) bsfs->Initialize(s.left[0], s.right[0], s.truth[0]);
      k = from_box ? 1 : 0;
      state.ResumeTiming();
    }
    const otsv::person::BsfsFrame f = bsfs->Process(s.left[k], s.right[k]);
    tracked += f.track.found ? 1 : 0;
    ++k;
  }
  state.SetItemsProcessed(state.iterations());  // items/s = stereo frames per second
  state.counters["tracked_share"] = static_cast<double>(tracked) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_BsfsFrame320x240)->Args({1, 1})->Args({1, 0})->Args({0, 1});

}  // namespace

BENCHMARK_MAIN();
