#include "otsv/eval/csv_reader.h"

#include <fstream>
#include <sstream>

#include "otsv/base/error.h"

namespace otsv::eval {

CsvData ParseCsv(std::string_view text, const std::filesystem::path& source) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string cell;
  bool in_quotes = false;
  bool after_quote = false;      // just closed a quoted cell; only ',' or a line end may follow
  bool record_has_text = false;  // so that blank lines are skipped
  std::size_t line = 1;
  std::size_t quote_line = 0;  // where an open quote started, for the error message

  const auto end_record = [&] {
    if (record_has_text) {
      record.push_back(std::move(cell));
      records.push_back(std::move(record));
    }
    record.clear();
    cell.clear();
    record_has_text = false;
    after_quote = false;
  };

  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          cell += '"';
          ++i;
        } else {
          in_quotes = false;
          after_quote = true;
        }
      } else {
        if (c == '\n') ++line;
        cell += c;
      }
      continue;
    }
    if (c == ',') {
      record.push_back(std::move(cell));
      cell.clear();
      record_has_text = true;
      after_quote = false;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
      ++line;
    } else if (after_quote) {
      throw InputError(source, line, "unexpected text after a closing quote");
    } else if (c == '"' && cell.empty()) {
      in_quotes = true;
      quote_line = line;
      record_has_text = true;
    } else {
      cell += c;
      record_has_text = true;
    }
  }
  if (in_quotes) throw InputError(source, quote_line, "quoted cell is never closed");
  end_record();

  CsvData data;
  if (!records.empty()) {
    data.header = std::move(records.front());
    data.rows.assign(std::make_move_iterator(records.begin() + 1),
                     std::make_move_iterator(records.end()));
  }
  return data;
}

CsvData ReadCsvFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open CSV file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "cannot read CSV file");
  return ParseCsv(text.str(), path);
}

}  // namespace otsv::eval
