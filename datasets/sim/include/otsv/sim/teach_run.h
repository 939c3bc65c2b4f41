#pragma once

// `otsv sim render`: drives a scenario's teleoperation script in closed loop and records
// the run in the logged-run format (otsv/io/logged_run.h): the robot's odometry, its true
// pose and the rendered frames, exactly as the runner records a real teach run.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

namespace otsv::sim {

struct TeachRunOptions {
  std::string scenario = "lab";
  std::uint32_t seed = 1;
  int width_px = 320;
  int height_px = 240;
  // "pinhole" (the scenario's field of view) or "wide" (110 degrees, equidistant fisheye).
  std::string camera = "pinhole";
  // A stereo pair (cameras "left" and "right", see SessionOptions), exposed this many
  // frames apart (0..1).
  bool stereo = false;
  // Photo textures (SessionOptions::textures_dir); empty: procedural only.
  std::string textures_dir;
  double stereo_lag_frames = 0.0;
  // Stop after this many frames; 0: when the teleoperation script ends.
  int max_frames = 0;
  // Replace an existing run in the output folder.
  bool overwrite = false;
  // The frames' image format, as io::LoggedRunWriterOptions::image_extension.
  std::string image_extension = ".png";
  std::ostream* progress = nullptr;  // "[i/N]" lines; null for none

  bool Check(std::string* error) const;
};

struct TeachRunResult {
  int frames = 0;
  double duration_s = 0;       // simulated time
  double path_length_m = 0;    // true distance driven
  double render_fps = 0;       // camera images rendered (and read back) per second of wall time
};

TeachRunResult RenderTeachRun(const TeachRunOptions& options, const std::filesystem::path& out_dir);

}  // namespace otsv::sim
