#include "otsv/io/logged_run.h"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/number.h"

namespace otsv::io {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
// Written with keys in the order a person reads them (format and version first).
using OrderedJson = nlohmann::ordered_json;

constexpr const char* kOdomColumns[] = {"odom_x_m", "odom_y_m", "odom_theta_rad"};
constexpr const char* kGtColumns[] = {"gt_x_m",      "gt_y_m",       "gt_z_m",
                                      "gt_roll_rad", "gt_pitch_rad", "gt_yaw_rad"};
constexpr const char* kGnssColumns[] = {"gnss_lat_deg", "gnss_lon_deg", "gnss_alt_m"};

bool IsFinite(double v) { return std::isfinite(v); }

bool IsValidCameraName(std::string_view name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

bool SetError(std::string* error, std::string message) {
  if (error != nullptr) *error = std::move(message);
  return false;
}

bool CheckLatLon(double lat_deg, double lon_deg, double alt_m, std::string* why) {
  if (!IsFinite(lat_deg) || lat_deg < -90.0 || lat_deg > 90.0) {
    return SetError(why, fmt::format("lat_deg must be in [-90, 90], got {}", lat_deg));
  }
  if (!IsFinite(lon_deg) || lon_deg < -180.0 || lon_deg > 180.0) {
    return SetError(why, fmt::format("lon_deg must be in [-180, 180], got {}", lon_deg));
  }
  if (!IsFinite(alt_m)) return SetError(why, fmt::format("alt_m must be finite, got {}", alt_m));
  return true;
}

bool DistortionCountValid(CameraModel model, std::size_t n) {
  switch (model) {
    case CameraModel::kPinhole:
      return n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
    case CameraModel::kWide:
      return n == 0 || n == 4;
    case CameraModel::kOmni:
      return n == 0 || n == 5;
  }
  return false;
}

std::string_view DistortionCountsText(CameraModel model) {
  switch (model) {
    case CameraModel::kPinhole:
      return "0, 4, 5, 8, 12 or 14";
    case CameraModel::kWide:
      return "0 or 4";
    case CameraModel::kOmni:
      return "0 or 5";
  }
  return "";
}

std::string Join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

std::string ReadFileText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(path, "read failed");
  return s.str();
}

// ---------------------------------------------------------------------------------------
// run.json: writing

OrderedJson MountToJson(const CameraMount& m) {
  OrderedJson j;
  j["x_m"] = m.x_m;
  j["y_m"] = m.y_m;
  j["z_m"] = m.z_m;
  j["roll_rad"] = m.roll_rad;
  j["pitch_rad"] = m.pitch_rad;
  j["yaw_rad"] = m.yaw_rad;
  return j;
}

std::string RunJsonText(const RunInfo& info) {
  OrderedJson j;
  j["format"] = std::string(kLoggedRunFormat);
  j["version"] = kLoggedRunVersion;
  j["source"] = info.source;
  j["scenario"] = info.scenario;
  j["seed"] = info.seed;
  j["rate_hz"] = info.rate_hz;
  OrderedJson cameras = OrderedJson::array();
  for (const CameraInfo& c : info.cameras) {
    OrderedJson cj;
    cj["name"] = c.name;
    cj["width_px"] = c.width_px;
    cj["height_px"] = c.height_px;
    cj["model"] = std::string(CameraModelName(c.model));
    cj["fx_px"] = c.fx_px;
    cj["fy_px"] = c.fy_px;
    cj["cx_px"] = c.cx_px;
    cj["cy_px"] = c.cy_px;
    cj["distortion"] = c.distortion;
    cj["mount"] = MountToJson(c.mount);
    cameras.push_back(std::move(cj));
  }
  j["cameras"] = std::move(cameras);
  // Checked to be an object by RunInfo::Check() before any writing.
  j["robot"] = OrderedJson::parse(info.robot_json);
  if (info.geodetic_origin) {
    OrderedJson g;
    g["lat_deg"] = info.geodetic_origin->lat_deg;
    g["lon_deg"] = info.geodetic_origin->lon_deg;
    g["alt_m"] = info.geodetic_origin->alt_m;
    j["geodetic_origin"] = std::move(g);
  }
  if (info.frame_count) j["frame_count"] = *info.frame_count;
  return j.dump(2) + "\n";
}

// ---------------------------------------------------------------------------------------
// run.json: reading, strictly (every key known, every type right)

std::string TypeName(const Json& v) { return v.type_name(); }

// One JSON object being read: each key asked for is remembered, so that whatever is left
// is an unknown key (a typo) and RejectUnknownKeys() names it.
class JsonObject {
 public:
  JsonObject(const Json& value, std::string where, const fs::path& file)
      : value_(value), where_(std::move(where)), file_(file) {
    if (!value_.is_object()) {
      throw InputError(file_, fmt::format("{}: expected an object, got {}",
                                          where_.empty() ? "top level" : "key '" + where_ + "'",
                                          TypeName(value_)));
    }
  }

