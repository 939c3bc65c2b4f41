#include "otsv/sim/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

namespace otsv::sim {

struct Renderer::Context {
  OSMesaContext ctx = nullptr;
};

namespace {
// Every call into OSMesa holds this lock, so that no two threads are inside Mesa at once
// (llvmpipe keeps state shared by all contexts, and its own rasterizer threads still work
// in parallel within a call). Renderers in different threads (parallel eval trials) crashed
// inside libOSMesa when one thread tore its context down while another rendered; with
// contexts created and destroyed under an exclusive lock and renders under a shared one,
// two renders drawing at once still crashed, rarely: a SIGSEGV in Mesa's immediate-mode
// draw (glEnd from DrawQuads) in one thread while the other waited on a mutex inside the
// same Mesa path (core dump of `eval person --sim person_follow --trials 10 --duration-s
// 300 --jobs 2`, which crashed in 3 of 6 runs before this). Renders are now exclusive too.
std::mutex& MesaMutex() {
  static std::mutex m;
  return m;
}

// Unbinds the calling thread's context when a Renderer method returns: between calls a
// context is current on no thread. Otherwise a thread kept a context current after another
// thread destroyed it, and the next OSMesaMakeCurrent on that thread crashed inside libOSMesa
// (`run replay --laps`: the capture thread replaced the simulator session, the main thread
// then destroyed the last one).
struct ReleaseCurrentOnExit {
  ~ReleaseCurrentOnExit() { OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0); }
};
}  // namespace

std::array<double, 16> GlProjectionFromPinhole(const PinholeCamera& c, double n, double f) {
  // OpenGL eye coordinates (x right, y up, z backward) are the camera's with y and z
  // negated. A pixel centre of OpenCV's convention, u, sits at window coordinate u + 0.5;
  // rows count from the top, window y from the bottom: y_win = H - v - 0.5. Solving
  // x_ndc = 2 x_win / W - 1 and y_ndc = 2 y_win / H - 1 for the pinhole projection gives
  // the first two rows; the depth rows are the usual perspective ones.
  const double w = c.width_px, h = c.height_px;
  const double a = 2.0 * c.fx_px / w;
  const double b = 1.0 - 2.0 * (c.cx_px + 0.5) / w;
  const double d = 2.0 * c.fy_px / h;
  const double e = -(1.0 - 2.0 * (c.cy_px + 0.5) / h);
  const double z1 = -(f + n) / (f - n), z2 = -2.0 * f * n / (f - n);
  // Row-major  [a 0 b 0; 0 d e 0; 0 0 z1 z2; 0 0 -1 0], stored column-major.
  return {a, 0, 0, 0, 0, d, 0, 0, b, e, z1, -1, 0, 0, z2, 0};
}

Renderer::Renderer(int width_px, int height_px)
    : width_(width_px), height_(height_px), context_(std::make_unique<Context>()) {
  if (width_px < 1 || height_px < 1) throw std::runtime_error("renderer: bad image size");
  std::lock_guard<std::mutex> lock(MesaMutex());
  const ReleaseCurrentOnExit release;
  // 8 stencil bits for the floor's pixels when it reflects (set_floor_reflectivity).
  context_->ctx = OSMesaCreateContextExt(OSMESA_BGRA, 24, 8, 0, nullptr);
  if (context_->ctx == nullptr) throw std::runtime_error("OSMesa: cannot create a context");
  buffer_.resize(static_cast<std::size_t>(width_) * height_ * 4);
  if (!OSMesaMakeCurrent(context_->ctx, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_)) {
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_->ctx);
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 of buffer_ is the top row of the image
  glViewport(0, 0, width_, height_);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_TEXTURE_2D);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glDisable(GL_DITHER);  // byte-identical frames: no ordered dither
  glAlphaFunc(GL_GEQUAL, 0.5f);  // for cut-out textures (AddTexture)
}

Renderer::~Renderer() {
  std::lock_guard<std::mutex> lock(MesaMutex());
  if (context_ != nullptr && context_->ctx != nullptr) {
    OSMesaMakeCurrent(context_->ctx, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_);
    if (scene_list_ != 0) glDeleteLists(scene_list_, 1);
    if (floor_list_ != 0) glDeleteLists(floor_list_, 1);
    if (!textures_.empty()) {
      glDeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
    }
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);  // not current anywhere when destroyed
    OSMesaDestroyContext(context_->ctx);
  }
}

