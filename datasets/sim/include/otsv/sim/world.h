#pragma once

// A simulated world: textured planes and boxes in metres, read from a JSON world file.
// World frame: x and y on the floor, z up; the floor is z = 0 (robotics convention; the
// renderer's camera axes are converted from it by the camera mount).
//
// World file (every key is checked; an unknown key, a missing one or a bad value is one
// InputError naming the file and the key's JSON path, e.g. "world.json: planes[2].corners:
// 4 corners expected"). Only "textures" is required; lengths in metres, angles in degrees:
//
//   {
//     "background_bgr": [b, g, r],                 // default sky grey
//     "floor_reflectivity": 0.3,                   // a polished floor (default 0: matt)
//     "textures": {                                // name -> procedural texture
//       "wall": {"kind": "brick", "size_px": 256, "seed": 3, "tint_bgr": [b, g, r]}
//     },                                           // without "seed": from the run's seed
//     "ground": {                                  // the surface the robot drives on
//       "kind": "ramp", "origin": [x, y], "heading_deg": 0, "keys": [[s, h], ...],
//       "round_m": 2,                              // or "kind": "rough", "seed": 1,
//                                                  // "extent": [x0, y0, x1, y1],
//                                                  // "margin_m", "max_slope_deg",
//                                                  // "min_wavelength_m", "max_wavelength_m",
//                                                  // "components" (otsv/sim/ground.h)
//       "draw": {"extent": [x0, y0, x1, y1], "texture": "grass", "cell_m": 0.5,
//                "tile_m": 0, "shade": 1}          // tessellated as the robot feels it
//     },
//     "planes": [                                  // quadrilaterals, corners in order
//       {"corners": [[x, y, z], [x, y, z], [x, y, z], [x, y, z]],
//        "texture": "wall", "tile_m": 1.0, "shade": 1.0}
//     ],
//     "boxes": [                                   // axis-aligned in their own yaw
//       {"center": [x, y, z], "size": [sx, sy, sz], "yaw_deg": 0, "texture": "wall",
//        "tile_m": 1.0, "shade": 1.0}
//     ],
//     "walls": [                                   // walls with doors (otsv/sim/door.h)
//       {"start": [x, y], "end": [x, y], "texture": "wall", "height_m": 2.6,
//        "thickness_m": 0.15, "tile_m": 1, "shade": 1, "floor_texture": "...",
//        "floor_tile_m": 1,
//        "doors": [{"offset_m": 1.0, "width_m": 0.96, "height_m": 2.03,
//                   "state": "closed|ajar|open", "open_angle_deg": 0, "recess_m": 0.05,
//                   "gap_m": 0.02, "light_inside": true, "kick_plate_height_m": 0,
//                   "knob": true, "hinges": 3, "hinge_left": false, ...}]}
//     ],                                           // (every DoorSpec field by its name)
//     "plants": [{"position": [x, y], "size_m": 6, "texture": "tree0", "yaw_deg": 0}],
//     "cars": [{"position": [x, y], "yaw_deg": 0, "paint": "red", "glass": "glass",
//               "tyre": "tyre"}],                  // parked saloons
//     "people": [{"path": [[x, y], {"at": [x, y], "stop_s": 2, "turn_round": true}],
//                 "shirt": "white|yellow|blue|textured|background", "speed_mps": 0.8,
//                 "start_s": 0, "loop": false, "height_m": 1.75, "seed": 1}],
//     "vans": [{"from": [x, y], "to": [x, y], "speed_mps": 5, "start_s": 0}],
//     "geodetic_origin": {"lat_deg": 34.676, "lon_deg": -82.836, "alt_m": 220}
//   }
//
// Door, person and van textures are added under their default names (door, door_frame,
// ..., person<i>_shirt, ..., van_body, ...) unless the file defines them. A scenario file
// (ReadScenarioFile in otsv/sim/scenario.h) is a world file with a "scenario" section
// that says how the robot is driven in it.
//
// Degenerate geometry (repeated or collinear corners, non-planar quads, zero box sizes,
// a wall of zero length, overlapping doors, non-finite numbers) is refused, naming the key.

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "otsv/io/logged_run.h"
#include "otsv/sim/textures.h"