  std::string Where(std::string_view key) const {
    return where_.empty() ? std::string(key) : fmt::format("{}.{}", where_, key);
  }

  const Json* Find(std::string_view key) {
    known_.insert(std::string(key));
    const auto it = value_.find(std::string(key));
    return it == value_.end() ? nullptr : &*it;
  }

  const Json& Get(std::string_view key) {
    const Json* v = Find(key);
    if (v == nullptr) throw InputError(file_, fmt::format("missing key '{}'", Where(key)));
    return *v;
  }

  double Number(std::string_view key) { return AsNumber(Get(key), Where(key)); }
  int Int(std::string_view key) {
    const std::int64_t v = AsInt64(Get(key), Where(key));
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      throw InputError(file_, fmt::format("key '{}': {} is out of range", Where(key), v));
    }
    return static_cast<int>(v);
  }
  std::int64_t Int64(std::string_view key) { return AsInt64(Get(key), Where(key)); }
  std::string String(std::string_view key) { return AsString(Get(key), Where(key)); }

  double AsNumber(const Json& v, const std::string& where) const {
    if (!v.is_number()) throw TypeError(where, "a number", v);
    const double d = v.get<double>();
    if (!IsFinite(d)) throw InputError(file_, fmt::format("key '{}': not finite", where));
    return d;
  }
  std::int64_t AsInt64(const Json& v, const std::string& where) const {
    if (!v.is_number_integer()) throw TypeError(where, "an integer", v);
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      throw InputError(file_, fmt::format("key '{}': out of range", where));
    }
    return v.get<std::int64_t>();
  }
  std::string AsString(const Json& v, const std::string& where) const {
    if (!v.is_string()) throw TypeError(where, "a string", v);
    return v.get<std::string>();
  }

  void RejectUnknownKeys() const {
    for (const auto& item : value_.items()) {
      if (known_.count(item.key()) == 0) {
        throw InputError(file_, fmt::format("unknown key '{}' (a typo? the known keys of {} "
                                            "are: {})",
                                            Where(item.key()),
                                            where_.empty() ? "the top level" : "'" + where_ + "'",
                                            Join({known_.begin(), known_.end()}, ", ")));
      }
    }
  }

 private:
  InputError TypeError(const std::string& where, std::string_view expected, const Json& v) const {
    return InputError(file_,
                      fmt::format("key '{}': expected {}, got {}", where, expected, TypeName(v)));
  }

  const Json& value_;
  std::string where_;
  const fs::path& file_;
  std::set<std::string> known_;
};

CameraMount ReadMount(const Json& value, const std::string& where, const fs::path& file) {
  JsonObject o(value, where, file);
  CameraMount m;
  m.x_m = o.Number("x_m");
  m.y_m = o.Number("y_m");
  m.z_m = o.Number("z_m");
  m.roll_rad = o.Number("roll_rad");
  m.pitch_rad = o.Number("pitch_rad");
  m.yaw_rad = o.Number("yaw_rad");
  o.RejectUnknownKeys();
  return m;
}

CameraInfo ReadCamera(const Json& value, const std::string& where, const fs::path& file) {
  JsonObject o(value, where, file);
  CameraInfo c;
  c.name = o.String("name");
  c.width_px = o.Int("width_px");
  c.height_px = o.Int("height_px");
  const std::string model = o.String("model");
  const std::optional<CameraModel> parsed = CameraModelFromName(model);
  if (!parsed) {
    throw InputError(file, fmt::format("key '{}': unknown camera model '{}' (known: pinhole, "
                                       "wide, omni)",
                                       o.Where("model"), model));
  }
  c.model = *parsed;
  c.fx_px = o.Number("fx_px");
  c.fy_px = o.Number("fy_px");
  c.cx_px = o.Number("cx_px");
  c.cy_px = o.Number("cy_px");
  if (const Json* d = o.Find("distortion")) {
    const std::string dw = o.Where("distortion");
    if (!d->is_array()) {
      throw InputError(file, fmt::format("key '{}': expected an array, got {}", dw, TypeName(*d)));
    }
    for (std::size_t i = 0; i < d->size(); ++i) {
      c.distortion.push_back(o.AsNumber((*d)[i], fmt::format("{}[{}]", dw, i)));
    }
  }
  c.mount = ReadMount(o.Get("mount"), o.Where("mount"), file);
  o.RejectUnknownKeys();
  return c;
}

