#include "otsv/datasets/place_pairs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv::datasets {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

using testing::InputErrorOf;

class PlacePairsTest : public testing::TempDirTest {
 protected:

  // The readers only check that images exist, so empty files do.
  void Touch(const fs::path& relative) {
    fs::create_directories((dir_ / relative).parent_path());
    std::ofstream(dir_ / relative) << "";
  }
  void Write(const fs::path& relative, const std::string& text) {
    fs::create_directories((dir_ / relative).parent_path());
    std::ofstream(dir_ / relative, std::ios::binary) << text;
  }
  void WriteSummerWinter(const std::string& body) {
    Touch("s/0.jpg");
    Touch("w/0.jpg");
    Touch("s/1.jpg");
    Touch("w/1.jpg");
    Write("pairs.csv", "place,summer_image,winter_image,dx_px,dy_px\n" + body);
  }

};

TEST_F(PlacePairsTest, ReadsSummerWinterCsv) {
  WriteSummerWinter("0,s/0.jpg,w/0.jpg,-109,-27\n1, s/1.jpg , w/1.jpg,12.5,+3\n\n");
  const PlacePairSet set = ReadGriefFolder(dir_);
  EXPECT_TRUE(set.warnings.empty());
  EXPECT_EQ(set.skipped_count, 0u);
  const auto& pairs = set.pairs;
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0].place, "0");
  EXPECT_EQ(pairs[0].image_a, dir_ / "s/0.jpg");
  EXPECT_EQ(pairs[0].image_b, dir_ / "w/0.jpg");
  EXPECT_EQ(pairs[0].dx_px, -109.0);
  ASSERT_TRUE(pairs[0].dy_px.has_value());
  EXPECT_EQ(*pairs[0].dy_px, -27.0);
  EXPECT_EQ(pairs[1].dx_px, 12.5);
  EXPECT_EQ(*pairs[1].dy_px, 3.0);
}

TEST_F(PlacePairsTest, BadCsvLineNamesFileAndLine) {
  WriteSummerWinter("0,s/0.jpg,w/0.jpg,-109,-27\n1,s/1.jpg,w/1.jpg,twelve,3\n");
  const std::string message = InputErrorOf([&] { ReadGriefPairsCsv(dir_ / "pairs.csv"); });
  EXPECT_THAT(message, HasSubstr("pairs.csv:3: dx_px 'twelve' is not a number"));
}

TEST_F(PlacePairsTest, CsvErrors) {
  WriteSummerWinter("0,s/0.jpg,w/0.jpg,-109\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_); }), HasSubstr("pairs.csv:2: expected 5"));
  WriteSummerWinter("0,s/0.jpg,w/missing.jpg,1,2\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_); }),
              HasSubstr("pairs.csv:2: winter_image not found"));
  WriteSummerWinter("0,s/0.jpg,w/0.jpg,1,2\n0,s/1.jpg,w/1.jpg,1,2\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_); }),
              HasSubstr("pairs.csv:3: place '0' listed twice"));
  WriteSummerWinter("");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_); }), HasSubstr("no pairs"));
  Write("pairs.csv", "place,a,b,dx,dy\n0,s/0.jpg,w/0.jpg,1,2\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_); }), HasSubstr("pairs.csv:1: header"));
}

TEST_F(PlacePairsTest, FolderWithNeitherLayoutThrows) {
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_); }), HasSubstr("neither pairs.csv"));
}

PlacePairOptions SkipBad() {
  PlacePairOptions options;
  options.skip_bad = true;
  return options;
}

TEST_F(PlacePairsTest, SkipBadSkipsBadCsvLinesWithWarnings) {
  // Line 3 has 4 fields, line 5 names a winter image that does not exist.
  WriteSummerWinter(
      "0,s/0.jpg,w/0.jpg,-109,-27\n"
      "x,s/0.jpg,w/0.jpg,1\n"
      "1,s/1.jpg,w/1.jpg,12.5,3\n"
      "2,s/1.jpg,w/missing.jpg,1,2\n");
  const PlacePairSet set = ReadGriefPairsCsv(dir_ / "pairs.csv", SkipBad());
  EXPECT_EQ(set.skipped_count, 2u);
  ASSERT_EQ(set.warnings.size(), 2u);
  EXPECT_THAT(set.warnings[0], HasSubstr("pairs.csv:3: expected 5"));
  EXPECT_THAT(set.warnings[1], HasSubstr("pairs.csv:5: winter_image not found"));
  ASSERT_EQ(set.pairs.size(), 2u);
  EXPECT_EQ(set.pairs[0].place, "0");
  EXPECT_EQ(set.pairs[0].dx_px, -109.0);
  EXPECT_EQ(set.pairs[1].place, "1");
  EXPECT_EQ(set.pairs[1].dx_px, 12.5);

  // Without skip_bad the first bad line throws, naming it (not the later one).
  EXPECT_THAT(InputErrorOf([&] { ReadGriefPairsCsv(dir_ / "pairs.csv"); }),
              AllOf(HasSubstr("pairs.csv:3: expected 5"), Not(HasSubstr("pairs.csv:5"))));
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_); }), HasSubstr("pairs.csv:3: expected 5"));
}

