#pragma once

// YOLO-format image folders: `ROOT/images/NAME.jpg` with `ROOT/labels/NAME.txt`, one box a
// line as `class x_center y_center width height`, all four normalised to [0, 1] by the
// image width and height (darknet / Yolo_mark / Roboflow export). The doors data sets
// (doordetect, doordetect_negatives, deepdoors2_findforway/valid) use this layout.
//
// What is an error (InputError with "FILE:LINE: why", or a skipped item with skip_bad):
//   - a label line without exactly 5 fields, a field that is not a finite number, a
//     class that is not a non-negative integer ("0.0" is refused: darknet reads an int);
//   - x_center, y_center, width or height outside [0, 1] by more than
//     coordinate_tolerance; width or height <= 0; a box reaching outside the image
//     (x_center +- width/2 or y_center +- height/2 outside [0, 1] beyond the tolerance);
//   - a label file with no image of the same stem, an image without a label file (unless
//     allow_missing_labels), two images of the same stem (a.jpg and a.png: which one does
//     a.txt label?), an image whose header cannot be read (when read_image_sizes).
// What is valid:
//   - an empty label file, or one of only blank lines: an image with no boxes (25 of the
//     doordetect_negatives and 4 of the deepdoors2 label files are empty);
//   - a missing final newline (all Roboflow files), Windows line ends;
//   - degenerate slivers with width, height > 0: doordetect has two door boxes of about
//     1x0.6 px and 1.5x4.4 px (0c30772b7ea51745.txt:3, DOR_S3_23.txt:3) and
//     doordetect_negatives one 0.5x2 px handle (8f24ccd5d86243b5.txt:2). They are real
//     lines of the data set and are kept as they are; an evaluation that matches boxes may
//     drop tiny ones itself.
// Always fatal, skip_bad or not: a missing ROOT/images folder, or no image in it (there is
// no data set to return), and a missing ROOT/labels folder unless allow_missing_labels.
// Files in images/ with other extensions and files in labels/ not ending in ".txt" are
// ignored, as are hidden files: exporters leave such files there (Ultralytics'
// labels.cache), and they label nothing.

#include <opencv2/core/types.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::datasets {

// One box as written in the label file.
struct YoloBox {
  int class_id = 0;
  // Normalised centre format: centre and size as fractions of the image width / height.
  double x_center = 0.0;
  double y_center = 0.0;
  double width = 0.0;
  double height = 0.0;
  std::size_t line = 0;  // 1-based line in the label file, for messages
};

// The boxes of one label file's text, every class, in file order; `file` names it in
// errors. Throws InputError("FILE:LINE: why") on the first bad line (rules above).
std::vector<YoloBox> ParseYoloLabels(std::string_view text, const std::filesystem::path& file,
                                     double coordinate_tolerance = 1e-6);

// The box in pixels of an image of `image_size`: top-left corner and size, with the
// image's top-left pixel corner at (0, 0) (so a box of width 1 covers x in [0, W)).
// Not clamped: a box within the tolerance stays as written.
cv::Rect2d ToPixelRect(const YoloBox& box, cv::Size image_size);

struct YoloItem {
  std::filesystem::path image_path;
  std::filesystem::path label_path;  // empty when the label file is missing and allowed
  // From the image header when YoloFolderOptions::read_image_sizes, else 0x0 (then call
  // ReadImageHeaderSize from image_files.h, or use the size of the decoded image).
  cv::Size image_size;
  std::vector<YoloBox> boxes;        // classes in YoloFolderOptions::door_classes
  std::vector<YoloBox> other_boxes;  // every other class, kept: the handles and cabinet
                                     // doors of the negatives set are its hard negatives
  // `boxes` in pixels. Throws std::logic_error when image_size is unknown (0x0).
  std::vector<cv::Rect2d> DoorRectsPx() const;
};

struct YoloFolderOptions {
  // Class ids counted as doors. doordetect: 0 door (1 handle, 2 cabinet door,
  // 3 refrigerator door); deepdoors2_findforway: 0 closed, 1 open, 2 semi-open, so {0, 1, 2}.
  std::vector<int> door_classes = {0};
  // Skip an image whose label file has any bad line (the whole image, not just the line:
  // dropping one box would turn that door into false positives), an orphan label file,
  // or an image without labels, each with one warning, instead of throwing.
  bool skip_bad = false;
  // Read each image header for its size (about 1 ms a JPEG, no pixel decoding). This also
  // catches images that are not images before an evaluation starts.
  bool read_image_sizes = true;
  // Take an image with no label file as having no boxes (Ultralytics' convention for
  // background images). Off, because the data sets here have a file for every image
  // (empty when nothing is labelled) and a missing one means a broken copy.
  bool allow_missing_labels = false;
  // Slack on the [0, 1] range for rounding in the written decimals.
  double coordinate_tolerance = 1e-6;

  bool Check() const;  // door_classes not empty and >= 0, tolerance in [0, 0.1)
};

struct YoloFolder {
  std::filesystem::path root;
  std::vector<YoloItem> items;        // sorted by image file name
  std::vector<std::string> warnings;  // one "FILE[:LINE]: why" per skipped item
  std::size_t skipped_count = 0;      // images skipped plus orphan label files ignored

  std::size_t NumDoorBoxes() const;  // sum of items[i].boxes.size()
};

// Reads ROOT/images and ROOT/labels. Throws InputError as described at the top, or (with
// skip_bad) collects warnings; also throws when skipping leaves no image. Throws
// std::invalid_argument when !options.Check().
YoloFolder ReadYoloFolder(const std::filesystem::path& root, const YoloFolderOptions& options = {});

}  // namespace otsv::datasets
