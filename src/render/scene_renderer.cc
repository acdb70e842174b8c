#include "render/scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "render/gl_context.h"

namespace carbench::render {
namespace {

// MuJoCo's mju_error() exits the process unless a handler is installed, and its GL loader
// keeps global function pointers: context creation is serialised, and errors raised while
// creating it are collected for this thread and turned into a ConfigError afterwards.
std::mutex g_context_mutex;
thread_local std::string* t_capture = nullptr;
void (*g_previous_error)(const char*) = nullptr;

void onMujocoError(const char* msg) {
  if (t_capture != nullptr) {
    *t_capture += msg;
    return;
  }
  if (g_previous_error != nullptr) {
    g_previous_error(msg);
    return;
  }
  std::fprintf(stderr, "MuJoCo error: %s\n", msg);
  std::abort();
}

void installErrorHandler() {
  static std::once_flag once;
  std::call_once(once, [] {
    g_previous_error = mju_user_error;
    mju_user_error = onMujocoError;
  });
}

using Rgb = std::array<float, 3>;
constexpr Rgb kLabelInk{0.78f, 0.86f, 1.0f};
constexpr Rgb kValueInk{1.0f, 1.0f, 1.0f};
constexpr float kPanelAlpha = 0.88f;

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

// One text line drawn left-aligned from (x, bottom): mjr_label centres its text in the box, so
// the box is exactly as wide as the text; its own background is transparent.
void drawLine(const mjrContext& con, int x, int bottom, int w, int h, const std::string& text, const Rgb& ink) {
  if (text.empty()) return;
  mjr_label(mjrRect{x, bottom, w, h}, mjFONT_NORMAL, text.c_str(), 0, 0, 0, 0, ink[0], ink[1], ink[2], &con);
}

}  // namespace

WorldBounds worldBounds(const mjModel* m) {
  WorldBounds b{1e300, -1e300, 1e300, -1e300};
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != 0) continue;
    const mjtNum* p = m->geom_pos + 3 * g;
    double rx = 0, ry = 0;
    if (m->geom_type[g] == mjGEOM_PLANE) {
      rx = m->geom_size[3 * g];
      ry = m->geom_size[3 * g + 1];
      if (rx <= 0 || ry <= 0) continue;  // infinite plane: no extent
    } else if (m->geom_type[g] == mjGEOM_BOX) {
      // Axis-aligned extent of a rotated box.
      const mjtNum* q = m->geom_quat + 4 * g;
      mjtNum mat[9];
      mju_quat2Mat(mat, q);
      for (int k = 0; k < 3; ++k) {
        rx += std::abs(mat[k]) * m->geom_size[3 * g + k];
        ry += std::abs(mat[3 + k]) * m->geom_size[3 * g + k];
      }
    } else {
      rx = ry = m->geom_rbound[g];
    }
    b.x_min = std::min(b.x_min, p[0] - rx);
    b.x_max = std::max(b.x_max, p[0] + rx);
    b.y_min = std::min(b.y_min, p[1] - ry);
    b.y_max = std::max(b.y_max, p[1] + ry);
  }
  if (b.x_min > b.x_max) b = WorldBounds{};
  return b;
}

FreeCamera topCamera(const WorldBounds& b, double aspect) {
  FreeCamera c;
  c.fovy_deg = 20.0;  // narrow: nearly orthographic from far away
  c.lookat = {0.5 * (b.x_min + b.x_max), 0.5 * (b.y_min + b.y_max), 0.0};
  const double half_h = std::max(0.5 * (b.y_max - b.y_min), 0.5 * (b.x_max - b.x_min) / aspect) * 1.05;
  c.distance = half_h / std::tan(0.5 * c.fovy_deg * core::kPi / 180.0);
  c.azimuth_deg = 90.0;  // world +y up, +x right in the picture
  c.elevation_deg = -90.0;
  return c;
}

struct SceneRenderer::Gl {
  OsMesaContext context;
  mjvScene scene;
  mjvOption option;
  mjvCamera camera;
  mjrContext con;
  Gl() {
    mjv_defaultScene(&scene);
    mjv_defaultOption(&option);
    mjv_defaultCamera(&camera);
    mjr_defaultContext(&con);
  }
  ~Gl() {
    try {
      context.makeCurrent();
    } catch (const core::ConfigError&) {
      return;  // the context is gone with OSMesa; nothing left to free through GL
    }
    mjr_freeContext(&con);  // safe on a default (never made) context
    mjv_freeScene(&scene);
  }
  Gl(const Gl&) = delete;
  Gl& operator=(const Gl&) = delete;
};

