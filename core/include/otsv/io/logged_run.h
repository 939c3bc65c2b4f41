#pragma once

// The logged-run format: what the simulator writes (`otsv sim render`), what the robot
// runner records and what `otsv eval pathfollow --runs` reads. One writer and one reader,
// shared by all of them; datasets/README.md describes the files byte by byte.
//
// A run is a folder:
//   run.json     format name and version, source, cameras (intrinsics, mount), robot, ...
//   frames.csv   header line, then one line per frame: t_ns, one image path per camera,
//                odometry, optional ground truth, optional GNSS
//   frames/<camera>/NNNNNN.<ext>   the images, one per camera and frame
//
// Crash safety: the writer writes a frame's images first (each to a temporary name, then
// renamed), then appends the frame's complete line, ending in '\n', with one write(2).
// A run killed at any moment therefore reads back up to its last complete frame: the
// reader drops a final line without its '\n' as a cut-off write (LoggedRun::truncated_tail)
// and rejects every other fault with an InputError naming "frames.csv:LINE" and the column.

#include <opencv2/core/mat.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/base/pose.h"
#include "otsv/image/image_io.h"

namespace otsv::io {

// run.json's "format" and "version". The version grows when a reader of the old version
// would misread a new run; a reader refuses a version newer than its own.
inline constexpr std::string_view kLoggedRunFormat = "otsv-logged-run";
inline constexpr int kLoggedRunVersion = 1;

inline constexpr std::string_view kRunJsonName = "run.json";
inline constexpr std::string_view kFramesCsvName = "frames.csv";
inline constexpr std::string_view kFramesDirName = "frames";

// The projection model a camera's intrinsics and distortion coefficients belong to.
enum class CameraModel {
  kPinhole,  // "pinhole": OpenCV's standard model; distortion 0, 4, 5, 8, 12 or 14 coeffs
             // (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1..s4[, tx, ty]]]]), as cv::undistort
  kWide,     // "wide": OpenCV's fisheye (equidistant) model; distortion 0 or 4 coeffs
             // (k1..k4), as cv::fisheye
  kOmni,     // "omni": Mei's unified omnidirectional model; distortion 0 or 5 coeffs
             // (xi, k1, k2, p1, p2), as cv::omnidir
};

// "pinhole", "wide", "omni".
std::string_view CameraModelName(CameraModel model);
// The model of a name, or nullopt for an unknown name.
std::optional<CameraModel> CameraModelFromName(std::string_view name);

// Where a camera sits on the robot: robot_from_camera, a translation in the robot frame
// (x forward, y left, z up, metres) and roll, pitch, yaw (radians, applied as
// R = Rz(yaw) * Ry(pitch) * Rx(roll)) of the camera's body frame.
using CameraMount = PoseRpy;

struct CameraInfo {
  // [A-Za-z0-9_-]+, unique within a run: names the column image_<name> and the folder
  // frames/<name>/.
  std::string name;
  int width_px = 0;
  int height_px = 0;
  CameraModel model = CameraModel::kPinhole;
  // Intrinsics in pixels; for the project's uncalibrated webcams these may be nominal
  // (e.g. from the field of view) with an empty distortion.
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  // Coefficients of `model` (see CameraModel); empty when unknown or none.
  std::vector<double> distortion;
  CameraMount mount;

  bool Check(std::string* error) const;
};

// The world point that the local metric frame of GNSS and ground truth starts from.
struct GeodeticOrigin {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
};

// Everything in run.json.
struct RunInfo {
  // Where the frames came from: "sim", "camera", a data set name, ... Not empty.
  std::string source = "sim";
  // The simulator scenario or a free description; may be empty.
  std::string scenario;
  // The simulator's seed; 0 where there is none (a real robot).
  std::int64_t seed = 0;
  // The nominal frame rate; the true times are each frame's t_ns.
  double rate_hz = 10.0;
  // At least one.
  std::vector<CameraInfo> cameras;
  // Free-form JSON object text (max speeds, wheel base, ...), kept as JSON because its
  // keys belong to the robot, not to this format. The reader gives it back compact and
  // with sorted keys (nlohmann::json::dump()).
  std::string robot_json = "{}";
  std::optional<GeodeticOrigin> geodetic_origin;
  // Written by LoggedRunWriter::Close(): the number of frames of a run that ended cleanly.
  // Absent in a run that is still being written or was killed. Ignored by the writer's
  // Create().
  std::optional<std::int64_t> frame_count;

