#include "otsv/eval/door_dataset.h"

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>

#include "otsv/base/error.h"
#include "otsv/base/json_file.h"
#include "otsv/base/number.h"
#include "otsv/datasets/yolo_folder.h"

namespace otsv::eval {
namespace {

namespace fs = std::filesystem;

bool IsSimulatorDb(const fs::path& root) {
  if (!fs::exists(root / "db.json")) return false;
  const nlohmann::json j = ReadJsonFile(root / "db.json", "the door database header");
  return j.is_object() && j.value("format", "") == "otsv-door-db";
}

std::vector<std::string> Fields(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> out;
  for (std::string f; s >> f;) out.push_back(f);
  return out;
}

double Number(const std::string& text, const fs::path& file, std::size_t line, const char* field) {
  const std::optional<double> v = ParseFiniteNumber(text);
  if (!v) throw InputError(file, line, std::string(field) + ": '" + text + "' is not a finite number");
  return *v;
}

// doors/NAME.txt: one door a line (columns in datasets/README.md).
std::vector<DoorLabel> ReadDoorLines(const fs::path& file, int width, int height) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open the door label file");
  std::vector<DoorLabel> out;
  std::string line;
  std::size_t n = 0;
  static const char* kNames[] = {"x_l", "x_r", "y_lt", "y_lb", "y_rt", "y_rb", "box_x0", "box_y0", "box_x1", "box_y1"};
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto f = Fields(line);
    if (f.size() < 12) throw InputError(file, n, "expected at least 12 fields, got " + std::to_string(f.size()));
    double v[10];
    for (int k = 0; k < 10; ++k) v[k] = Number(f[k], file, n, kNames[k]);
    DoorLabel d;
    doors::DoorHypothesis m;
    m.x_l = v[0];
    m.x_r = v[1];
    m.y_lt = v[2];
    m.y_lb = v[3];
    m.y_rt = v[4];
    m.y_rb = v[5];
    d.x0 = v[6];
    d.y0 = v[7];
    d.x1 = v[8];
    d.y1 = v[9];
    if (d.x0 < -1e-6 || d.y0 < -1e-6 || d.x1 > width + 1e-6 || d.y1 > height + 1e-6 || d.x1 <= d.x0 || d.y1 <= d.y0) {
      throw InputError(file, n, "box outside the " + std::to_string(width) + "x" + std::to_string(height) + " image");
    }
    if (m.x_r <= m.x_l) throw InputError(file, n, "x_r must be greater than x_l");
    if (f[10] != "0" && f[10] != "1") throw InputError(file, n, "lintel_visible: must be 0 or 1");
    d.lintel_visible = f[10] == "1";
    d.state = f[11];
    if (d.state != "closed" && d.state != "ajar" && d.state != "open") {
      throw InputError(file, n, "state: '" + d.state + "' (closed, ajar, open)");
    }
    d.model = m;
    out.push_back(d);
  }
  return out;
}

Eigen::Matrix3d ReadHomography(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open the floor homography file");
  std::vector<double> v;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    const auto f = Fields(line);
    if (f.size() != 3) throw InputError(file, n, "expected 3 numbers in a row of H");
    for (const auto& s : f) v.push_back(Number(s, file, n, "H"));
  }
  if (v.size() != 9) throw InputError(file, "expected 3 rows of H");
  Eigen::Matrix3d H;
  H << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  if (std::abs(H.determinant()) < 1e-12) throw InputError(file, "the floor homography is singular");
  return H;
}

