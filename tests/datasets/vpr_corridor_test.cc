#include "otsv/datasets/vpr_corridor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv::datasets {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

using testing::InputErrorOf;

class VprCorridorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("corridor");
    for (const char* sub : {"ref", "query"}) {
      fs::create_directories(dir_ / sub);
      for (const char* name : {"000.jpg", "001.jpg", "002.jpg"}) {
        std::ofstream(dir_ / sub / name) << "";
      }
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  void WriteGroundTruth(const std::string& body) {
    std::ofstream(dir_ / "ground_truth.csv") << "query_index,matching_ref_indices\n" << body;
  }
  fs::path dir_;
};

TEST_F(VprCorridorTest, ReadsSynthetic) {
  WriteGroundTruth("0,0 1\n1,0 1 2\n2,\n");
  const VprCorridor corridor = ReadVprCorridor(dir_);
  ASSERT_EQ(corridor.query_images.size(), 3u);
  EXPECT_EQ(corridor.ref_images[2], dir_ / "ref/002.jpg");
  ASSERT_EQ(corridor.matching_refs.size(), 3u);
  EXPECT_THAT(corridor.matching_refs[0], ElementsAre(0, 1));
  EXPECT_THAT(corridor.matching_refs[1], ElementsAre(0, 1, 2));
  EXPECT_TRUE(corridor.matching_refs[2].empty());
}

TEST_F(VprCorridorTest, Errors) {
  WriteGroundTruth("0,0 1\n2,1\n1,1\n");
  EXPECT_THAT(InputErrorOf([&] { ReadVprCorridor(dir_); }),
              HasSubstr("ground_truth.csv:3: query_index 2 out of order, expected 1"));
  WriteGroundTruth("0,0 1\n1,0 3\n2,1\n");
  EXPECT_THAT(InputErrorOf([&] { ReadVprCorridor(dir_); }),
              HasSubstr("ground_truth.csv:3: ref index 3 outside ref/"));
  WriteGroundTruth("0,0 1\n1,0 a\n2,1\n");
  EXPECT_THAT(InputErrorOf([&] { ReadVprCorridor(dir_); }),
              HasSubstr("ground_truth.csv:3: ref index 'a' is not an integer"));
  WriteGroundTruth("0,0 1\n1,0\n");
  EXPECT_THAT(InputErrorOf([&] { ReadVprCorridor(dir_); }),
              HasSubstr("2 ground-truth lines for 3 query images"));
  WriteGroundTruth("0,0 1,2\n");
  EXPECT_THAT(InputErrorOf([&] { ReadVprCorridor(dir_); }),
              HasSubstr("ground_truth.csv:2: expected 2"));
  fs::remove_all(dir_ / "query");
  EXPECT_THAT(InputErrorOf([&] { ReadVprCorridor(dir_); }), HasSubstr("query: folder not found"));
}

TEST(VprCorridorRealDataTest, Loads111Plus111) {
  OTSV_REQUIRE_DATA("pathfollow/vprbench_corridor");
  const fs::path dir = data_root / "pathfollow/vprbench_corridor";
  const VprCorridor corridor = ReadVprCorridor(dir);
  EXPECT_EQ(corridor.ref_images.size(), 111u);
  EXPECT_EQ(corridor.query_images.size(), 111u);
  ASSERT_EQ(corridor.matching_refs.size(), 111u);
  EXPECT_EQ(corridor.query_images[5], dir / "query/0000005.jpg");
  EXPECT_THAT(corridor.matching_refs[0], ElementsAre(0, 1, 2));
  EXPECT_THAT(corridor.matching_refs[5], ElementsAre(3, 4, 5, 6, 7));
  EXPECT_THAT(corridor.matching_refs[110], ElementsAre(108, 109, 110));
  // Frame-aligned: every query's matches are within +-2 of its own index.
  for (std::size_t q = 0; q < corridor.matching_refs.size(); ++q) {
    for (const int r : corridor.matching_refs[q]) {
      EXPECT_LE(std::abs(r - static_cast<int>(q)), 2) << "query " << q;
    }
  }
}

}  // namespace
}  // namespace otsv::datasets
