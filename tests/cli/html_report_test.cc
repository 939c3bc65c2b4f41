// otsv/reports: the library behind `otsv report` (CSV reading, HTML rendering).

#include "otsv/reports/html_report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "otsv/base/error.h"
#include "otsv/reports/csv_reader.h"
#include "test_util.h"

namespace otsv::reports {
namespace {

namespace fs = std::filesystem;
using testing::WriteText;

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

TEST(ParseCsvTest, HeaderRowsAndQuoting) {
  const CsvData data = ParseCsv(
      "a,b,c\n"
      "1,\"x,y\",\"say \"\"hi\"\"\"\n"
      "2,\"two\nlines\",\n");
  EXPECT_EQ(data.header, (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(data.rows.size(), 2u);
  EXPECT_EQ(data.rows[0], (std::vector<std::string>{"1", "x,y", "say \"hi\""}));
  EXPECT_EQ(data.rows[1], (std::vector<std::string>{"2", "two\nlines", ""}));
}

TEST(ParseCsvTest, CrLfBlankLinesAndNoFinalNewline) {
  const CsvData data = ParseCsv("a,b\r\n\r\n1,2\r\n\n3,4");
  EXPECT_EQ(data.header, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(data.rows.size(), 2u);
  EXPECT_EQ(data.rows[1], (std::vector<std::string>{"3", "4"}));
}

TEST(ParseCsvTest, EmptyText) {
  const CsvData data = ParseCsv("");
  EXPECT_TRUE(data.header.empty());
  EXPECT_TRUE(data.rows.empty());
}

TEST(ParseCsvTest, UnterminatedQuoteNamesSourceAndLine) {
  try {
    ParseCsv("a\n\"open\nstill open\n", "t.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "t.csv:2: quoted cell is never closed");
  }
  EXPECT_THROW(ParseCsv("a\n\"x\"y\n", "t.csv"), InputError);
}

TEST(EscapeHtmlTest, EscapesMarkup) {
  EXPECT_EQ(EscapeHtml("<a href=\"x\">&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(EscapeHtml("plain 1.5"), "plain 1.5");
}

class HtmlReportTest : public testing::TempDirTest {
 protected:

  fs::path MakeFolder(const std::string& name, int csv_rows) const {
    const fs::path folder = dir_ / name;
    fs::create_directories(folder);
    WriteText(folder / "summary.json",
              R"({"metrics": {"epe_px": 0.123456789, "n": 3},
                  "timing": {},
                  "config": {"klt": {"window_size": 7, "levels": 3}, "name": "<x>"}})");
    std::string csv = "i,value\n";
    for (int i = 0; i < csv_rows; ++i) csv += std::to_string(i) + ",v" + std::to_string(i) + "\n";
    WriteText(folder / "rows.csv", csv);
    WriteText(folder / "a_first.csv", "k\n");
    WriteText(folder / "notes.txt", "not a csv");
    return folder;
  }

};

TEST_F(HtmlReportTest, ReadsSummaryAndCsvFilesSorted) {
  const ReportInput input = ReadReportInput(MakeFolder("run1", 3));
  EXPECT_EQ(input.name, "run1");
  EXPECT_EQ(input.summary.metrics["n"], 3);
  ASSERT_EQ(input.csv_files.size(), 2u);
  EXPECT_EQ(input.csv_files[0].file_name, "a_first.csv");
  EXPECT_EQ(input.csv_files[1].file_name, "rows.csv");
  EXPECT_EQ(input.csv_files[1].total_rows, 3u);
}

TEST_F(HtmlReportTest, FolderNameWithTrailingSlash) {
  const fs::path folder = MakeFolder("run1", 1);
  EXPECT_EQ(ReadReportInput(folder.string() + "/").name, "run1");
}

TEST_F(HtmlReportTest, CapsLongCsvWithANote) {
  ReportOptions options;
  options.max_csv_rows = 200;
  const ReportInput input = ReadReportInput(MakeFolder("long", 250), options);
  EXPECT_EQ(input.csv_files[1].rows.size(), 200u);
  EXPECT_EQ(input.csv_files[1].total_rows, 250u);
  const std::string html = RenderHtmlReport({input}, options);
  EXPECT_NE(html.find("showing the first 200 of 250 rows"), std::string::npos);
  EXPECT_NE(html.find(">v199<"), std::string::npos);
  EXPECT_EQ(html.find(">v200<"), std::string::npos);
}

TEST_F(HtmlReportTest, RendersTablesEscapedAndFlattened) {
  const std::string html = RenderHtmlReport({ReadReportInput(MakeFolder("run1", 2))});
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<style>"), std::string::npos);
  EXPECT_NE(html.find("epe_px"), std::string::npos);
  EXPECT_NE(html.find("0.123457"), std::string::npos);  // 6 significant digits
  EXPECT_NE(html.find("klt.window_size"), std::string::npos);
  EXPECT_NE(html.find("&lt;x&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<x>"), std::string::npos);
  EXPECT_NE(html.find("Timing</h3>\n<p class=\"empty\">none</p>"), std::string::npos);
  EXPECT_EQ(Count(html, "</table>"), 2u + 2u);  // metrics, config, two CSVs
}

TEST_F(HtmlReportTest, WriteCreatesFolderAndIndex) {
  const ReportInput input = ReadReportInput(MakeFolder("run1", 1));
  const fs::path path = WriteHtmlReport({input}, dir_ / "out" / "deep");
  EXPECT_EQ(path, dir_ / "out" / "deep" / "index.html");
  EXPECT_TRUE(fs::exists(path));
}

TEST_F(HtmlReportTest, MissingFolderAndSummaryAreInputErrors) {
  try {
    ReadReportInput(dir_ / "nope");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir_ / "nope").string()), std::string::npos);
  }
  fs::create_directories(dir_ / "empty");
  try {
    ReadReportInput(dir_ / "empty");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
}

TEST_F(HtmlReportTest, MalformedCsvNamesTheFile) {
  const fs::path folder = MakeFolder("run1", 1);
  WriteText(folder / "bad.csv", "a\n\"open\n");
  try {
    ReadReportInput(folder);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((folder / "bad.csv").string() + ":2:"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace otsv::reports
