// Frame rate of the simulator's offscreen renderer (render plus read-back), one camera at
// 320x240. llvmpipe renders with several threads unless told otherwise; for the one-core
// figure of issue 3 run it as
//   LP_NUM_THREADS=1 build/benchmarks/sim_benchmark
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "otsv/sim/renderer.h"

namespace {

// A corridor-like scene: a textured floor, two walls and `n` textured panels along them.
void BuildScene(otsv::sim::Renderer* r, int n) {
  cv::Mat tex(256, 256, CV_8UC3);
  cv::theRNG().state = 7;
  cv::randu(tex, cv::Scalar::all(30), cv::Scalar::all(220));
  const int t = r->AddTexture(tex);
  auto quad = [&](Eigen::Vector3d a, Eigen::Vector3d b, Eigen::Vector3d c, Eigen::Vector3d d,
                  double repeat) {
    otsv::sim::TexturedQuad q;
    q.corners = {a, b, c, d};
    q.texture = t;
    q.u_repeat = q.v_repeat = repeat;
    r->AddQuad(q);
  };
  // Camera axes: x right, y down, z forward; the floor is at y = 0.3 m.
  quad({-1.5, 0.3, 0}, {1.5, 0.3, 0}, {1.5, 0.3, 40}, {-1.5, 0.3, 40}, 20);
  quad({-1.5, -2.2, 0}, {-1.5, 0.3, 0}, {-1.5, 0.3, 40}, {-1.5, -2.2, 40}, 10);
  quad({1.5, -2.2, 0}, {1.5, 0.3, 0}, {1.5, 0.3, 40}, {1.5, -2.2, 40}, 10);
  for (int k = 0; k < n; ++k) {
    const double z = 1.0 + 39.0 * k / n, x = (k % 2) ? 1.49 : -1.49;
    quad({x, -1.8, z}, {x, 0.2, z}, {x, 0.2, z + 0.9}, {x, -1.8, z + 0.9}, 1);
  }
}

void BM_RenderFrame320x240(benchmark::State& state) {
  otsv::sim::Renderer r(320, 240);
  BuildScene(&r, static_cast<int>(state.range(0)));
  const auto cam = otsv::sim::PinholeCamera::FromHorizontalFov(320, 240, 60.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (auto _ : state) {
    pose.translation().z() += 0.01;  // a moving robot: every frame differs
    benchmark::DoNotOptimize(r.Render(pose, cam).data);
  }
  state.SetItemsProcessed(state.iterations());  // items/s = frames per second
}
// Real time: llvmpipe rasterises on its own threads, so CPU time of this one understates.
BENCHMARK(BM_RenderFrame320x240)->Arg(0)->Arg(50)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
