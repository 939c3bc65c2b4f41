#pragma once

// Procedural textures for the simulator's planes: photo-like surfaces made from seeded
// noise and drawn shapes, so that a fresh clone needs no photographs. Every texture is
// periodic (a torus): the renderer repeats textures with GL_REPEAT, so the right edge
// continues into the left and the bottom into the top, with no visible seam.
//
// Output is deterministic: the same (kind, size, seed) gives byte-identical pixels on the
// same build. Randomness comes only from a std::mt19937 seeded with `seed`, and only its
// raw 32-bit outputs are used (no std::*_distribution, whose results differ between
// standard libraries).
//
// Every kind but plaster is rich in corners for the KLT tracker; plaster is deliberately
// almost flat (the untextured corridor of the 'hallway' scenario).
//
// Billboard kinds (tree, bush) are the exception to the tiling rule: cut-out images with an
// alpha channel for the crossed billboards of outdoor scenes, transparent round the plant
// and along every edge, drawn once per quad (top row at the quad's corners[0]) by the
// renderer's alpha test. They are listed in kBillboardTextureKinds, not kAllTextureKinds.

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <optional>
#include <string_view>

namespace otsv::sim {

enum class TextureKind {
  kBrick,     // staggered courses of red bricks in light mortar; per-brick colour, grain
  kPlaster,   // off-white, nearly flat, faint low-frequency mottling (low texture)
  kWood,      // floor boards: grain stripes bending round knots, end joints
  kAsphalt,   // dark grey, fine speckle and small light/dark aggregate stones
  kGrass,     // dense green blades over darker soil
  kFoliage,   // clumps of lit leaves with dark gaps between them
  kCloth,     // woven threads (twill or plain weave), plain, striped or checked (shirts)
  kConcrete,  // mid grey, mottled, with small dark pores
  kTiles,     // square tiles with grout lines, per-tile shade, faint marbling
  kFacade,    // one window bay of a building (about 3 m square): wall, frame, glass, sill
  kCarPaint,  // a car's paint: one colour (by seed), soft reflections, metallic flecks
  kGravel,    // an unpaved path: packed brown dirt with pebbles lit from the upper left
  // Billboards (CV_8UC4 BGRA, not tiling):
  kTree,      // a deciduous tree: trunk from the bottom centre, a leafy crown above
  kBush,      // a low, wide shrub sitting on the bottom edge
  // Kinds for people (otsv/sim/person.h), CV_8UC3 BGR like the surfaces:
  kFace,      // a frontal face, brow to chin, filling the square: brows, eye sockets, eyes,
              // nose with lit bridge and dark nostrils, cheeks, lips, jaw shading; skin
              // tone by seed. Not a repeating pattern (map it once, u and v 0..1); its
              // border is plain skin, so it still wraps without a seam.
  kHair,      // hair: fine strands along x, colour by seed (black, browns, blonde, grey)
};

inline constexpr TextureKind kAllTextureKinds[] = {
    TextureKind::kBrick,   TextureKind::kPlaster, TextureKind::kWood,
    TextureKind::kAsphalt, TextureKind::kGrass,   TextureKind::kFoliage,
    TextureKind::kCloth,   TextureKind::kConcrete, TextureKind::kTiles,
    TextureKind::kFacade,  TextureKind::kCarPaint, TextureKind::kGravel,
    TextureKind::kFace,    TextureKind::kHair};

// The cut-out kinds with an alpha channel (see above).
inline constexpr TextureKind kBillboardTextureKinds[] = {TextureKind::kTree, TextureKind::kBush};

// Whether MakeTexture gives `kind` an alpha channel (a billboard).
bool IsBillboard(TextureKind kind);

// "brick", "plaster", "wood", "asphalt", "grass", "foliage", "cloth", "concrete", "tiles",
// "facade", "car_paint", "gravel", "tree", "bush", "face", "hair".
std::string_view ToString(TextureKind kind);
// The inverse of ToString (exact, lower case); nullopt for an unknown name.
std::optional<TextureKind> TextureKindFromString(std::string_view name);

// A CV_8UC3 BGR texture of size_px x size_px that tiles seamlessly (a billboard kind:
// CV_8UC4 BGRA, alpha 0 or 255 with anti-aliased edges, not tiling). size_px must be a power
// of two in 64..1024, else std::invalid_argument. The layout (number of bricks, boards,
// tiles) is the same at every size; a larger size adds detail, so a texture stands for a
// fixed patch of surface (about 0.9 m square for brick and tiles).
//
// tint_bgr: when all three components are >= 0, the texture's luminance pattern is kept
// and recoloured so that its mean colour is tint_bgr (e.g. a shirt of a given colour);
// when any is < 0 (the default), the kind's natural colours are used, chosen by `seed`
// where a kind has several (cloth colours and patterns, tile glazes, facade walls, car
// colours, leaf greens). A billboard's tint recolours its colour channels only.
cv::Mat MakeTexture(TextureKind kind, int size_px, std::uint32_t seed,
                    const cv::Scalar& tint_bgr = cv::Scalar(-1, -1, -1));

}  // namespace otsv::sim
