#include "otsv/datasets/yolo_folder.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/datasets/image_files.h"
#include "text_util.h"

namespace otsv::datasets {
namespace {

constexpr std::string_view kFieldNames[5] = {"class", "x_center", "y_center", "width", "height"};

YoloBox ParseLine(const std::filesystem::path& file, std::size_t line_no,
                  const std::vector<std::string_view>& fields, double tol) {
  if (fields.size() != 5) {
    throw InputError(file, line_no,
                     fmt::format("expected 5 fields 'class x_center y_center width height', "
                                 "found {}",
                                 fields.size()));
  }
  YoloBox box;
  box.line = line_no;
  const std::optional<long long> class_id = ParseInteger<long long>(fields[0]);
  if (!class_id) {
    throw InputError(file, line_no,
                     fmt::format("class '{}' is not {}", fields[0],
                                 ParseFiniteNumber(fields[0]) ? "an integer" : "a number"));
  }
  if (*class_id < 0 || *class_id > INT_MAX) {
    throw InputError(file, line_no, fmt::format("class {} is out of range", *class_id));
  }
  box.class_id = static_cast<int>(*class_id);

  double* const values[4] = {&box.x_center, &box.y_center, &box.width, &box.height};
  for (int i = 0; i < 4; ++i) {
    const std::optional<double> v = ParseFiniteNumber(fields[i + 1]);
    if (!v) {
      throw InputError(
          file, line_no,
          fmt::format("{} '{}' is not a finite number", kFieldNames[i + 1], fields[i + 1]));
    }
    *values[i] = *v;
    if (*values[i] < -tol || *values[i] > 1.0 + tol) {
      throw InputError(file, line_no,
                       fmt::format("{} {} is outside [0, 1] (coordinates must be normalised "
                                   "by the image size)",
                                   kFieldNames[i + 1], *values[i]));
    }
  }
  if (box.width <= 0.0 || box.height <= 0.0) {
    throw InputError(file, line_no,
                     fmt::format("box size {} x {} must be positive", box.width, box.height));
  }
  const double x0 = box.x_center - box.width / 2;
  const double x1 = box.x_center + box.width / 2;
  const double y0 = box.y_center - box.height / 2;
  const double y1 = box.y_center + box.height / 2;
  if (x0 < -tol || x1 > 1.0 + tol || y0 < -tol || y1 > 1.0 + tol) {
    throw InputError(file, line_no,
                     fmt::format("box reaches outside the image: x {:.6g}..{:.6g}, y "
                                 "{:.6g}..{:.6g} (allowed 0..1)",
                                 x0, x1, y0, y1));
  }
  return box;
}

bool IsDoorClass(const YoloFolderOptions& options, int class_id) {
  return std::find(options.door_classes.begin(), options.door_classes.end(), class_id) !=
         options.door_classes.end();
}

// Fills item.boxes / item.other_boxes from the label file; throws on the first bad line.
void ReadLabelFile(const std::filesystem::path& file, const YoloFolderOptions& options,
                   YoloItem* item) {
  for (const YoloBox& box : ParseYoloLabels(internal::ReadText(file, "label file"), file,
                                            options.coordinate_tolerance)) {
    (IsDoorClass(options, box.class_id) ? item->boxes : item->other_boxes).push_back(box);
  }
}

}  // namespace

std::vector<YoloBox> ParseYoloLabels(std::string_view text, const std::filesystem::path& file,
                                     double coordinate_tolerance) {
  const std::vector<std::string> lines = internal::SplitLines(text);
  std::vector<YoloBox> boxes;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (internal::IsBlank(lines[i])) continue;
    boxes.push_back(
        ParseLine(file, i + 1, internal::SplitWhitespace(lines[i]), coordinate_tolerance));
  }
  return boxes;
}

cv::Rect2d ToPixelRect(const YoloBox& box, cv::Size image_size) {
  const double w = image_size.width;
  const double h = image_size.height;
  return {(box.x_center - box.width / 2) * w, (box.y_center - box.height / 2) * h, box.width * w,
          box.height * h};
}

