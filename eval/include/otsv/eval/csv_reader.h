#pragma once

// Reads back the CSV files that evals write (CsvTable, otsv/eval/output.h): a header line, then rows;
// cells quoted with '"' when they contain a comma, a quote or a newline, quotes doubled.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::eval {

struct CsvData {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

// Parses CSV text. `source` names the text in errors. Throws InputError "source:LINE: ..."
// on an unterminated quote or text after a closing quote. Accepts "\n" and "\r\n" line ends;
// blank lines are skipped.
CsvData ParseCsv(std::string_view text, const std::filesystem::path& source = {});

// Reads and parses a CSV file. Throws InputError naming the file when it cannot be read.
CsvData ReadCsvFile(const std::filesystem::path& path);

}  // namespace otsv::eval
