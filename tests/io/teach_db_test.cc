#include "otsv/io/teach_db.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cstdint>
#include <fstream>
#include <limits>

#include "test_util.h"

namespace otsv::io {
namespace {

TeachDatabase SmallDatabase() {
  TeachDatabase db;
  db.width_px = 32;
  db.height_px = 24;
  db.cx_px = 15.5;
  db.cy_px = 11.5;
  db.rate_hz = 30;
  db.camera = "front";
  db.source_run = "sim:lab";
  for (int s = 0; s < 2; ++s) {
    TeachSegment g;
    g.first_frame = s * 30;
    g.last_frame = s * 30 + 30;
    g.duration_s = 1.0;
    g.length_m = 0.6;
    g.heading_change_rad = 0.1 * s;
    g.max_heading_variation_rad = 0.12 * s;
    g.profile = {{0, 0, 0.6}, {0.3, 0.05 * s, 0.6}, {0.6, 0.1 * s, 0.6}};
    g.features = {{{3.5f, 4.25f}, {2.0f, 4.5f}}, {{20.f, 10.f}, {22.5f, 11.f}}};
    g.first_image = cv::Mat(24, 32, CV_8UC1);
    cv::randu(g.first_image, 0, 255);
    db.segments.push_back(g);
  }
  return db;
}

using TeachDbTest = otsv::testing::TempDirTest;

TEST_F(TeachDbTest, RoundTripKeepsEverything) {
  const TeachDatabase db = SmallDatabase();
  WriteTeachDatabase(dir_ / "teach.db", db);
  const TeachDatabase back = ReadTeachDatabase(dir_ / "teach.db");
  EXPECT_EQ(back.width_px, 32);
  EXPECT_EQ(back.camera, "front");
  EXPECT_EQ(back.source_run, "sim:lab");
  ASSERT_EQ(back.segments.size(), 2u);
  for (std::size_t s = 0; s < 2; ++s) {
    EXPECT_EQ(back.segments[s].first_frame, db.segments[s].first_frame);
    EXPECT_DOUBLE_EQ(back.segments[s].heading_change_rad, db.segments[s].heading_change_rad);
    ASSERT_EQ(back.segments[s].profile.size(), 3u);
    EXPECT_DOUBLE_EQ(back.segments[s].profile[1].heading_rad, db.segments[s].profile[1].heading_rad);
    ASSERT_EQ(back.segments[s].features.size(), 2u);
    EXPECT_EQ(back.segments[s].features[0].first_px, db.segments[s].features[0].first_px);
    EXPECT_EQ(back.segments[s].features[1].milestone_px, db.segments[s].features[1].milestone_px);
    EXPECT_EQ(cv::norm(back.segments[s].first_image, db.segments[s].first_image, cv::NORM_INF), 0.0);
  }
}

TEST_F(TeachDbTest, DamagedFilesFailWithAClearError) {
  WriteTeachDatabase(dir_ / "teach.db", SmallDatabase());
  const std::string bytes = otsv::testing::ReadAll(dir_ / "teach.db");
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir_ / name, std::ios::binary) << content;
    return dir_ / name;
  };
  // Cut anywhere: a truncation error, never a crash or a half-read database.
  for (std::size_t cut : {std::size_t{5}, std::size_t{20}, bytes.size() / 2, bytes.size() - 1}) {
    const auto path = write("cut.db", bytes.substr(0, cut));
    const std::string e = otsv::testing::InputErrorOf([&] { ReadTeachDatabase(path); });
    EXPECT_NE(e.find("cut.db"), std::string::npos) << e;
    EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("magic") != std::string::npos) << cut << ": " << e;
  }
  std::string flipped = bytes;
  flipped[bytes.size() - 100] ^= 0x40;  // inside the last image
  EXPECT_NE(otsv::testing::InputErrorOf([&] { ReadTeachDatabase(write("flip.db", flipped)); }).find("checksum"), std::string::npos);
  std::string newer = bytes;
  newer[10] = 2;  // the version
  EXPECT_NE(otsv::testing::InputErrorOf([&] { ReadTeachDatabase(write("v2.db", newer)); }).find("version 2 is not supported"),
            std::string::npos);
  EXPECT_NE(otsv::testing::InputErrorOf([&] { ReadTeachDatabase(write("x.db", "hello")); }).find("not a teach database"),
            std::string::npos);
  EXPECT_NE(otsv::testing::InputErrorOf([&] { ReadTeachDatabase(dir_ / "missing.db"); }).find("cannot open"), std::string::npos);
}