std::vector<cv::Rect2d> YoloItem::DoorRectsPx() const {
  if (image_size.width <= 0 || image_size.height <= 0) {
    throw std::logic_error("YoloItem::DoorRectsPx: image size unknown for " + image_path.string() +
                           " (read_image_sizes was off)");
  }
  std::vector<cv::Rect2d> rects;
  rects.reserve(boxes.size());
  for (const YoloBox& box : boxes) rects.push_back(ToPixelRect(box, image_size));
  return rects;
}

bool YoloFolderOptions::Check() const {
  if (door_classes.empty()) return false;
  for (const int c : door_classes) {
    if (c < 0) return false;
  }
  return coordinate_tolerance >= 0.0 && coordinate_tolerance < 0.1;
}

std::size_t YoloFolder::NumDoorBoxes() const {
  std::size_t n = 0;
  for (const YoloItem& item : items) n += item.boxes.size();
  return n;
}

YoloFolder ReadYoloFolder(const std::filesystem::path& root, const YoloFolderOptions& options) {
  if (!options.Check()) {
    throw std::invalid_argument(
        "YoloFolderOptions: door_classes must be non-empty and >= 0, coordinate_tolerance "
        "in [0, 0.1)");
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) throw InputError(root, "data set folder not found");
  const std::filesystem::path images_dir = root / "images";
  const std::filesystem::path labels_dir = root / "labels";
  if (!std::filesystem::is_directory(images_dir, ec)) {
    throw InputError(images_dir, "images folder not found (a YOLO folder has images/ and labels/)");
  }
  const std::vector<std::filesystem::path> images = ListImageFiles(images_dir);
  if (images.empty()) throw InputError(images_dir, "no image files in the images folder");

  const bool have_labels = std::filesystem::is_directory(labels_dir, ec);
  if (!have_labels && !options.allow_missing_labels) {
    throw InputError(labels_dir, "labels folder not found (a YOLO folder has images/ and labels/)");
  }
  std::map<std::string, std::filesystem::path> labels_by_stem;
  if (have_labels) {
    for (auto& file : internal::ListFilesSorted(labels_dir)) {
      if (internal::LowerExtension(file) == ".txt") {
        labels_by_stem.emplace(file.stem().string(), std::move(file));
      }
    }
  }
  std::map<std::string, std::vector<std::filesystem::path>> images_by_stem;
  for (const auto& image : images) images_by_stem[image.stem().string()].push_back(image);

  YoloFolder result;
  result.root = root;
  const auto report = [&](const InputError& error) {
    if (!options.skip_bad) throw error;
    result.warnings.emplace_back(error.what());
    ++result.skipped_count;
  };

  for (const auto& image : images) {
    const std::string stem = image.stem().string();
    try {
      const auto& same_stem = images_by_stem.at(stem);
      if (same_stem.size() > 1) {
        throw InputError(
            image,
            fmt::format("{} images share the stem '{}' (also {}), so "
                        "labels/{}.txt is ambiguous",
                        same_stem.size(), stem,
                        (same_stem[0] == image ? same_stem[1] : same_stem[0]).filename().string(),
                        stem));
      }
      YoloItem item;
      item.image_path = image;
      if (const auto it = labels_by_stem.find(stem); it != labels_by_stem.end()) {
        item.label_path = it->second;
        ReadLabelFile(item.label_path, options, &item);
      } else if (!options.allow_missing_labels) {
        throw InputError(image, fmt::format("no label file labels/{}.txt (an image without "
                                            "boxes needs an empty one)",
                                            stem));
      }
      if (options.read_image_sizes) item.image_size = ReadImageHeaderSize(image);
      result.items.push_back(std::move(item));
    } catch (const InputError& error) {
      report(error);
    }
  }
  for (const auto& [stem, label] : labels_by_stem) {
    if (images_by_stem.count(stem) == 0) {
      report(InputError(label, fmt::format("label file has no image images/{}.* beside it", stem)));
    }
  }
  if (result.items.empty()) {
    throw InputError(root, fmt::format("no usable image: all {} skipped ({})", result.skipped_count,
                                       result.warnings.empty() ? "" : result.warnings.front()));
  }
  return result;
}

}  // namespace otsv::datasets
