#pragma once

// Poses shared by every area, with units in their names (DESIGN.md, "Types worth agreeing
// on early").

namespace otsv {

// A pose on the floor: position and heading (counter-clockwise from the x axis).
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double theta_rad = 0.0;
};

// A pose in space: translation, then yaw about z, pitch about y and roll about x
// (R = Rz(yaw) Ry(pitch) Rx(roll)), in a frame with x forward, y left, z up.
struct PoseRpy {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

}  // namespace otsv
