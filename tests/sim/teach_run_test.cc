#include "otsv/sim/teach_run.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>

#include "otsv/io/logged_run.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

class TeachRunTest : public testing::TempDirTest {};

TEST_F(TeachRunTest, WritesALoggedRunThatReadsBackWithTheTruth) {
  TeachRunOptions o;
  o.max_frames = 12;
  const TeachRunResult r = RenderTeachRun(o, dir_ / "run");
  EXPECT_EQ(r.frames, 12);
  EXPECT_GT(r.render_fps, 0);
  const io::LoggedRun run = io::ReadLoggedRun(dir_ / "run");
  ASSERT_EQ(run.frames.size(), 12u);
  EXPECT_FALSE(run.truncated_tail);
  EXPECT_EQ(run.info.scenario, "lab");
  ASSERT_EQ(run.info.cameras.size(), 1u);
  EXPECT_DOUBLE_EQ(run.info.cameras[0].mount.z_m, 0.30);
  // The robot starts at the origin and drives east at up to 0.6 m/s: after 11 steps of
  // 1/30 s the truth is a little east of the start, and the odometry is close to it.
  const io::FrameRecord& last = run.frames.back();
  ASSERT_TRUE(last.gt.has_value());
  EXPECT_GT(last.gt->x_m, 0.0);
  EXPECT_LT(last.gt->x_m, 0.25);
  EXPECT_NEAR(last.odom.x_m, last.gt->x_m, 0.02);
  EXPECT_EQ(last.t_ns, std::llround(11 * 1e9 / 30));  // frame k at round(k / rate)
  const cv::Mat img = io::LoadFrameImage(run, 11, 0);
  EXPECT_EQ(img.size(), cv::Size(320, 240));
}

TEST_F(TeachRunTest, SameSeedGivesByteIdenticalFrames) {
  TeachRunOptions o;
  o.max_frames = 4;
  o.seed = 9;
  RenderTeachRun(o, dir_ / "a");
  RenderTeachRun(o, dir_ / "b");
  o.seed = 10;
  RenderTeachRun(o, dir_ / "c");
  const io::LoggedRun a = io::ReadLoggedRun(dir_ / "a");
  const io::LoggedRun b = io::ReadLoggedRun(dir_ / "b");
  const io::LoggedRun c = io::ReadLoggedRun(dir_ / "c");
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(testing::ReadAll(io::FrameImagePath(a, k, 0)), testing::ReadAll(io::FrameImagePath(b, k, 0)));
  }
  EXPECT_NE(testing::ReadAll(io::FrameImagePath(a, 0, 0)), testing::ReadAll(io::FrameImagePath(c, 0, 0)));
  EXPECT_EQ(testing::ReadAll(dir_ / "a" / "frames.csv"), testing::ReadAll(dir_ / "b" / "frames.csv"));
}

TEST_F(TeachRunTest, WideCameraRunAndBadOptions) {
  TeachRunOptions o;
  o.max_frames = 2;
  o.camera = "wide";
  RenderTeachRun(o, dir_ / "wide");
  const io::LoggedRun run = io::ReadLoggedRun(dir_ / "wide");
  EXPECT_EQ(run.info.cameras[0].model, io::CameraModel::kWide);
  std::string error;
  o.camera = "fisheye";
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("--camera"), std::string::npos);
  // A second run into the same folder is refused unless asked to overwrite.
  o.camera = "pinhole";
  EXPECT_THROW(RenderTeachRun(o, dir_ / "wide"), InputError);
  o.overwrite = true;
  EXPECT_NO_THROW(RenderTeachRun(o, dir_ / "wide"));
}

}  // namespace
}  // namespace otsv::sim
