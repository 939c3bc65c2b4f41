#pragma once

// A simulated world: textured planes and boxes in metres, read from a JSON world file.
// World frame: x and y on the floor, z up; the floor is z = 0 (robotics convention; the
// renderer's camera axes are converted from it by the camera mount).
//
// World file (every key is checked; an unknown key, a missing one or a bad value is one
// InputError naming the file and the key's JSON path, e.g. "world.json: planes[2].corners:
// 4 corners expected"):
//
//   {
//     "background_bgr": [b, g, r],                 // optional, default sky grey
//     "textures": {                                // name -> procedural texture
//       "wall": {"kind": "brick", "size_px": 256, "seed": 3, "tint_bgr": [b, g, r]}
//     },                                           // size_px, seed, tint_bgr optional
//     "planes": [                                  // quadrilaterals, corners in order
//       {"corners": [[x, y, z], [x, y, z], [x, y, z], [x, y, z]],
//        "texture": "wall", "tile_m": 1.0, "shade": 1.0}   // tile_m, shade optional
//     ],
//     "boxes": [                                   // axis-aligned in their own yaw
//       {"center": [x, y, z], "size": [sx, sy, sz], "yaw_deg": 0, "texture": "wall",
//        "tile_m": 1.0, "shade": 1.0}             // the six faces, yaw_deg etc. optional
//     ]
//   }
//
// Degenerate geometry (repeated or collinear corners, non-planar quads, zero box sizes,
// non-finite numbers) is refused, naming the key.

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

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

struct World {
  cv::Scalar background_bgr{200, 190, 180};
  std::map<std::string, TextureSpec> textures;
  std::vector<WorldQuad> quads;  // planes, and the faces of the boxes
};

// Appends the six faces of a box (centre and size in metres, turned by yaw_rad about z),
// each with the texture, tile size and shade of `surface`; sides first, bottom edge first.
void AddBoxFaces(const Eigen::Vector3d& center, const Eigen::Vector3d& size, double yaw_rad,
                 const WorldQuad& surface, std::vector<WorldQuad>* quads);

// Parses a world from JSON text; `source` names it in errors (usually the file path).
World ParseWorld(const std::string& json_text, const std::filesystem::path& source);
// Reads and parses a world file.
World ReadWorldFile(const std::filesystem::path& path);

class Renderer;
// Uploads the world's textures (generated procedurally) and quads into a renderer.
void AddWorldToRenderer(const World& world, Renderer* renderer);

}  // namespace otsv::sim
