#pragma once

// A synthetic corridor wall seen face on by the simulator's camera (320x240, f = 277.1 px,
// 0.30 m above the floor, image plane perpendicular to the floor), with a door of known
// geometry: the wall 2 m ahead, so the wall-floor line is at row 119.5 + 277.1 * 0.3 / 2
// = 161.1 and a 0.96 m door is 133 px wide; its lintel (2.03 m) is above the image.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

#include "otsv/doors/cues.h"

namespace otsv::doors::testing {

inline constexpr double kF = 277.1281292110204;
inline constexpr double kCx = 159.5, kCy = 119.5;
inline constexpr double kHeight = 0.30, kDistance = 2.0;

inline double FloorRow() { return kCy + kF * kHeight / kDistance; }

// An upright door of the model of Sec. 5.1: vertical sides x_l, x_r, level top and bottom.
inline DoorHypothesis UprightDoor(double x_l, double x_r, double top, double bottom) {
  DoorHypothesis d;
  d.x_l = x_l;
  d.x_r = x_r;
  d.y_lt = d.y_rt = top;
  d.y_lb = d.y_rb = bottom;
  return d;
}

// Pixel (u, v) ~ H (x forward, y left) on the floor.
inline FloorCalibration Calibration() {
  FloorCalibration c;
  c.image_from_floor << kCx, -kF, 0, kCy, 0, kF * kHeight, 1, 0, 0;
  c.camera_height_m = kHeight;
  return c;
}

struct SyntheticDoor {
  cv::Mat image;
  DoorHypothesis door;  // the truth
};

// A light, slightly noisy wall, a darker floor, a dark door 0.96 m wide centred at
// lateral offset 0.1 m with a bright gap below it, optionally a kick plate, and a
// textured poster on the wall to the right.
inline SyntheticDoor MakeSyntheticDoor(bool kick_plate = false, bool poster = true) {
  SyntheticDoor s;
  s.image = cv::Mat(240, 320, CV_8UC3, cv::Scalar(185, 200, 205));
  const int floor_row = static_cast<int>(std::lround(FloorRow()));
  cv::rectangle(s.image, cv::Rect(0, floor_row, 320, 240 - floor_row), cv::Scalar(70, 90, 110), cv::FILLED);
  const double px_per_m = kF / kDistance;
  const double x_l = kCx - px_per_m * 0.58, x_r = x_l + px_per_m * 0.96;
  const int xl = static_cast<int>(std::lround(x_l)), xr = static_cast<int>(std::lround(x_r));
  cv::rectangle(s.image, cv::Rect(xl, 0, xr - xl, floor_row - 3), cv::Scalar(40, 60, 120), cv::FILLED);
  // The gap below the leaf: 3 rows brighter than both the leaf and the floor.
  cv::rectangle(s.image, cv::Rect(xl, floor_row - 3, xr - xl, 3), cv::Scalar(235, 235, 235), cv::FILLED);
  if (kick_plate) {
    const int plate_top = static_cast<int>(std::lround(floor_row - 0.5 * (floor_row - kCy)));
    cv::rectangle(s.image, cv::Rect(xl + 2, plate_top, xr - xl - 4, floor_row - 3 - plate_top),
                  cv::Scalar(150, 170, 180), cv::FILLED);
  }
  // A textured poster on the wall, right of the door.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> u(0, 255);
  for (int y = 40; y < (poster ? 140 : 40); ++y) {
    for (int x = 260; x < 310; ++x) s.image.at<cv::Vec3b>(y, x) = cv::Vec3b(u(rng), u(rng), u(rng));
  }
  cv::Mat noise(s.image.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(2));
  s.image += noise;
  s.door.x_l = xl - 0.5;
  s.door.x_r = xr - 0.5;
  s.door.y_lt = s.door.y_rt = 0;
  s.door.y_lb = s.door.y_rb = floor_row - 0.5;
  return s;
}

}  // namespace otsv::doors::testing
