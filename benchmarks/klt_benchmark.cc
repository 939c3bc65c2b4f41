// Google Benchmark micro-benchmarks of the KLT tracker against OpenCV's pyramidal
// Lucas-Kanade, with matched settings (window 7x7, 3 pyramid levels, 30 iterations /
// 0.01 px), 60 features at 320x240 on one thread. The accuracy side of the comparison is
// `otsv bench klt`; run this for stable per-stage timings:
//   build/benchmarks/klt_benchmark --benchmark_repetitions=5
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "otsv/image/pyramid.h"
#include "otsv/image/synthetic.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"

namespace {

struct Scene {
  cv::Mat I, J;
  std::vector<cv::Point2f> pts;
  Scene() {
    cv::setNumThreads(1);
    I = otsv::image::MakeSyntheticTexture({320, 240}, 7);
    cv::Mat m = cv::getRotationMatrix2D({159.5f, 119.5f}, 2.0, 1.02);
    m.at<double>(0, 2) += 6.5;
    m.at<double>(1, 2) -= 3.25;
    cv::warpAffine(I, J, m, I.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT101);
    otsv::klt::SelectorOptions sel;
    sel.max_features = 60;
    sel.border_px = 30;
    for (const auto& f : otsv::klt::SelectFeatures(I, sel)) pts.push_back(f.pt);
  }
};

const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

void BM_PyramidBuild(benchmark::State& state) {
  const Scene& s = GetScene();
  otsv::image::Pyramid pyr;
  for (auto _ : state) {
    pyr.Build(s.I, 3);
    benchmark::DoNotOptimize(pyr.level(3).data);
  }
}
BENCHMARK(BM_PyramidBuild);

void BM_OursFrame(benchmark::State& state) {
  const Scene& s = GetScene();
  otsv::klt::TrackerOptions o;
  o.gain_model = static_cast<otsv::klt::GainModel>(state.range(0));
  o.affine_check = state.range(1) != 0;
  otsv::klt::Tracker tracker(o);
  otsv::image::Pyramid pi, pj;
  std::vector<otsv::klt::TrackResult> r(s.pts.size());
  for (auto _ : state) {
    pi.Build(s.I, 3);
    pj.Build(s.J, 3);
    tracker.Track(pi, pj, s.pts, r);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel(std::string(otsv::klt::ToString(o.gain_model)) +
                 (o.affine_check ? "+affine" : ""));
}
BENCHMARK(BM_OursFrame)->Args({1, 1})->Args({1, 0})->Args({0, 1})->Args({2, 1});

void BM_OpenCvFrame(benchmark::State& state) {
  const Scene& s = GetScene();
  std::vector<cv::Point2f> out;
  std::vector<unsigned char> status;
  std::vector<float> err;
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  for (auto _ : state) {
    cv::calcOpticalFlowPyrLK(s.I, s.J, s.pts, out, status, err, cv::Size(7, 7), 3, crit);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_OpenCvFrame);

void BM_SelectFeatures(benchmark::State& state) {
  const Scene& s = GetScene();
  otsv::klt::SelectorOptions sel;
  sel.max_features = 60;
  for (auto _ : state) benchmark::DoNotOptimize(otsv::klt::SelectFeatures(s.I, sel));
}
BENCHMARK(BM_SelectFeatures);

// Selection inside a person-sized box (80x160 of 320x240), as BSFS tops up its features:
// G is computed around the mask's bounding box only.
void BM_SelectFeaturesInBox(benchmark::State& state) {
  const Scene& s = GetScene();
  otsv::klt::SelectorOptions sel;
  sel.max_features = 60;
  cv::Mat mask = cv::Mat::zeros(s.I.size(), CV_8UC1);
  mask(cv::Rect(120, 40, 80, 160)).setTo(255);
  for (auto _ : state) benchmark::DoNotOptimize(otsv::klt::SelectFeatures(s.I, sel, {}, mask));
}
BENCHMARK(BM_SelectFeaturesInBox);

}  // namespace

BENCHMARK_MAIN();