int Renderer::AddTexture(const cv::Mat& image) {
  CV_Assert(image.depth() == CV_8U &&
            (image.channels() == 1 || image.channels() == 3 || image.channels() == 4));
  const bool alpha = image.channels() == 4;
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = image.isContinuous() ? image : image.clone();
  }
  std::lock_guard<std::mutex> lock(MesaMutex());
  const ReleaseCurrentOnExit release;
  OSMesaMakeCurrent(context_->ctx, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_);
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexImage2D(GL_TEXTURE_2D, 0, alpha ? GL_RGBA8 : GL_RGB8, bgr.cols, bgr.rows, 0,
               alpha ? GL_BGRA : GL_BGR, GL_UNSIGNED_BYTE, bgr.data);
  glGenerateMipmap(GL_TEXTURE_2D);
  textures_.push_back(id);
  texture_has_alpha_.push_back(alpha);
  return static_cast<int>(textures_.size()) - 1;
}

void Renderer::AddQuad(const TexturedQuad& quad) {
  CV_Assert(quad.texture >= 0 && quad.texture < static_cast<int>(textures_.size()));
  if (quad.reflective) {
    for (const Eigen::Vector3d& c : quad.corners) CV_Assert(std::abs(c.z()) <= 1e-9);
  }
  (quad.reflective ? floor_quads_ : quads_).push_back(quad);
  scene_dirty_ = true;
}

void Renderer::set_floor_reflectivity(float r) {
  CV_Assert(r >= 0.0f && r <= 1.0f);
  reflectivity_ = r;
}

void Renderer::ClearScene() {
  quads_.clear();
  floor_quads_.clear();
  dynamic_quads_.clear();
  dynamic_floor_quads_.clear();
  scene_dirty_ = true;
}

void Renderer::SetDynamicQuads(std::vector<TexturedQuad> quads) {
  dynamic_quads_.clear();
  dynamic_floor_quads_.clear();
  for (TexturedQuad& q : quads) {
    CV_Assert(q.texture >= 0 && q.texture < static_cast<int>(textures_.size()));
    if (q.reflective) {
      for (const Eigen::Vector3d& c : q.corners) CV_Assert(std::abs(c.z()) <= 1e-9);
    }
    (q.reflective ? dynamic_floor_quads_ : dynamic_quads_).push_back(std::move(q));
  }
}

void Renderer::DrawQuads(const std::vector<TexturedQuad>& quads) const {
  // Consecutive quads of one texture share one glBegin/glEnd (the shade is a vertex
  // colour), so that a display list holds one draw per run of a texture rather than one
  // per quad: state changes between draws cost llvmpipe far more than the vertices of a
  // tessellated ground. The order of the quads is kept; pixels may differ by one grey
  // level from drawing each quad on its own (the shade is now interpolated).
  // The alpha test is switched on only around quads with a cut-out texture: opaque quads
  // keep llvmpipe's faster path.
  bool alpha_test = false;
  int bound = -1;
  for (const TexturedQuad& q : quads) {
    if (q.texture != bound) {
      if (bound >= 0) glEnd();
      const bool alpha = texture_has_alpha_[static_cast<std::size_t>(q.texture)];
      if (alpha != alpha_test) {
        if (alpha) {
          glEnable(GL_ALPHA_TEST);
        } else {
          glDisable(GL_ALPHA_TEST);
        }
        alpha_test = alpha;
      }
      glBindTexture(GL_TEXTURE_2D, textures_[static_cast<std::size_t>(q.texture)]);
      bound = q.texture;
      glBegin(GL_QUADS);
    }
    glColor3f(q.shade, q.shade, q.shade);
    const double uv[4][2] = {{0, 0}, {q.u_repeat, 0}, {q.u_repeat, q.v_repeat}, {0, q.v_repeat}};
    for (int k = 0; k < 4; ++k) {
      glTexCoord2d(uv[k][0], uv[k][1]);
      glVertex3d(q.corners[k].x(), q.corners[k].y(), q.corners[k].z());
    }
  }
  if (bound >= 0) glEnd();
  if (alpha_test) glDisable(GL_ALPHA_TEST);
}

