#pragma once

// The simulator's door database (`otsv sim doors-db`): random single images of doors in
// many styles and poses from a low camera, 30 cm above the floor with its image plane
// perpendicular to the floor, as the dissertation's database of 577 images was taken
// (Sec. 5.9). Each image is a stretch of corridor with zero, one or two doors (closed,
// ajar or open), labelled in the model d = (x_l, x_r, y_lt, y_lb, y_rt, y_rb) of Sec. 5.1
// with the bounding box, whether the lintel is visible, the state, and the floor
// homography of the camera (Sec. 5.2). The folder layout is documented in
// datasets/README.md ("The simulator's door database"); images/ and labels/ are a YOLO
// folder that datasets/yolo_folder.h reads.
//
// Image i depends only on (seed, i, image size, options): the first k images of a
// database of n > k are those of a database of k.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "otsv/sim/door.h"
#include "otsv/sim/pinhole_camera.h"

namespace otsv::sim {

struct DoorDbOptions {
  int n = 600;  // images
  std::uint32_t seed = 1;
  int width_px = 320;
  int height_px = 240;
  // Horizontal field of view; about that of the Logitech QuickCam Pro 4000 of Sec. 5.9.
  double hfov_deg = 60.0;
  // Sec. 5.9: the camera about 30 cm above the floor (Sec. 5.2 measures rho at 0.32 m).
  double camera_height_m = 0.30;
  // Fractions of images with no door and with two doors (the rest have one).
  double p_no_door = 0.15;
  double p_two_doors = 0.25;
  // Fractions of doors ajar (5..60 degrees) and open (60..100 degrees); the rest closed.
  double p_ajar = 0.12;
  double p_open = 0.08;
  // Fraction of images with a polished floor that reflects the walls and doors.
  double p_reflective_floor = 0.25;
  // Size of the palette's textures (a power of two, 64..1024; the layout of bricks, boards
  // and tiles is the same at every size, a larger one adds detail).
  int texture_px = 256;
  // Webcam noise (grey levels, Gaussian).
  double noise_sigma = 2.0;
  // > 0: DoorDbGenerator::Generate also renders a second view with the camera this far to
  // its right (the open-door test of Sec. 5.7 compares two views); WriteDoorDb ignores it.
  double second_view_step_m = 0.0;
  // Replace a database already in the output folder.
  bool overwrite = false;
  std::ostream* progress = nullptr;  // "[i/N]" lines; null for none

  bool Check(std::string* error) const;
};

// One generated image and its labels.
struct DoorDbSample {
  cv::Mat image;  // CV_8UC3 BGR
  // The doors in view, left to right; every one is fully visible (both vertical edges and
  // both bottom corners inside the image): partly visible doors are never generated.
  std::vector<DoorImageLabel> doors;
  std::vector<BuiltDoor> doors_3d;  // the same doors in the world
  // The doors' bottom corners (lb, rb) on the floor, metres in the floor frame.
  std::vector<std::array<Eigen::Vector2d, 2>> bottoms_floor_m;
  // Floor frame: origin on the floor below the camera, x along the optical axis, y to the
  // left, z up. image_from_floor maps (x, y, 1) to pixels (pixel-centre convention).
  Eigen::Matrix3d image_from_floor = Eigen::Matrix3d::Identity();
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_from_floor = Eigen::Isometry3d::Identity();
  bool reflective_floor = false;
  // With DoorDbOptions::second_view_step_m > 0: the same scene from the camera moved right.
  cv::Mat second_view;  // CV_8UC3 BGR, its own sensor noise
  Eigen::Isometry3d world_from_second_camera = Eigen::Isometry3d::Identity();
};

// Generates database images; holds one offscreen renderer and the texture palette.
class DoorDbGenerator {
 public:
  // Throws std::invalid_argument for options that fail Check().
  explicit DoorDbGenerator(const DoorDbOptions& options);
  ~DoorDbGenerator();
  DoorDbGenerator(const DoorDbGenerator&) = delete;
  DoorDbGenerator& operator=(const DoorDbGenerator&) = delete;

  // Image `index` of the database (deterministic in the seed and the index).
  DoorDbSample Generate(int index);

  const PinholeCamera& camera() const;
  // Wall time spent in the renderer (drawing and read-back), and the passes drawn.
  double render_seconds() const;
  int render_passes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DoorDbResult {
  int images = 0;
  int doors = 0;
  int closed = 0, ajar = 0, open = 0;
  int lintel_visible = 0;
  int images_without_doors = 0;
  int images_with_two_doors = 0;
  int reflective_floors = 0;
  double render_fps = 0;   // images per second of render time (all passes of an image)
  double images_per_s = 0; // images per second of wall time, files written
  double wall_s = 0;
};

// Writes a database of options.n images into out_dir (layout in datasets/README.md).
// Throws InputError when out_dir holds a database already and !options.overwrite, or when
// a file cannot be written; std::invalid_argument for options that fail Check().
DoorDbResult WriteDoorDb(const DoorDbOptions& options, const std::filesystem::path& out_dir);

// The text of one image's door label file and floor homography file (as written).
std::string DoorLabelsText(const DoorDbSample& sample);
std::string FloorHomographyText(const DoorDbSample& sample);
// The YOLO label text: "0 cx cy w h" per door, normalised by the image size.
std::string YoloLabelsText(const DoorDbSample& sample, int width_px, int height_px);

}  // namespace otsv::sim
