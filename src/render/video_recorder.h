// A run observer that renders the run as it goes: one frame every 1/fps of simulated time
// (frame k shows the state at the first physics step at or after k / fps, for k / fps before
// the scenario's end), with the overlays drawn into the scene, to an MP4, a PNG sequence or a
// single PNG. It only reads the simulator and the stack view and renders with its own copy of
// the model, so the run's metrics are the same with and without it.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/path.h"
#include "core/path_geometry.h"
#include "core/time.h"
#include "render/follow_camera.h"
#include "render/frame_sink.h"
#include "render/overlays.h"
#include "render/render_options.h"
#include "render/scan_pose.h"
#include "render/scene_renderer.h"
#include "scenario/run_observer.h"

namespace carbench::render {

// Wall-clock figures of a recording (throughput report only; never part of a result).
struct RecorderStats {
  std::size_t frames = 0;
  double scene_s = 0.0;     // state copy, scene update and overlays
  double render_s = 0.0;    // mjr_render + text overlay
  double readback_s = 0.0;  // reading the pixels
  double submit_s = 0.0;    // waiting for / handing over to the writer (encode when not async)
  double finish_s = 0.0;    // flushing the encoder at the end
  std::string gl_renderer;
};

using RenderProgressFn = std::function<void(std::size_t frame, std::size_t total_frames)>;

class VideoRecorder : public scenario::RunObserver {
 public:
  // `out` is the MP4 file, the PNG folder or the PNG file, by options.format. Validates the
  // options and opens the writer (temporary name) at once, so bad options, a missing codec or
  // an unwritable path fail before the run starts (core::ConfigError).
  VideoRecorder(std::string out, RenderOptions options, RenderProgressFn progress = {});
  ~VideoRecorder() override;

  void onStart(const scenario::Scenario& scenario, const sim::Simulator& sim, const core::Path& path) override;
  void onStep(const sim::Simulator& sim, const scenario::StackView& stack) override;
  // A delivered scan is placed at once, with the lidar poses of its beams' times (scan_pose.h).
  void onMessage(double t_delivered, const core::SensorMessage& message) override;
  // Finishes the file and renames it into place; throws core::ConfigError on a writer error.
  void onFinish(const scenario::RunResult& result) override;

  const RecorderStats& stats() const { return stats_; }
  const std::string& out() const { return out_; }
  // The last scan as it is drawn (world points); nullopt before the first scan.
  const std::optional<PlacedScan>& lastScan() const { return scan_; }

 private:
  void renderFrame(const sim::Simulator& sim, const scenario::StackView& stack, double t);
  // The frame's camera: the top view, else the follow camera behind `car` (which it smooths).
  FreeCamera camera(const core::Pose2& car);
  // Path, trails, lidar and lookahead, as the options select them; `m_per_px` is the picture's
  // scale where the camera looks (for the truth band's width).
  void drawOverlays(mjvScene& scene, const scenario::StackView& stack, double m_per_px);
  // The colours of the overlays that are drawn, with their meaning.
  std::vector<LegendEntry> legend() const;
  // The text block: scenario, time, speed and lateral error at the true pose.
  void textOverlay(const core::GroundTruth& truth, double t, std::string* labels, std::string* values);
  // Renders, reads the pixels back and hands them to the writer; reports progress.
  void captureFrame(const std::string& labels, const std::string& values);

  std::string out_;
  RenderOptions o_;
  RenderProgressFn progress_;
  std::unique_ptr<FramePipe> pipe_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::string scenario_name_;
  core::Path path_;
  std::vector<Point3> path_line_;
  Trail truth_trail_{0.01}, estimate_trail_{0.01};
  WorldBounds bounds_;
  FollowState follow_;
  int lidar_site_ = -1;  // -1: the model has no lidar site, or the lidar is not drawn
  LidarTrack lidar_track_;
  std::optional<PlacedScan> scan_;
  std::size_t path_hint_ = 0;
  std::int64_t next_frame_ = 0;  // index of the next frame to render
  core::Nanos end_ = 0;
  std::size_t total_frames_ = 0;
  std::size_t last_progress_ = 0;
  bool failed_ = false;  // a frame failed: the error is rethrown from onFinish
  std::exception_ptr error_;
  RecorderStats stats_;
};

}  // namespace carbench::render
