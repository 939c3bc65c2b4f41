#include "otsv/io/teach_db.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"

namespace otsv::io {
namespace {

using Json = nlohmann::json;

constexpr std::string_view kMagic = "OTSVTEACH\n";

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32).
std::uint32_t Crc32(const unsigned char* data, std::size_t n) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

template <typename T>
void AppendLe(std::string* out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out->push_back(static_cast<char>((static_cast<std::uint64_t>(value) >> (8 * i)) & 0xFFu));
  }
}

template <typename T>
T ReadLe(const unsigned char* p) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return static_cast<T>(v);
}

Json PointJson(const cv::Point2f& p) { return Json::array({p.x, p.y}); }

// Header parsing with the JSON path of each value in errors.
class HeaderReader {
 public:
  explicit HeaderReader(const std::filesystem::path& file) : file_(file) {}
  [[noreturn]] void Fail(const std::string& path, const std::string& why) const {
    throw InputError(file_, "header: " + path + ": " + why);
  }
  const Json& Get(const Json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object()) Fail(path, "an object expected");
    const auto it = obj.find(key);
    if (it == obj.end()) Fail(path.empty() ? key : path + "." + key, "missing");
    return *it;
  }
  double Number(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = Get(obj, path, key);
    const std::string p = path.empty() ? key : path + "." + key;
    if (!v.is_number()) Fail(p, "a number expected");
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(p, "not finite");
    return x;
  }
  std::int64_t Integer(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = Get(obj, path, key);
    if (!v.is_number_integer()) Fail(path.empty() ? key : path + "." + key, "an integer expected");
    return v.get<std::int64_t>();
  }
  std::string String(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = Get(obj, path, key);
    if (!v.is_string()) Fail(path.empty() ? key : path + "." + key, "a string expected");
    return v.get<std::string>();
  }
  const Json& Array(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = Get(obj, path, key);
    if (!v.is_array()) Fail(path.empty() ? key : path + "." + key, "an array expected");
    return v;
  }
  cv::Point2f Point(const Json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
      Fail(path, "[x, y] expected");
    }
    const cv::Point2f p(v[0].get<float>(), v[1].get<float>());
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) Fail(path, "not finite");
    return p;
  }

 private:
  std::filesystem::path file_;
};

}  // namespace

bool TeachDatabase::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    return fail("image size must be 16..8192 px");
  }
  if (!std::isfinite(cx_px) || !std::isfinite(cy_px)) return fail("principal point not finite");
  if (!(rate_hz > 0)) return fail("rate_hz must be > 0");
  if (segments.empty()) return fail("no segments");
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const TeachSegment& g = segments[s];
    const std::string where = fmt::format("segments[{}]", s);
    if (g.first_image.type() != CV_8UC1 || g.first_image.cols != width_px ||
        g.first_image.rows != height_px) {
      return fail(where + ": first image must be 8-bit grey of the database's size");
    }
    if (g.last_frame < g.first_frame) return fail(where + ": last_frame before first_frame");
    if (g.profile.empty()) return fail(where + ": empty odometry profile");
    for (double v : {g.duration_s, g.length_m, g.heading_change_rad, g.max_heading_variation_rad}) {
      if (!std::isfinite(v)) return fail(where + ": odometry not finite");
    }
    for (const TeachSample& p : g.profile) {
      if (!std::isfinite(p.distance_m) || !std::isfinite(p.heading_rad) || !std::isfinite(p.speed_mps)) {
        return fail(where + ": profile not finite");
      }
    }
    for (const TaughtFeature& f : g.features) {
      if (!std::isfinite(f.first_px.x) || !std::isfinite(f.first_px.y) ||
          !std::isfinite(f.milestone_px.x) || !std::isfinite(f.milestone_px.y)) {
        return fail(where + ": feature position not finite");
      }
    }
  }
  return true;
}

void WriteTeachDatabase(const std::filesystem::path& path, const TeachDatabase& db) {
  std::string error;
  if (!db.Check(&error)) throw InputError(path, "invalid teach database: " + error);
  Json header = {{"width_px", db.width_px}, {"height_px", db.height_px}, {"cx_px", db.cx_px},
                 {"cy_px", db.cy_px},       {"rate_hz", db.rate_hz},     {"camera", db.camera},
                 {"source_run", db.source_run}};
  Json segments = Json::array();
  for (const TeachSegment& g : db.segments) {
    Json features = Json::array();
    for (const TaughtFeature& f : g.features) {
      features.push_back({{"first_px", PointJson(f.first_px)}, {"milestone_px", PointJson(f.milestone_px)}});
    }
    Json profile = Json::array();
    for (const TeachSample& p : g.profile) profile.push_back({p.distance_m, p.heading_rad, p.speed_mps});
    segments.push_back({{"first_frame", g.first_frame},
                        {"last_frame", g.last_frame},
                        {"duration_s", g.duration_s},
                        {"length_m", g.length_m},
                        {"heading_change_rad", g.heading_change_rad},
                        {"max_heading_variation_rad", g.max_heading_variation_rad},
                        {"profile", profile},
                        {"features", features}});
  }
  header["segments"] = segments;
  const std::string text = header.dump();

  std::string bytes(kMagic);
  AppendLe<std::uint32_t>(&bytes, kTeachDbVersion);
  AppendLe<std::uint64_t>(&bytes, text.size());
  bytes += text;
  for (const TeachSegment& g : db.segments) {
    for (int r = 0; r < g.first_image.rows; ++r) {
      bytes.append(g.first_image.ptr<char>(r), static_cast<std::size_t>(g.first_image.cols));
    }
  }
  AppendLe<std::uint32_t>(&bytes, Crc32(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()));
  WriteFileAtomic(path, bytes);
}