namespace otsv::sim {

struct TextureSpec {
  TextureKind kind = TextureKind::kConcrete;
  int size_px = 256;
  std::uint32_t seed = 1;
  cv::Scalar tint_bgr{-1, -1, -1};  // < 0: the kind's own colours
};

struct WorldQuad {
  std::array<Eigen::Vector3d, 4> corners_m;
  std::string texture;
  double tile_m = 1.0;  // one texture repeat per tile_m along each side
  float shade = 1.0f;
};

// The ground the robot drives on, where it is not the flat floor z = 0: its height at a
// point of the floor plan. The world's quads must draw the same surface (the model only
// tells the robot where its wheels stand; see BodyPoseOnGround in otsv/sim/robot.h).
class GroundModel {
 public:
  virtual ~GroundModel() = default;
  virtual double HeightAt(double x_m, double y_m) const = 0;
};

// Something that moves in the world (a walking person, a van): its quads at a time,
// textured with names of World::textures. Deterministic in t_s; called once per frame.
class Actor {
 public:
  virtual ~Actor() = default;
  virtual void QuadsAt(double t_s, std::vector<WorldQuad>* quads) const = 0;
};

// An actor that answers the robot (ours: a walker who steps round it, otsv/sim/person.h).
// SimSession calls Advance once per step, after moving the robot and before rendering,
// with the step's end time and the robot's true position; QuadsAt then draws the actor as
// it stands after that step (t_s back to the step's start for a camera exposed earlier).
// Never advanced (a contact sheet), it is where its script puts it at t_s. It holds state,
// so each SimSession works on its own Fresh() copy and a scenario can start many sessions.
class ReactiveActor : public Actor {
 public:
  virtual void Advance(double t_s, const Eigen::Vector2d& robot_xy_m) = 0;
  // A copy as it stands before its first Advance.
  virtual std::shared_ptr<ReactiveActor> Fresh() const = 0;
};

struct World {
  cv::Scalar background_bgr{200, 190, 180};
  // A polished floor: the quads in the plane z = 0 mirror the scene with this weight
  // (Renderer::set_floor_reflectivity); 0: matt. Only on the flat floor (no `ground`).
  float floor_reflectivity = 0.0f;
  std::map<std::string, TextureSpec> textures;
  std::vector<WorldQuad> quads;  // planes, and the faces of the boxes
  // The ground's height field; null: the flat floor z = 0.
  std::shared_ptr<const GroundModel> ground;
  // Moving things; their textures are in `textures` too.
  std::vector<std::shared_ptr<const Actor>> actors;
  // Moving things that answer the robot, drawn like `actors`.
  std::vector<std::shared_ptr<ReactiveActor>> reactive_actors;
  // Where the world's (x east, y north, z up) frame sits on the globe, for simulated GNSS;
  // none indoors.
  std::optional<io::GeodeticOrigin> geodetic_origin;
  // Photo textures: where set, a texture named N is read from N.png, N.jpg or N.jpeg in this
  // folder when one exists (e.g. crops of real photos), resized to its size_px square and
  // tinted like a procedural one; the others stay procedural. `--textures DIR`.
  std::filesystem::path photo_textures_dir;
};

// Whether the quad lies in the floor plane z = 0 (every corner within 1e-9 m).
bool IsFloorQuad(const WorldQuad& quad);

// Appends the six faces of a box (centre and size in metres, turned by yaw_rad about z),
// each with the texture, tile size and shade of `surface`; sides first, bottom edge first.
void AddBoxFaces(const Eigen::Vector3d& center, const Eigen::Vector3d& size, double yaw_rad,
                 const WorldQuad& surface, std::vector<WorldQuad>* quads);

// Appends a plant as two crossed cut-out billboards: squares of side size_m through `at_m`,
// the first turned yaw_rad from the x axis, the second square to it, standing on base_z_m;
// each with the texture, shade and (tile_m = size_m) of `surface`, top edge first.
void AddCrossedBillboards(const Eigen::Vector2d& at_m, double base_z_m, double size_m, double yaw_rad,
                          const WorldQuad& surface, std::vector<WorldQuad>* quads);

// Appends a parked mid-size saloon (4.5 m x 1.8 m) standing on base_z_m, facing yaw_rad:
// body, cabin with windows, wheels, with the named textures.
void AddParkedCar(const Eigen::Vector2d& at_m, double base_z_m, double yaw_rad, const std::string& paint,
                  const std::string& glass, const std::string& tyre, std::vector<WorldQuad>* quads);

// Parses a world from JSON text; `source` names it in errors (usually the file path). The
// seed varies what the file leaves to it (textures without a seed, people's faces).
World ParseWorld(const std::string& json_text, const std::filesystem::path& source,
                 std::uint32_t seed = 1);
// Reads and parses a world file.
World ReadWorldFile(const std::filesystem::path& path, std::uint32_t seed = 1);

class Renderer;
struct TexturedQuad;
// Renderer texture ids by World::textures name.
using TextureIds = std::map<std::string, int>;

// Uploads the world's textures (generated procedurally) and static quads into a renderer,
// with its floor's reflectivity (the quads in z = 0 marked reflective when it is > 0);
// returns the texture ids, for the actors' quads (ToTexturedQuad).
TextureIds AddWorldToRenderer(const World& world, Renderer* renderer);

// The image of texture `name`: the photo of photo_textures_dir where there is one, else the
// procedural texture of `spec`. Throws InputError naming a photo that cannot be read.
cv::Mat WorldTexture(const World& world, const std::string& name, const TextureSpec& spec);

// A world quad as the renderer takes it. Throws InputError for a texture not in `ids`.
TexturedQuad ToTexturedQuad(const WorldQuad& quad, const TextureIds& ids);

}  // namespace otsv::sim
