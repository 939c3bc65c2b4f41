// Google Benchmark of door detection (Ch. 5) per image at 320x240 on one thread, on the
// first 20 images of the simulator's door database (`otsv sim doors-db --seed 1`), rendered
// once in memory, with the floor calibration the database records and the shipped
// calibrated weights. Each iteration is all 20 images (so every figure is over the same
// images; items_per_second is images per second): each image's scene (lines, gradients,
// bins, Felzenszwalb regions; BM_DoorScene alone) and the detector, as `otsv eval doors`
// times them (fps_<method>_320x240) without the image's decoding:
//   taskset -c 0 build/benchmarks/doors_benchmark --benchmark_repetitions=3
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/default_weights.h"
#include "otsv/doors/detector.h"
#include "otsv/sim/door_db.h"

namespace {

struct Images {
  std::vector<cv::Mat> images;
  std::vector<otsv::doors::FloorCalibration> calibrations;
  Images() {
    cv::setNumThreads(1);
    otsv::sim::DoorDbOptions o;
    o.n = 20;
    o.seed = 1;
    otsv::sim::DoorDbGenerator generator(o);
    for (int i = 0; i < o.n; ++i) {
      otsv::sim::DoorDbSample s = generator.Generate(i);
      images.push_back(s.image);
      calibrations.push_back({s.image_from_floor, o.camera_height_m});
    }
  }
};

const Images& GetImages() {
  static const Images images;
  return images;
}

void BM_DoorScene(benchmark::State& state) {
  const Images& im = GetImages();
  for (auto _ : state) {
    for (std::size_t i = 0; i < im.images.size(); ++i) {
      otsv::doors::DoorScene scene = otsv::doors::BuildDoorScene(im.images[i], im.calibrations[i]);
      benchmark::DoNotOptimize(scene.regions.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(im.images.size()));
}
BENCHMARK(BM_DoorScene)->Unit(benchmark::kMillisecond);

// The method by its index in kMethods.
const char* const kMethods[] = {"adaboost", "ddmcmc_90", "ddmcmc"};

void BM_DetectDoors(benchmark::State& state) {
  const Images& im = GetImages();
  const std::string method = kMethods[state.range(0)];
  state.SetLabel(method);
  const otsv::doors::DoorWeights weights = otsv::doors::DefaultDoorWeights(true);
  const otsv::doors::DetectorOptions base = otsv::doors::DetectorOptionsFor(method, {});
  for (auto _ : state) {
    for (std::size_t i = 0; i < im.images.size(); ++i) {
      otsv::doors::DetectorOptions options = base;
      options.seed = base.seed * 1000003u + static_cast<std::uint32_t>(i);  // as the eval seeds each image
      const otsv::doors::DoorScene scene = otsv::doors::BuildDoorScene(im.images[i], im.calibrations[i]);
      benchmark::DoNotOptimize(otsv::doors::DetectDoors(scene, weights, options));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(im.images.size()));
}
BENCHMARK(BM_DetectDoors)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
