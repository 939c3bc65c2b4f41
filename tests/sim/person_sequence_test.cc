#include "otsv/sim/person_sequence.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>

#include "otsv/io/logged_run.h"
#include "test_util.h"

namespace otsv::sim {
namespace {

using ::testing::HasSubstr;

class PersonSequenceTest : public testing::TempDirTest {
 protected:
  static PersonSequenceOptions Small() {
    PersonSequenceOptions o;
    o.frames = 12;
    o.width_px = 160;
    o.height_px = 120;
    return o;
  }
};

TEST_F(PersonSequenceTest, WritesAStereoRunWithOnePersonLinePerFrame) {
  const PersonSequenceResult r = WritePersonSequence(Small(), dir_ / "seq");
  EXPECT_EQ(r.frames, 12);
  EXPECT_EQ(r.frames_visible, 12);
  const io::LoggedRun run = io::ReadLoggedRun(dir_ / "seq");
  ASSERT_EQ(run.frames.size(), 12u);
  ASSERT_EQ(run.info.cameras.size(), 2u);
  EXPECT_EQ(run.info.cameras[0].name, "left");
  EXPECT_EQ(run.info.scenario, "person_follow");
  const std::vector<PersonCsvRow> rows = ReadPersonCsv(dir_ / "seq" / "person.csv");
  ASSERT_EQ(rows.size(), run.frames.size());
  const double fx = run.info.cameras[0].fx_px;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(rows[k].t_ns, run.frames[k].t_ns);
    EXPECT_GT(rows[k].box_left.area(), 0);
    EXPECT_GT(rows[k].box_right.area(), 0);
    EXPECT_NEAR(rows[k].disparity_px, fx * 0.055 / rows[k].depth_m, 1e-3);
    // The right camera is to the right: the person appears further left in it.
    EXPECT_LT(rows[k].box_right.x, rows[k].box_left.x);
    EXPECT_GT(rows[k].rig_disparity_px, 0);
  }
  // At the start the person stands 1.75 m ahead, facing the robot, the face in the box.
  EXPECT_NEAR(rows[0].person_x_m - run.frames[0].gt->x_m, 1.75, 0.01);
  EXPECT_TRUE(rows[0].facing_camera);
  EXPECT_GT(rows[0].face_left.area(), 0);
  EXPECT_GT(rows[0].face_left.y, rows[0].box_left.y - 1);
}

TEST_F(PersonSequenceTest, SameSeedGivesIdenticalFilesAndAnotherShirtDiffers) {
  WritePersonSequence(Small(), dir_ / "a");
  WritePersonSequence(Small(), dir_ / "b");
  PersonSequenceOptions yellow = Small();
  yellow.shirt = Shirt::kYellow;
  WritePersonSequence(yellow, dir_ / "c");
  EXPECT_EQ(testing::ReadAll(dir_ / "a" / "person.csv"), testing::ReadAll(dir_ / "b" / "person.csv"));
  for (const char* f : {"frames/left/000011.png", "frames/right/000011.png"}) {
    EXPECT_EQ(testing::ReadAll(dir_ / "a" / f), testing::ReadAll(dir_ / "b" / f)) << f;
    EXPECT_NE(testing::ReadAll(dir_ / "a" / f), testing::ReadAll(dir_ / "c" / f)) << f;
  }
}

TEST_F(PersonSequenceTest, BadOptionsAndExistingRunsAreClearErrors) {
  PersonSequenceOptions o = Small();
  o.frames = 0;
  EXPECT_THAT(testing::InputErrorOf([&] { WritePersonSequence(o, dir_ / "x"); }), HasSubstr("--frames"));
  o = Small();
  o.speed_mps = 5;
  EXPECT_THAT(testing::InputErrorOf([&] { WritePersonSequence(o, dir_ / "x"); }), HasSubstr("--speed"));
  o = Small();
  o.frames = 2;
  WritePersonSequence(o, dir_ / "y");
  EXPECT_THAT(testing::InputErrorOf([&] { WritePersonSequence(o, dir_ / "y"); }), HasSubstr("already holds"));
  o.overwrite = true;
  o.frames = 3;
  WritePersonSequence(o, dir_ / "y");
  EXPECT_EQ(ReadPersonCsv(dir_ / "y" / "person.csv").size(), 3u);
}

TEST_F(PersonSequenceTest, ReaderDropsACutOffLineAndNamesBadLines) {
  PersonSequenceOptions o = Small();
  o.frames = 3;
  WritePersonSequence(o, dir_ / "s");
  const std::filesystem::path csv = dir_ / "s" / "person.csv";
  const std::string text = testing::ReadAll(csv);
  testing::WriteText(csv, text + "100,1,2");
  EXPECT_EQ(ReadPersonCsv(csv).size(), 3u);
  const std::size_t line3 = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);
  std::string bad = text;
  bad.replace(line3 - 6, 6, "abcdef");
  testing::WriteText(csv, bad);
  EXPECT_THAT(testing::InputErrorOf([&] { ReadPersonCsv(csv); }), HasSubstr("person.csv:3"));
  testing::WriteText(csv, "t_ns,oops\n");
  EXPECT_THAT(testing::InputErrorOf([&] { ReadPersonCsv(csv); }), HasSubstr("header"));
}

}  // namespace
}  // namespace otsv::sim
