#include "otsv/datasets/yolo_folder.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "otsv/base/error.h"
#include "otsv/image/image_io.h"
#include "test_util.h"

namespace otsv::datasets {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using testing::InputErrorOf;

// Builds ROOT/images and ROOT/labels in a temporary folder.
class YoloFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::MakeTempDir("yolo");
    fs::create_directories(root_ / "images");
    fs::create_directories(root_ / "labels");
  }
  void TearDown() override { fs::remove_all(root_); }

  // A real 40x20 PNG, so that the header size can be read.
  void AddImage(const std::string& name) {
    image::WriteImage(root_ / "images" / name, cv::Mat(20, 40, CV_8UC1, cv::Scalar(90)));
  }
  void AddLabel(const std::string& name, const std::string& text) {
    std::ofstream(root_ / "labels" / name, std::ios::binary) << text;
  }
  // An image with a one-line label file.
  void AddItem(const std::string& stem, const std::string& label) {
    AddImage(stem + ".png");
    AddLabel(stem + ".txt", label);
  }

  fs::path root_;
};

TEST_F(YoloFolderTest, ReadsGoodFolder) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n1 0.1 0.1 0.1 0.1\n");
  AddItem("b", "");
  AddItem("c", "0 0.25 0.5 0.5 1.0");             // touches three edges; no final newline
  AddItem("d", "\r\n2 0.5 0.5 0.2 0.2\r\n\r\n");  // Windows line ends, blank lines
  const YoloFolder folder = ReadYoloFolder(root_);
  ASSERT_EQ(folder.items.size(), 4u);
  EXPECT_EQ(folder.items[0].image_path.filename(), "a.png");
  EXPECT_EQ(folder.items[1].image_path.filename(), "b.png");
  EXPECT_EQ(folder.items[0].label_path.filename(), "a.txt");
  EXPECT_EQ(folder.items[0].image_size, cv::Size(40, 20));
  EXPECT_EQ(folder.items[0].boxes.size(), 1u);
  EXPECT_EQ(folder.items[0].other_boxes.size(), 1u);
  EXPECT_EQ(folder.items[0].other_boxes[0].class_id, 1);
  EXPECT_EQ(folder.items[0].other_boxes[0].line, 2u);
  EXPECT_TRUE(folder.items[1].boxes.empty());
  EXPECT_EQ(folder.items[2].boxes.size(), 1u);
  EXPECT_EQ(folder.items[3].other_boxes.size(), 1u);
  EXPECT_EQ(folder.items[3].other_boxes[0].line, 2u);
  EXPECT_EQ(folder.NumDoorBoxes(), 2u);
  EXPECT_TRUE(folder.warnings.empty());
  EXPECT_EQ(folder.skipped_count, 0u);

  // 0.5 0.5 0.5 0.5 on 40x20: centre (20, 10), size 20x10, top-left (10, 5).
  const auto rects = folder.items[0].DoorRectsPx();
  ASSERT_EQ(rects.size(), 1u);
  EXPECT_EQ(rects[0], cv::Rect2d(10, 5, 20, 10));
  EXPECT_EQ(ToPixelRect(folder.items[2].boxes[0], cv::Size(40, 20)), cv::Rect2d(0, 0, 20, 20));
}

TEST_F(YoloFolderTest, SelectsDoorClasses) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n1 0.1 0.1 0.1 0.1\n3 0.5 0.5 0.1 0.1\n");
  YoloFolderOptions options;
  options.door_classes = {0, 1};
  const YoloFolder folder = ReadYoloFolder(root_, options);
  ASSERT_EQ(folder.items.size(), 1u);
  EXPECT_EQ(folder.items[0].boxes.size(), 2u);
  EXPECT_EQ(folder.items[0].other_boxes.size(), 1u);
  EXPECT_EQ(folder.items[0].other_boxes[0].class_id, 3);
}