std::size_t LineOfByte(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<std::size_t>(
                 std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
}

RunInfo ReadRunJson(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path, fs::exists(path, ec)
                               ? "not a regular file"
                               : "not found: the folder holds no logged run (no run.json)");
  }
  return ParseRunJson(ReadFileText(path), path);
}

}  // namespace

RunInfo ParseRunJson(const std::string& text, const fs::path& path) {
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte is 1-based, the byte at which parsing stopped.
    throw InputError(path, LineOfByte(text, e.byte > 0 ? e.byte - 1 : 0),
                     std::string("malformed JSON: ") + e.what());
  } catch (const Json::exception& e) {
    // out_of_range: a number too large for a double ("1e999"); it has no byte offset.
    throw InputError(path, std::string("malformed JSON: ") + e.what());
  }

  JsonObject o(root, "", path);
  // Format and version first: a newer version may have keys this reader does not know,
  // and "newer version" is the message that helps then.
  const std::string format = o.String("format");
  if (format != kLoggedRunFormat) {
    throw InputError(path,
                     fmt::format("key 'format' is '{}', expected '{}'", format, kLoggedRunFormat));
  }
  const std::int64_t version = o.Int64("version");
  if (version > kLoggedRunVersion) {
    throw InputError(path, fmt::format("format version {} is newer than this reader's ({}); "
                                       "update otsv",
                                       version, kLoggedRunVersion));
  }
  if (version < 1) throw InputError(path, fmt::format("invalid format version {}", version));

  RunInfo info;
  info.source = o.String("source");
  if (o.Find("scenario") != nullptr) info.scenario = o.String("scenario");
  if (o.Find("seed") != nullptr) info.seed = o.Int64("seed");
  info.rate_hz = o.Number("rate_hz");

  const Json& cameras = o.Get("cameras");
  if (!cameras.is_array()) {
    throw InputError(path,
                     fmt::format("key 'cameras': expected an array, got {}", TypeName(cameras)));
  }
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    info.cameras.push_back(ReadCamera(cameras[i], fmt::format("cameras[{}]", i), path));
  }

  // Free-form: its keys are the robot's, not checked here.
  if (const Json* robot = o.Find("robot")) {
    if (!robot->is_object()) {
      throw InputError(path,
                       fmt::format("key 'robot': expected an object, got {}", TypeName(*robot)));
    }
    info.robot_json = robot->dump();
  }
  if (const Json* g = o.Find("geodetic_origin")) {
    JsonObject go(*g, "geodetic_origin", path);
    GeodeticOrigin origin;
    origin.lat_deg = go.Number("lat_deg");
    origin.lon_deg = go.Number("lon_deg");
    origin.alt_m = go.Number("alt_m");
    go.RejectUnknownKeys();
    info.geodetic_origin = origin;
  }
  if (o.Find("frame_count") != nullptr) info.frame_count = o.Int64("frame_count");
  o.RejectUnknownKeys();

  std::string why;
  if (!info.Check(&why)) throw InputError(path, why);
  return info;
}

namespace {

// ---------------------------------------------------------------------------------------
// frames.csv: one line per frame

// Shortest text that parses back to the same double ({fmt}'s default), so the round trip
// is exact.
void AppendDouble(fmt::memory_buffer& out, double v) {
  fmt::format_to(std::back_inserter(out), ",{}", v);
}

void AppendEmpty(fmt::memory_buffer& out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out.push_back(',');
}

std::string FrameLine(const FrameRecord& r) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "{}", r.t_ns);
  for (const std::string& p : r.image_paths) fmt::format_to(std::back_inserter(out), ",{}", p);
  AppendDouble(out, r.odom.x_m);
  AppendDouble(out, r.odom.y_m);
  AppendDouble(out, r.odom.theta_rad);
  if (r.gt) {
    for (double v :
         {r.gt->x_m, r.gt->y_m, r.gt->z_m, r.gt->roll_rad, r.gt->pitch_rad, r.gt->yaw_rad}) {
      AppendDouble(out, v);
    }
  } else {
    AppendEmpty(out, std::size(kGtColumns));
  }
  if (r.gnss) {
    for (double v : {r.gnss->lat_deg, r.gnss->lon_deg, r.gnss->alt_m}) AppendDouble(out, v);
  } else {
    AppendEmpty(out, std::size(kGnssColumns));
  }
  out.push_back('\n');
  return fmt::to_string(out);
}

