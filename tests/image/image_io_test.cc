#include "otsv/image/image_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv::image {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::InputErrorOf;

// Seeded noise: every pixel differs from its neighbours, so a lossless round trip that
// shifted or swapped anything would show.
cv::Mat NoiseImage(int rows, int cols, int type, unsigned seed) {
  cv::Mat image(rows, cols, type);
  std::mt19937 rng(seed);
  const std::size_t bytes = image.total() * image.elemSize();
  for (std::size_t i = 0; i < bytes; ++i) image.data[i] = static_cast<uchar>(rng() & 0xff);
  return image;
}

// A smooth image that JPEG keeps close to the original.
cv::Mat GradientImage(int rows, int cols) {
  cv::Mat image(rows, cols, CV_8UC3);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(x * 255 / cols), static_cast<uchar>(y * 255 / rows), 128);
    }
  }
  return image;
}

class ImageIoTest : public testing::TempDirTest {
 protected:
};

TEST_F(ImageIoTest, PngRoundTripIsExact) {
  const cv::Mat bgr = NoiseImage(37, 53, CV_8UC3, 1);
  WriteImage(dir_ / "noise.png", bgr);
  const cv::Mat back = ReadImage(dir_ / "noise.png", ColorMode::kBgr);
  ASSERT_EQ(back.type(), CV_8UC3);
  ASSERT_EQ(back.size(), bgr.size());
  EXPECT_EQ(cv::norm(back, bgr, cv::NORM_INF), 0.0);

  const cv::Mat grey = NoiseImage(20, 30, CV_8UC1, 2);
  WriteImage(dir_ / "grey.png", grey);
  const cv::Mat grey_back = ReadImage(dir_ / "grey.png", ColorMode::kGray);
  ASSERT_EQ(grey_back.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(grey_back, grey, cv::NORM_INF), 0.0);
}

TEST_F(ImageIoTest, RoiIsWrittenWithItsStride) {
  const cv::Mat big = NoiseImage(40, 40, CV_8UC3, 3);
  const cv::Mat roi = big(cv::Rect(5, 7, 21, 13));
  ASSERT_FALSE(roi.isContinuous());
  WriteImage(dir_ / "roi.png", roi);
  EXPECT_EQ(cv::norm(ReadImage(dir_ / "roi.png", ColorMode::kBgr), roi, cv::NORM_INF), 0.0);
}

TEST_F(ImageIoTest, GreyFromColourUsesRec601Weights) {
  // Pure red, green, blue, white and a mix, stored as BGR.
  const cv::Vec3b colours[] = {
      {0, 0, 255}, {0, 255, 0}, {255, 0, 0}, {255, 255, 255}, {50, 100, 200}};
  cv::Mat bgr(1, 5, CV_8UC3);
  for (int i = 0; i < 5; ++i) bgr.at<cv::Vec3b>(0, i) = colours[i];
  WriteImage(dir_ / "colours.png", bgr);
  const cv::Mat grey = ReadImage(dir_ / "colours.png", ColorMode::kGray);
  ASSERT_EQ(grey.type(), CV_8UC1);
  ASSERT_EQ(grey.size(), cv::Size(5, 1));
  for (int i = 0; i < 5; ++i) {
    const cv::Vec3b c = colours[i];
    const double luma = 0.299 * c[2] + 0.587 * c[1] + 0.114 * c[0];
    EXPECT_EQ(grey.at<uchar>(0, i), static_cast<int>(std::lround(luma))) << "colour " << i;
  }
  // Red 76, green 150, blue 29: a reader that took one channel, or averaged, would differ.
  EXPECT_EQ(grey.at<uchar>(0, 0), 76);
  EXPECT_EQ(grey.at<uchar>(0, 1), 150);
  EXPECT_EQ(grey.at<uchar>(0, 2), 29);
}

TEST_F(ImageIoTest, GreyFileReadAsBgrIsReplicated) {
  const cv::Mat grey = NoiseImage(8, 9, CV_8UC1, 4);
  WriteImage(dir_ / "g.png", grey);
  const cv::Mat bgr = ReadImage(dir_ / "g.png", ColorMode::kBgr);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  cv::Mat channels[3];
  cv::split(bgr, channels);
  for (const cv::Mat& c : channels) EXPECT_EQ(cv::norm(c, grey, cv::NORM_INF), 0.0);
}

TEST_F(ImageIoTest, JpegRoundTripIsClose) {
  const cv::Mat bgr = GradientImage(64, 96);
  WriteImage(dir_ / "gradient.jpg", bgr);
  const cv::Mat back = ReadImage(dir_ / "gradient.jpg", ColorMode::kBgr);
  ASSERT_EQ(back.size(), bgr.size());
  EXPECT_LT(cv::norm(back, bgr, cv::NORM_L1) / bgr.total() / 3, 3.0);
  // And the file really is a JPEG, not a PNG under a .jpg name.
  std::ifstream in(dir_ / "gradient.jpg", std::ios::binary);
  unsigned char magic[2] = {0, 0};
  in.read(reinterpret_cast<char*>(magic), 2);
  EXPECT_EQ(magic[0], 0xFF);
  EXPECT_EQ(magic[1], 0xD8);
}

