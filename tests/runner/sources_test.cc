// Sources: logged runs (recorded rate and --fast), image folders (with a corrupt image),
// video files.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include <fstream>

#include "otsv/base/error.h"
#include "otsv/image/image_io.h"
#include "otsv/io/logged_run.h"
#include "otsv/runner/source.h"
#include "sanitizer_slowdown.h"
#include "test_util.h"

namespace otsv::runner {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

class SourceTest : public otsv::testing::TempDirTest {
 protected:
  // A logged run of n frames at 30 Hz whose pixel (0, 0) is the frame index.
  void WriteRun(const fs::path& dir, int n) {
    io::RunInfo info;
    info.source = "test";
    info.rate_hz = 30;
    info.cameras = {NominalCamera("front", 32, 24, 60)};
    io::LoggedRunWriter w = io::LoggedRunWriter::Create(dir, info);
    for (int k = 0; k < n; ++k) {
      io::FrameRecord r;
      r.t_ns = 1'000'000'000 + k * 33'333'333LL;
      r.odom = {0.1 * k, 0, 0};
      w.AppendFrame(r, {cv::Mat(24, 32, CV_8UC3, cv::Scalar(k, k, k))});
    }
    w.Close();
  }
};

TEST_F(SourceTest, LoggedRunPlaysAtItsRecordedRateOrFast) {
  WriteRun(dir_ / "run", 10);
  for (const bool fast : {false, true}) {
    auto source = MakeLoggedRunSource(dir_ / "run", fast, &DefaultClock());
    EXPECT_EQ(source->Info().cameras.at(0).width_px, 32);
    const std::int64_t t0 = DefaultClock().NowNs();
    Frame f;
    std::string error;
    int n = 0;
    while (source->Read(&f, &error) == ReadStatus::kFrame) {
      EXPECT_EQ(f.images.at(0).at<cv::Vec3b>(0, 0)[0], n);
      EXPECT_DOUBLE_EQ(f.odometry->x_m, 0.1 * n);
      ++n;
    }
    const double elapsed_s = NsToSeconds(DefaultClock().NowNs() - t0);
    EXPECT_EQ(n, 10);
    if (fast) {
      // Not paced. (In the sanitizer builds reading each image through OpenImageIO takes
      // 0.3-0.5 s: no bound there.)
      if (otsv::testing::kSanitizerSlowdown == 1.0) {
        EXPECT_LT(elapsed_s, 0.25);
      }
    } else {
      EXPECT_GE(elapsed_s, 0.29);  // 9 intervals of 1/30 s
    }
  }
}

TEST_F(SourceTest, ImageFolderReportsACorruptImageAndGoesOn) {
  fs::create_directories(dir_ / "images");
  for (int k = 0; k < 3; ++k) {
    image::WriteImage(dir_ / "images" / ("f" + std::to_string(k) + ".png"), cv::Mat(24, 32, CV_8UC1, cv::Scalar(k)));
  }
  Write("images/f1.png", "not a png");
  auto source = MakeImageFolderSource(dir_ / "images", 1000.0, true, 60.0, &DefaultClock());
  Frame f;
  std::string error;
  EXPECT_EQ(source->Read(&f, &error), ReadStatus::kFrame);
  EXPECT_EQ(source->Read(&f, &error), ReadStatus::kError);
  EXPECT_THAT(error, HasSubstr("f1.png"));
  EXPECT_EQ(source->Read(&f, &error), ReadStatus::kFrame);
  EXPECT_EQ(f.images.at(0).at<cv::Vec3b>(0, 0)[0], 2);
  EXPECT_EQ(source->Read(&f, &error), ReadStatus::kEnd);
  EXPECT_THROW(MakeImageFolderSource(dir_, 30.0, true, 60.0, &DefaultClock()), InputError);
}

TEST_F(SourceTest, VideoFileEnds) {
  const fs::path video = dir_ / "v.avi";
  {
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(64, 48));
    if (!writer.isOpened()) GTEST_SKIP() << "OpenCV has no video writer backend here";
    for (int k = 0; k < 5; ++k) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * k, 0, 0)));
  }
  VideoSourceOptions o;
  o.devices = {video.string()};
  o.is_file = true;
  auto source = MakeVideoSource(o, &DefaultClock());
  EXPECT_EQ(source->Info().cameras.at(0).width_px, 64);
  Frame f;
  std::string error;
  int n = 0;
  while (source->Read(&f, &error) == ReadStatus::kFrame) ++n;
  EXPECT_EQ(n, 5);
  o.devices = {(dir_ / "missing.avi").string()};
  EXPECT_THROW(MakeVideoSource(o, &DefaultClock()), InputError);
}

}  // namespace
}  // namespace otsv::runner
