#include "otsv/doors/floor_calibration.h"

#include <Eigen/LU>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/geometry/homography.h"

namespace otsv::doors {
namespace {

constexpr const char* kFormat = "otsv-floor-calibration";
constexpr int kVersion = 1;

bool Finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

std::vector<Eigen::Vector2d> Points(const nlohmann::json& j, const char* field, const std::filesystem::path& path) {
  if (!j.contains(field) || !j[field].is_array()) throw InputError(path, std::string(field) + ": missing or not an array");
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < j[field].size(); ++i) {
    const nlohmann::json& p = j[field][i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
      throw InputError(path, fmt::format("{}[{}]: not a pair of numbers", field, i));
    }
    out.emplace_back(p[0].get<double>(), p[1].get<double>());
  }
  return out;
}

double Number(const nlohmann::json& j, const char* field, const std::filesystem::path& path) {
  if (!j.contains(field) || !j[field].is_number()) throw InputError(path, std::string(field) + ": missing or not a number");
  const double v = j[field].get<double>();
  if (!std::isfinite(v)) throw InputError(path, std::string(field) + ": not finite");
  return v;
}

}  // namespace

std::vector<Eigen::Vector2d> SheetCorners(double width_m, double height_m) {
  return {{0, 0}, {width_m, 0}, {width_m, height_m}, {0, height_m}};
}

FloorCalibrationFile CalibrateFloor(const std::vector<Eigen::Vector2d>& floor_points_m,
                                    const std::vector<Eigen::Vector2d>& image_points_px, int image_width_px,
                                    int image_height_px, double camera_height_m) {
  if (floor_points_m.size() != image_points_px.size()) {
    throw InputError(fmt::format("floor calibration: {} floor points but {} image points", floor_points_m.size(),
                                 image_points_px.size()));
  }
  if (floor_points_m.size() < 4) throw InputError("floor calibration: needs at least 4 points (the corners of a sheet)");
  if (image_width_px < 1 || image_height_px < 1) throw InputError("floor calibration: the image size must be positive");
  if (!(camera_height_m > 0) || !std::isfinite(camera_height_m)) {
    throw InputError("floor calibration: the camera height must be > 0 m");
  }
  for (std::size_t i = 0; i < floor_points_m.size(); ++i) {
    const Eigen::Vector2d& u = image_points_px[i];
    if (!Finite(floor_points_m[i]) || !Finite(u)) throw InputError(fmt::format("floor calibration: point {} is not finite", i + 1));
    if (u.x() < -0.5 || u.y() < -0.5 || u.x() > image_width_px - 0.5 || u.y() > image_height_px - 0.5) {
      throw InputError(fmt::format("floor calibration: image point {} ({}, {}) is outside the {}x{} image", i + 1, u.x(),
                                   u.y(), image_width_px, image_height_px));
    }
  }
  FloorCalibrationFile f;
  Eigen::Matrix3d H;
  try {
    // Sec. 5.2: the normalised DLT, then the reprojection error minimised (Ceres).
    H = geometry::HomographyDlt(floor_points_m, image_points_px);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("floor calibration: ") + e.what());
  }
  f.calibration.image_from_floor = geometry::RefineHomography(H, floor_points_m, image_points_px, &f.rms_px);
  f.calibration.camera_height_m = camera_height_m;
  f.image_width_px = image_width_px;
  f.image_height_px = image_height_px;
  f.floor_points_m = floor_points_m;
  f.image_points_px = image_points_px;
  return f;
}

void WriteFloorCalibration(const std::filesystem::path& path, const FloorCalibrationFile& f) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["image_width_px"] = f.image_width_px;
  j["image_height_px"] = f.image_height_px;
  j["camera_height_m"] = f.calibration.camera_height_m;
  std::vector<double> h;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h.push_back(f.calibration.image_from_floor(r, c));
  }
  j["image_from_floor"] = h;
  j["rms_px"] = f.rms_px;
  auto pairs = [](const std::vector<Eigen::Vector2d>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const Eigen::Vector2d& p : v) a.push_back({p.x(), p.y()});
    return a;
  };
  j["floor_points_m"] = pairs(f.floor_points_m);
  j["image_points_px"] = pairs(f.image_points_px);
  WriteFileAtomic(path, j.dump(2) + "\n");
}

FloorCalibrationFile ReadFloorCalibration(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path, "the floor calibration");
  if (!j.is_object()) throw InputError(path, "not a JSON object");
  if (!j.contains("format") || j["format"] != kFormat) throw InputError(path, std::string("format: not an ") + kFormat + " file");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != kVersion) {
    throw InputError(path, "version: only version " + std::to_string(kVersion) + " is supported");
  }
  FloorCalibrationFile f;
  for (const auto& [field, out] : {std::pair{"image_width_px", &f.image_width_px}, {"image_height_px", &f.image_height_px}}) {
    if (!j.contains(field) || !j[field].is_number_integer() || j[field].get<int>() < 1) {
      throw InputError(path, std::string(field) + ": missing or not a positive integer");
    }
    *out = j[field].get<int>();
  }
  f.calibration.camera_height_m = Number(j, "camera_height_m", path);
  if (!(f.calibration.camera_height_m > 0)) throw InputError(path, "camera_height_m: must be > 0");
  if (!j.contains("image_from_floor") || !j["image_from_floor"].is_array() || j["image_from_floor"].size() != 9) {
    throw InputError(path, "image_from_floor: needs 9 numbers (row-major)");
  }
  for (int k = 0; k < 9; ++k) {
    const nlohmann::json& v = j["image_from_floor"][static_cast<std::size_t>(k)];
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      throw InputError(path, fmt::format("image_from_floor[{}]: not a finite number", k));
    }
    f.calibration.image_from_floor(k / 3, k % 3) = v.get<double>();
  }
  if (std::abs(f.calibration.image_from_floor.determinant()) < 1e-12) {
    throw InputError(path, "image_from_floor: the homography is singular");
  }
  f.rms_px = j.contains("rms_px") ? Number(j, "rms_px", path) : 0.0;
  if (j.contains("floor_points_m")) f.floor_points_m = Points(j, "floor_points_m", path);
  if (j.contains("image_points_px")) f.image_points_px = Points(j, "image_points_px", path);
  return f;
}

}  // namespace otsv::doors