  bool Check(std::string* error) const;
};

// The robot's own dead-reckoning pose in its odometry frame.
using OdometryPose = Pose2;

// Ground truth world_from_robot (simulator, motion capture): translation in metres and
// roll, pitch, yaw as in CameraMount.
using GroundTruthPose = PoseRpy;

// A GNSS fix (WGS-84).
struct GnssFix {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;
};

// One line of frames.csv.
struct FrameRecord {
  std::int64_t t_ns = 0;
  // One per camera, in RunInfo::cameras order, relative to the run folder with '/'
  // separators ("frames/left/000123.png"). Filled in by LoggedRunWriter::AppendFrame.
  std::vector<std::string> image_paths;
  OdometryPose odom;
  std::optional<GroundTruthPose> gt;  // none for a real robot
  std::optional<GnssFix> gnss;        // none without a receiver or without a fix
};

// The columns of frames.csv for a run's cameras, in order: t_ns, image_<camera>...,
// odom_x_m, odom_y_m, odom_theta_rad, gt_x_m, gt_y_m, gt_z_m, gt_roll_rad, gt_pitch_rad,
// gt_yaw_rad, gnss_lat_deg, gnss_lon_deg, gnss_alt_m.
std::vector<std::string> FramesCsvColumns(const RunInfo& info);

struct LoggedRunWriterOptions {
  // Replace a run already in the folder (its run.json, frames.csv and frames/ are removed
  // first; nothing else in the folder is touched). Off, Create() refuses such a folder.
  bool overwrite = false;
  // The image format, by extension. PNG is lossless, so what the reader loads is what the
  // camera gave; ".jpg" trades that for a tenth of the disk on long real runs.
  std::string image_extension = ".png";

  bool Check(std::string* error) const;
};

// Writes a run. Not thread-safe: one thread appends frames.
//
//   auto writer = LoggedRunWriter::Create(dir, info);
//   for (...) writer.AppendFrame(record, {left_image, right_image});
//   writer.Close();
//
// Every fault (an invalid RunInfo, a frame the reader would reject, a failed write) throws
// InputError, so the writer never leaves a run that its reader refuses.
class LoggedRunWriter {
 public:
  // Creates `dir` (and parents) when missing, frames/<camera>/ for each camera, frames.csv
  // holding only its header, and then run.json (without frame_count), each atomically.
  // Throws InputError when `info` or `options` is invalid, or when `dir` already holds a
  // run.json or frames.csv and options.overwrite is off.
  static LoggedRunWriter Create(const std::filesystem::path& dir, const RunInfo& info,
                                const LoggedRunWriterOptions& options = {});

  LoggedRunWriter(LoggedRunWriter&& other) noexcept;
  LoggedRunWriter& operator=(LoggedRunWriter&& other) noexcept;
  LoggedRunWriter(const LoggedRunWriter&) = delete;
  LoggedRunWriter& operator=(const LoggedRunWriter&) = delete;
  // Closes frames.csv without Close()'s run.json update: the run reads back as one that
  // was cut off (no frame_count), which is what it is.
  ~LoggedRunWriter();