SceneRenderer::SceneRenderer(const mjModel* sim_model, const RenderOptions& o, int extra_geoms)
    : width_(o.width), height_(o.height), samples_(o.samples) {
  validateRenderOptions(o);
  installErrorHandler();
  std::lock_guard lock(g_context_mutex);
  gl_ = std::make_unique<Gl>();
  const int max_side = gl_->context.maxRenderbufferSize();
  if (width_ > max_side || height_ > max_side) {
    throw core::ConfigError(fmt::format("--size {}x{}: larger than the renderer's largest buffer ({} px a side)",
                                        width_, height_, max_side));
  }
  model_.reset(mj_copyModel(nullptr, sim_model));
  if (model_ == nullptr) throw core::ConfigError("render: cannot copy the MuJoCo model");
  data_.reset(mj_makeData(model_.get()));
  if (data_ == nullptr) throw core::ConfigError("render: cannot make MuJoCo data for rendering");
  model_->vis.global.offwidth = width_;
  model_->vis.global.offheight = height_;
  model_->vis.quality.offsamples = samples_;
  model_->vis.quality.shadowsize = o.shadow_size;
  if (o.camera.mode == CameraMode::kFixed) {
    fixed_camera_ = mj_name2id(model_.get(), mjOBJ_CAMERA, o.camera.name.c_str());
    if (fixed_camera_ < 0) {
      std::string names;
      for (int i = 0; i < model_->ncam; ++i) {
        const char* n = mj_id2name(model_.get(), mjOBJ_CAMERA, i);
        names += fmt::format("{}{}", names.empty() ? "" : ", ", n != nullptr ? n : "(unnamed)");
      }
      throw core::ConfigError(fmt::format("--camera fixed:{}: no camera of that name in the world or car model ({})",
                                          o.camera.name, names.empty() ? "the model has no cameras" : "cameras: " + names));
    }
  }

  mjv_makeScene(model_.get(), &gl_->scene, model_->ngeom + extra_geoms + 100);
  gl_->scene.flags[mjRND_SHADOW] = o.shadows ? 1 : 0;
  gl_->scene.flags[mjRND_REFLECTION] = o.reflections ? 1 : 0;
  gl_->scene.flags[mjRND_SKYBOX] = 0;

  const int font_scale = height_ <= 300 ? mjFONTSCALE_50 : height_ <= 800 ? mjFONTSCALE_100 : mjFONTSCALE_150;
  std::string errors;
  t_capture = &errors;
  mjr_makeContext(model_.get(), &gl_->con, font_scale);
  mjr_setBuffer(mjFB_OFFSCREEN, &gl_->con);
  t_capture = nullptr;
  if (!errors.empty()) {
    throw core::ConfigError(fmt::format("render: MuJoCo could not create the off-screen buffer at {}x{}: {}", width_,
                                        height_, errors));
  }
  if (gl_->con.currentBuffer != mjFB_OFFSCREEN || gl_->con.offFBO == 0) {
    throw core::ConfigError("render: the off-screen framebuffer is not in use (mjr_setBuffer did not select it)");
  }
  // MuJoCo samples textures trilinearly; in llvmpipe that is most of the cost of a textured floor.
  for (int i = 0; i < gl_->con.ntexture; ++i) {
    if (gl_->con.textureType[i] == mjTEXTURE_2D) gl_->context.setTextureFilter(gl_->con.texture[i], o.texture_filter);
  }
  if (gl_->con.offWidth != width_ || gl_->con.offHeight != height_) {
    throw core::ConfigError(fmt::format("render: the off-screen buffer is {}x{}, not the requested {}x{}",
                                        gl_->con.offWidth, gl_->con.offHeight, width_, height_));
  }
}

SceneRenderer::~SceneRenderer() = default;

std::string SceneRenderer::glRenderer() const { return gl_->context.renderer(); }

void SceneRenderer::setState(const mjData* sim_data) {
  data_->time = sim_data->time;
  std::memcpy(data_->qpos, sim_data->qpos, sizeof(mjtNum) * model_->nq);
  if (model_->nmocap > 0) {
    std::memcpy(data_->mocap_pos, sim_data->mocap_pos, sizeof(mjtNum) * 3 * model_->nmocap);
    std::memcpy(data_->mocap_quat, sim_data->mocap_quat, sizeof(mjtNum) * 4 * model_->nmocap);
  }
  mj_kinematics(model_.get(), data_.get());
  mj_comPos(model_.get(), data_.get());
  mj_camlight(model_.get(), data_.get());
}

