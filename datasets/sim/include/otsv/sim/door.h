#pragma once

// Doors for the simulator: a wall with door openings, built from quads, with the parts the
// door cues of Ch. 5 of the dissertation look for (Fig. 5.1): the frame (casing on the
// wall face, jambs inside the opening), the recess of the leaf into the wall (concavity,
// Sec. 5.3.6), the gap below the leaf (Sec. 5.3.7), a kick plate (Sec. 5.3.4), a knob and
// hinges; closed, ajar or open into a small room with textured walls behind the opening.
// And the labels of a door in an image in the dissertation's model
// d = (x_l, x_r, y_lt, y_lb, y_rt, y_rb) (Sec. 5.1), with the floor homography (Sec. 5.2).
//
// Wall frame: a wall runs on the floor from `start` to `end`; its front face is the one a
// viewer sees with `end` to the right (the front normal is the direction start -> end
// turned 90 degrees clockwise seen from above). Along the wall, u counts metres from
// `start`; a door's offset is where the left edge of its opening is (left as seen from
// the front). The wall surface is the plane of the front face; the wall is thickness_m
// thick behind it.
//
// Lighting: every quad the builder emits is shaded by its orientation (Lambert, a fixed
// light from above and to one side, plus ambient), so faces of different orientation (a
// wall and the jamb inside its opening) differ in brightness as they do under ceiling
// lights; the renderer itself has no lighting.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/io/logged_run.h"
#include "otsv/sim/pinhole_camera.h"
#include "otsv/sim/world.h"

namespace otsv::sim {

enum class DoorState { kClosed, kAjar, kOpen };

// "closed", "ajar", "open".
std::string_view ToString(DoorState state);

struct DoorSpec {
  // Along the wall from its start to the left edge of the opening.
  double offset_m = 1.0;
  // Opening width and height. Sec. 5.2: real doors are w_hat = 0.96 m wide with
  // sigma_w = 0.08 m; heights 2.0-2.1 m.
  double width_m = 0.96;
  double height_m = 2.03;
  // Casing (the frame around the opening on the wall face): its width on the wall and how
  // far it stands proud of the wall surface. 0 width: no casing (the wall meets the jamb).
  double frame_width_m = 0.07;
  double frame_depth_m = 0.015;
  // How far the closed leaf's front face lies behind the wall surface: the concavity of
  // Sec. 5.3.6 (the slim "U" of jamb and leaf edge, the bottom edge above the wall-floor
  // line). At most the wall thickness less the leaf thickness.
  double recess_m = 0.05;
  double leaf_thickness_m = 0.04;
  // Gap between the floor and the leaf's bottom (Sec. 5.3.7): seen from the corridor as a
  // strip a few pixels high, brighter than the floor with the room's light on, darker with
  // it off. Closed doors only; an open or ajar door shows the room instead.
  double gap_m = 0.02;
  bool light_inside = true;
  // Kick plate height on the leaf's front face, from its bottom (Sec. 5.3.4); 0: none.
  double kick_plate_height_m = 0.0;
  bool knob = true;
  int hinges = 3;            // 0..4 knuckles on the hinge edge
  bool hinge_left = false;   // hinge edge on the left as seen from the front
  DoorState state = DoorState::kClosed;
  // Opening angle into the room (0: closed; ajar 5..60; open 60..100 degrees).
  double open_angle_deg = 0.0;
  // Textures (names in World::textures; AddDoorTextures adds the default ones).
  std::string leaf_texture = "door";
  std::string frame_texture = "door_frame";
  std::string metal_texture = "door_metal";        // kick plate, knob, hinges
  std::string gap_light_texture = "door_gap_light";
  std::string gap_dark_texture = "door_gap_dark";
  std::string room_wall_texture = "door_room_wall";
  std::string room_floor_texture = "door_room_floor";
  float leaf_shade = 1.0f;
  float frame_shade = 1.0f;
  // The room behind an open or ajar door: depth behind the wall, width centred on the
  // opening, height; its shade is 1 with the light on and room_dark_shade with it off.
  double room_depth_m = 3.0;
  double room_width_m = 2.4;
  double room_height_m = 2.6;
  float room_dark_shade = 0.35f;