TEST_F(YoloFolderTest, MalformedLineNamesFileAndLine) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n");
  AddItem("x", "0 0.5 0.5 0.5 0.5\n0 0.5 0.5 0.5 0.5\n0 0.5 0.5 0.5\n");
  const std::string message = InputErrorOf([&] { ReadYoloFolder(root_); });
  EXPECT_THAT(message, HasSubstr("labels/x.txt:3"));
  EXPECT_THAT(message, HasSubstr("expected 5 fields"));
}

struct BadLineCase {
  const char* name;  // test name suffix
  const char* line;
  const char* why;
};

void PrintTo(const BadLineCase& c, std::ostream* os) { *os << '"' << c.line << '"'; }

class YoloBadLineTest : public YoloFolderTest, public ::testing::WithParamInterface<BadLineCase> {};

TEST_P(YoloBadLineTest, Throws) {
  AddItem("x", std::string("0 0.5 0.5 0.1 0.1\n") + GetParam().line + "\n");
  const std::string message = InputErrorOf([&] { ReadYoloFolder(root_); });
  EXPECT_THAT(message, HasSubstr("labels/x.txt:2: "));
  EXPECT_THAT(message, HasSubstr(GetParam().why));
}

INSTANTIATE_TEST_SUITE_P(
    Lines, YoloBadLineTest,
    ::testing::Values(
        BadLineCase{"NonNumeric", "0 0.5 abc 0.1 0.1", "y_center 'abc' is not a finite number"},
        BadLineCase{"SixFields", "0 0.5 0.5 0.1 0.1 7", "found 6"},
        BadLineCase{"NaN", "0 0.5 0.5 nan 0.1", "is not a finite number"},
        BadLineCase{"TrailingGarbage", "0 0.5 0.5 0.1x 0.1", "is not a finite number"},
        BadLineCase{"FractionalClass", "0.0 0.5 0.5 0.1 0.1", "class '0.0' is not an integer"},
        BadLineCase{"ClassName", "door 0.5 0.5 0.1 0.1", "class 'door' is not a number"},
        BadLineCase{"NegativeClass", "-1 0.5 0.5 0.1 0.1", "class -1 is out of range"},
        BadLineCase{"XOutOfRange", "0 1.2 0.5 0.1 0.1", "x_center 1.2 is outside [0, 1]"},
        BadLineCase{"YNegative", "0 0.5 -0.01 0.1 0.1", "y_center -0.01 is outside [0, 1]"},
        BadLineCase{"ZeroWidth", "0 0.5 0.5 0 0.1", "must be positive"},
        BadLineCase{"ZeroHeight", "0 0.5 0.5 0.1 0.0", "must be positive"},
        BadLineCase{"ReachesRight", "0 0.9 0.5 0.4 0.1", "reaches outside the image"},
        BadLineCase{"ReachesTop", "0 0.5 0.05 0.1 0.2", "reaches outside the image"}),
    [](const ::testing::TestParamInfo<BadLineCase>& info) { return std::string(info.param.name); });

TEST_F(YoloFolderTest, ToleratesRoundingWithinEpsilon) {
  AddItem("a", "0 0.5 0.5 1.0000005 0.5\n0 0.0000004 0.5 0.0000008 0.5\n");
  EXPECT_EQ(ReadYoloFolder(root_).NumDoorBoxes(), 2u);
  AddItem("b", "0 0.5 0.5 1.00001 0.5\n");
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }), HasSubstr("labels/b.txt:1"));
}

TEST_F(YoloFolderTest, DegenerateSliverIsValid) {
  // As in doordetect 0c30772b7ea51745.txt:3, a door box of about 1x0.6 px.
  AddItem("a", "0 0.330469 0.888194 0.001563 0.001389\n");
  const YoloFolder folder = ReadYoloFolder(root_);
  EXPECT_EQ(folder.NumDoorBoxes(), 1u);
}

