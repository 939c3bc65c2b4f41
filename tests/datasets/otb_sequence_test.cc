#include "otsv/datasets/otb_sequence.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv::datasets {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::InputErrorOf;

class OtbTest : public testing::TempDirTest {
 protected:
  void MakeFrames(int n) {
    fs::create_directories(dir_ / "img");
    for (int i = 1; i <= n; ++i) {
      char name[16];
      std::snprintf(name, sizeof(name), "%04d.jpg", i);
      std::ofstream(dir_ / "img" / name) << "";
    }
  }
};

TEST_F(OtbTest, CommaTabAndSpaceSeparatedParse) {
  const cv::Rect2d first(50, 46, 25, 62);  // 51 47 25 62 in 1-based pixels
  for (const std::string text :
       {"51,47,25,62\n10,20,3.5,4\n", "51\t47\t25\t62\n10\t20\t3.5\t4",
        "51 47  25 62\r\n 10 20 3.5 4 \n\n", "51, 47, 25, 62\n10,20,3.5,4\n"}) {
    const auto rects = ReadOtbRects(Write("gt.txt", text));
    ASSERT_EQ(rects.size(), 2u) << text;
    EXPECT_EQ(rects[0], first) << text;
    EXPECT_EQ(rects[1], cv::Rect2d(9, 19, 3.5, 4)) << text;
  }
}

TEST_F(OtbTest, MalformedLinesNameFileAndLine) {
  EXPECT_THAT(InputErrorOf([&] { ReadOtbRects(Write("gt.txt", "1,2,3,4\n1,2,3,4\n1,2,3\n")); }),
              HasSubstr("gt.txt:3: expected 4 fields"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbRects(Write("gt.txt", "1,2,3,4\n1,,3,4\n")); }),
              HasSubstr("gt.txt:2: y '' is not a finite number"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbRects(Write("gt.txt", "1\t2\tNaN\t4\n")); }),
              HasSubstr("gt.txt:1: w 'NaN' is not a finite number"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbRects(Write("gt.txt", "1 2 3 4\n1 2 0 4\n")); }),
              HasSubstr("gt.txt:2: box size 0 x 4 must be positive"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbRects(Write("gt.txt", "1 2 3 4\n1 2 3 -4\n")); }),
              HasSubstr("gt.txt:2: box size"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbRects(Write("gt.txt", "1 2 3 4\n\n1 2 3 4\n")); }),
              HasSubstr("gt.txt:2: blank line"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbRects(Write("gt.txt", "\n")); }), HasSubstr("no boxes"));
}

TEST_F(OtbTest, SequenceNeedsOneBoxPerFrame) {
  MakeFrames(3);
  Write("groundtruth_rect.txt", "1 2 3 4\n1 2 3 4\n1 2 3 4\n");
  const OtbSequence sequence = ReadOtbSequence(dir_);
  EXPECT_EQ(sequence.frames.size(), 3u);
  EXPECT_EQ(sequence.frames[2], dir_ / "img/0003.jpg");
  Write("groundtruth_rect.txt", "1 2 3 4\n1 2 3 4\n");
  EXPECT_THAT(InputErrorOf([&] { ReadOtbSequence(dir_); }),
              HasSubstr("groundtruth_rect.txt: 2 boxes for 3 frames"));
}