mjvScene& SceneRenderer::updateScene(const FreeCamera& c, bool use_fixed) {
  mjvCamera& cam = gl_->camera;
  if (use_fixed && fixed_camera_ >= 0) {
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = fixed_camera_;
  } else {
    cam.type = mjCAMERA_FREE;
    for (int k = 0; k < 3; ++k) cam.lookat[k] = c.lookat[k];
    cam.distance = c.distance;
    cam.azimuth = c.azimuth_deg;
    cam.elevation = c.elevation_deg;
    model_->vis.global.fovy = static_cast<float>(c.fovy_deg);
  }
  mjv_updateScene(model_.get(), data_.get(), &gl_->option, nullptr, &cam, mjCAT_ALL, &gl_->scene);
  return gl_->scene;
}

void SceneRenderer::render(const std::string& labels, const std::string& values, const std::vector<LegendEntry>& legend) {
  gl_->context.makeCurrent();  // several renderers may share a thread
  const mjrRect viewport{0, 0, width_, height_};
  mjr_render(viewport, &gl_->scene, &gl_->con);
  if (!labels.empty()) drawTextBlock(labels, values);
  if (!legend.empty()) drawLegend(legend);
}

int SceneRenderer::textWidth(const std::string& text) const {
  int w = 0;
  for (unsigned char c : text) w += c < 127 ? gl_->con.charWidth[c] : gl_->con.charWidth[static_cast<int>('?')];
  return w;
}


// MuJoCo's overlay writes grey labels on a dark grey panel; this one writes near-white text
// (labels light blue-grey) on a near-black panel.
void SceneRenderer::drawTextBlock(const std::string& labels, const std::string& values) {
  const auto left = splitLines(labels), right = splitLines(values);
  const int line_h = gl_->con.charHeight + 2, pad = std::max(4, gl_->con.charHeight / 3);
  int wl = 0, wr = 0;
  for (const auto& l : left) wl = std::max(wl, textWidth(l));
  for (const auto& r : right) wr = std::max(wr, textWidth(r));
  const int n = static_cast<int>(std::max(left.size(), right.size()));
  const int gap = 2 * pad, w = wl + gap + wr + 2 * pad, h = n * line_h + 2 * pad;
  const int top = height_ - pad;
  mjr_rectangle(mjrRect{pad, top - h, w, h}, 0.02f, 0.02f, 0.03f, kPanelAlpha);
  for (int i = 0; i < n; ++i) {
    const int bottom = top - pad - (i + 1) * line_h;
    const std::size_t k = static_cast<std::size_t>(i);
    if (k < left.size()) drawLine(gl_->con, 2 * pad, bottom, textWidth(left[k]), line_h, left[k], kLabelInk);
    if (k < right.size()) drawLine(gl_->con, 2 * pad + wl + gap, bottom, textWidth(right[k]), line_h, right[k], kValueInk);
  }
}

// A swatch and a name per entry, bottom left.
void SceneRenderer::drawLegend(const std::vector<LegendEntry>& legend) {
  const int line_h = gl_->con.charHeight + 2, pad = std::max(4, gl_->con.charHeight / 3);
  const int swatch = std::max(6, line_h - 2 * std::max(2, line_h / 5));
  int wt = 0;
  for (const auto& e : legend) wt = std::max(wt, textWidth(e.label));
  const int n = static_cast<int>(legend.size());
  const int w = 3 * pad + swatch + wt + pad, h = n * line_h + 2 * pad;
  mjr_rectangle(mjrRect{pad, pad, w, h}, 0.02f, 0.02f, 0.03f, kPanelAlpha);
  for (int i = 0; i < n; ++i) {
    const auto& e = legend[static_cast<std::size_t>(i)];
    const int bottom = pad + h - pad - (i + 1) * line_h;
    mjr_rectangle(mjrRect{2 * pad, bottom + (line_h - swatch) / 2, swatch, swatch}, e.rgb[0], e.rgb[1], e.rgb[2], 1.0f);
    drawLine(gl_->con, 3 * pad + swatch, bottom, textWidth(e.label), line_h, e.label, kValueInk);
  }
}

void SceneRenderer::readRgba(unsigned char* out) {
  if (samples_ > 0) {
    // Multisampled: MuJoCo resolves into its second buffer; read RGB and widen.
    std::vector<unsigned char> rgb(static_cast<std::size_t>(width_) * height_ * 3);
    mjr_readPixels(rgb.data(), nullptr, mjrRect{0, 0, width_, height_}, &gl_->con);
    const std::size_t n = static_cast<std::size_t>(width_) * height_;
    for (std::size_t i = 0; i < n; ++i) {
      out[4 * i] = rgb[3 * i];
      out[4 * i + 1] = rgb[3 * i + 1];
      out[4 * i + 2] = rgb[3 * i + 2];
      out[4 * i + 3] = 255;
    }
    return;
  }
  gl_->context.readRgba(width_, height_, out);
}

}  // namespace carbench::render
