#include "otsv/datasets/otb_sequence.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <climits>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <system_error>

#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/datasets/image_files.h"
#include "text_util.h"

namespace otsv::datasets {
namespace {

// The OTB files are MATLAB's 1-based pixel coordinates; OpenCV's are 0-based.
cv::Rect2d FromOneBased(double x, double y, double w, double h) { return {x - 1.0, y - 1.0, w, h}; }

}  // namespace

std::vector<cv::Rect2d> ReadOtbRects(const std::filesystem::path& path) {
  return ParseOtbRects(internal::ReadText(path, "ground-truth file"), path);
}

std::vector<cv::Rect2d> ParseOtbRects(std::string_view text, const std::filesystem::path& path) {
  const std::vector<std::string> lines = internal::SplitLines(text);
  std::size_t last = lines.size();
  while (last > 0 && internal::IsBlank(lines[last - 1])) --last;

  std::vector<cv::Rect2d> rects;
  for (std::size_t i = 0; i < last; ++i) {
    const std::size_t line_no = i + 1;
    if (internal::IsBlank(lines[i])) {
      throw InputError(path, line_no,
                       "blank line between boxes (one box per frame; it would shift the "
                       "later boxes onto the wrong frames)");
    }
    // One separator kind per line: commas when there is any, else tabs and spaces.
    const auto fields = lines[i].find(',') != std::string::npos
                            ? internal::SplitCommas(lines[i])
                            : internal::SplitWhitespace(lines[i]);
    if (fields.size() != 4) {
      throw InputError(path, line_no,
                       fmt::format("expected 4 fields 'x y w h', found {}", fields.size()));
    }
    double v[4];
    static constexpr const char* kNames[4] = {"x", "y", "w", "h"};
    for (int k = 0; k < 4; ++k) {
      const std::optional<double> parsed = ParseFiniteNumber(fields[k]);
      if (!parsed) {
        throw InputError(path, line_no,
                         fmt::format("{} '{}' is not a finite number", kNames[k], fields[k]));
      }
      v[k] = *parsed;
    }
    if (v[2] <= 0.0 || v[3] <= 0.0) {
      throw InputError(path, line_no, fmt::format("box size {} x {} must be positive", v[2], v[3]));
    }
    rects.push_back(FromOneBased(v[0], v[1], v[2], v[3]));
  }
  if (rects.empty()) throw InputError(path, "no boxes in file");
  return rects;
}

OtbSequence ReadOtbSequence(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(dir, "sequence folder not found");
  OtbSequence sequence;
  sequence.dir = dir;
  sequence.name =
      dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  sequence.frames = ListImageFiles(dir / "img");
  if (sequence.frames.empty()) throw InputError(dir / "img", "no image files in folder");
  const std::filesystem::path gt_path = dir / "groundtruth_rect.txt";
  sequence.ground_truth = ReadOtbRects(gt_path);
  if (sequence.ground_truth.size() != sequence.frames.size()) {
    throw InputError(gt_path, fmt::format("{} boxes for {} frames in img/ (one box per frame "
                                          "expected)",
                                          sequence.ground_truth.size(), sequence.frames.size()));
  }
  return sequence;
}

OtbTrackerResult ReadOtbResultJson(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "result file not found");
  return ParseOtbResultJson(internal::ReadText(path, "result file"), path);
}

OtbTrackerResult ParseOtbResultJson(std::string_view text, const std::filesystem::path& path) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("malformed JSON: ") + e.what());
  }
  // The OTB Python toolkit writes a list of runs: one for OPE, several for TRE / SRE.
  if (doc.is_array()) {
    if (doc.size() != 1) {
      throw InputError(path, fmt::format("expected one OPE run in the array, found {} "
                                         "(TRE/SRE result files are not supported)",
                                         doc.size()));
    }
    doc = doc[0];
  }
  if (!doc.is_object()) throw InputError(path, "expected a JSON object with the run");

  OtbTrackerResult result;
  try {
    const auto require = [&](const char* key) -> const nlohmann::json& {
      if (!doc.contains(key)) throw InputError(path, fmt::format("missing field '{}'", key));
      return doc.at(key);
    };
    result.tracker = require("tracker").get<std::string>();
    result.sequence = require("seqName").get<std::string>();
    // An integer in int's range: get<int>() of 1e30 would be undefined behaviour.
    const auto frame = [&](const char* key) {
      const nlohmann::json& v = require(key);
      if (!v.is_number_integer() || v.get<std::int64_t>() < INT_MIN ||
          v.get<std::int64_t>() > INT_MAX || (v.is_number_unsigned() && v.get<std::uint64_t>() > INT_MAX)) {
        throw InputError(path, fmt::format("field '{}' = {} is not a frame number", key, v.dump()));
      }
      return static_cast<int>(v.get<std::int64_t>());
    };
    result.start_frame = frame("startFrame");
    result.end_frame = frame("endFrame");
    if (!require("fps").is_number()) throw InputError(path, "field 'fps' is not a number");
    result.fps = doc.at("fps").get<double>();
    if (doc.contains("resType") && doc.at("resType") != "rect") {
      throw InputError(path, fmt::format("resType {} is not supported (only \"rect\")",
                                         doc.at("resType").dump()));
    }
    const nlohmann::json& res = require("res");
    if (!res.is_array()) throw InputError(path, "field 'res' is not an array");
    const long long expected = static_cast<long long>(result.end_frame) - result.start_frame + 1;
    if (expected <= 0 || static_cast<long long>(res.size()) != expected) {
      throw InputError(path, fmt::format("{} boxes in 'res' for frames {}..{}", res.size(),
                                         result.start_frame, result.end_frame));
    }
    for (std::size_t i = 0; i < res.size(); ++i) {
      const nlohmann::json& box = res[i];
      bool ok = box.is_array() && box.size() == 4;
      double v[4] = {0, 0, 0, 0};
      for (std::size_t k = 0; ok && k < 4; ++k) {
        ok = box[k].is_number() && std::isfinite(v[k] = box[k].get<double>());
      }
      if (!ok) {
        throw InputError(
            path, fmt::format("res[{}] = {} is not 4 finite numbers [x, y, w, h]", i, box.dump()));
      }
      result.boxes.push_back(FromOneBased(v[0], v[1], v[2], v[3]));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("unexpected JSON content: ") + e.what());
  }
  return result;
}

}  // namespace otsv::datasets