TEST_F(ImageIoTest, WriteLeavesNoTemporaryFile) {
  WriteImage(dir_ / "a.png", NoiseImage(4, 4, CV_8UC1, 5));
  WriteImage(dir_ / "a.png", NoiseImage(4, 4, CV_8UC1, 6));  // overwrite in place
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "a.png");
  }
  EXPECT_EQ(files, 1);
  EXPECT_EQ(cv::norm(ReadImage(dir_ / "a.png"), NoiseImage(4, 4, CV_8UC1, 6), cv::NORM_INF), 0.0);
}

TEST_F(ImageIoTest, WriteFailuresThrow) {
  EXPECT_THAT(InputErrorOf([&] {
                WriteImage(dir_ / "no_such_dir" / "x.png", NoiseImage(4, 4, CV_8UC1, 7));
              }),
              HasSubstr("x.png"));
  EXPECT_THAT(InputErrorOf([&] { WriteImage(dir_ / "f.png", cv::Mat(4, 4, CV_32FC1, 0.5)); }),
              HasSubstr("f.png"));
  EXPECT_THAT(InputErrorOf([&] { WriteImage(dir_ / "e.png", cv::Mat()); }), HasSubstr("e.png"));
  EXPECT_FALSE(fs::exists(dir_ / "f.png"));
}

TEST_F(ImageIoTest, TruncatedJpegThrowsNamingTheFile) {
  // Noise compresses badly, so half the file cuts deep into the entropy-coded data.
  const fs::path path = dir_ / "half.jpg";
  WriteImage(path, NoiseImage(128, 128, CV_8UC3, 8));
  ASSERT_NO_THROW(ReadImage(path));  // whole, it reads
  fs::resize_file(path, fs::file_size(path) / 2);
  const std::string message = InputErrorOf([&] { ReadImage(path); });
  EXPECT_THAT(message, HasSubstr("half.jpg"));
  EXPECT_THAT(message, HasSubstr("truncated"));
}

TEST_F(ImageIoTest, TruncatedPngThrowsNamingTheFile) {
  const fs::path path = dir_ / "half.png";
  WriteImage(path, NoiseImage(128, 128, CV_8UC3, 9));
  fs::resize_file(path, fs::file_size(path) / 2);
  EXPECT_THAT(InputErrorOf([&] { ReadImage(path, ColorMode::kBgr); }), HasSubstr("half.png"));
}

TEST_F(ImageIoTest, MissingFileThrows) {
  EXPECT_THAT(InputErrorOf([&] { ReadImage(dir_ / "missing.png"); }),
              HasSubstr("missing.png: image file not found"));
}

TEST_F(ImageIoTest, TextFileNamedPngThrows) {
  const fs::path path = dir_ / "notes.png";
  std::ofstream(path) << "this is not an image\n";
  EXPECT_THAT(InputErrorOf([&] { ReadImage(path); }), HasSubstr("notes.png"));
}

TEST_F(ImageIoTest, FolderIsNotAnImage) {
  fs::create_directory(dir_ / "dir.png");
  EXPECT_THAT(InputErrorOf([&] { ReadImage(dir_ / "dir.png"); }), HasSubstr("dir.png"));
}

TEST_F(ImageIoTest, ReadImageOfSizeNamesBothSizes) {
  const fs::path path = dir_ / "small.png";
  WriteImage(path, NoiseImage(48, 64, CV_8UC1, 10));
  EXPECT_EQ(ReadImageOfSize(path, cv::Size(64, 48)).size(), cv::Size(64, 48));
  const std::string message = InputErrorOf([&] { ReadImageOfSize(path, cv::Size(100, 50)); });
  EXPECT_THAT(message, HasSubstr("small.png"));
  EXPECT_THAT(message, HasSubstr("64x48"));
  EXPECT_THAT(message, HasSubstr("100x50"));
}

TEST(ImageIoRealDataTest, ReadsOtbFrame) {
  OTSV_REQUIRE_DATA("person/otb/Couple/img");
  const cv::Mat grey = ReadImage(data_root / "person/otb/Couple/img/0001.jpg");
  EXPECT_EQ(grey.size(), cv::Size(320, 240));
  EXPECT_EQ(grey.type(), CV_8UC1);
  const cv::Mat bgr = ReadImage(data_root / "person/otb/Couple/img/0001.jpg", ColorMode::kBgr);
  EXPECT_EQ(bgr.type(), CV_8UC3);
}

}  // namespace
}  // namespace otsv::image
