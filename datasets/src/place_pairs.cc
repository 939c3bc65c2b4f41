#include "otsv/datasets/place_pairs.h"

#include <fmt/format.h>

#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "text_util.h"

namespace otsv::datasets {
namespace {

constexpr std::string_view kPairsHeader = "place,summer_image,winter_image,dx_px,dy_px";

// Relative paths in a list file are relative to the list's folder, so the data set can
// be moved as a whole.
std::filesystem::path ResolveImage(const std::filesystem::path& list_file, std::size_t line_no,
                                   std::string_view field, std::string_view column) {
  if (field.empty()) throw InputError(list_file, line_no, fmt::format("{} is empty", column));
  std::filesystem::path image(field);
  if (image.is_relative()) image = list_file.parent_path() / image;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(image, ec)) {
    throw InputError(list_file, line_no, fmt::format("{} not found: {}", column, image.string()));
  }
  return image;
}

double ParseOffset(const std::filesystem::path& file, std::size_t line_no, std::string_view field,
                   std::string_view column) {
  const std::optional<double> value = ParseFiniteNumber(field);
  if (!value) {
    throw InputError(file, line_no, fmt::format("{} '{}' is not a number", column, field));
  }
  return *value;
}

void CheckOptions(const PlacePairOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw std::invalid_argument("PlacePairOptions: " + error);
}

// What to do with a bad pair: throw it, or (skip_bad) keep its message and count it.
void Report(const InputError& error, const PlacePairOptions& options, PlacePairSet* result) {
  if (!options.skip_bad) throw error;
  result->warnings.emplace_back(error.what());
  ++result->skipped_count;
}

// skip_bad must not turn a broken copy into an empty data set that scores as perfect.
void ThrowIfAllSkipped(const std::filesystem::path& file, const PlacePairSet& result) {
  if (!result.pairs.empty()) return;
  throw InputError(file, fmt::format("no usable pair: all {} skipped ({})", result.skipped_count,
                                     result.warnings.empty() ? "" : result.warnings.front()));
}

}  // namespace

bool PlacePairOptions::Check(std::string* /*error*/) const { return true; }

PlacePairSet ReadGriefPairsCsv(const std::filesystem::path& csv_path,
                               const PlacePairOptions& options) {
  CheckOptions(options);
  return ParseGriefPairsCsv(internal::ReadText(csv_path, "pairs file"), csv_path, options);
}

PlacePairSet ParseGriefPairsCsv(std::string_view text, const std::filesystem::path& csv_path,
                                const PlacePairOptions& options) {
  CheckOptions(options);
  const std::vector<std::string> lines = internal::SplitLines(text);
  std::size_t i = 0;
  while (i < lines.size() && internal::IsBlank(lines[i])) ++i;
  if (i == lines.size()) throw InputError(csv_path, "empty pairs file");
  {
    // Compare field by field so that spaces after the commas do not matter.
    const auto header = internal::SplitCommas(lines[i]);
    const auto expected = internal::SplitCommas(kPairsHeader);
    if (header != expected) {
      throw InputError(csv_path, i + 1,
                       fmt::format("header must be '{}', found '{}'", kPairsHeader, lines[i]));
    }
  }
  PlacePairSet result;
  std::set<std::string> places;
  for (++i; i < lines.size(); ++i) {
    if (internal::IsBlank(lines[i])) continue;
    const std::size_t line_no = i + 1;
    try {
      const auto fields = internal::SplitCommas(lines[i]);
      if (fields.size() != 5) {
        throw InputError(csv_path, line_no,
                         fmt::format("expected 5 comma-separated fields ({}), found {}",
                                     kPairsHeader, fields.size()));
      }
      PlacePair pair;
      pair.place = std::string(fields[0]);
      if (pair.place.empty()) throw InputError(csv_path, line_no, "place is empty");
      // Claimed before the rest of the line is checked: see "listed twice" in the header.
      if (!places.insert(pair.place).second) {
        throw InputError(csv_path, line_no, fmt::format("place '{}' listed twice", pair.place));
      }
      pair.label = "summer-winter";
      pair.image_a = ResolveImage(csv_path, line_no, fields[1], "summer_image");
      pair.image_b = ResolveImage(csv_path, line_no, fields[2], "winter_image");
      pair.dx_px = ParseOffset(csv_path, line_no, fields[3], "dx_px");
      pair.dy_px = ParseOffset(csv_path, line_no, fields[4], "dy_px");
      result.pairs.push_back(std::move(pair));
    } catch (const InputError& error) {
      Report(error, options, &result);
    }
  }
  if (result.pairs.empty() && result.skipped_count == 0) {
    throw InputError(csv_path, "no pairs after the header");
  }
  ThrowIfAllSkipped(csv_path, result);
  return result;
}

