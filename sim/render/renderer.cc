#include "sim/render/renderer.h"

#include <GL/osmesa.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/error.h"

namespace gtrs::render {

// GL entry points are fetched from OSMesa itself, so that no other libGL in
// the process (GLU pulls one in) can capture the calls.
struct Renderer::Gl {
  OSMesaContext context = nullptr;
  std::vector<uint8_t> buffer;  // RGBA, bottom row first
  void (*Viewport)(GLint, GLint, GLsizei, GLsizei);
  void (*ClearColor)(GLclampf, GLclampf, GLclampf, GLclampf);
  void (*Clear)(GLbitfield);
  void (*Enable)(GLenum);
  void (*Disable)(GLenum);
  void (*DepthFunc)(GLenum);
  void (*MatrixMode)(GLenum);
  void (*LoadMatrixd)(const GLdouble*);
  void (*EnableClientState)(GLenum);
  void (*VertexPointer)(GLint, GLenum, GLsizei, const void*);
  void (*ColorPointer)(GLint, GLenum, GLsizei, const void*);
  void (*DrawArrays)(GLenum, GLint, GLsizei);
  void (*Finish)();
  GLenum (*GetError)();

  template <typename F>
  void Load(F*& f, const char* name) {
    f = reinterpret_cast<F*>(OSMesaGetProcAddress(name));
    if (!f) throw std::runtime_error(std::string("OSMesa lacks ") + name);
  }

  Gl() {
    // Rasterise on the calling thread, with no helper threads at all:
    // deterministic and safe across fork.
    setenv("LP_NUM_THREADS", "0", 1);
    setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);  // no cache thread, no files in ~/.cache
    cv::setNumThreads(0);  // OpenCV's resizes and degradations run on this thread too
    context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!context) throw std::runtime_error("OSMesa could not create a context");
    Load(Viewport, "glViewport");
    Load(ClearColor, "glClearColor");
    Load(Clear, "glClear");
    Load(Enable, "glEnable");
    Load(Disable, "glDisable");
    Load(DepthFunc, "glDepthFunc");
    Load(MatrixMode, "glMatrixMode");
    Load(LoadMatrixd, "glLoadMatrixd");
    Load(EnableClientState, "glEnableClientState");
    Load(VertexPointer, "glVertexPointer");
    Load(ColorPointer, "glColorPointer");
    Load(DrawArrays, "glDrawArrays");
    Load(Finish, "glFinish");
    Load(GetError, "glGetError");
  }
  ~Gl() {
    if (context) OSMesaDestroyContext(context);
  }

  void MakeCurrent(int w, int h) {
    buffer.resize(static_cast<size_t>(w) * h * 4);  // glClear fills it; reuse avoids page faults
    if (!OSMesaMakeCurrent(context, buffer.data(), GL_UNSIGNED_BYTE, w, h))
      throw std::runtime_error("OSMesa could not bind a " + std::to_string(w) + " x " +
                               std::to_string(h) + " buffer");
  }

  // Draws the chunks for which `visible` holds, consecutive ones in one call.
  template <typename Visible>
  void DrawMesh(const Mesh& m, Visible&& visible) {
    if (m.xyz.empty()) return;
    VertexPointer(3, GL_FLOAT, 0, m.xyz.data());
    ColorPointer(3, GL_UNSIGNED_BYTE, 0, m.rgb.data());
    uint32_t first = 0, count = 0;
    for (const Chunk& c : m.chunks) {
      if (visible(c)) {
        if (count == 0) first = c.first;
        count += c.count;
        continue;
      }
      if (count)
        DrawArrays(GL_TRIANGLES, static_cast<GLint>(first * 3), static_cast<GLsizei>(count * 3));
      count = 0;
    }
    if (count)
      DrawArrays(GL_TRIANGLES, static_cast<GLint>(first * 3), static_cast<GLsizei>(count * 3));
  }
};