  // Writes images[i] (8-bit grey or BGR, of camera i's size) to
  // frames/<camera i>/<frame index, 6 digits><extension>, then appends the frame's line
  // and hands it to the OS (a killed process loses nothing already appended). The record's
  // image_paths are ignored and replaced by the written paths; the written record is
  // returned. Throws InputError (naming frames.csv and the frame) when the images do not
  // match the cameras, t_ns does not increase or a pose is not finite, and WriteError (an
  // InputError) when a write fails (disk full); the run is left as it was before the call,
  // apart from image files no line refers to.
  FrameRecord AppendFrame(const FrameRecord& record, const std::vector<cv::Mat>& images);

  // Syncs and closes frames.csv, then rewrites run.json with frame_count. Calling it twice
  // is harmless; appending after it is a programmer error (std::logic_error).
  void Close();

  const std::filesystem::path& dir() const { return dir_; }
  const RunInfo& info() const { return info_; }
  std::int64_t frame_count() const { return frame_count_; }

 private:
  LoggedRunWriter(std::filesystem::path dir, RunInfo info, LoggedRunWriterOptions options,
                  int csv_fd, std::uint64_t csv_size);
  void CloseFd() noexcept;

  std::filesystem::path dir_;
  RunInfo info_;
  LoggedRunWriterOptions options_;
  int csv_fd_ = -1;
  std::uint64_t csv_size_ = 0;  // bytes of frames.csv known to be complete lines
  std::int64_t frame_count_ = 0;
  std::optional<std::int64_t> last_t_ns_;
  bool closed_ = false;
};

struct ReadLoggedRunOptions {
  // Check that every image a line names exists as a regular file (one stat per image).
  bool check_image_files = true;
};

// A run as read back.
struct LoggedRun {
  std::filesystem::path dir;
  RunInfo info;
  std::vector<FrameRecord> frames;
  // The last line of frames.csv lacked its '\n' (a write cut off by a crash) and was
  // dropped; one of `warnings` says so.
  bool truncated_tail = false;
  // The run did not end cleanly: run.json has no frame_count (the writer was never closed:
  // the recording process was killed or crashed, or is still writing), or the tail was cut
  // off. Its frames up to the last complete line are whole.
  bool cut_short = false;
  // "FILE:LINE: why" for each thing tolerated.
  std::vector<std::string> warnings;
};

// Reads and checks a whole run (run.json and frames.csv; images only for existence).
// Throws InputError naming the file, and for frames.csv the line and column, on any fault:
// a missing or malformed run.json, an unknown key in it (anywhere but inside "robot"), a
// format or newer version it does not know, a header that does not match the cameras, a
// complete line with the wrong field count, a non-numeric or non-finite value, a partly
// filled ground truth or GNSS group, a t_ns not greater than the previous one, an image
// path that escapes the run folder or names no file, or a frame_count in run.json that
// differs from the number of complete lines.
LoggedRun ReadLoggedRun(const std::filesystem::path& dir, const ReadLoggedRunOptions& options = {});

// The two halves of ReadLoggedRun, from text already read: run.json's text (`path` names
// it in errors), and frames.csv's text checked against `info` as the run in `dir` (image
// files are looked up there when options.check_image_files). Same errors as ReadLoggedRun.
RunInfo ParseRunJson(const std::string& text, const std::filesystem::path& path);
LoggedRun ParseLoggedRun(const std::filesystem::path& dir, const RunInfo& info,
                         const std::string& frames_csv_text,
                         const ReadLoggedRunOptions& options = {});

// The absolute path of frame `frame_index`'s image from camera `camera_index`.
// Throws std::out_of_range for an index outside the run.
std::filesystem::path FrameImagePath(const LoggedRun& run, std::size_t frame_index,
                                     std::size_t camera_index);

// Loads that image; throws InputError naming the file when it is missing, corrupt or not
// of the camera's size, std::out_of_range for an index outside the run.
cv::Mat LoadFrameImage(const LoggedRun& run, std::size_t frame_index, std::size_t camera_index,
                       image::ColorMode mode = image::ColorMode::kGray);

}  // namespace otsv::io
