// Renders a MuJoCo model off-screen at a fixed size: its own copy of the model (with the
// off-screen buffer sized to the request and the render effects chosen) and its own mjData,
// into which the caller copies the simulation state. It never touches the simulator's model
// or data, so rendering cannot change a run.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <mujoco/mujoco.h>

#include "render/render_options.h"
#include "sim/mujoco_util.h"

namespace carbench::render {

// Axis-aligned extent of the static world (floor planes, walls), for the top camera.
struct WorldBounds {
  double x_min = -1, x_max = 1, y_min = -1, y_max = 1;
};
WorldBounds worldBounds(const mjModel* m);

// A camera pose for a free camera (MuJoCo's mjvCamera fields).
struct FreeCamera {
  std::array<double, 3> lookat{0, 0, 0};
  double distance = 2.0;
  double azimuth_deg = 0.0;
  double elevation_deg = -30.0;
  double fovy_deg = 45.0;
};

// A free camera above the middle of `b`, looking straight down, far away with a narrow field
// of view so that the picture is nearly orthographic and shows all of `b` at `aspect` (w/h).
FreeCamera topCamera(const WorldBounds& b, double aspect);

// One line of the frame's legend: a colour swatch and its meaning.
struct LegendEntry {
  std::string label;
  std::array<float, 3> rgb{1, 1, 1};
};

class SceneRenderer {
 public:
  // Creates the OSMesa context, copies `sim_model` and builds MuJoCo's render context. Throws
  // core::ConfigError when the off-screen buffer cannot be created at the requested size or is
  // not the buffer in use, or when the fixed camera is not in the model.
  SceneRenderer(const mjModel* sim_model, const RenderOptions& options, int extra_geoms);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  std::string glRenderer() const;

  // Copies the pose of everything from `sim_data` (a data of the model passed in) and computes
  // the positions the renderer needs, in this renderer's own mjData.
  void setState(const mjData* sim_data);
  // Builds the abstract scene from the current state seen by `camera` (a free camera), or by
  // the fixed camera chosen in the options when `use_fixed` is true. Overlays are appended to
  // the returned scene's geoms afterwards (see overlays.h).
  mjvScene& updateScene(const FreeCamera& camera, bool use_fixed);
  // Renders the scene, a text block (left column: labels, right: values; one line each) at the
  // top left and the legend at the bottom left, both in light text on a near-black panel.
  void render(const std::string& labels, const std::string& values, const std::vector<LegendEntry>& legend = {});
  // Reads the rendered picture: RGBA, 4 bytes per pixel, bottom row first.
  void readRgba(unsigned char* out);

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  // Owned through RAII so that a constructor that throws (an unknown camera, a buffer that
  // cannot be made) frees everything it had built.
  sim::ModelPtr model_;
  sim::DataPtr data_;
  int width_, height_, samples_;
  int fixed_camera_ = -1;

  int textWidth(const std::string& text) const;
  void drawTextBlock(const std::string& labels, const std::string& values);
  void drawLegend(const std::vector<LegendEntry>& legend);
};

}  // namespace carbench::render