// Checks the parts of a record that do not depend on the run's files; "" when fine, else
// "column NAME: why".
std::string RecordProblem(const FrameRecord& r, const std::optional<std::int64_t>& last_t_ns) {
  if (last_t_ns && r.t_ns <= *last_t_ns) {
    return fmt::format("column t_ns: {} is not greater than the previous frame's {}", r.t_ns,
                       *last_t_ns);
  }
  const double odom[] = {r.odom.x_m, r.odom.y_m, r.odom.theta_rad};
  for (std::size_t i = 0; i < std::size(odom); ++i) {
    if (!IsFinite(odom[i]))
      return fmt::format("column {}: not finite: {}", kOdomColumns[i], odom[i]);
  }
  if (r.gt) {
    const double gt[] = {r.gt->x_m,      r.gt->y_m,       r.gt->z_m,
                         r.gt->roll_rad, r.gt->pitch_rad, r.gt->yaw_rad};
    for (std::size_t i = 0; i < std::size(gt); ++i) {
      if (!IsFinite(gt[i])) return fmt::format("column {}: not finite: {}", kGtColumns[i], gt[i]);
    }
  }
  if (r.gnss) {
    const GnssFix& g = *r.gnss;
    if (!IsFinite(g.lat_deg) || g.lat_deg < -90.0 || g.lat_deg > 90.0) {
      return fmt::format("column gnss_lat_deg: {} is not in [-90, 90]", g.lat_deg);
    }
    if (!IsFinite(g.lon_deg) || g.lon_deg < -180.0 || g.lon_deg > 180.0) {
      return fmt::format("column gnss_lon_deg: {} is not in [-180, 180]", g.lon_deg);
    }
    if (!IsFinite(g.alt_m)) return fmt::format("column gnss_alt_m: not finite: {}", g.alt_m);
  }
  return "";
}

// An image path may not leave the run folder: the run must stay self-contained so that it
// can be moved or copied as one folder.
std::string ImagePathProblem(std::string_view text) {
  const fs::path p{std::string(text)};
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) {
    return fmt::format("path '{}' must be relative to the run folder", text);
  }
  for (const fs::path& part : p) {
    if (part == "..") return fmt::format("path '{}' leaves the run folder ('..')", text);
  }
  return "";
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

// The parser of one frames.csv line; every error names the file, the line and the column.
class LineParser {
 public:
  LineParser(const fs::path& file, std::size_t line_no, const std::vector<std::string>& columns,
             const std::vector<std::string_view>& fields)
      : file_(file), line_no_(line_no), columns_(columns), fields_(fields) {}

  [[noreturn]] void Fail(std::size_t column, const std::string& why) const {
    throw InputError(file_, line_no_, fmt::format("column {}: {}", columns_[column], why));
  }

  std::string_view Field(std::size_t column) const { return fields_[column]; }
  bool Empty(std::size_t column) const { return fields_[column].empty(); }

  std::int64_t Int64(std::size_t column) const {
    const std::string_view f = fields_[column];
    if (f.empty()) Fail(column, "empty (required)");
    const std::optional<std::int64_t> v = ParseInteger<std::int64_t>(f);
    if (!v) Fail(column, fmt::format("not an integer: '{}'", f));
    return *v;
  }

  double Double(std::size_t column) const {
    const std::string_view f = fields_[column];
    if (f.empty()) Fail(column, "empty (required)");
    const std::optional<double> v = ParseNumber(f);
    if (!v) Fail(column, fmt::format("not a number: '{}'", f));
    if (!IsFinite(*v)) Fail(column, fmt::format("not a finite number: '{}'", f));
    return *v;
  }

  // A group of columns that is all empty (nullopt) or all numbers; `first` is its first
  // column, `n` its size.
  bool GroupPresent(std::size_t first, std::size_t n, std::string_view group) const {
    std::size_t empty = 0;
    for (std::size_t i = 0; i < n; ++i) empty += fields_[first + i].empty() ? 1 : 0;
    if (empty == n) return false;
    if (empty == 0) return true;
    for (std::size_t i = 0; i < n; ++i) {
      if (fields_[first + i].empty()) {
        Fail(first + i, fmt::format("empty while other {} columns are set ({} is all {} "
                                    "columns or none)",
                                    group, group, n));
      }
    }
    return true;
  }

 private:
  const fs::path& file_;
  std::size_t line_no_;
  const std::vector<std::string>& columns_;
  const std::vector<std::string_view>& fields_;
};

