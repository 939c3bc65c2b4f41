// otsv bench klt on the real images of the data root: the tracker's claims as outcomes
// against the truth of known warps (a reduced run: one warp per image).
#include "otsv/eval/klt_bench.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace otsv::eval {
namespace {

TEST(KltBenchRealDataTest, GainBiasModelKeepsFeaturesOpenCvLoses) {
  OTSV_REQUIRE_DATA("stereo_flow");
  KltBenchOptions o;
  o.data_root = data_root;
  o.warps_per_image = 1;
  o.timing_frames = 1;
  const KltBenchResult r = RunKltBench(o);
  ASSERT_EQ(r.summary.config["source"], "data_root");
  ASSERT_GE(r.summary.config["images"].size(), 10u);
  const auto& m = r.summary.metrics;
  // Reference figures of the full run (README): ours 0.918 at gain 0.6 and at 1.0,
  // OpenCV 0.020 and 0.936. A reduced run scatters a little around them.
  EXPECT_GE(m["survival_ours_gain_0_6"].get<double>(), 0.85);
  EXPECT_LT(m["survival_opencv_gain_0_6"].get<double>(), 0.1);
  EXPECT_GE(m["survival_ours_gain_1_0"].get<double>(), 0.85);
  EXPECT_GE(m["survival_opencv_gain_1_0"].get<double>(), 0.85);
  // Without the gain model our tracker is no better than OpenCV's under a gain change.
  EXPECT_LT(m["survival_ours_no_gain_gain_0_6"].get<double>(), 0.1);
  // Sub-pixel accuracy of what is reported tracked.
  EXPECT_LT(m["median_epe_ours_px"].get<double>(), 0.25);
}

TEST(KltBenchTest, OptionsCheckNamesTheFlag) {
  KltBenchOptions o;
  std::string error;
  EXPECT_TRUE(o.Check(&error));
  o.window_size = 4;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("--window"), std::string::npos);
}

}  // namespace
}  // namespace otsv::eval
