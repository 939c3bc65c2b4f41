#pragma once

// Place pairs seen at two different times with the horizontal image offset between them
// known (GRIEF Stromovka, Krajník et al., RAS 2016): the ground truth for visual
// teach-and-repeat heading correction. Two layouts:
//
// Summer/winter (`grief_stromovka_summer_winter/`): `pairs.csv` with the header line
// `place,summer_image,winter_image,dx_px,dy_px`, image paths relative to the folder of
// pairs.csv, dx = x(winter) - x(summer) for the same scene point. 101 pairs. (The
// season_01/displacements.txt beside it holds the same offsets without names; it is not
// read.)
//
// Monthly (`grief_monthly_stromovka/`): `images/MMLL.jpg` (MM month 01..12, LL place
// 01..05) and `ground_truth/angles.txt`, one line per place, one whitespace-separated
// integer per month: x(month) - x(month 01) in px. Each month 02..12 is paired with
// month 01 of the same place (5 x 11 = 55 pairs); month 01 against itself (offset 0) is
// left out, since it measures nothing. No vertical offset is given, so dy_px is empty.
// (pairs_vs_month01.csv beside it lists the same offsets and is not read.)
//
// What is an error (InputError "FILE:LINE: why", or with skip_bad a skipped pair with a
// warning of the same text):
//   - pairs.csv, one data line: the wrong number of fields, an empty place, a place
//     listed twice (the later line goes; the first listing owns the place, kept or not,
//     so a skipped line never lets a second offset for the same place in), an empty or
//     non-numeric offset, an image field that is empty or names no file;
//   - monthly: an image MMLL.jpg that does not exist. Only the pairs that need it go: a
//     missing month MM image drops "month MM vs 01" of that place, a missing month 01
//     image all the pairs of that place, each with its own warning. The line named is the
//     place's line in angles.txt.
// Always fatal, skip_bad or not (the file itself is not what the reader takes it for, so
// there is no item to skip): a pairs.csv or angles.txt that is missing or unreadable; an
// empty pairs.csv, a wrong or missing header line, or no data line after it; in
// angles.txt rows of unequal length, fewer than 2 months, more than 99 places or months
// (the MMLL names have two digits), an entry that is not a number, a month-01 entry that
// is not 0 (the file is not offsets against month 01, e.g. transposed), or no rows; a
// folder with neither layout. With skip_bad the readers also throw when skipping leaves
// no pair. Blank lines are ignored. Images are only checked to exist, not decoded.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::datasets {

struct PlacePair {
  std::string place;              // "0".."100" (summer/winter), "01".."05" (monthly)
  std::string label;              // e.g. "summer-winter", "month 03 vs 01"
  std::filesystem::path image_a;  // the reference: summer, or month 01
  std::filesystem::path image_b;  // the other time: winter, or month MM
  double dx_px = 0.0;             // x(image_b) - x(image_a) for the same scene point
  std::optional<double> dy_px;    // likewise vertically; absent in the monthly layout
};

struct PlacePairOptions {
  // Skip a bad pair (see the list at the top) with one warning instead of throwing. Off,
  // because the GRIEF copies here are complete, and a broken line or a missing image
  // means a broken copy that an evaluation should not silently score on fewer pairs.
  bool skip_bad = false;

  // Always true for now (skip_bad has no invalid value); kept so that the readers check
  // their options the same way as the others when a field with limits comes.
  bool Check(std::string* error) const;
};

struct PlacePairSet {
  std::vector<PlacePair> pairs;       // in file order (monthly: by place, then month)
  std::vector<std::string> warnings;  // one "FILE:LINE: why" per skipped pair
  std::size_t skipped_count = 0;      // pairs skipped; equals warnings.size()
};

// pairs.csv of the summer/winter layout (path to the csv file itself). Throws InputError
// as described at the top, and std::invalid_argument when !options.Check().
PlacePairSet ReadGriefPairsCsv(const std::filesystem::path& csv_path,
                               const PlacePairOptions& options = {});

// The monthly layout rooted at `dir` (holding images/ and ground_truth/angles.txt).
// Throws as ReadGriefPairsCsv does.
PlacePairSet ReadGriefMonthly(const std::filesystem::path& dir,
                              const PlacePairOptions& options = {});

// The same from the text of the file (pairs.csv, or ground_truth/angles.txt under `dir`).
// The images are still looked up on disk, relative to csv_path's folder or dir/images.
PlacePairSet ParseGriefPairsCsv(std::string_view text, const std::filesystem::path& csv_path,
                                const PlacePairOptions& options = {});
PlacePairSet ParseGriefMonthly(std::string_view angles_text, const std::filesystem::path& dir,
                               const PlacePairOptions& options = {});

// Either layout, told apart by what `dir` holds: pairs.csv, else ground_truth/angles.txt.
// Throws InputError naming `dir` when it holds neither, else as the reader it picks.
PlacePairSet ReadGriefFolder(const std::filesystem::path& dir,
                             const PlacePairOptions& options = {});

}  // namespace otsv::datasets
