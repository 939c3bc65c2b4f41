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
// Errors (InputError "FILE:LINE: why"): a wrong header, a line with the wrong number of
// fields, a non-numeric offset, a duplicate place in pairs.csv, an image that does not
// exist; for angles.txt, rows of unequal length, fewer than 2 months, more than 99
// places or months (the MMLL names have two digits), or a month-01 entry that is not 0
// (the file is not offsets against month 01, e.g. transposed). Blank lines are ignored.
// Images are only checked to exist, not decoded.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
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

// pairs.csv of the summer/winter layout (path to the csv file itself).
std::vector<PlacePair> ReadGriefPairsCsv(const std::filesystem::path& csv_path);

// The monthly layout rooted at `dir` (holding images/ and ground_truth/angles.txt).
std::vector<PlacePair> ReadGriefMonthly(const std::filesystem::path& dir);

// Either layout, told apart by what `dir` holds: pairs.csv, else ground_truth/angles.txt.
// Throws InputError naming `dir` when it holds neither.
std::vector<PlacePair> ReadGriefFolder(const std::filesystem::path& dir);

}  // namespace otsv::datasets