TEST_F(YoloFolderTest, LabelWithoutImageThrows) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n");
  AddLabel("orphan.txt", "0 0.5 0.5 0.5 0.5\n");
  const std::string message = InputErrorOf([&] { ReadYoloFolder(root_); });
  EXPECT_THAT(message, HasSubstr("labels/orphan.txt"));
  EXPECT_THAT(message, HasSubstr("has no image"));
}

TEST_F(YoloFolderTest, ImageWithoutLabelThrowsUnlessAllowed) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n");
  AddImage("bare.png");
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }),
              HasSubstr("bare.png: no label file labels/bare.txt"));
  YoloFolderOptions options;
  options.allow_missing_labels = true;
  const YoloFolder folder = ReadYoloFolder(root_, options);
  ASSERT_EQ(folder.items.size(), 2u);
  EXPECT_EQ(folder.items[1].image_path.filename(), "bare.png");
  EXPECT_TRUE(folder.items[1].label_path.empty());
  EXPECT_TRUE(folder.items[1].boxes.empty());
}

TEST_F(YoloFolderTest, TwoImagesWithOneStemThrow) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n");
  AddImage("a.jpg");
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }), HasSubstr("ambiguous"));
}

TEST_F(YoloFolderTest, EmptyOrMissingFoldersThrow) {
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }), HasSubstr("no image files"));
  AddLabel("a.txt", "");
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }), HasSubstr("no image files"));
  fs::remove_all(root_ / "images");
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }), HasSubstr("images folder not found"));
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_ / "nothing"); }),
              HasSubstr("data set folder not found"));
  // Not even skip_bad makes an empty folder a data set.
  YoloFolderOptions options;
  options.skip_bad = true;
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_, options); }),
              HasSubstr("images folder not found"));
}

TEST_F(YoloFolderTest, MissingLabelsFolderThrows) {
  AddImage("a.png");
  fs::remove_all(root_ / "labels");
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }), HasSubstr("labels folder not found"));
}

TEST_F(YoloFolderTest, IgnoresOtherFiles) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n");
  std::ofstream(root_ / "images" / "notes.md") << "not an image";
  std::ofstream(root_ / "images" / ".DS_Store") << "x";
  std::ofstream(root_ / "labels" / "labels.cache") << "x";
  fs::create_directories(root_ / "images" / "sub.png");
  EXPECT_EQ(ReadYoloFolder(root_).items.size(), 1u);
}

TEST_F(YoloFolderTest, UnreadableImageHeader) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n");
  std::ofstream(root_ / "images" / "broken.png") << "not a png";
  AddLabel("broken.txt", "");
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_); }), HasSubstr("broken.png"));
  YoloFolderOptions options;
  options.read_image_sizes = false;
  const YoloFolder folder = ReadYoloFolder(root_, options);
  ASSERT_EQ(folder.items.size(), 2u);
  EXPECT_EQ(folder.items[0].image_size, cv::Size(0, 0));
  EXPECT_THROW(folder.items[0].DoorRectsPx(), std::logic_error);
}

TEST_F(YoloFolderTest, SkipBadCollectsWarnings) {
  AddItem("a", "0 0.5 0.5 0.5 0.5\n");
  AddItem("b", "0 0.5 0.5 0.2 0.2\n1 0.5 0.5 0.2 0.2\n");
  AddItem("x", "0 0.5 0.5 0.5 0.5\n0 0.5 0.5 0.5 0.5\n0 0.5 0.5 0.5\n");
  AddLabel("orphan.txt", "0 0.5 0.5 0.5 0.5\n");
  AddImage("bare.png");
  YoloFolderOptions options;
  options.skip_bad = true;
  const YoloFolder folder = ReadYoloFolder(root_, options);
  ASSERT_EQ(folder.items.size(), 2u);
  EXPECT_EQ(folder.items[0].image_path.filename(), "a.png");
  EXPECT_EQ(folder.items[1].image_path.filename(), "b.png");
  EXPECT_EQ(folder.NumDoorBoxes(), 2u);  // nothing of x.txt survives, not even lines 1-2
  EXPECT_EQ(folder.skipped_count, 3u);
  ASSERT_EQ(folder.warnings.size(), 3u);
  EXPECT_THAT(folder.warnings[0], HasSubstr("bare.png"));
  EXPECT_THAT(folder.warnings[1], HasSubstr("labels/x.txt:3"));
  EXPECT_THAT(folder.warnings[2], HasSubstr("labels/orphan.txt"));
}

