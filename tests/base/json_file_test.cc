#include "otsv/base/json_file.h"

#include <gtest/gtest.h>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv {
namespace {

class JsonFileTest : public testing::TempDirTest {};

TEST_F(JsonFileTest, ReadsAnObjectAndNamesTheFileInEveryError) {
  testing::WriteText(dir_ / "ok.json", R"({"a": [1, 2.5], "b": "x"})");
  const nlohmann::json j = ReadJsonFile(dir_ / "ok.json", "the test file");
  EXPECT_EQ(j.at("a").at(1).get<double>(), 2.5);
  EXPECT_EQ(j.at("b"), "x");

  EXPECT_EQ(testing::InputErrorOf([&] { ReadJsonFile(dir_ / "missing.json", "the test file"); }),
            (dir_ / "missing.json").string() + ": cannot open the test file");
  testing::WriteText(dir_ / "bad.json", "{\"a\": ");
  const std::string bad = testing::InputErrorOf([&] { ReadJsonFile(dir_ / "bad.json", "the test file"); });
  EXPECT_EQ(bad.rfind((dir_ / "bad.json").string() + ": not valid JSON: ", 0), 0u) << bad;
  // A number out of range is nlohmann's out_of_range, not a parse error: the same message.
  const std::string huge = testing::InputErrorOf([&] { ParseJson("[1e999]", "huge.json"); });
  EXPECT_EQ(huge.rfind("huge.json: not valid JSON: ", 0), 0u) << huge;
}

}  // namespace
}  // namespace otsv