TEST_F(PlacePairsTest, SkipBadSkipsBadOffsetsAndDuplicates) {
  // Place 0 on line 2 is skipped for its image, and still owns the place: line 3 gives a
  // second offset for it and is skipped too; line 5 repeats place 1.
  WriteSummerWinter(
      "0,s/0.jpg,w/missing.jpg,1,2\n"
      "0,s/0.jpg,w/0.jpg,1,2\n"
      "1,s/1.jpg,w/1.jpg,5,nan\n"
      "3,s/1.jpg,w/1.jpg,7,8\n"
      "3,s/0.jpg,w/0.jpg,9,9\n"
      "4,,w/0.jpg,1,2\n");
  const PlacePairSet set = ReadGriefFolder(dir_, SkipBad());
  ASSERT_EQ(set.pairs.size(), 1u);
  EXPECT_EQ(set.pairs[0].place, "3");
  EXPECT_EQ(set.pairs[0].dx_px, 7.0);
  EXPECT_EQ(set.skipped_count, 5u);
  ASSERT_EQ(set.warnings.size(), 5u);
  EXPECT_THAT(set.warnings[0], HasSubstr("pairs.csv:2: winter_image not found"));
  EXPECT_THAT(set.warnings[1], HasSubstr("pairs.csv:3: place '0' listed twice"));
  EXPECT_THAT(set.warnings[2], HasSubstr("pairs.csv:4: dy_px 'nan' is not a number"));
  EXPECT_THAT(set.warnings[3], HasSubstr("pairs.csv:6: place '3' listed twice"));
  EXPECT_THAT(set.warnings[4], HasSubstr("pairs.csv:7: summer_image is empty"));
}

TEST_F(PlacePairsTest, SkipBadWithEveryLineBadThrows) {
  WriteSummerWinter("0,s/0.jpg,w/0.jpg,-109\n1,s/1.jpg,w/missing.jpg,1,2\n");
  const std::string message = InputErrorOf([&] { ReadGriefFolder(dir_, SkipBad()); });
  EXPECT_THAT(message, HasSubstr("no usable pair: all 2 skipped"));
  EXPECT_THAT(message, HasSubstr("pairs.csv:2: expected 5"));  // the first reason
}

TEST_F(PlacePairsTest, SkipBadKeepsStructuralErrorsFatal) {
  Write("pairs.csv", "place,a,b,dx,dy\n0,s/0.jpg,w/0.jpg,1,2\n");
  Touch("s/0.jpg");
  Touch("w/0.jpg");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_, SkipBad()); }),
              HasSubstr("pairs.csv:1: header"));
  WriteSummerWinter("");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_, SkipBad()); }), HasSubstr("no pairs"));
  Write("pairs.csv", "\n\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_, SkipBad()); }),
              HasSubstr("empty pairs file"));
  EXPECT_THAT(InputErrorOf([&] { ReadGriefPairsCsv(dir_ / "absent.csv", SkipBad()); }),
              HasSubstr("absent.csv"));
  fs::remove(dir_ / "pairs.csv");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_, SkipBad()); }),
              HasSubstr("neither pairs.csv"));
}

TEST(PlacePairOptionsTest, DefaultIsStrictAndValid) {
  const PlacePairOptions options;
  EXPECT_FALSE(options.skip_bad);
  std::string error;
  EXPECT_TRUE(options.Check(&error));
  EXPECT_TRUE(error.empty());
}

class GriefMonthlyTest : public PlacePairsTest {
 protected:
  void MakeImages(int months, int places) {
    for (int m = 1; m <= months; ++m) {
      for (int p = 1; p <= places; ++p) {
        char name[16];
        std::snprintf(name, sizeof(name), "%02d%02d.jpg", m, p);
        Touch(fs::path("images") / name);
      }
    }
  }
};

