#pragma once

// Ground that is not the flat floor: the GroundModel implementations of the outdoor
// scenarios (a ramp, rough terrain), and the tessellation that draws a ground model as the
// world's quads, so that the surface the robot's wheels stand on (BodyPoseOnGround,
// otsv/sim/robot.h) is the surface the cameras see.
//
// The dissertation drove down and up a ramp (Fig. 3.12) and along rough terrain "in which
// roll and tilt angles up to 5 degrees were encountered" (Sec. 3.4.3, Fig. 3.16); the
// teach-and-replay follower makes no flat-ground assumption (Ch. 3) and compensates for
// the camera's roll.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "otsv/sim/world.h"

namespace otsv::sim {

// A ramp: the height depends only on the distance s along a heading from an origin,
// piecewise linear between keys (s_m increasing), constant before the first key and
// after the last, with every break between two slopes rounded by a parabola over
// round_m (centred on the key), as a paved ramp's transitions are. Between the rounded
// breaks the surface is exactly planar.
struct RampOptions {
  struct Key {
    double s_m = 0.0;
    double height_m = 0.0;
  };
  double origin_x_m = 0.0;
  double origin_y_m = 0.0;
  double heading_rad = 0.0;  // direction of increasing s, from the world's x axis
  // The default: flat, down 1 m over 8 m, flat for 8 m, up 1 m over 8 m, flat: the
  // "down and up a ramp" of Fig. 3.12 (a 1:8 slope, 7.1 degrees).
  std::vector<Key> keys = {{8.0, 0.0}, {16.0, -1.0}, {24.0, -1.0}, {32.0, 0.0}};
  double round_m = 2.0;  // 0: sharp breaks; at most the shortest segment between keys

  bool Check(std::string* error) const;
};

class RampGround : public GroundModel {
 public:
  // Throws InputError for options that fail Check().
  explicit RampGround(const RampOptions& options);
  double HeightAt(double x_m, double y_m) const override;
  // The height and slope (dh/ds) at a distance s along the heading.
  double HeightAlong(double s_m) const;
  double SlopeAlong(double s_m) const;
  const RampOptions& options() const { return options_; }

 private:
  RampOptions options_;
};

// Rough terrain: a smooth random height field inside a rectangle, the sum of sinusoids
// with random directions and phases and wavelengths spread log-uniformly over
// [min, max]_wavelength_m (amplitude proportional to wavelength: every component tilts
// the ground as much), scaled so that the steepest slope anywhere is max_slope_deg. It
// fades smoothly to zero over margin_m inside the rectangle's border and is exactly flat
// (height 0) outside, so the rest of a world stays the flat floor. A robot's roll and
// pitch over its footprint stay below the steepest slope (they are averages of it).
// Deterministic for a seed on every standard library (only std::mt19937's raw outputs).
struct RoughOptions {
  std::uint32_t seed = 1;
  double x0_m = -10, y0_m = -10, x1_m = 10, y1_m = 10;  // the rough rectangle
  double margin_m = 3.0;
  // Sec. 3.4.3: "roll and tilt angles up to 5 degrees"; a little below, so that no pose
  // of the robot exceeds 5.
  double max_slope_deg = 4.8;
  double min_wavelength_m = 2.0;  // bumps well wider than a wheel; cells of 0.5 m stay flat
  double max_wavelength_m = 12.0;
  int components = 16;

  bool Check(std::string* error) const;
};

class RoughGround : public GroundModel {
 public:
  // Throws InputError for options that fail Check().
  explicit RoughGround(const RoughOptions& options);
  double HeightAt(double x_m, double y_m) const override;
  // The gradient (dh/dx, dh/dy) at a point.
  Eigen::Vector2d GradientAt(double x_m, double y_m) const;
  const RoughOptions& options() const { return options_; }

 private:
  // Height and gradient together (the envelope times the sum of sinusoids).
  double Evaluate(double x_m, double y_m, Eigen::Vector2d* gradient) const;

  struct Wave {
    double kx, ky, phase, amplitude;
  };
  RoughOptions options_;
  std::vector<Wave> waves_;
};

// How TessellateGround draws a ground model over a rectangle.
struct GroundTessellation {
  double x0_m = 0, y0_m = 0, x1_m = 1, y1_m = 1;
  // Grid cells along x and y (the rectangle is divided into whole cells, each at most this
  // size). Curved ground is drawn cell by cell; a cell's four corners lie on the ground,
  // and GL_QUADS draws a non-planar cell as two triangles, which stray from the cell's
  // best plane by a quarter of QuadNonPlanarity: for RoughGround's defaults and 0.5 m
  // cells, at most about 4 mm.
  double cell_m = 0.5;
  std::string texture;  // World::textures name
  // Texture repeat (World's tile_m). Cells tile exactly when cell_m is a whole number of
  // tiles: each quad starts its texture at its first corner, and the periodic textures
  // continue across the shared edge. Each quad's tile is stretched a little so that a
  // whole number of tiles fits along its first edge (a slope's length is longer than its
  // plan); 0: one tile per cell.
  double tile_m = 0.0;
  float shade = 1.0f;
  // The texture of the cell whose centre is at (x, y), where the surface changes (a gravel
  // path through grass); empty: `texture` everywhere.
  std::function<std::string(double x_m, double y_m)> texture_at;

  bool Check(std::string* error) const;
};

// The quads of the ground over a rectangle: a grid of cells whose corners lie on the
// ground, merged into larger quads wherever the ground is exactly planar over them (a
// ramp's slopes, flat ground), so that flat parts cost few quads. Corners counter-
// clockwise seen from above, texture u along x. Throws InputError for a tessellation
// that fails Check().
std::vector<WorldQuad> TessellateGround(const GroundModel& ground, const GroundTessellation& t);

// The largest distance of a quad's fourth corner from the plane of the other three, in
// metres (0 for a planar quad; for a tessellated cell, the drawing error's bound).
double QuadNonPlanarity(const WorldQuad& quad);

}  // namespace otsv::sim