DoorDataset ReadSimulatorDb(const fs::path& root, const DoorDatasetOptions& o) {
  DoorDataset ds;
  ds.root = root;
  ds.simulator = true;
  const fs::path db_json = root / "db.json";
  const nlohmann::json j = ReadJsonFile(db_json, "the door database header");
  int width = 0, height = 0;
  try {
    // Integers checked before the cast (a string, 1e30 or 2^32 + 16 would throw, be undefined
    // behaviour or wrap round).
    auto size = [&](const char* key) {
      const auto it = j.find(key);
      if (it == j.end() || !it->is_number_integer() || it->get<std::int64_t>() <= 0 || it->get<std::int64_t>() > 100000) {
        throw InputError(db_json, std::string(key) + ": missing, not an integer, or not in 1..100000");
      }
      return static_cast<int>(it->get<std::int64_t>());
    };
    width = size("width_px");
    height = size("height_px");
    const auto h = j.find("camera_height_m");
    if (h != j.end() && (!h->is_number() || !(h->get<double>() > 0))) {
      throw InputError(db_json, "camera_height_m: not a positive number");
    }
    ds.camera_height_m = h != j.end() ? h->get<double>() : 0.30;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(db_json, std::string("not a door database header: ") + e.what());
  }
  if (!fs::is_directory(root / "images")) throw InputError(root / "images", "missing images folder");
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(root / "images")) {
    if (e.path().extension() == ".png") images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) throw InputError(root / "images", "no images: the database is empty");
  // A label without its image.
  if (fs::is_directory(root / "doors")) {
    for (const auto& e : fs::directory_iterator(root / "doors")) {
      if (e.path().extension() != ".txt") continue;
      if (!fs::exists(root / "images" / (e.path().stem().string() + ".png"))) {
        const std::string why = "a label for a missing image";
        if (!o.skip_bad) throw InputError(e.path(), why);
        ds.warnings.push_back(e.path().string() + ": " + why + " (ignored)");
        ++ds.skipped;
      }
    }
  }
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string stem = images[i].stem().string();
    DoorImage item;
    item.image_path = images[i];
    item.index = static_cast<int>(i);
    try {
      std::vector<DoorLabel> labels = ReadDoorLines(root / "doors" / (stem + ".txt"), width, height);
      for (auto& d : labels) {
        const bool counted = o.states == "all" || d.state == o.states;
        (counted ? item.doors : item.ignored).push_back(d);
      }
      item.image_from_floor = ReadHomography(root / "floor" / (stem + ".txt"));
    } catch (const InputError& e) {
      if (!o.skip_bad) throw;
      ds.warnings.push_back(std::string(e.what()) + " (image skipped)");
      ++ds.skipped;
      continue;
    }
    ds.images.push_back(std::move(item));
  }
  if (ds.images.empty()) throw InputError(root, "no usable images");
  return ds;
}

}  // namespace

bool InSplit(int index, const std::string& split) {
  if (split == "all") return true;
  if (split == "train") return index % 5 == 0;
  if (split == "test") return index % 5 != 0;
  throw std::invalid_argument("unknown split '" + split + "' (train, test, all)");
}

DoorDataset ReadDoorDataset(const fs::path& root, const DoorDatasetOptions& o) {
  if (o.states != "closed" && o.states != "all" && o.states != "ajar" && o.states != "open") {
    throw std::invalid_argument("states: closed, ajar, open or all");
  }
  if (IsSimulatorDb(root)) return ReadSimulatorDb(root, o);
  datasets::YoloFolderOptions yo;
  yo.door_classes = o.door_classes;
  yo.skip_bad = o.skip_bad;
  yo.read_image_sizes = true;
  const datasets::YoloFolder folder = datasets::ReadYoloFolder(root, yo);
  DoorDataset ds;
  ds.root = root;
  ds.warnings = folder.warnings;
  ds.skipped = folder.skipped_count;
  for (std::size_t i = 0; i < folder.items.size(); ++i) {
    const auto& it = folder.items[i];
    DoorImage item;
    item.image_path = it.image_path;
    item.index = static_cast<int>(i);
    // Boxes of other classes (handles, cabinet doors) are the set's hard negatives: a
    // detection on them is a false positive, so they are not kept.
    for (const auto& b : it.boxes) {
      const cv::Rect2d r = datasets::ToPixelRect(b, it.image_size);
      DoorLabel d;
      d.x0 = r.x;
      d.y0 = r.y;
      d.x1 = r.x + r.width;
      d.y1 = r.y + r.height;
      item.doors.push_back(d);
    }
    ds.images.push_back(std::move(item));
  }
  return ds;
}

}  // namespace otsv::eval