namespace {

// GTRS's crops of a 1920 x 1080 image: rows [28, 1052); side cameras
// columns [416, 1504), the centre camera all columns. Stitched width 4096.
constexpr double kCropTop = 28.0, kCropSide = 416.0;

void CheckSize(int w, int h, const char* what) {
  core::Require(
      w >= 8 && h >= 8 && w <= 8192 && h <= 8192, what,
      "image size " + std::to_string(w) + " x " + std::to_string(h) + " is outside 8 ... 8192");
}

}  // namespace

Renderer::Renderer(std::vector<Camera> rig) : rig_(std::move(rig)) {}
Renderer::~Renderer() = default;

std::vector<Renderer::Viewport> Renderer::StitchedViewports(StitchedView view, int width) const {
  const char* names[3] = {"CAM_L0", "CAM_F0", "CAM_R0"};
  if (view == StitchedView::kBack) names[0] = "CAM_R2", names[1] = "CAM_B0", names[2] = "CAM_L2";
  std::vector<Viewport> out;
  const double total = 4096.0;
  double x_full = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Camera& c = FindCamera(rig_, names[i]);
    const double side = i == 1 ? 0.0 : kCropSide * c.width / 1920.0;
    const double top = kCropTop * c.height / 1080.0;
    Viewport v{&c, side, c.width - side, top, c.height - top, 0, 0};
    const double span = i == 1 ? 1920.0 : 1920.0 - 2.0 * kCropSide;
    const int x0 = static_cast<int>(std::lround(x_full / total * width));
    x_full += span;
    const int x1 = static_cast<int>(std::lround(x_full / total * width));
    v.x = x0;
    v.width = x1 - x0;
    out.push_back(v);
  }
  return out;
}