TEST_F(OtbTest, ResultJson) {
  const auto path = Write("r.json", R"([{"tracker": "T", "seqName": "S", "startFrame": 1,
      "endFrame": 2, "fps": 11, "resType": "rect", "res": [[51, 47, 25, 62], [1.5, -2, 3, 4]]}])");
  const OtbTrackerResult result = ReadOtbResultJson(path);
  EXPECT_EQ(result.tracker, "T");
  EXPECT_EQ(result.sequence, "S");
  EXPECT_EQ(result.fps, 11.0);
  ASSERT_EQ(result.boxes.size(), 2u);
  EXPECT_EQ(result.boxes[0], cv::Rect2d(50, 46, 25, 62));
  EXPECT_EQ(result.boxes[1], cv::Rect2d(0.5, -3, 3, 4));

  EXPECT_THAT(InputErrorOf([&] {
                ReadOtbResultJson(Write("r.json", R"([{"tracker": "T", "seqName": "S",
      "startFrame": 1, "endFrame": 3, "fps": 1, "res": [[1, 1, 1, 1]]}])"));
              }),
              HasSubstr("1 boxes in 'res' for frames 1..3"));
  EXPECT_THAT(InputErrorOf([&] {
                ReadOtbResultJson(Write("r.json", R"([{"tracker": "T", "seqName": "S",
      "startFrame": 1, "endFrame": 1, "fps": 1, "res": [[1, 1, "x", 1]]}])"));
              }),
              HasSubstr("res[0]"));
  EXPECT_THAT(InputErrorOf([&] {
                ReadOtbResultJson(Write("r.json", R"([{"tracker": "T", "seqName": "S",
      "startFrame": 1, "endFrame": 1, "res": [[1, 1, 1, 1]]}])"));
              }),
              HasSubstr("missing field 'fps'"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbResultJson(Write("r.json", "[{\"tracker\": ")); }),
              HasSubstr("r.json: malformed JSON"));
  EXPECT_THAT(InputErrorOf([&] { ReadOtbResultJson(Write("r.json", "[{}, {}]")); }),
              HasSubstr("found 2"));
}

TEST(OtbRealDataTest, Couple) {
  OTSV_REQUIRE_DATA("person/otb/Couple");
  const OtbSequence couple = ReadOtbSequence(data_root / "person/otb/Couple");
  EXPECT_EQ(couple.name, "Couple");
  EXPECT_EQ(couple.frames.size(), 140u);
  ASSERT_EQ(couple.ground_truth.size(), 140u);
  EXPECT_EQ(couple.frames.front().filename(), "0001.jpg");
  EXPECT_EQ(couple.frames.back().filename(), "0140.jpg");
  // groundtruth_rect.txt line 1: "51\t47\t25\t62"; line 140: "130\t25\t39\t90".
  EXPECT_EQ(couple.ground_truth.front(), cv::Rect2d(50, 46, 25, 62));
  EXPECT_EQ(couple.ground_truth.back(), cv::Rect2d(129, 24, 39, 90));
}

TEST(OtbRealDataTest, Crossing) {
  OTSV_REQUIRE_DATA("person/otb/Crossing");
  const OtbSequence crossing = ReadOtbSequence(data_root / "person/otb/Crossing");
  EXPECT_EQ(crossing.frames.size(), 120u);
  ASSERT_EQ(crossing.ground_truth.size(), 120u);
  EXPECT_EQ(crossing.ground_truth.front(), cv::Rect2d(204, 150, 17, 50));
}

TEST(OtbRealDataTest, ReferenceResults) {
  OTSV_REQUIRE_DATA("person/otb/reference_results");
  const fs::path dir = data_root / "person/otb/reference_results";
  const OtbTrackerResult struck = ReadOtbResultJson(dir / "STRUCK_OPE_Couple.json");
  EXPECT_EQ(struck.tracker, "STRUCK");
  EXPECT_EQ(struck.sequence, "Couple");
  EXPECT_DOUBLE_EQ(struck.fps, 10.7311);
  ASSERT_EQ(struck.boxes.size(), 140u);
  // STRUCK starts from the ground truth, so its first box is the first ground-truth box.
  EXPECT_EQ(struck.boxes[0], cv::Rect2d(50, 46, 25, 62));
  for (const char* tracker : {"STRUCK", "MEEM", "MUSTer"}) {
    EXPECT_EQ(ReadOtbResultJson(dir / (std::string(tracker) + "_OPE_Couple.json")).boxes.size(),
              140u);
    EXPECT_EQ(ReadOtbResultJson(dir / (std::string(tracker) + "_OPE_Crossing.json")).boxes.size(),
              120u);
  }
  EXPECT_EQ(ReadOtbResultJson(dir / "MEEM_OPE_Couple.json").fps, 11.0);
}

}  // namespace
}  // namespace otsv::datasets
