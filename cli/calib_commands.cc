// otsv calib floor: the floor calibration of a real camera (Sec. 5.2) from the image points
// of marks of known position on the floor, for `otsv run doors --floor-calib FILE`
// (otsv/doors/floor_calibration.h).
//
//   otsv calib floor --image-points "u,v u,v u,v u,v" (--sheet WxH | --floor-points "x,y ...")
//                    --size WxH --camera-height M --out FILE

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "otsv/base/number.h"
#include "otsv/doors/floor_calibration.h"

namespace otsv::cli {
namespace {

struct CalibFloorArgs {
  std::string image_points, floor_points, sheet, size;
  double camera_height_m = 0;
  std::string out;
};

// "a,b c,d ..." (pairs separated by spaces or semicolons) or "AxB" (one pair).
std::vector<Eigen::Vector2d> Pairs(const std::string& text, const char* option, char separator = ',') {
  std::string spaced = text;
  for (char& c : spaced) {
    if (c == ';') c = ' ';
  }
  std::istringstream in(spaced);
  std::vector<Eigen::Vector2d> out;
  std::string token;
  while (in >> token) {
    const auto at = token.find(separator);
    const std::optional<double> a = at == std::string::npos ? std::nullopt : ParseFiniteNumber(token.substr(0, at));
    const std::optional<double> b = at == std::string::npos ? std::nullopt : ParseFiniteNumber(token.substr(at + 1));
    if (!a || !b) {
      throw UsageError(fmt::format("{}: '{}' is not a pair of numbers like 12.5{}30", option, token, separator));
    }
    out.emplace_back(*a, *b);
  }
  return out;
}

int RunCalibFloor(const CalibFloorArgs& a) {
  const std::vector<Eigen::Vector2d> image = Pairs(a.image_points, "--image-points");
  if (a.sheet.empty() == a.floor_points.empty()) throw UsageError("give one of --sheet WxH and --floor-points");
  std::vector<Eigen::Vector2d> floor;
  if (!a.sheet.empty()) {
    const std::vector<Eigen::Vector2d> s = Pairs(a.sheet, "--sheet", 'x');
    if (s.size() != 1 || !(s[0].x() > 0) || !(s[0].y() > 0)) throw UsageError("--sheet: one size WxH in metres, e.g. 0.297x0.210");
    floor = doors::SheetCorners(s[0].x(), s[0].y());
  } else {
    floor = Pairs(a.floor_points, "--floor-points");
  }
  const std::vector<Eigen::Vector2d> size = Pairs(a.size, "--size", 'x');
  if (size.size() != 1 || size[0].x() < 1 || size[0].y() < 1 || size[0].x() != std::floor(size[0].x()) ||
      size[0].y() != std::floor(size[0].y())) {
    throw UsageError("--size: the camera's image size WxH in pixels, e.g. 320x240");
  }
  const doors::FloorCalibrationFile f = doors::CalibrateFloor(floor, image, static_cast<int>(size[0].x()),
                                                              static_cast<int>(size[0].y()), a.camera_height_m);
  doors::WriteFloorCalibration(a.out, f);
  std::cout << fmt::format("calib floor: {} points, reprojection RMS {:.3f} px; wrote {}\n", image.size(), f.rms_px,
                           a.out);
  return 0;
}

}  // namespace

void AddCalibCommands(CLI::App* app, CommandTable* table) {
  CLI::App* calib = app->add_subcommand("calib", "Camera calibrations for the robot");
  auto args = std::make_shared<CalibFloorArgs>();
  CLI::App* floor = calib->add_subcommand(
      "floor", "The floor-to-image homography of a camera from marks on the floor (Sec. 5.2), for run doors");
  floor->footer(
      "Lay a sheet (or four marks) of known size flat in the camera's view, click its corners in an image "
      "of the camera at the resolution the robot runs at, in the order (0, 0), (W, 0), (W, H), (0, H) of the "
      "sheet's own frame (x along its first edge). Door positions from run doors are in that frame. A sheet "
      "larger and farther than A4 at 1 m places far doors better (README).");
  floor->add_option("--image-points", args->image_points, "The marks' image points, \"u,v u,v u,v u,v\" (pixels)")
      ->required();
  floor->add_option("--sheet", args->sheet, "A sheet's size WxH in metres (its corners are the marks)");
  floor->add_option("--floor-points", args->floor_points, "Or the marks' floor points \"x,y ...\" in metres");
  floor->add_option("--size", args->size, "The camera's image size WxH in pixels")->required();
  floor->add_option("--camera-height", args->camera_height_m, "The lens's height above the floor, m")->required();
  floor->add_option("--out", args->out, "The calibration file to write (JSON)")->required();
  table->Add(floor, [args] { return RunCalibFloor(*args); });
}

}  // namespace otsv::cli