TEST_F(GriefMonthlyTest, PairsEachMonthWithMonthOne) {
  MakeImages(3, 2);
  Write("ground_truth/angles.txt", "0 10 -20 \n0\t5\t7\n");
  const auto pairs = ReadGriefFolder(dir_).pairs;
  ASSERT_EQ(pairs.size(), 4u);
  EXPECT_EQ(pairs[0].place, "01");
  EXPECT_EQ(pairs[0].image_a, dir_ / "images/0101.jpg");
  EXPECT_EQ(pairs[0].image_b, dir_ / "images/0201.jpg");
  EXPECT_EQ(pairs[0].dx_px, 10.0);
  EXPECT_FALSE(pairs[0].dy_px.has_value());
  EXPECT_EQ(pairs[1].image_b, dir_ / "images/0301.jpg");
  EXPECT_EQ(pairs[1].dx_px, -20.0);
  EXPECT_EQ(pairs[3].place, "02");
  EXPECT_EQ(pairs[3].label, "month 03 vs 01");
  EXPECT_EQ(pairs[3].image_a, dir_ / "images/0102.jpg");
  EXPECT_EQ(pairs[3].image_b, dir_ / "images/0302.jpg");
  EXPECT_EQ(pairs[3].dx_px, 7.0);
}

TEST_F(GriefMonthlyTest, Errors) {
  MakeImages(3, 2);
  Write("ground_truth/angles.txt", "0 10 -20\n0 5\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_); }), HasSubstr("angles.txt:2: 2 months"));
  Write("ground_truth/angles.txt", "0 10 -20\n0 5 x\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_); }),
              HasSubstr("angles.txt:2: month 03 offset 'x' is not a number"));
  Write("ground_truth/angles.txt", "3 10 -20\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_); }),
              HasSubstr("angles.txt:1: month 01 offset is 3"));
  Write("ground_truth/angles.txt", "0 1 2\n0 1 2\n0 1 2\n");  // place 03 has no images
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_); }),
              HasSubstr("angles.txt:3: image for place 03 month 01 not found"));
  fs::remove(dir_ / "ground_truth/angles.txt");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_); }), HasSubstr("angles.txt"));
}

TEST_F(GriefMonthlyTest, SkipBadSkipsThePairOfAMissingImage) {
  MakeImages(3, 2);
  Write("ground_truth/angles.txt", "0 10 -20\n0 5 7\n");
  fs::remove(dir_ / "images/0302.jpg");  // place 02, month 03

  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_); }),
              HasSubstr("angles.txt:2: image for place 02 month 03 not found"));

  const PlacePairSet set = ReadGriefMonthly(dir_, SkipBad());
  EXPECT_EQ(set.skipped_count, 1u);
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_THAT(set.warnings[0], HasSubstr("angles.txt:2: image for place 02 month 03 not found"));
  EXPECT_THAT(set.warnings[0], HasSubstr("0302.jpg"));
  ASSERT_EQ(set.pairs.size(), 3u);
  EXPECT_EQ(set.pairs[0].image_b, dir_ / "images/0201.jpg");
  EXPECT_EQ(set.pairs[1].image_b, dir_ / "images/0301.jpg");
  EXPECT_EQ(set.pairs[2].place, "02");
  EXPECT_EQ(set.pairs[2].label, "month 02 vs 01");
  EXPECT_EQ(set.pairs[2].dx_px, 5.0);
}

TEST_F(GriefMonthlyTest, SkipBadMissingReferenceSkipsEveryPairOfThePlace) {
  MakeImages(3, 2);
  Write("ground_truth/angles.txt", "0 10 -20\n0 5 7\n");
  fs::remove(dir_ / "images/0101.jpg");  // month 01 of place 01: both its pairs go
  const PlacePairSet set = ReadGriefFolder(dir_, SkipBad());
  EXPECT_EQ(set.skipped_count, 2u);
  ASSERT_EQ(set.warnings.size(), 2u);
  EXPECT_THAT(set.warnings[0], HasSubstr("angles.txt:1: image for place 01 month 01 not found"));
  EXPECT_THAT(set.warnings[0], HasSubstr("pair month 02 vs 01"));
  EXPECT_THAT(set.warnings[1], HasSubstr("pair month 03 vs 01"));
  ASSERT_EQ(set.pairs.size(), 2u);
  EXPECT_EQ(set.pairs[0].place, "02");
  EXPECT_EQ(set.pairs[1].place, "02");

  fs::remove(dir_ / "images/0102.jpg");  // now nothing is left
  EXPECT_THAT(InputErrorOf([&] { ReadGriefFolder(dir_, SkipBad()); }),
              HasSubstr("angles.txt: no usable pair: all 4 skipped"));
}

