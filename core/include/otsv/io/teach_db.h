#pragma once

// The teach database of funnel-lane path following (Sec. 3.3): what a teach run leaves for
// the replays. One file, written atomically (otsv/base/atomic_file.h), so a crash leaves
// either the previous database or the new one, never a mixture.
//
// Per segment (a constant amount of travel time of the teach run): its first image (8-bit
// grey; the features' grey-level patterns are cut from it; see below), every feature that
// survived tracking through the segment with its position in the first image and in the
// last (milestone) image, and the segment's odometry: its length, its heading change, the
// largest heading variation within it, and a profile of distance, heading and speed per
// teach frame, from which a replay takes its desired odometry heading (Eq. 3.1) and its
// speed (slower in turns, Sec. 3.4.3).
//
// Where we differ from the text: Sec. 3.3 stores each feature's grey-level pattern; we store
// the segment's whole first image instead (a 320x240 image is 77 kB), because pyramidal KLT
// needs the surroundings of a pattern at its coarse levels to bridge the offsets of a
// replay (a 7x7 window at level 3 covers 56x56 pixels of the original).
//
// File layout (little-endian):
//   "OTSVTEACH\n"                     10 bytes, the magic
//   u32 version                       kTeachDbVersion
//   u64 n                             length of the header
//   n bytes of JSON                   everything but the images (see teach_db.cc for keys)
//   for each segment: width*height bytes, its first image, row by row
//   u32 CRC-32 (IEEE) of every byte before it
// A reader refuses a wrong magic, a newer version, a truncated file, a bad checksum and a
// header that misses or mistypes a key, each with an InputError naming the file.

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::io {

inline constexpr std::uint32_t kTeachDbVersion = 1;

struct TaughtFeature {
  cv::Point2f first_px;      // in the segment's first image
  cv::Point2f milestone_px;  // in its last image
};

// The teach run's odometry at one frame of a segment, relative to the segment's start.
struct TeachSample {
  double distance_m = 0.0;  // path length driven since the segment's first frame
  double heading_rad = 0.0;  // odometry heading minus the heading at the first frame
  double speed_mps = 0.0;    // driving speed there
};

struct TeachSegment {
  std::int64_t first_frame = 0;  // indices into the teach run's frames
  std::int64_t last_frame = 0;
  double duration_s = 0.0;
  double length_m = 0.0;             // odometry path length of the segment
  double heading_change_rad = 0.0;   // odometry heading at the end minus at the start
  double max_heading_variation_rad = 0.0;  // max |heading - heading at the start|
  std::vector<TeachSample> profile;  // one per teach frame, first to last
  std::vector<TaughtFeature> features;
  cv::Mat first_image;               // CV_8UC1, the database's size
};

struct TeachDatabase {
  int width_px = 0;
  int height_px = 0;
  // The principal point the feature coordinates u are taken from (Sec. 3.1); for an
  // uncalibrated webcam the image centre.
  double cx_px = 0.0;
  double cy_px = 0.0;
  double rate_hz = 0.0;
  std::string camera;      // the teach run's camera name
  std::string source_run;  // where the teach run came from (a folder, "sim:lab", ...)
  std::vector<TeachSegment> segments;

  bool Check(std::string* error) const;
};

// Writes atomically; throws InputError naming the path on an invalid database or a failed
// write (the previous file, if any, is left intact).
void WriteTeachDatabase(const std::filesystem::path& path, const TeachDatabase& db);

// Reads and checks a database; throws InputError naming the file and the fault.
TeachDatabase ReadTeachDatabase(const std::filesystem::path& path);
// The same from the file's bytes; `path` names it in errors.
TeachDatabase ParseTeachDatabase(std::string_view bytes, const std::filesystem::path& path);

}  // namespace otsv::io
