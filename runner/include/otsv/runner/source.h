#pragma once

// One source interface for every way frames arrive (live cameras, a video file, an image
// folder, a logged run, the simulator in closed loop), so that live cameras and playback run
// the same pipeline. Each source paces itself (a camera by its exposure, playback by the
// recorded or nominal times, on absolute deadlines); the pipeline's capture thread calls
// Read() in a loop.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "otsv/io/logged_run.h"
#include "otsv/runner/clock.h"
#include "otsv/runner/types.h"

namespace otsv::runner {

enum class ReadStatus {
  kFrame,  // *frame holds the next frame
  kEnd,    // no more frames (end of a file, folder, run or teleoperation script)
  kError,  // no frame this time (a camera gone, a corrupt file); *error says why. The
           // pipeline stops the robot and calls Read() again: a source may recover.
};

class Source {
 public:
  virtual ~Source() = default;
  // Blocks until the next frame is due and fills images, t_s and what the source knows of
  // odometry, ground truth, GNSS and the operator. seq and capture_ns are the pipeline's.
  virtual ReadStatus Read(Frame* frame, std::string* error) = 0;
  // run.json of the recorded run: the cameras (names, sizes, nominal intrinsics), rate, ...
  virtual io::RunInfo Info() const = 0;
};

// A logged run (otsv/io/logged_run.h) played at its recorded rate (frame times relative to
// the first), or as fast as the pipeline takes them with `fast`. Odometry, ground truth and
// GNSS come from frames.csv. Throws InputError for a run its reader rejects; a frame image
// that fails to load is a kError naming the file.
std::unique_ptr<Source> MakeLoggedRunSource(const std::filesystem::path& dir, bool fast,
                                            const Clock* clock);

// The images of a folder in file-name order (otsv/datasets/image_files.h) at rate_hz, or as
// fast as taken; every image must have the first one's size. hfov_deg gives the nominal
// intrinsics of run.json. Throws InputError when the folder holds no image.
std::unique_ptr<Source> MakeImageFolderSource(const std::filesystem::path& dir, double rate_hz, bool fast,
                                              double hfov_deg, const Clock* clock);

struct VideoSourceOptions {
  // A video file, or V4L2 devices ("/dev/video0", or an index "0"); a second device makes a
  // stereo pair ("left", "right"), grabbed together and then decoded.
  std::vector<std::string> devices;
  bool is_file = false;
  int width_px = 320;   // asked of a camera (it may choose another; the first frame tells)
  int height_px = 240;
  double rate_hz = 30.0;
  double hfov_deg = 60.0;  // nominal intrinsics for run.json (uncalibrated webcams)
  // A camera that gives no frame is reopened at most this often.
  double reopen_interval_s = 0.5;
};

// cv::VideoCapture. A file that ends is kEnd; a camera that gives no frame (unplugged,
// driver error) is kError, and the source tries to reopen it. Throws InputError when a
// device or file cannot be opened at all.
std::unique_ptr<Source> MakeVideoSource(const VideoSourceOptions& options, const Clock* clock);

// Nominal pinhole intrinsics for an uncalibrated camera of this size and horizontal field
// of view.
io::CameraInfo NominalCamera(const std::string& name, int width_px, int height_px, double hfov_deg);

}  // namespace otsv::runner
