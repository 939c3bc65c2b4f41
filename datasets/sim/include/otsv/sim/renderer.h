#pragma once

// Offscreen OpenGL rendering through OSMesa (Mesa's llvmpipe; no GPU, no display): the
// simulator's textured planes drawn with a depth test and mipmapped textures, seen by a
// pinhole camera, read back into a cv::Mat. Not a rasteriser of our own: OpenGL does the
// drawing; this class holds the context, the textures and the scene, and maps the camera
// model onto OpenGL's matrices exactly (see renderer.cc), so that a rendered point lands
// where PinholeCamera::Project puts it.
//
// One Renderer owns one OSMesa context and must be used from one thread at a time. Renderers
// in different threads may be used at once: their calls into OSMesa take turns under one
// process-wide lock (Mesa crashed when two contexts drew at once; renderer.cc).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <array>
#include <memory>
#include <vector>

#include "otsv/sim/pinhole_camera.h"

namespace otsv::sim {

// A planar quadrilateral in world coordinates (metres), corners in order around it; the
// texture's (0, 0) corner is at corners[0], (u_repeat, 0) at corners[1], (u_repeat,
// v_repeat) at corners[2]. `shade` scales the texture's colour (simple lighting).
struct TexturedQuad {
  std::array<Eigen::Vector3d, 4> corners;
  int texture = -1;  // from Renderer::AddTexture
  double u_repeat = 1.0, v_repeat = 1.0;
  float shade = 1.0f;
  // Part of a polished floor (Renderer::set_floor_reflectivity); must lie in z = 0.
  bool reflective = false;
};

class Renderer {
 public:
  // Creates the offscreen context for images of the given size. Throws std::runtime_error
  // when OSMesa cannot create it.
  Renderer(int width_px, int height_px);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads an 8-bit BGR (or grey) texture with a full mipmap chain; returns its id. A
  // BGRA texture (CV_8UC4, the billboards of textures.h) is drawn with an alpha test:
  // fragments whose alpha is below one half are discarded, so a crossed billboard shows
  // the plant's outline and the scene behind it, with no sorting by depth.
  int AddTexture(const cv::Mat& image);
  void AddQuad(const TexturedQuad& quad);
  void ClearScene();
  // Quads that move (people, vehicles): drawn by every Render() after the static scene
  // until replaced; not compiled into the display list, so replacing them is cheap.
  void SetDynamicQuads(std::vector<TexturedQuad> quads);

  // Colour of what no quad covers.
  void set_background(const cv::Scalar& bgr) { background_ = bgr; }
  // A polished floor: the quads marked `reflective` (in the plane z = 0) show the scene
  // mirrored in that plane, each pixel floor * (1 - r) + mirror image * r, where the mirror
  // image holds what lies above the floor (z > 0) and the background elsewhere. 0 (the
  // default): matt, drawn as any quad. r in [0, 1].
  void set_floor_reflectivity(float r);
  float floor_reflectivity() const { return reflectivity_; }

  // Renders the scene seen from `world_from_camera` (camera axes as in PinholeCamera).
  // The camera must have this renderer's size. Returns CV_8UC3 BGR, top row first. Depth
  // is clipped to [near_m, far_m].
  cv::Mat Render(const Eigen::Isometry3d& world_from_camera, const PinholeCamera& camera,
                 double near_m = 0.05, double far_m = 500.0);

  int width_px() const { return width_; }
  int height_px() const { return height_; }

 private:
  struct Context;
  void CompileScene();
  void DrawQuads(const std::vector<TexturedQuad>& quads) const;

  int width_, height_;
  std::unique_ptr<Context> context_;
  std::vector<unsigned char> buffer_;  // BGRA, OSMesa draws straight into it
  std::vector<TexturedQuad> quads_;          // static, matt (or all, when no reflection)
  std::vector<TexturedQuad> floor_quads_;    // static, reflective
  std::vector<TexturedQuad> dynamic_quads_;
  std::vector<TexturedQuad> dynamic_floor_quads_;
  std::vector<unsigned> textures_;
  std::vector<bool> texture_has_alpha_;  // by texture id
  unsigned scene_list_ = 0;  // OpenGL display list of quads_
  unsigned floor_list_ = 0;  // ... and of floor_quads_
  bool scene_dirty_ = true;
  cv::Scalar background_{0, 0, 0};
  float reflectivity_ = 0.0f;
};

// The OpenGL projection matrix (column-major, as glLoadMatrixd takes it) that maps the
// pinhole camera onto window coordinates, pixel centres included (exposed for tests).
std::array<double, 16> GlProjectionFromPinhole(const PinholeCamera& camera, double near_m,
                                               double far_m);

}  // namespace otsv::sim
