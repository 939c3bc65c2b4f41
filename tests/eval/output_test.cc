#include "otsv/eval/output.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;
using testing::WriteText;

class OutputTest : public testing::TempDirTest {
 protected:
};

TEST(CsvTableTest, HeaderThenRows) {
  CsvTable table({"name", "value"});
  table.AddRow({"a", "1"});
  table.AddRow({"b", "2.5"});
  EXPECT_EQ(table.ToString(), "name,value\na,1\nb,2.5\n");
  EXPECT_EQ(table.num_rows(), 2u);
  EXPECT_EQ(table.header(), (std::vector<std::string>{"name", "value"}));
}

TEST(CsvTableTest, HeaderOnlyWhenNoRows) {
  EXPECT_EQ(CsvTable({"x", "y"}).ToString(), "x,y\n");
}

TEST(CsvTableTest, QuotesCellsWithCommaQuoteOrNewline) {
  CsvTable table({"text", "plain"});
  table.AddRow({"a,b", "x"});
  table.AddRow({"say \"hi\"", "y"});
  table.AddRow({"two\nlines", "z"});
  table.AddRow({"cr\r", ""});
  EXPECT_EQ(table.ToString(),
            "text,plain\n"
            "\"a,b\",x\n"
            "\"say \"\"hi\"\"\",y\n"
            "\"two\nlines\",z\n"
            "\"cr\r\",\n");
}

TEST(CsvTableTest, QuotesHeaderCellsToo) {
  EXPECT_EQ(CsvTable({"a,b", "c"}).ToString(), "\"a,b\",c\n");
}

TEST(CsvTableTest, RowSizeMismatchThrows) {
  CsvTable table({"a", "b"});
  EXPECT_THROW(table.AddRow({"1"}), std::invalid_argument);
  EXPECT_THROW(table.AddRow({"1", "2", "3"}), std::invalid_argument);
  EXPECT_EQ(table.num_rows(), 0u);
}

TEST_F(OutputTest, CsvTableWritesFile) {
  CsvTable table({"a"});
  table.AddRow({"1"});
  table.Write(dir_ / "t.csv");
  EXPECT_EQ(ReadAll(dir_ / "t.csv"), "a\n1\n");
}