PlacePairSet ReadGriefMonthly(const std::filesystem::path& dir, const PlacePairOptions& options) {
  CheckOptions(options);
  return ParseGriefMonthly(
      internal::ReadText(dir / "ground_truth" / "angles.txt", "offsets file"), dir, options);
}

PlacePairSet ParseGriefMonthly(std::string_view angles_text, const std::filesystem::path& dir,
                               const PlacePairOptions& options) {
  CheckOptions(options);
  const std::filesystem::path angles_path = dir / "ground_truth" / "angles.txt";
  const std::vector<std::string> lines = internal::SplitLines(angles_text);

  // offsets[place][month], both 0-based here. Every error in this table is fatal: its
  // shape and its month-01 column are what tell that the file is offsets against month 01.
  std::vector<std::vector<double>> offsets;
  std::vector<std::size_t> line_of_place;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (internal::IsBlank(lines[i])) continue;
    const std::size_t line_no = i + 1;
    const auto fields = internal::SplitWhitespace(lines[i]);
    if (!offsets.empty() && fields.size() != offsets.front().size()) {
      throw InputError(angles_path, line_no,
                       fmt::format("{} months on this line, {} on line {} (one column per "
                                   "month, one line per place)",
                                   fields.size(), offsets.front().size(), line_of_place.front()));
    }
    if (fields.size() < 2 || fields.size() > 99) {
      throw InputError(angles_path, line_no,
                       fmt::format("{} months on a line; expected 2 to 99", fields.size()));
    }
    std::vector<double> row;
    for (std::size_t m = 0; m < fields.size(); ++m) {
      row.push_back(
          ParseOffset(angles_path, line_no, fields[m], fmt::format("month {:02d} offset", m + 1)));
    }
    if (row.front() != 0.0) {
      throw InputError(angles_path, line_no,
                       fmt::format("month 01 offset is {}, expected 0: rows must be offsets "
                                   "against month 01",
                                   row.front()));
    }
    offsets.push_back(std::move(row));
    line_of_place.push_back(line_no);
  }
  if (offsets.empty()) throw InputError(angles_path, "no offsets in file");
  if (offsets.size() > 99) {
    throw InputError(angles_path,
                     fmt::format("{} places; the MMLL image names allow 99", offsets.size()));
  }

  PlacePairSet result;
  for (std::size_t p = 0; p < offsets.size(); ++p) {
    // The message names the pair too, since a missing month 01 image costs every pair of
    // the place and each gets its own warning.
    const auto image_for = [&](std::size_t month, std::size_t pair_month) {
      const std::filesystem::path image =
          dir / "images" / fmt::format("{:02d}{:02d}.jpg", month + 1, p + 1);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(image, ec)) {
        throw InputError(angles_path, line_of_place[p],
                         fmt::format("image for place {:02d} month {:02d} not found: {} (pair "
                                     "month {:02d} vs 01)",
                                     p + 1, month + 1, image.string(), pair_month + 1));
      }
      return image;
    };
    for (std::size_t m = 1; m < offsets[p].size(); ++m) {
      try {
        PlacePair pair;
        pair.place = fmt::format("{:02d}", p + 1);
        pair.label = fmt::format("month {:02d} vs 01", m + 1);
        pair.image_a = image_for(0, m);
        pair.image_b = image_for(m, m);
        pair.dx_px = offsets[p][m];
        result.pairs.push_back(std::move(pair));
      } catch (const InputError& error) {
        Report(error, options, &result);
      }
    }
  }
  ThrowIfAllSkipped(angles_path, result);
  return result;
}

PlacePairSet ReadGriefFolder(const std::filesystem::path& dir, const PlacePairOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir / "pairs.csv", ec)) {
    return ReadGriefPairsCsv(dir / "pairs.csv", options);
  }
  if (std::filesystem::is_regular_file(dir / "ground_truth" / "angles.txt", ec)) {
    return ReadGriefMonthly(dir, options);
  }
  throw InputError(dir, std::filesystem::is_directory(dir, ec)
                            ? "neither pairs.csv nor ground_truth/angles.txt found"
                            : "data set folder not found");
}

}  // namespace otsv::datasets
