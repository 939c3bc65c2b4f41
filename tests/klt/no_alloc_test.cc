// The per-frame path must not allocate once warmed up (issue: "allocation-free"). This
// binary replaces the global operator new to count allocations while a flag is set.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "otsv/image/pyramid.h"
#include "otsv/image/synthetic.h"
#include "otsv/klt/feature_selector.h"
#include "otsv/klt/tracker.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace otsv::klt {
namespace {

TEST(NoAllocTest, PyramidAndTrackDoNotAllocateAfterWarmUp) {
  const cv::Mat I = image::MakeSyntheticTexture({320, 240}, 4);
  const cv::Mat J = image::MakeSyntheticTexture({320, 240}, 4)(cv::Rect(0, 0, 320, 240)).clone();
  SelectorOptions sel;
  sel.max_features = 60;
  std::vector<cv::Point2f> pts;
  for (const auto& f : SelectFeatures(I, sel)) pts.push_back(f.pt);
  std::vector<TrackResult> results(pts.size());
  TrackerOptions o;
  Tracker tracker(o);
  image::Pyramid pi, pj;
  pi.Build(I, o.pyramid_levels);  // warm-up: sizes the buffers
  pj.Build(J, o.pyramid_levels);
  tracker.Track(pi, pj, pts, results);

  g_allocations = 0;
  g_counting = true;
  for (int frame = 0; frame < 3; ++frame) {
    pi.Build(I, o.pyramid_levels);
    pj.Build(J, o.pyramid_levels);
    tracker.Track(pi, pj, pts, results);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(results[0].status, TrackStatus::kTracked);
}

}  // namespace
}  // namespace otsv::klt