// The static quads go into display lists (the reflective floor's in a second one), rebuilt
// only when the scene changed, so a frame is one call however many quads there are.
void Renderer::CompileScene() {
  if (scene_list_ == 0) scene_list_ = glGenLists(1);
  glNewList(scene_list_, GL_COMPILE);
  DrawQuads(quads_);
  glEndList();
  if (floor_list_ == 0) floor_list_ = glGenLists(1);
  glNewList(floor_list_, GL_COMPILE);
  DrawQuads(floor_quads_);
  glEndList();
  scene_dirty_ = false;
}

cv::Mat Renderer::Render(const Eigen::Isometry3d& world_from_camera, const PinholeCamera& camera,
                         double near_m, double far_m) {
  CV_Assert(camera.width_px == width_ && camera.height_px == height_);
  std::lock_guard<std::mutex> lock(MesaMutex());
  const ReleaseCurrentOnExit release;
  OSMesaMakeCurrent(context_->ctx, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_);
  if (scene_dirty_) CompileScene();

  glClearColor(static_cast<float>(background_[2] / 255.0), static_cast<float>(background_[1] / 255.0),
               static_cast<float>(background_[0] / 255.0), 1.0f);
  const bool mirror = reflectivity_ > 0.0f && (!floor_quads_.empty() || !dynamic_floor_quads_.empty());
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | (mirror ? GL_STENCIL_BUFFER_BIT : 0));
  glMatrixMode(GL_PROJECTION);
  const std::array<double, 16> projection = GlProjectionFromPinhole(camera, near_m, far_m);
  glLoadMatrixd(projection.data());
  // View: OpenGL eye from world = diag(1, -1, -1) * camera_from_world.
  Eigen::Matrix4d gl_from_camera = Eigen::Matrix4d::Identity();
  gl_from_camera(1, 1) = -1;
  gl_from_camera(2, 2) = -1;
  const Eigen::Matrix4d view = gl_from_camera * world_from_camera.inverse().matrix();
  glMatrixMode(GL_MODELVIEW);
  if (mirror) {
    // A planar mirror with the stencil buffer, as OpenGL's fixed pipeline does it.
    // 1. The floor's pixels into the stencil buffer; colour and depth untouched.
    glLoadMatrixd(view.data());  // Eigen is column-major, as OpenGL wants
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDepthMask(GL_FALSE);
    glCallList(floor_list_);
    DrawQuads(dynamic_floor_quads_);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);
    // 2. On those pixels only, the scene mirrored in z = 0 (the view times diag(1, 1, -1),
    // a reflection, so faces turn their winding; nothing is culled), clipped to what lies
    // above the floor in the scene (the plane is given in object coordinates, so it is set
    // under the mirrored view).
    glStencilFunc(GL_EQUAL, 1, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    Eigen::Matrix4d mirror_z = Eigen::Matrix4d::Identity();
    mirror_z(2, 2) = -1;
    const Eigen::Matrix4d mirrored_view = view * mirror_z;
    glLoadMatrixd(mirrored_view.data());
    const GLdouble above_floor[4] = {0.0, 0.0, 1.0, -1e-6};  // z >= 1e-6 stays
    glClipPlane(GL_CLIP_PLANE0, above_floor);
    glEnable(GL_CLIP_PLANE0);
    glCallList(scene_list_);
    DrawQuads(dynamic_quads_);
    glDisable(GL_CLIP_PLANE0);
    glDisable(GL_STENCIL_TEST);
    glClear(GL_DEPTH_BUFFER_BIT);
  }
  glLoadMatrixd(view.data());
  glCallList(scene_list_);
  DrawQuads(dynamic_quads_);
  if (mirror) {
    // 3. The floor over its mirror image where nothing nearer hides it:
    // floor * (1 - r) + mirror * r, by a constant blend factor.
    glEnable(GL_BLEND);
    glBlendColor(0.0f, 0.0f, 0.0f, 1.0f - reflectivity_);
    glBlendFunc(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA);
    glCallList(floor_list_);
    DrawQuads(dynamic_floor_quads_);
    glDisable(GL_BLEND);
  } else {
    glCallList(floor_list_);
    DrawQuads(dynamic_floor_quads_);
  }
  glFinish();

  cv::Mat bgra(height_, width_, CV_8UC4, buffer_.data());
  cv::Mat out;
  cv::cvtColor(bgra, out, cv::COLOR_BGRA2BGR);
  return out;
}

}  // namespace otsv::sim