core::Image Renderer::Draw(const SceneMesh& mesh, const core::Scene& scene,
                           const std::vector<Viewport>& viewports, const ViewOptions& options) {
  CheckSize(options.width, options.height, "view options");
  core::Require(options.supersample >= 1 && options.supersample <= 4, "view options",
                "supersample " + std::to_string(options.supersample) + " is outside 1 ... 4");
  if (!gl_) gl_ = std::make_unique<Gl>();
  const int s = options.supersample;
  const int w = options.width * s, h = options.height * s;
  gl_->MakeCurrent(w, h);
  gl_->ClearColor(118 / 255.0f, 162 / 255.0f, 218 / 255.0f, 1.0f);
  gl_->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_->Disable(GL_CULL_FACE);
  gl_->Disable(GL_DITHER);
  gl_->Disable(GL_LIGHTING);
  gl_->EnableClientState(GL_VERTEX_ARRAY);
  gl_->EnableClientState(GL_COLOR_ARRAY);
  const double near = 0.25, far = options.mesh.far_m * 1.5;
  for (const Viewport& v : viewports) {
    if (v.width <= 0) continue;
    const Camera& c = *v.camera;
    const CameraPose pose =
        CameraPoseInWorld(CameraPoseInEgo(c, options.perturbation), scene.ego.pose, mesh.origin);
    // Off-axis frustum over the crop (pixel v grows downwards).
    const double l = (v.crop_x0 - c.cx) / c.fx * near, r = (v.crop_x1 - c.cx) / c.fx * near;
    const double t = (c.cy - v.crop_y0) / c.fy * near, b = (c.cy - v.crop_y1) / c.fy * near;
    const double proj[16] = {2 * near / (r - l),
                             0,
                             0,
                             0,
                             0,
                             2 * near / (t - b),
                             0,
                             0,
                             (r + l) / (r - l),
                             (t + b) / (t - b),
                             -(far + near) / (far - near),
                             -1,
                             0,
                             0,
                             -2 * far * near / (far - near),
                             0};
    // GL eye axes: x right (= -left), y up, z backwards (= -forward).
    const double* axes[3] = {pose.left, pose.up, pose.forward};
    const double sign[3] = {-1.0, 1.0, -1.0};
    double view[16] = {0};
    for (int row = 0; row < 3; ++row) {
      double dot = 0.0;
      for (int col = 0; col < 3; ++col) {
        view[col * 4 + row] = sign[row] * axes[row][col];
        dot += view[col * 4 + row] * pose.position[col];
      }
      view[12 + row] = -dot;
    }
    view[15] = 1.0;
    gl_->Viewport(v.x * s, 0, v.width * s, h);
    gl_->MatrixMode(GL_PROJECTION);
    gl_->LoadMatrixd(proj);
    gl_->MatrixMode(GL_MODELVIEW);
    gl_->LoadMatrixd(view);
    // Chunks wholly outside the crop's left, right or near plane are skipped
    // (the sphere test is conservative: what is drawn is unchanged).
    const double a = (c.cx - v.crop_x0) / c.fx, bnd = (c.cx - v.crop_x1) / c.fx;
    const double na = std::sqrt(1.0 + a * a), nb = std::sqrt(1.0 + bnd * bnd);
    auto visible = [&](const Chunk& ch) {
      const double d[3] = {ch.centre[0] - pose.position[0], ch.centre[1] - pose.position[1],
                           ch.centre[2] - pose.position[2]};
      const double depth = d[0] * pose.forward[0] + d[1] * pose.forward[1] + d[2] * pose.forward[2];
      const double left = d[0] * pose.left[0] + d[1] * pose.left[1] + d[2] * pose.left[2];
      return depth > -ch.radius && (left - a * depth) / na < ch.radius &&
             (bnd * depth - left) / nb < ch.radius;
    };
    gl_->Disable(GL_DEPTH_TEST);  // ground layers: painter's order on z = 0
    gl_->DrawMesh(mesh.ground, visible);
    gl_->Enable(GL_DEPTH_TEST);
    gl_->DepthFunc(GL_LESS);
    gl_->DrawMesh(mesh.solid, visible);
  }
  gl_->Finish();
  if (const GLenum e = gl_->GetError(); e != GL_NO_ERROR)
    throw std::runtime_error("OpenGL error " + std::to_string(e) + " while rendering");
  // RGBA bottom-up to RGB top-down, then area-average the supersampling.
  cv::Mat rgba(h, w, CV_8UC4, gl_->buffer.data()), rgb;
  cv::cvtColor(rgba, rgb, cv::COLOR_RGBA2RGB);
  cv::flip(rgb, rgb, 0);
  core::Image out(options.width, options.height);
  cv::Mat dst(options.height, options.width, CV_8UC3, out.rgb.data());
  if (s == 1)
    rgb.copyTo(dst);
  else
    cv::resize(rgb, dst, dst.size(), 0, 0, cv::INTER_AREA);
  return out;
}

core::Image Renderer::Stitched(const core::Scene& scene, StitchedView view,
                               const ViewOptions& options) {
  const SceneMesh mesh = BuildSceneMesh(scene, options.mesh);
  return Draw(mesh, scene, StitchedViewports(view, options.width), options);
}

std::pair<core::Image, core::Image> Renderer::FrontAndBack(const core::Scene& scene,
                                                           const ViewOptions& options) {
  const SceneMesh mesh = BuildSceneMesh(scene, options.mesh);
  core::Image front =
      Draw(mesh, scene, StitchedViewports(StitchedView::kFront, options.width), options);
  core::Image back =
      Draw(mesh, scene, StitchedViewports(StitchedView::kBack, options.width), options);
  return {std::move(front), std::move(back)};
}

core::Image Renderer::SingleCamera(const core::Scene& scene, const std::string& camera,
                                   const ViewOptions& options) {
  const Camera& c = FindCamera(rig_, camera);
  const SceneMesh mesh = BuildSceneMesh(scene, options.mesh);
  return Draw(mesh, scene, {{&c, 0.0, double(c.width), 0.0, double(c.height), 0, options.width}},
              options);
}

}  // namespace gtrs::render
