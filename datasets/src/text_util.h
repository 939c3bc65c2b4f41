#pragma once

// Line and number parsing shared by the data-set readers (private to otsv_datasets). Every
// reader reports a bad line as InputError(file, line, why); these helpers keep the "why"
// wording the same across readers.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::datasets::internal {

// The whole file as lines, without '\n' or a trailing '\r' (files written on Windows).
// A missing last newline is fine (the Roboflow label files have none). Throws InputError
// naming the file when it cannot be read; `what` says what the file is ("label file").
std::vector<std::string> ReadLines(const std::filesystem::path& path, std::string_view what);

// The whole file as bytes; throws like ReadLines.
std::string ReadText(const std::filesystem::path& path, std::string_view what);

// `text` split as ReadLines splits a file: at '\n', each line without a trailing '\r', no
// empty line after a final '\n'.
std::vector<std::string> SplitLines(std::string_view text);

// True for a line of only spaces and tabs.
bool IsBlank(std::string_view line);

// Fields separated by runs of spaces and tabs.
std::vector<std::string_view> SplitWhitespace(std::string_view line);

// Fields separated by single commas, each trimmed of spaces and tabs; "a,,b" gives an
// empty middle field, which the number parsers (otsv/base/number.h) then reject.
std::vector<std::string_view> SplitCommas(std::string_view line);

// Regular files directly in `dir` (not recursive), sorted by file name so that every run
// sees the same order. Hidden files (".name") are left out: they are editor and OS
// droppings (.DS_Store) or half-written temporaries of our own AtomicFileWriter.
std::vector<std::filesystem::path> ListFilesSorted(const std::filesystem::path& dir);

// Lower-case extension with the dot (".jpg").
std::string LowerExtension(const std::filesystem::path& path);

}  // namespace otsv::datasets::internal