TEST_F(YoloFolderTest, SkipBadWithNothingLeftThrows) {
  AddItem("x", "0 2 0.5 0.5 0.5\n");
  YoloFolderOptions options;
  options.skip_bad = true;
  EXPECT_THAT(InputErrorOf([&] { ReadYoloFolder(root_, options); }), HasSubstr("no usable image"));
}

TEST_F(YoloFolderTest, InvalidOptionsThrow) {
  AddItem("a", "");
  YoloFolderOptions options;
  options.door_classes = {};
  EXPECT_FALSE(options.Check());
  EXPECT_THROW(ReadYoloFolder(root_, options), std::invalid_argument);
}

// The counts below were computed from the label files with awk, independently of this
// reader: `cat labels/*.txt | awk '$1==0' | wc -l` and so on.
TEST(YoloRealDataTest, DoorDetect) {
  OTSV_REQUIRE_DATA("doors/doordetect");
  const YoloFolder folder = ReadYoloFolder(data_root / "doors/doordetect");
  EXPECT_EQ(folder.items.size(), 300u);
  EXPECT_EQ(folder.NumDoorBoxes(), 460u);
  std::size_t others = 0;
  std::size_t without_door = 0;
  for (const YoloItem& item : folder.items) {
    others += item.other_boxes.size();
    without_door += item.boxes.empty();
    EXPECT_GT(item.image_size.width, 0);
    EXPECT_LE(std::max(item.image_size.width, item.image_size.height), 640);
  }
  EXPECT_EQ(others, 1647u - 460u);
  // "300 photos that contain at least one door": every label file has a class-0 line.
  EXPECT_EQ(without_door, 0u);
  EXPECT_TRUE(folder.warnings.empty());
}

TEST(YoloRealDataTest, DoorDetectNegativesHaveNoDoors) {
  OTSV_REQUIRE_DATA("doors/doordetect_negatives");
  const YoloFolder folder = ReadYoloFolder(data_root / "doors/doordetect_negatives");
  EXPECT_EQ(folder.items.size(), 200u);
  EXPECT_EQ(folder.NumDoorBoxes(), 0u);
  std::size_t others = 0;
  std::size_t empty = 0;
  for (const YoloItem& item : folder.items) {
    others += item.other_boxes.size();
    empty += item.other_boxes.empty();
  }
  EXPECT_EQ(others, 1644u);
  EXPECT_EQ(empty, 25u);
}

TEST(YoloRealDataTest, DeepDoors2AllStates) {
  OTSV_REQUIRE_DATA("doors/deepdoors2_findforway/valid");
  YoloFolderOptions options;
  options.door_classes = {0, 1, 2};
  const YoloFolder folder =
      ReadYoloFolder(data_root / "doors/deepdoors2_findforway/valid", options);
  EXPECT_EQ(folder.items.size(), 319u);
  EXPECT_EQ(folder.NumDoorBoxes(), 327u);  // 106 closed + 130 open + 91 semi-open
  std::size_t empty = 0;
  for (const YoloItem& item : folder.items) {
    EXPECT_EQ(item.image_size, cv::Size(416, 416)) << item.image_path;
    EXPECT_TRUE(item.other_boxes.empty());
    empty += item.boxes.empty();
  }
  // The data README says 5 label files are empty; 4 are (`find labels -empty`).
  EXPECT_EQ(empty, 4u);
}

}  // namespace
}  // namespace otsv::datasets