std::string_view StripCr(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

void CheckHeader(const fs::path& path, std::string_view header,
                 const std::vector<std::string>& columns) {
  const std::vector<std::string_view> names = SplitFields(header);
  for (std::size_t i = 0; i < std::max(names.size(), columns.size()); ++i) {
    if (i >= names.size()) {
      throw InputError(path, 1,
                       fmt::format("header lacks column '{}' (expected, from run.json's "
                                   "cameras: {})",
                                   columns[i], Join(columns, ",")));
    }
    if (i >= columns.size()) {
      throw InputError(path, 1,
                       fmt::format("header has an extra column '{}' (expected, from "
                                   "run.json's cameras: {})",
                                   names[i], Join(columns, ",")));
    }
    if (names[i] != columns[i]) {
      throw InputError(path, 1,
                       fmt::format("header column {} is '{}', expected '{}' (expected, "
                                   "from run.json's cameras: {})",
                                   i + 1, names[i], columns[i], Join(columns, ",")));
    }
  }
}

FrameRecord ParseFrameLine(const fs::path& csv_path, const fs::path& dir, std::size_t line_no,
                           std::string_view line, const std::vector<std::string>& columns,
                           std::size_t num_cameras, const ReadLoggedRunOptions& options) {
  const std::vector<std::string_view> fields = SplitFields(line);
  if (fields.size() != columns.size()) {
    const std::string detail = fields.size() < columns.size()
                                   ? fmt::format("column {} is missing", columns[fields.size()])
                                   : fmt::format("extra field after column {}", columns.back());
    throw InputError(
        csv_path, line_no,
        fmt::format("{} fields, expected {}: {}", fields.size(), columns.size(), detail));
  }
  const LineParser p(csv_path, line_no, columns, fields);
  FrameRecord r;
  std::size_t c = 0;
  r.t_ns = p.Int64(c++);
  for (std::size_t i = 0; i < num_cameras; ++i, ++c) {
    const std::string_view f = p.Field(c);
    if (f.empty()) p.Fail(c, "empty (every frame has an image from every camera)");
    if (const std::string why = ImagePathProblem(f); !why.empty()) p.Fail(c, why);
    if (options.check_image_files) {
      std::error_code ec;
      if (!fs::is_regular_file(dir / fs::path(std::string(f)), ec)) {
        p.Fail(c, fmt::format("image file not found: {}", f));
      }
    }
    r.image_paths.emplace_back(f);
  }
  r.odom.x_m = p.Double(c++);
  r.odom.y_m = p.Double(c++);
  r.odom.theta_rad = p.Double(c++);
  if (p.GroupPresent(c, std::size(kGtColumns), "ground-truth")) {
    GroundTruthPose gt;
    gt.x_m = p.Double(c);
    gt.y_m = p.Double(c + 1);
    gt.z_m = p.Double(c + 2);
    gt.roll_rad = p.Double(c + 3);
    gt.pitch_rad = p.Double(c + 4);
    gt.yaw_rad = p.Double(c + 5);
    r.gt = gt;
  }
  c += std::size(kGtColumns);
  if (p.GroupPresent(c, std::size(kGnssColumns), "GNSS")) {
    GnssFix g;
    g.lat_deg = p.Double(c);
    g.lon_deg = p.Double(c + 1);
    g.alt_m = p.Double(c + 2);
    if (g.lat_deg < -90.0 || g.lat_deg > 90.0) p.Fail(c, "not in [-90, 90]");
    if (g.lon_deg < -180.0 || g.lon_deg > 180.0) p.Fail(c + 1, "not in [-180, 180]");
    r.gnss = g;
  }
  return r;
}

}  // namespace

// -----------------------------------------------------------------------------------------
// Names and checks

std::string_view CameraModelName(CameraModel model) {
  switch (model) {
    case CameraModel::kPinhole:
      return "pinhole";
    case CameraModel::kWide:
      return "wide";
    case CameraModel::kOmni:
      return "omni";
  }
  return "pinhole";
}

std::optional<CameraModel> CameraModelFromName(std::string_view name) {
  for (CameraModel m : {CameraModel::kPinhole, CameraModel::kWide, CameraModel::kOmni}) {
    if (CameraModelName(m) == name) return m;
  }
  return std::nullopt;
}

bool CameraInfo::Check(std::string* error) const {
  if (!IsValidCameraName(name)) {
    return SetError(error, fmt::format("name '{}' must be non-empty and of [A-Za-z0-9_-] only "
                                       "(it names a CSV column and a folder)",
                                       name));
  }
  if (width_px <= 0 || height_px <= 0) {
    return SetError(error, fmt::format("camera '{}': width_px and height_px must be positive, "
                                       "got {}x{}",
                                       name, width_px, height_px));
  }
  if (!IsFinite(fx_px) || fx_px <= 0.0 || !IsFinite(fy_px) || fy_px <= 0.0) {
    return SetError(error, fmt::format("camera '{}': fx_px and fy_px must be positive, got {} "
                                       "and {}",
                                       name, fx_px, fy_px));
  }
  if (!IsFinite(cx_px) || !IsFinite(cy_px)) {
    return SetError(error, fmt::format("camera '{}': cx_px and cy_px must be finite", name));
  }
  if (!DistortionCountValid(model, distortion.size())) {
    return SetError(error, fmt::format("camera '{}': model '{}' takes {} distortion "
                                       "coefficients, got {}",
                                       name, CameraModelName(model), DistortionCountsText(model),
                                       distortion.size()));
  }
  if (!std::all_of(distortion.begin(), distortion.end(), IsFinite)) {
    return SetError(error,
                    fmt::format("camera '{}': distortion coefficients must be finite", name));
  }
  for (double v :
       {mount.x_m, mount.y_m, mount.z_m, mount.roll_rad, mount.pitch_rad, mount.yaw_rad}) {
    if (!IsFinite(v)) {
      return SetError(error, fmt::format("camera '{}': mount values must be finite", name));
    }
  }
  return true;
}

