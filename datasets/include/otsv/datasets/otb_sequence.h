#pragma once

// OTB single-target tracking sequences (Wu, Lim and Yang, CVPR 2013 / TPAMI 2015):
// `SEQ/img/NNNN.jpg` frames and `SEQ/groundtruth_rect.txt` with one `x y w h` line per
// frame, fields separated by commas, tabs or spaces (OTB mixes them across sequences;
// Couple and Crossing use tabs), in 1-based pixels: the top-left pixel of the image is
// (1, 1), as in MATLAB.
//
// Boxes are returned as 0-based cv::Rect2d: (x - 1, y - 1, w, h), so that (0, 0) is the
// top-left pixel as in OpenCV. Widths and heights are unchanged. The stored tracker results
// use the same 1-based convention and are converted the same way, so centre errors and
// overlaps between them are as in the OTB toolkit.
//
// Errors (InputError "FILE:LINE: why"): a line without exactly 4 fields, a field that is
// not a finite number (OTB marks lost targets with NaN in some sequences; none here),
// w or h <= 0, a blank line before the last box (it would shift every later box onto the
// wrong frame; blank lines at the end are fine), and a box count that differs from the
// frame count (both sequences here have one box per frame; OTB sequences whose ground
// truth starts later than frame 1, such as David, are not supported).

#include <opencv2/core/types.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::datasets {

// Boxes of a groundtruth_rect.txt, converted to 0-based as described above.
std::vector<cv::Rect2d> ReadOtbRects(const std::filesystem::path& path);
// The same from the file's text; `path` names it in errors.
std::vector<cv::Rect2d> ParseOtbRects(std::string_view text, const std::filesystem::path& path);

struct OtbSequence {
  std::string name;  // the folder name, e.g. "Couple"
  std::filesystem::path dir;
  std::vector<std::filesystem::path> frames;  // img/, sorted by name (zero-padded numbers)
  std::vector<cv::Rect2d> ground_truth;       // one 0-based box per frame
};

// `dir` holds img/ and groundtruth_rect.txt.
OtbSequence ReadOtbSequence(const std::filesystem::path& dir);

// One stored tracker run from `reference_results/TRACKER_OPE_SEQ.json`: a JSON array
// holding one object with "tracker", "seqName", "startFrame", "endFrame", "fps",
// "resType" ("rect") and "res" (one [x, y, w, h] per frame, 1-based).
struct OtbTrackerResult {
  std::string tracker;
  std::string sequence;
  int start_frame = 1;  // 1-based frame numbers, as in the file
  int end_frame = 0;
  double fps = 0.0;  // as reported by the tracker's authors, on their machine
  // One 0-based box per frame start_frame..end_frame. Only required to be finite:
  // trackers drift off the image (MUSTer on Couple has y < 0), and an evaluation must
  // score a bad box, not refuse it.
  std::vector<cv::Rect2d> boxes;
};

// Throws InputError naming the file for malformed JSON, missing or mistyped fields, a
// resType other than "rect", more than one run in the file (TRE/SRE results), or a box
// count that differs from endFrame - startFrame + 1 (the entry index is in the message).
OtbTrackerResult ReadOtbResultJson(const std::filesystem::path& path);
// The same from the file's text; `path` names it in errors.
OtbTrackerResult ParseOtbResultJson(std::string_view text, const std::filesystem::path& path);

}  // namespace otsv::datasets