TEST(FormatNumberTest, SignificantDigitsAndSpecialValues) {
  EXPECT_EQ(FormatNumber(0.5), "0.5");
  EXPECT_EQ(FormatNumber(1.0 / 3.0, 3), "0.333");
  EXPECT_EQ(FormatNumber(12345678.0, 6), "1.23457e+07");
  EXPECT_EQ(FormatNumber(std::nan("")), "nan");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST_F(OutputTest, SummaryRoundTrip) {
  Summary summary;
  summary.metrics["survival"] = 0.875;
  summary.metrics["count"] = 42;
  summary.timing["us_per_frame"] = 123.5;
  summary.config["window"] = 7;
  summary.config["name"] = "klt";
  summary.config["nested"] = {{"levels", 3}};
  summary.config["machine"] = "the test's machine";  // given: kept as it is
  WriteSummary(dir_, summary);
  ASSERT_TRUE(fs::exists(dir_ / "summary.json"));
  const Summary back = ReadSummary(dir_ / "summary.json");
  EXPECT_EQ(back.metrics, summary.metrics);
  EXPECT_EQ(back.timing, summary.timing);
  EXPECT_EQ(back.config, summary.config);
  EXPECT_EQ(back.ToJson(), summary.ToJson());
}

TEST_F(OutputTest, SummaryNamesTheMachineItRanOn) {
  WriteSummary(dir_, Summary{});
  const Summary back = ReadSummary(dir_ / "summary.json");
  ASSERT_TRUE(back.config.contains("machine"));
  const std::string machine = back.config["machine"].get<std::string>();
  EXPECT_EQ(machine, MachineDescription());
  EXPECT_NE(machine.find(fmt::format("{} logical CPUs", std::thread::hardware_concurrency())), std::string::npos)
      << machine;
  EXPECT_NE(machine.find("Linux"), std::string::npos) << machine;
}

TEST_F(OutputTest, EmptySummaryRoundTrip) {
  WriteSummary(dir_, Summary{});
  const Summary back = ReadSummary(dir_ / "summary.json");
  EXPECT_TRUE(back.metrics.is_object());
  EXPECT_TRUE(back.metrics.empty());
}

TEST_F(OutputTest, ReadSummaryMissingTimingNamesField) {
  const fs::path path = dir_ / "summary.json";
  WriteText(path, R"({"metrics": {"a": 1}, "config": {}})");
  try {
    ReadSummary(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("timing"), std::string::npos) << what;
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
  }
}

TEST_F(OutputTest, ReadSummaryFieldNotAnObject) {
  const fs::path path = dir_ / "summary.json";
  WriteText(path, R"({"metrics": [], "timing": {}, "config": {}})");
  EXPECT_THROW(ReadSummary(path), InputError);
}

TEST_F(OutputTest, ReadSummaryMalformedJson) {
  const fs::path path = dir_ / "summary.json";
  WriteText(path, "{\"metrics\": ");
  try {
    ReadSummary(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST_F(OutputTest, ReadSummaryMissingFile) {
  EXPECT_THROW(ReadSummary(dir_ / "nope.json"), InputError);
}

TEST_F(OutputTest, EnsureOutputDirCreatesParents) {
  EnsureOutputDir(dir_ / "a" / "b");
  EXPECT_TRUE(fs::is_directory(dir_ / "a" / "b"));
  EnsureOutputDir(dir_ / "a" / "b");  // again: fine
}

TEST_F(OutputTest, EnsureOutputDirOnAFileThrows) {
  WriteText(dir_ / "file", "x");
  EXPECT_THROW(EnsureOutputDir(dir_ / "file"), InputError);
}

// summary.json and a CSV table written while the disk fills (the file-size limit of a child
// process) fail with an error naming the file; the previous ones are left as they were.
TEST_F(OutputTest, OutputsWrittenOnAFullDiskFailCleanlyAndKeepThePreviousFiles) {
  Summary old_summary;
  old_summary.metrics["survival"] = 0.5;
  WriteSummary(dir_, old_summary);
  CsvTable old_table({"frame", "error_px"});
  old_table.AddRow({"0", "1.5"});
  old_table.Write(dir_ / "frames.csv");
  const std::string summary_before = ReadAll(dir_ / "summary.json");
  const std::string table_before = ReadAll(dir_ / "frames.csv");

  const testing::LimitedRun r = testing::RunWithFileSizeLimit(16 * 1024, [&] {
    Summary big;
    for (int i = 0; i < 2000; ++i) big.metrics["metric_" + std::to_string(i)] = i * 0.5;
    WriteSummary(dir_, big);
    return std::string("written");
  });
  ASSERT_EQ(r.outcome, testing::LimitedRun::Outcome::kInputError) << r.message;
  EXPECT_EQ(r.message, (dir_ / "summary.json").string() + ": write failed: File too large; previous file left unchanged");
  EXPECT_EQ(ReadAll(dir_ / "summary.json"), summary_before);

  const testing::LimitedRun t = testing::RunWithFileSizeLimit(16 * 1024, [&] {
    CsvTable big({"frame", "error_px"});
    for (int i = 0; i < 5000; ++i) big.AddRow({std::to_string(i), "0.25"});
    big.Write(dir_ / "frames.csv");
    return std::string("written");
  });
  ASSERT_EQ(t.outcome, testing::LimitedRun::Outcome::kInputError) << t.message;
  EXPECT_EQ(t.message, (dir_ / "frames.csv").string() + ": write failed: File too large; previous file left unchanged");
  EXPECT_EQ(ReadAll(dir_ / "frames.csv"), table_before);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frames.csv", "summary.json"}));
}

}  // namespace
}  // namespace otsv::eval