bool RunInfo::Check(std::string* error) const {
  if (source.empty()) return SetError(error, "source must not be empty");
  if (!IsFinite(rate_hz) || rate_hz <= 0.0) {
    return SetError(error, fmt::format("rate_hz must be positive, got {}", rate_hz));
  }
  if (cameras.empty()) return SetError(error, "a logged run needs at least one camera");
  std::set<std::string> names;
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    std::string why;
    if (!cameras[i].Check(&why)) return SetError(error, fmt::format("cameras[{}]: {}", i, why));
    if (!names.insert(cameras[i].name).second) {
      return SetError(
          error, fmt::format("cameras[{}]: camera name '{}' is used twice", i, cameras[i].name));
    }
  }
  try {
    if (!Json::parse(robot_json).is_object()) {
      return SetError(error, "robot must be a JSON object");
    }
  } catch (const Json::exception& e) {
    return SetError(error, std::string("robot is not valid JSON: ") + e.what());
  }
  if (geodetic_origin) {
    std::string why;
    if (!CheckLatLon(geodetic_origin->lat_deg, geodetic_origin->lon_deg, geodetic_origin->alt_m,
                     &why)) {
      return SetError(error, "geodetic_origin: " + why);
    }
  }
  if (frame_count && *frame_count < 0) {
    return SetError(error, fmt::format("frame_count must not be negative, got {}", *frame_count));
  }
  return true;
}

bool LoggedRunWriterOptions::Check(std::string* error) const {
  if (image_extension.size() < 2 || image_extension[0] != '.' ||
      !IsValidCameraName(std::string_view(image_extension).substr(1))) {
    return SetError(
        error, fmt::format("image_extension must look like '.png', got '{}'", image_extension));
  }
  return true;
}

std::vector<std::string> FramesCsvColumns(const RunInfo& info) {
  std::vector<std::string> columns{"t_ns"};
  for (const CameraInfo& c : info.cameras) columns.push_back("image_" + c.name);
  for (const char* c : kOdomColumns) columns.emplace_back(c);
  for (const char* c : kGtColumns) columns.emplace_back(c);
  for (const char* c : kGnssColumns) columns.emplace_back(c);
  return columns;
}

// -----------------------------------------------------------------------------------------
// Writer

LoggedRunWriter::LoggedRunWriter(fs::path dir, RunInfo info, LoggedRunWriterOptions options,
                                 int csv_fd, std::uint64_t csv_size)
    : dir_(std::move(dir)),
      info_(std::move(info)),
      options_(std::move(options)),
      csv_fd_(csv_fd),
      csv_size_(csv_size) {}

LoggedRunWriter::LoggedRunWriter(LoggedRunWriter&& other) noexcept
    : dir_(std::move(other.dir_)),
      info_(std::move(other.info_)),
      options_(std::move(other.options_)),
      csv_fd_(std::exchange(other.csv_fd_, -1)),
      csv_size_(other.csv_size_),
      frame_count_(other.frame_count_),
      last_t_ns_(other.last_t_ns_),
      closed_(std::exchange(other.closed_, true)) {}

LoggedRunWriter& LoggedRunWriter::operator=(LoggedRunWriter&& other) noexcept {
  if (this != &other) {
    CloseFd();
    dir_ = std::move(other.dir_);
    info_ = std::move(other.info_);
    options_ = std::move(other.options_);
    csv_fd_ = std::exchange(other.csv_fd_, -1);
    csv_size_ = other.csv_size_;
    frame_count_ = other.frame_count_;
    last_t_ns_ = other.last_t_ns_;
    closed_ = std::exchange(other.closed_, true);
  }
  return *this;
}

LoggedRunWriter::~LoggedRunWriter() { CloseFd(); }

void LoggedRunWriter::CloseFd() noexcept {
  if (csv_fd_ >= 0) {
    ::close(csv_fd_);
    csv_fd_ = -1;
  }
}