TeachDatabase ReadTeachDatabase(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open teach database: ") + std::strerror(errno));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "read error in teach database");
  return ParseTeachDatabase(bytes, path);
}

TeachDatabase ParseTeachDatabase(std::string_view bytes, const std::filesystem::path& path) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t fixed = kMagic.size() + 4 + 8;
  if (bytes.size() < kMagic.size() || std::string_view(bytes).substr(0, kMagic.size()) != kMagic) {
    throw InputError(path, "not a teach database (no OTSVTEACH magic)");
  }
  if (bytes.size() < fixed + 4) throw InputError(path, "truncated teach database (header cut off)");
  const auto version = ReadLe<std::uint32_t>(data + kMagic.size());
  if (version > kTeachDbVersion || version == 0) {
    throw InputError(path, fmt::format("teach database version {} is not supported (this reader: {}); "
                                       "teach the path again with this version",
                                       version, kTeachDbVersion));
  }
  const auto n = ReadLe<std::uint64_t>(data + kMagic.size() + 4);
  if (n > bytes.size() - fixed - 4) throw InputError(path, "truncated teach database (header cut off)");
  Json header;
  try {
    header = Json::parse(bytes.substr(fixed, static_cast<std::size_t>(n)));
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for "1e999"
    throw InputError(path, std::string("header: malformed JSON: ") + e.what());
  }
  HeaderReader h(path);
  TeachDatabase db;
  // Checked before the cast to int, which would turn 2^32 + 16 into an accepted 16.
  const std::int64_t width_px = h.Integer(header, "", "width_px");
  const std::int64_t height_px = h.Integer(header, "", "height_px");
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    h.Fail("width_px", "image size must be 16..8192 px");
  }
  db.width_px = static_cast<int>(width_px);
  db.height_px = static_cast<int>(height_px);
  db.cx_px = h.Number(header, "", "cx_px");
  db.cy_px = h.Number(header, "", "cy_px");
  db.rate_hz = h.Number(header, "", "rate_hz");
  db.camera = h.String(header, "", "camera");
  db.source_run = h.String(header, "", "source_run");
  const Json& segments = h.Array(header, "", "segments");
  const std::size_t image_bytes = static_cast<std::size_t>(db.width_px) * db.height_px;
  const std::size_t expected = fixed + n + segments.size() * image_bytes + 4;
  if (bytes.size() < expected) {
    throw InputError(path, fmt::format("truncated teach database: {} bytes, {} expected", bytes.size(), expected));
  }
  if (bytes.size() > expected) {
    throw InputError(path, fmt::format("teach database has {} trailing bytes", bytes.size() - expected));
  }
  if (Crc32(data, expected - 4) != ReadLe<std::uint32_t>(data + expected - 4)) {
    throw InputError(path, "teach database is damaged (checksum mismatch)");
  }
  std::size_t offset = fixed + n;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const std::string p = fmt::format("segments[{}]", s);
    const Json& j = segments[s];
    TeachSegment g;
    g.first_frame = h.Integer(j, p, "first_frame");
    g.last_frame = h.Integer(j, p, "last_frame");
    g.duration_s = h.Number(j, p, "duration_s");
    g.length_m = h.Number(j, p, "length_m");
    g.heading_change_rad = h.Number(j, p, "heading_change_rad");
    g.max_heading_variation_rad = h.Number(j, p, "max_heading_variation_rad");
    const Json& profile = h.Array(j, p, "profile");
    for (std::size_t k = 0; k < profile.size(); ++k) {
      const Json& e = profile[k];
      const std::string pk = fmt::format("{}.profile[{}]", p, k);
      if (!e.is_array() || e.size() != 3 || !e[0].is_number() || !e[1].is_number() || !e[2].is_number()) {
        h.Fail(pk, "[distance_m, heading_rad, speed_mps] expected");
      }
      g.profile.push_back({e[0].get<double>(), e[1].get<double>(), e[2].get<double>()});
    }
    const Json& features = h.Array(j, p, "features");
    for (std::size_t k = 0; k < features.size(); ++k) {
      const std::string pk = fmt::format("{}.features[{}]", p, k);
      TaughtFeature f;
      f.first_px = h.Point(h.Get(features[k], pk, "first_px"), pk + ".first_px");
      f.milestone_px = h.Point(h.Get(features[k], pk, "milestone_px"), pk + ".milestone_px");
      g.features.push_back(f);
    }
    g.first_image = cv::Mat(db.height_px, db.width_px, CV_8UC1);
    std::memcpy(g.first_image.data, data + offset, image_bytes);
    offset += image_bytes;
    db.segments.push_back(std::move(g));
  }
  std::string error;
  if (!db.Check(&error)) throw InputError(path, error);
  return db;
}

}  // namespace otsv::io