TEST_F(GriefMonthlyTest, SkipBadKeepsTableErrorsFatal) {
  MakeImages(3, 2);
  Write("ground_truth/angles.txt", "0 10 -20\n0 5\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_, SkipBad()); }),
              HasSubstr("angles.txt:2: 2 months"));
  Write("ground_truth/angles.txt", "0 10 -20\n0 5 x\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_, SkipBad()); }),
              HasSubstr("angles.txt:2: month 03 offset 'x' is not a number"));
  Write("ground_truth/angles.txt", "0 10 -20\n3 5 7\n");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_, SkipBad()); }),
              HasSubstr("angles.txt:2: month 01 offset is 3"));
  fs::remove(dir_ / "ground_truth/angles.txt");
  EXPECT_THAT(InputErrorOf([&] { ReadGriefMonthly(dir_, SkipBad()); }), HasSubstr("angles.txt"));
}

TEST(GriefRealDataTest, SummerWinter) {
  OTSV_REQUIRE_DATA("pathfollow/grief_stromovka_summer_winter");
  const fs::path dir = data_root / "pathfollow/grief_stromovka_summer_winter";
  const PlacePairSet set = ReadGriefFolder(dir);
  EXPECT_TRUE(set.warnings.empty());
  const auto& pairs = set.pairs;
  ASSERT_EQ(pairs.size(), 101u);
  EXPECT_EQ(pairs[0].dx_px, -109.0);
  EXPECT_EQ(*pairs[0].dy_px, -27.0);
  // pairs.csv line 44: 42,season_00/000000042.jpg,season_01/000000042.jpg,163,14
  EXPECT_EQ(pairs[42].place, "42");
  EXPECT_EQ(pairs[42].image_a, dir / "season_00/000000042.jpg");
  EXPECT_EQ(pairs[42].image_b, dir / "season_01/000000042.jpg");
  EXPECT_EQ(pairs[42].dx_px, 163.0);
  EXPECT_EQ(*pairs[42].dy_px, 14.0);
  EXPECT_EQ(pairs[100].dx_px, 15.0);
}

// Checks the month/place mapping of angles.txt against pairs_vs_month01.csv, which lists
// the same offsets with explicit file names: a transposed reading would disagree.
TEST(GriefRealDataTest, MonthlyAgreesWithPairsVsMonth01) {
  OTSV_REQUIRE_DATA("pathfollow/grief_monthly_stromovka");
  const fs::path dir = data_root / "pathfollow/grief_monthly_stromovka";
  const PlacePairSet set = ReadGriefFolder(dir);
  EXPECT_TRUE(set.warnings.empty());
  const auto& pairs = set.pairs;
  ASSERT_EQ(pairs.size(), 55u);  // 5 places x months 02..12

  std::map<std::pair<std::string, std::string>, double> expected;  // (image, ref) -> dx
  std::ifstream csv(dir / "pairs_vs_month01.csv");
  std::string line;
  std::getline(csv, line);  // location,month,image,ref_image,dx_px
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string location, month, image, ref, dx;
    std::getline(fields, location, ',');
    std::getline(fields, month, ',');
    std::getline(fields, image, ',');
    std::getline(fields, ref, ',');
    std::getline(fields, dx, ',');
    if (image != ref) expected[{image, ref}] = std::stod(dx);
  }
  ASSERT_EQ(expected.size(), 55u);
  for (const PlacePair& pair : pairs) {
    const auto key = std::make_pair(pair.image_b.lexically_relative(dir).string(),
                                    pair.image_a.lexically_relative(dir).string());
    ASSERT_EQ(expected.count(key), 1u) << key.first << " vs " << key.second;
    EXPECT_EQ(pair.dx_px, expected[key]) << key.first;
  }
  // angles.txt line 1, month 02: place 01 moved 69 px.
  EXPECT_EQ(pairs[0].image_b, dir / "images/0201.jpg");
  EXPECT_EQ(pairs[0].dx_px, 69.0);
}

}  // namespace
}  // namespace otsv::datasets
