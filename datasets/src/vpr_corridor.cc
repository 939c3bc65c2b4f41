#include "otsv/datasets/vpr_corridor.h"

#include <fmt/format.h>

#include <optional>
#include <string_view>

#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/datasets/image_files.h"
#include "text_util.h"

namespace otsv::datasets {
namespace {

constexpr std::string_view kHeader = "query_index,matching_ref_indices";

std::vector<std::filesystem::path> ListNonEmpty(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> images = ListImageFiles(dir);
  if (images.empty()) throw InputError(dir, "no image files in folder");
  return images;
}

}  // namespace

VprCorridor ReadVprCorridor(const std::filesystem::path& dir) {
  VprCorridor corridor;
  corridor.ref_images = ListNonEmpty(dir / "ref");
  corridor.query_images = ListNonEmpty(dir / "query");

  const std::filesystem::path gt_path = dir / "ground_truth.csv";
  const std::vector<std::string> lines = internal::ReadLines(gt_path, "ground-truth file");
  std::size_t i = 0;
  while (i < lines.size() && internal::IsBlank(lines[i])) ++i;
  if (i == lines.size()) throw InputError(gt_path, "empty ground-truth file");
  if (internal::SplitCommas(lines[i]) != internal::SplitCommas(kHeader)) {
    throw InputError(gt_path, i + 1,
                     fmt::format("header must be '{}', found '{}'", kHeader, lines[i]));
  }
  const long long num_refs = static_cast<long long>(corridor.ref_images.size());
  for (++i; i < lines.size(); ++i) {
    if (internal::IsBlank(lines[i])) continue;
    const std::size_t line_no = i + 1;
    const auto fields = internal::SplitCommas(lines[i]);
    if (fields.size() != 2) {
      throw InputError(
          gt_path, line_no,
          fmt::format("expected 2 comma-separated fields ({}), found {}", kHeader, fields.size()));
    }
    const std::optional<long long> parsed_query = ParseInteger<long long>(fields[0]);
    if (!parsed_query) {
      throw InputError(gt_path, line_no,
                       fmt::format("query_index '{}' is not an integer", fields[0]));
    }
    const long long query = *parsed_query;
    const auto expected = static_cast<long long>(corridor.matching_refs.size());
    if (query != expected) {
      throw InputError(gt_path, line_no,
                       fmt::format("query_index {} out of order, expected {}", query, expected));
    }
    if (query >= static_cast<long long>(corridor.query_images.size())) {
      throw InputError(gt_path, line_no,
                       fmt::format("query_index {} but query/ has only {} images", query,
                                   corridor.query_images.size()));
    }
    std::vector<int> refs;
    for (const std::string_view field : internal::SplitWhitespace(fields[1])) {
      const std::optional<long long> parsed_ref = ParseInteger<long long>(field);
      if (!parsed_ref) {
        throw InputError(gt_path, line_no, fmt::format("ref index '{}' is not an integer", field));
      }
      const long long ref = *parsed_ref;
      if (ref < 0 || ref >= num_refs) {
        throw InputError(gt_path, line_no,
                         fmt::format("ref index {} outside ref/ (0..{})", ref, num_refs - 1));
      }
      refs.push_back(static_cast<int>(ref));
    }
    corridor.matching_refs.push_back(std::move(refs));
  }
  if (corridor.matching_refs.size() != corridor.query_images.size()) {
    throw InputError(gt_path,
                     fmt::format("{} ground-truth lines for {} query images",
                                 corridor.matching_refs.size(), corridor.query_images.size()));
  }
  return corridor;
}

}  // namespace otsv::datasets