LoggedRunWriter LoggedRunWriter::Create(const fs::path& dir, const RunInfo& info,
                                        const LoggedRunWriterOptions& options) {
  const fs::path run_json = dir / kRunJsonName;
  const fs::path csv = dir / kFramesCsvName;
  std::string why;
  if (!options.Check(&why)) throw InputError(dir, "logged-run writer options: " + why);
  if (!info.Check(&why)) throw InputError(run_json, "invalid run info: " + why);

  std::error_code ec;
  for (const fs::path& marker : {run_json, csv}) {
    if (fs::exists(marker, ec) && !options.overwrite) {
      throw InputError(marker,
                       "the folder already holds a logged run; choose another folder "
                       "or overwrite it");
    }
  }
  if (options.overwrite) {
    // run.json first: it is what marks the folder as a run, so a crash in the middle of
    // this leaves no run.json describing frames that are gone.
    for (const fs::path& p : {run_json, csv, dir / kFramesDirName}) {
      fs::remove_all(p, ec);
      if (ec) throw InputError(p, "cannot remove the previous run: " + ec.message());
    }
  }
  for (const CameraInfo& c : info.cameras) {
    const fs::path camera_dir = dir / kFramesDirName / c.name;
    fs::create_directories(camera_dir, ec);
    if (ec) throw InputError(camera_dir, "cannot create folder: " + ec.message());
  }

  // frames.csv before run.json: once run.json exists, frames.csv holds at least its header.
  const std::string header = Join(FramesCsvColumns(info), ",") + "\n";
  WriteFileAtomic(csv, header);
  RunInfo started = info;
  started.frame_count.reset();
  WriteFileAtomic(run_json, RunJsonText(started));

  const int fd = ::open(csv.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) {
    throw InputError(csv, std::string("cannot open for appending: ") + std::strerror(errno));
  }
  return LoggedRunWriter(dir, std::move(started), options, fd, header.size());
}

FrameRecord LoggedRunWriter::AppendFrame(const FrameRecord& record,
                                         const std::vector<cv::Mat>& images) {
  if (closed_ || csv_fd_ < 0) {
    throw std::logic_error("LoggedRunWriter::AppendFrame after Close()");
  }
  const fs::path csv = dir_ / kFramesCsvName;
  const auto fail = [&](const std::string& why) {
    return InputError(csv, fmt::format("frame {} (t_ns {}): {}", frame_count_, record.t_ns, why));
  };
  if (images.size() != info_.cameras.size()) {
    throw fail(fmt::format("{} images given for {} cameras", images.size(), info_.cameras.size()));
  }
  for (std::size_t i = 0; i < images.size(); ++i) {
    const CameraInfo& c = info_.cameras[i];
    const cv::Mat& im = images[i];
    if (im.empty() || im.depth() != CV_8U || (im.channels() != 1 && im.channels() != 3)) {
      throw fail(fmt::format("camera '{}': image must be 8-bit grey or BGR, got OpenCV type {}",
                             c.name, im.empty() ? -1 : im.type()));
    }
    if (im.cols != c.width_px || im.rows != c.height_px) {
      throw fail(fmt::format("camera '{}': image is {}x{} pixels, run.json says {}x{}", c.name,
                             im.cols, im.rows, c.width_px, c.height_px));
    }
  }
  if (const std::string why = RecordProblem(record, last_t_ns_); !why.empty()) throw fail(why);

  FrameRecord out = record;
  out.image_paths.clear();
  // Images first, each atomically: a line in frames.csv is only ever written after every
  // image it names is complete under its final name.
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string relative =
        fmt::format("{}/{}/{:06d}{}", kFramesDirName, info_.cameras[i].name, frame_count_,
                    options_.image_extension);
    image::WriteImage(dir_ / relative, images[i]);
    out.image_paths.push_back(relative);
  }

  // One write(2) of the whole line on an O_APPEND descriptor, no user-space buffer: once it
  // returns, the line is the kernel's and survives the process being killed.
  const std::string line = FrameLine(out);
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(csv_fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string reason = n < 0 ? std::strerror(errno) : "no progress";
      // Take back a partial line, so that the next append does not glue onto it.
      const bool restored = ::ftruncate(csv_fd_, static_cast<off_t>(csv_size_)) == 0;
      throw WriteError(csv, fmt::format("frame {} (t_ns {}): append failed ({}){}", frame_count_, record.t_ns, reason,
                                        restored ? "" : "; frames.csv may end in a partial line"));
    }
    done += static_cast<std::size_t>(n);
  }
  csv_size_ += line.size();
  ++frame_count_;
  last_t_ns_ = record.t_ns;
  return out;
}