// 2^32 + 32 used to be cast to int first and read as 32 (found while fuzzing the reader).
TEST_F(TeachDbTest, ImageSizeBeyondIntIsRefusedNotWrappedAround) {
  WriteTeachDatabase(dir_ / "teach.db", SmallDatabase());
  const std::string bytes = otsv::testing::ReadAll(dir_ / "teach.db");
  const std::size_t fixed = 10 + 4 + 8;  // magic, version, header length
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[14 + i])) << (8 * i);
  std::string header = bytes.substr(fixed, n);
  const std::string key = "\"width_px\":32";
  ASSERT_NE(header.find(key), std::string::npos) << header;
  header.replace(header.find(key), key.size(), "\"width_px\":4294967328");
  std::string patched = bytes.substr(0, 14);
  for (int i = 0; i < 8; ++i) patched.push_back(static_cast<char>((header.size() >> (8 * i)) & 0xFF));
  patched += header + bytes.substr(fixed + n);
  EXPECT_NE(otsv::testing::InputErrorOf([&] { ParseTeachDatabase(patched, "wide.db"); }).find("16..8192"),
            std::string::npos);
}

TEST_F(TeachDbTest, InvalidDatabaseIsNotWrittenAndThePreviousFileSurvives) {
  WriteTeachDatabase(dir_ / "teach.db", SmallDatabase());
  const std::string before = otsv::testing::ReadAll(dir_ / "teach.db");
  TeachDatabase bad = SmallDatabase();
  bad.segments[1].features[0].milestone_px.x = std::numeric_limits<float>::quiet_NaN();
  const std::string e = otsv::testing::InputErrorOf([&] { WriteTeachDatabase(dir_ / "teach.db", bad); });
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
  EXPECT_EQ(otsv::testing::ReadAll(dir_ / "teach.db"), before);
}

// A teach database written while the disk fills (the file-size limit of a child process:
// the write fails with EFBIG) fails with one error naming teach.db, and the previous
// database reads back as it was.
TEST_F(TeachDbTest, WriteFailingOnAFullDiskLeavesThePreviousDatabaseIntact) {
  const std::filesystem::path path = dir_ / "teach.db";
  WriteTeachDatabase(path, SmallDatabase());
  const std::string before = otsv::testing::ReadAll(path);
  TeachDatabase bigger = SmallDatabase();
  for (int s = 2; s < 40; ++s) {
    TeachSegment g = bigger.segments[1];
    g.first_frame = s * 30;
    g.last_frame = s * 30 + 30;
    g.first_image = cv::Mat(24, 32, CV_8UC1);
    cv::randu(g.first_image, 0, 255);
    bigger.segments.push_back(g);
  }
  ASSERT_GT(before.size(), 2000u);
  const otsv::testing::LimitedRun r = otsv::testing::RunWithFileSizeLimit(before.size() + 1000, [&] {
    WriteTeachDatabase(path, bigger);
    return std::string("written");
  });
  ASSERT_EQ(r.outcome, otsv::testing::LimitedRun::Outcome::kInputError) << r.message;
  EXPECT_EQ(r.message, path.string() + ": write failed: File too large; previous file left unchanged");
  EXPECT_EQ(otsv::testing::ReadAll(path), before);
  EXPECT_EQ(ReadTeachDatabase(path).segments.size(), 2u);
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1);  // no temporary left
}

}  // namespace
}  // namespace otsv::io
