#pragma once

// The floor calibration of Sec. 5.2 for a real camera: the image points of four or more
// marks of known position on the floor (the corners of a sheet of known size, as the
// dissertation does) give the floor-to-image homography by the normalised DLT, refined on
// the reprojection error with Ceres (otsv/geometry/homography.h). Written by
// `otsv calib floor`, read by `otsv run doors --floor-calib FILE`.
//
// The file (JSON, written atomically):
//   {"format": "otsv-floor-calibration", "version": 1,
//    "image_width_px": 320, "image_height_px": 240,   the camera's image size
//    "camera_height_m": 0.30,                         the lens above the floor
//    "image_from_floor": [h00, h01, ..., h22],        row-major, floor metres -> pixels
//    "rms_px": 0.4,                                   the fit's reprojection error
//    "floor_points_m": [[x, y], ...], "image_points_px": [[u, v], ...]}
// The floor frame is the marks' (for a sheet: its first corner, x along its first edge);
// door positions are reported in it.

#include <Eigen/Core>

#include <filesystem>
#include <vector>

#include "otsv/doors/cues.h"

namespace otsv::doors {

struct FloorCalibrationFile {
  FloorCalibration calibration;
  int image_width_px = 0, image_height_px = 0;
  double rms_px = 0;
  std::vector<Eigen::Vector2d> floor_points_m, image_points_px;
};

// The calibration from n >= 4 correspondences. Throws InputError for fewer than four, a
// degenerate set (three marks on a line), non-finite values, a point outside the image or
// a camera height <= 0.
FloorCalibrationFile CalibrateFloor(const std::vector<Eigen::Vector2d>& floor_points_m,
                                    const std::vector<Eigen::Vector2d>& image_points_px, int image_width_px,
                                    int image_height_px, double camera_height_m);

// The floor points of a w x h sheet's corners in order: (0, 0), (w, 0), (w, h), (0, h).
std::vector<Eigen::Vector2d> SheetCorners(double width_m, double height_m);

void WriteFloorCalibration(const std::filesystem::path& path, const FloorCalibrationFile& f);
// Throws InputError naming the file and field for a missing or malformed field, another
// format or version, or a singular homography.
FloorCalibrationFile ReadFloorCalibration(const std::filesystem::path& path);

}  // namespace otsv::doors