void LoggedRunWriter::Close() {
  if (closed_) return;
  const fs::path csv = dir_ / kFramesCsvName;
  if (csv_fd_ >= 0) {
    const bool synced = ::fsync(csv_fd_) == 0;
    const int err = errno;
    CloseFd();
    if (!synced) throw WriteError(csv, std::string("sync failed: ") + std::strerror(err));
  }
  info_.frame_count = frame_count_;
  WriteFileAtomic(dir_ / kRunJsonName, RunJsonText(info_));
  closed_ = true;
}

// -----------------------------------------------------------------------------------------
// Reader

LoggedRun ReadLoggedRun(const fs::path& dir, const ReadLoggedRunOptions& options) {
  const RunInfo info = ReadRunJson(dir / kRunJsonName);
  const fs::path csv = dir / kFramesCsvName;
  std::error_code ec;
  if (!fs::is_regular_file(csv, ec)) {
    throw InputError(csv, fs::exists(csv, ec) ? "not a regular file" : "not found");
  }
  return ParseLoggedRun(dir, info, ReadFileText(csv), options);
}

LoggedRun ParseLoggedRun(const fs::path& dir, const RunInfo& info, const std::string& text,
                         const ReadLoggedRunOptions& options) {
  LoggedRun run;
  run.dir = dir;
  run.info = info;
  const fs::path csv = dir / kFramesCsvName;
  if (text.empty()) throw InputError(csv, "empty: expected the header line");

  const std::vector<std::string> columns = FramesCsvColumns(run.info);
  std::size_t pos = text.find('\n');
  // The header is written atomically with the file, so it is never cut off; a file that
  // is only a header without '\n' (made by hand) is read as such.
  CheckHeader(csv, StripCr(std::string_view(text).substr(0, pos)), columns);

  std::size_t line_no = 1;
  std::size_t previous_line = 0;
  while (pos != std::string::npos && pos + 1 < text.size()) {
    const std::size_t start = pos + 1;
    pos = text.find('\n', start);
    ++line_no;
    if (pos == std::string::npos) {
      // The writer ends every line with '\n' in the same write(2) as the line: a last line
      // without one is a write that a crash cut off. Drop it; all before it is whole.
      run.truncated_tail = true;
      run.warnings.push_back(
          fmt::format("{}:{}: last line has no end-of-line (a write cut off by a crash?); dropped, "
                      "{} complete frames kept",
                      csv.string(), line_no, run.frames.size()));
      break;
    }
    const std::string_view line = StripCr(std::string_view(text).substr(start, pos - start));
    FrameRecord r =
        ParseFrameLine(csv, dir, line_no, line, columns, run.info.cameras.size(), options);
    if (!run.frames.empty() && r.t_ns <= run.frames.back().t_ns) {
      throw InputError(csv, line_no,
                       fmt::format("column t_ns: {} is not greater than the previous frame's "
                                   "{} (line {})",
                                   r.t_ns, run.frames.back().t_ns, previous_line));
    }
    previous_line = line_no;
    run.frames.push_back(std::move(r));
  }

  run.cut_short = run.truncated_tail || !run.info.frame_count;
  if (run.info.frame_count &&
      *run.info.frame_count != static_cast<std::int64_t>(run.frames.size())) {
    throw InputError(dir / kRunJsonName,
                     fmt::format("frame_count is {} but frames.csv holds {} complete frames{} "
                                 "(frames lost after the run was closed; remove frame_count "
                                 "from a run shortened on purpose)",
                                 *run.info.frame_count, run.frames.size(),
                                 run.truncated_tail ? " and a cut-off line" : ""));
  }
  return run;
}

fs::path FrameImagePath(const LoggedRun& run, std::size_t frame_index, std::size_t camera_index) {
  if (frame_index >= run.frames.size()) {
    throw std::out_of_range(
        fmt::format("frame index {} outside the run's {} frames", frame_index, run.frames.size()));
  }
  const FrameRecord& frame = run.frames[frame_index];
  if (camera_index >= run.info.cameras.size() || camera_index >= frame.image_paths.size()) {
    throw std::out_of_range(fmt::format("camera index {} outside the run's {} cameras",
                                        camera_index, run.info.cameras.size()));
  }
  return run.dir / fs::path(frame.image_paths[camera_index]);
}

cv::Mat LoadFrameImage(const LoggedRun& run, std::size_t frame_index, std::size_t camera_index,
                       image::ColorMode mode) {
  const fs::path path = FrameImagePath(run, frame_index, camera_index);
  const CameraInfo& camera = run.info.cameras[camera_index];
  return image::ReadImageOfSize(path, cv::Size(camera.width_px, camera.height_px), mode);
}

}  // namespace otsv::io