  // Empty when valid, else why (the field named).
  std::string Check(double wall_thickness_m) const;
};

struct WallSpec {
  Eigen::Vector2d start_m{0, 0};
  Eigen::Vector2d end_m{5, 0};
  double height_m = 2.6;
  double thickness_m = 0.15;
  std::string texture = "wall";
  double tile_m = 1.0;
  float shade = 1.0f;
  // The floor inside the openings (between the wall surface and the room); empty: the
  // doors' frame texture.
  std::string floor_texture;
  double floor_tile_m = 1.0;
};

// A built door: where it is, for labels.
struct BuiltDoor {
  // The four corners of the opening in the wall plane (Sec. 5.1's four end points, as 3D
  // points): left-top, left-bottom, right-top, right-bottom, left and right as seen from
  // the front; bottoms on the floor (z = 0), tops at the opening's height.
  std::array<Eigen::Vector3d, 4> corners_m;
  Eigen::Vector3d front_normal{0, 1, 0};
  DoorState state = DoorState::kClosed;
  double open_angle_deg = 0.0;
  double width_m = 0.0, height_m = 0.0;
  // The other vertical edges a camera sees beside each labelled one (DoorSpec's fields):
  // the casing's inner and outer edges, frame_depth_m proud of the wall, the outer one
  // frame_width_m out along the wall; the leaf's front face, recess_m behind the wall.
  double frame_width_m = 0.0, frame_depth_m = 0.0, recess_m = 0.0;
};

// Appends the wall's front face split into pieces around the openings (no piece covers a
// door), and each door's casing, jambs, threshold, leaf with kick plate, knob and hinges,
// the gap strip or the room behind; returns the doors in the order given. Throws
// InputError naming `source` and the door ("corridor: doors[3].offset_m: ...") for a door
// that fails its Check, reaches past the wall's ends or top, or overlaps another.
std::vector<BuiltDoor> AddWallWithDoors(const WallSpec& wall, const std::vector<DoorSpec>& doors,
                                        std::vector<WorldQuad>* quads,
                                        const std::string& source = "wall");

// Adds the default textures DoorSpec names (door, door_frame, door_metal, door_gap_light,
// door_gap_dark, door_room_wall, door_room_floor) to a world, seeded; existing entries of
// the same names are kept.
void AddDoorTextures(std::uint32_t seed, World* world);

// The brightness factor the builder gives a face of this normal (Lambert plus ambient).
float FaceShade(const Eigen::Vector3d& normal);

// A door in an image, in the model of Sec. 5.1: x_l, x_r of the two vertical edges and the
// rows of their top and bottom ends, in the pinhole camera's pixel-centre convention
// (pixel (0, 0) is the centre of the top-left pixel; otsv/sim/pinhole_camera.h). With the
// image plane perpendicular to the floor (Sec. 5.1's assumption: no pitch or roll) the
// edges are exactly vertical; otherwise x_l and x_r are the means of the top and bottom
// ends. Values may lie outside the image (a lintel above the top row: y_lt < 0).
struct DoorImageLabel {
  double x_l = 0, x_r = 0, y_lt = 0, y_lb = 0, y_rt = 0, y_rb = 0;
  // The projected corners (lt, lb, rt, rb), pixel-centre convention.
  std::array<Eigen::Vector2d, 4> corners_px;
  // Bounding box of the opening clipped to the image, in the pixel-corner convention of
  // datasets/yolo_folder.h (the top-left pixel covers [0, 1) x [0, 1)): x0 = min u + 0.5.
  double box_x0 = 0, box_y0 = 0, box_x1 = 0, box_y1 = 0;
  // Both top corners inside the image. Occlusion by other objects is not tested.
  bool lintel_visible = false;
  // Both vertical edges and both bottom corners inside the image.
  bool fully_visible = false;
  DoorState state = DoorState::kClosed;
  double open_angle_deg = 0.0;
};

// Projects a door; nullopt when any corner is not in front of the camera.
std::optional<DoorImageLabel> LabelDoor(const BuiltDoor& door,
                                        const Eigen::Isometry3d& world_from_camera,
                                        const PinholeCamera& camera);

// The floor homography of Sec. 5.2: image pixel (pixel-centre convention) ~ H * (x, y, 1)
// for the floor point at (x, y) metres of `world_from_floor`'s frame (its z = 0 plane is
// the floor). Normalised to H(2, 2) = 1 where that is not 0. Its inverse maps image points
// to the floor, as Eq. (5.7) uses it.
Eigen::Matrix3d ImageFromFloorHomography(const Eigen::Isometry3d& world_from_camera,
                                         const Eigen::Isometry3d& world_from_floor,
                                         const PinholeCamera& camera);

// A logged run's camera as a PinholeCamera (for LabelDoor and the floor homography).
// Throws InputError for a camera that is not an undistorted pinhole one.
PinholeCamera PinholeFromCameraInfo(const io::CameraInfo& camera);

// The same for a camera of a robot on the flat floor (a logged run's camera: pinhole
// intrinsics and mount), with the floor in the robot's frame (x forward, y left, metres):
// the floor calibration of Sec. 5.2 that the simulator knows exactly. Throws as
// PinholeFromCameraInfo.
Eigen::Matrix3d ImageFromRobotFloor(const io::CameraInfo& camera);

// The doors of the `corridor_doors` scenario for a seed, as the scenario builds them
// (for labelling its frames with LabelDoor).
std::vector<BuiltDoor> CorridorDoors(std::uint32_t seed);

}  // namespace otsv::sim
