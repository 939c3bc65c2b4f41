#include "otsv/person/face_detector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "otsv/person/bsfs.h"
#include "test_util.h"

namespace otsv::person {
namespace {

using ::testing::HasSubstr;

class FaceDetectorTest : public testing::TempDirTest {};

TEST_F(FaceDetectorTest, EmptyMissingOrBadCascadePathIsAClearError) {
  FaceDetectorOptions o;
  o.cascade_path = "";
  EXPECT_THAT(testing::InputErrorOf([&] { FaceDetector d(o); }), HasSubstr("cascade path is empty"));
  BsfsOptions b;
  b.face.cascade_path = "";
  EXPECT_THAT(testing::InputErrorOf([&] { BsfsTracker t(b); }), HasSubstr("cascade path is empty"));
  o.cascade_path = dir_ / "none.xml";
  EXPECT_THAT(testing::InputErrorOf([&] { FaceDetector d(o); }), HasSubstr("none.xml"));
  testing::WriteText(dir_ / "bad.xml", "<opencv_storage>nothing</opencv_storage>\n");
  o.cascade_path = dir_ / "bad.xml";
  EXPECT_THAT(testing::InputErrorOf([&] { FaceDetector d(o); }), HasSubstr("bad.xml"));
}

TEST_F(FaceDetectorTest, BodyBoxIsBelowTheFaceAndClipped) {
  if (!std::filesystem::exists(DefaultFaceCascadePath())) GTEST_SKIP() << "opencv-data is not installed";
  FaceDetector d(FaceDetectorOptions{});
  const cv::Rect2d body = d.BodyBox(cv::Rect(100, 20, 20, 20), cv::Size(320, 240));
  EXPECT_DOUBLE_EQ(body.x, 70);  // 4 face widths, centred
  EXPECT_DOUBLE_EQ(body.width, 80);
  EXPECT_DOUBLE_EQ(body.y, 40);  // from the face's bottom
  EXPECT_DOUBLE_EQ(body.height, 140);
  const cv::Rect2d clipped = d.BodyBox(cv::Rect(300, 200, 20, 20), cv::Size(320, 240));
  EXPECT_LE(clipped.x + clipped.width, 320);
  EXPECT_LE(clipped.y + clipped.height, 240);
}

}  // namespace
}  // namespace otsv::person
