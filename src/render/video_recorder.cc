#include "render/video_recorder.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <variant>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/files.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "sim/simulator.h"

namespace carbench::render {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr Rgba kPathColour{0.1f, 0.75f, 0.2f, 1.0f};
constexpr Rgba kTruthColour{0.1f, 0.3f, 0.95f, 1.0f};
constexpr Rgba kEstimateColour{1.0f, 0.55f, 0.0f, 1.0f};
constexpr Rgba kBeamColour{0.95f, 0.2f, 0.2f, 0.2f};
constexpr Rgba kHitColour{0.95f, 0.1f, 0.1f, 1.0f};
constexpr Rgba kLookaheadColour{0.9f, 0.1f, 0.9f, 1.0f};
constexpr double kTruthHalfWidthPx = 2.5;  // the truth band: 5 px wide where the camera looks
constexpr double kLineZ = 0.004;  // m above the floor: no z-fighting with the floor plane
constexpr int kOverlayGeoms = 6000;
constexpr std::size_t kBeamStride = 10;
constexpr double kContourGapM = 0.15;  // neighbouring hits further apart are not joined

std::unique_ptr<FrameWriter> makeWriter(const std::string& out, const RenderOptions& o) {
  switch (o.format) {
    case OutputFormat::kMp4: return makeMp4Writer(out, o);
    case OutputFormat::kPngSequence: return makePngSequenceWriter(out, o);
    case OutputFormat::kPngFrame: return makePngFrameWriter(out, o);
  }
  return nullptr;
}

// Every beam as a line would cover the picture: draw one in kBeamStride. The hits are drawn
// as the scan's contour — neighbouring hits joined, straight runs merged — because a
// software renderer pays per geom and 360 markers cost more than the rest of the frame.
void drawScan(mjvScene& scene, const Point3& origin, const std::vector<Point3>& hits, float line_px) {
  std::vector<Point3> rays;
  for (std::size_t i = 0; i < hits.size(); i += kBeamStride) rays.push_back(hits[i]);
  addRays(scene, origin, rays, 1.0f, kBeamColour);
  std::vector<Point3> run;
  auto flush = [&] {
    if (run.size() == 1) run.push_back({run[0].x + 0.01, run[0].y + 0.01, run[0].z});  // a lone hit: a dot
    addPolyline(scene, simplifyPolyline(run, 0.02, 1.0, 0.1), line_px + 1.0f, kHitColour);
    run.clear();
  };
  for (const auto& h : hits) {
    if (!run.empty() && std::hypot(h.x - run.back().x, h.y - run.back().y) > kContourGapM) flush();
    run.push_back(h);
  }
  if (!run.empty()) flush();
}

}  // namespace

VideoRecorder::VideoRecorder(std::string out, RenderOptions options, RenderProgressFn progress)
    : out_(std::move(out)), o_(std::move(options)), progress_(std::move(progress)) {
  validateRenderOptions(o_);
  const std::filesystem::path p(out_);
  if (p.has_parent_path() && !core::isFolder(p.parent_path())) {
    throw core::ConfigError(fmt::format("--out {}: folder {} does not exist", out_, p.parent_path().string()));
  }
  if (o_.format != OutputFormat::kPngSequence && core::isFolder(p)) {
    throw core::ConfigError(fmt::format("--out {}: is a folder, expected a file name", out_));
  }
  const bool async = o_.async_encode && o_.format == OutputFormat::kMp4;
  pipe_ = std::make_unique<FramePipe>(makeWriter(out_, o_), o_.width, o_.height, async);
}

VideoRecorder::~VideoRecorder() = default;

void VideoRecorder::onStart(const scenario::Scenario& sc, const sim::Simulator& sim, const core::Path& path) {
  renderer_ = std::make_unique<SceneRenderer>(sim.model(), o_, kOverlayGeoms);
  stats_.gl_renderer = renderer_->glRenderer();
  scenario_name_ = sc.name;
  path_ = path;
  std::vector<Point3> line;
  for (const auto& pt : path.points) line.push_back({pt.x, pt.y, kLineZ});
  path_line_ = simplifyPolyline(line, 0.02);
  bounds_ = worldBounds(renderer_->model());
  lidar_site_ = mj_name2id(renderer_->model(), mjOBJ_SITE, "lidar");
  if (!o_.overlays.lidar) lidar_site_ = -1;  // no scans drawn: no pose track kept
  if (lidar_site_ >= 0) {
    // The lidar site on the car, measured once at the start (it is rigid).
    renderer_->setState(sim.data());
    const mjData* d = renderer_->data();
    Pose3 site;
    site.p = {d->site_xpos[3 * lidar_site_], d->site_xpos[3 * lidar_site_ + 1], d->site_xpos[3 * lidar_site_ + 2]};
    for (std::size_t k = 0; k < 9; ++k) site.R[k] = d->site_xmat[9 * static_cast<std::size_t>(lidar_site_) + k];
    lidar_track_.setMount(relativePose(carPose(sim.truth()), site));
    lidar_track_.add(sim.now(), sim.truth());
  }
  end_ = core::toNanos(sc.duration_s);
  total_frames_ = static_cast<std::size_t>((end_ * o_.fps + core::kNanosPerSecond - 1) /
                                           core::kNanosPerSecond);
  if (o_.format == OutputFormat::kPngFrame) {
    // Only the frame at the requested time: start the frame clock there.
    next_frame_ = -1;
    total_frames_ = 1;
  }
}

void VideoRecorder::onStep(const sim::Simulator& sim, const scenario::StackView& stack) {
  if (failed_ || !renderer_) return;
  const core::Nanos now = sim.now();
  // Trails follow every step (cheap); pictures only at video time.
  const core::GroundTruth gt = sim.truth();
  if (lidar_site_ >= 0) lidar_track_.add(now, gt);
  truth_trail_.add(gt.pose.x, gt.pose.y, kLineZ * 2);
  if (stack.estimate != nullptr) {
    const core::Pose2 e = stack.map_to_odom.compose(stack.estimate->pose);
    estimate_trail_.add(e.x, e.y, kLineZ * 3);
  }
  try {
    if (o_.format == OutputFormat::kPngFrame) {
      if (next_frame_ == -1 && now >= core::toNanos(o_.frame_time_s)) {
        renderFrame(sim, stack, sim.time());
        next_frame_ = 0;
      }
      return;
    }
    while (true) {
      const core::Nanos t_frame =
          next_frame_ * core::kNanosPerSecond / o_.fps;
      if (t_frame >= end_ || now < t_frame) break;
      renderFrame(sim, stack, sim.time());
      ++next_frame_;
    }
  } catch (...) {
    // Never throw into the run (that would turn into a failed run): stop and report at the end.
    failed_ = true;
    error_ = std::current_exception();
  }
}

void VideoRecorder::onMessage(double /*t_delivered*/, const core::SensorMessage& message) {
  if (lidar_site_ < 0) return;
  if (const auto* scan = std::get_if<core::LaserScan>(&message)) {
    if (auto placed = placeScan(*scan, lidar_track_)) scan_ = std::move(placed);
  }
}

void VideoRecorder::renderFrame(const sim::Simulator& sim, const scenario::StackView& stack, double t) {
  const auto t0 = Clock::now();
  renderer_->setState(sim.data());
  const core::GroundTruth gt = sim.truth();
  const FreeCamera cam = camera(gt.pose);
  mjvScene& scene = renderer_->updateScene(cam, o_.camera.mode == CameraMode::kFixed);
  // Metres per pixel where the camera looks (a fixed camera: as the follow camera's).
  const double m_per_px = 2.0 * cam.distance * std::tan(0.5 * cam.fovy_deg * core::kPi / 180.0) / o_.height;
  drawOverlays(scene, stack, m_per_px);
  std::string labels, values;
  if (o_.overlays.text) textOverlay(gt, t, &labels, &values);
  stats_.scene_s += since(t0);
  captureFrame(labels, values);
}

std::vector<LegendEntry> VideoRecorder::legend() const {
  const auto& ov = o_.overlays;
  std::vector<LegendEntry> out;
  auto add = [&](bool on, const char* label, Rgba c) {
    if (on) out.push_back({label, {c.r, c.g, c.b}});
  };
  add(ov.path, "reference path", kPathColour);
  add(ov.truth, "true trajectory", kTruthColour);
  add(ov.estimate, "estimate", kEstimateColour);
  add(ov.lidar, "lidar hits", kHitColour);
  add(ov.lookahead, "lookahead", kLookaheadColour);
  return out;
}

FreeCamera VideoRecorder::camera(const core::Pose2& car) {
  const double aspect = static_cast<double>(o_.width) / o_.height;
  if (o_.camera.mode == CameraMode::kTop) return topCamera(bounds_, aspect);
  return followCamera(follow_, car, 1.0 / o_.fps, o_);
}

void VideoRecorder::drawOverlays(mjvScene& scene, const scenario::StackView& stack, double m_per_px) {
  const float line_px = o_.height >= 600 ? 3.0f : 2.0f;
  const auto& ov = o_.overlays;
  if (ov.path) addPolyline(scene, path_line_, line_px, kPathColour);
  // The truth as a band under the estimate's line, so it shows on both sides where they overlap.
  if (ov.truth) addRibbon(scene, truth_trail_.forDrawing(), kTruthHalfWidthPx * m_per_px, kTruthColour);
  if (ov.estimate) addPolyline(scene, estimate_trail_.forDrawing(), line_px, kEstimateColour);
  if (ov.lidar && scan_) drawScan(scene, scan_->origin, scan_->hits, line_px);
  if (ov.lookahead && stack.lookahead) {
    const core::Pose2 la = stack.map_to_odom.compose(*stack.lookahead);
    addSphere(scene, Point3{la.x, la.y, 0.03}, 0.03, kLookaheadColour);
  }
}

void VideoRecorder::textOverlay(const core::GroundTruth& gt, double t, std::string* labels, std::string* values) {
  const double speed = std::hypot(gt.linear_velocity.x(), gt.linear_velocity.y());
  std::string lateral = "-";
  if (path_.points.size() >= 2) {
    const auto proj = core::projectOntoPath(path_, gt.pose.x, gt.pose.y, path_hint_, 5, 200);
    path_hint_ = proj.segment;
    lateral = fmt::format("{:+.3f} m", proj.lateral);
  }
  *labels = "scenario\ntime\nspeed\nlateral error";
  *values = fmt::format("{}\n{:.2f} s\n{:.2f} m/s\n{}", scenario_name_, t, speed, lateral);
}

void VideoRecorder::captureFrame(const std::string& labels, const std::string& values) {
  auto t0 = Clock::now();
  renderer_->render(labels, values, o_.overlays.text ? legend() : std::vector<LegendEntry>{});
  stats_.render_s += since(t0);
  t0 = Clock::now();
  unsigned char* buffer = pipe_->buffer();
  stats_.submit_s += since(t0);
  t0 = Clock::now();
  renderer_->readRgba(buffer);
  stats_.readback_s += since(t0);
  t0 = Clock::now();
  pipe_->submit();
  stats_.submit_s += since(t0);
  ++stats_.frames;
  if (progress_ && (stats_.frames - last_progress_ >= 30 || stats_.frames == total_frames_)) {
    last_progress_ = stats_.frames;
    progress_(stats_.frames, total_frames_);
  }
}

void VideoRecorder::onFinish(const scenario::RunResult& /*result*/) {
  if (error_) {
    renderer_.reset();
    pipe_.reset();  // removes the temporary file
    std::rethrow_exception(error_);
  }
  if (!renderer_) throw core::ConfigError(fmt::format("{}: the run ended before rendering started", out_));
  const auto t0 = Clock::now();
  pipe_->finish();
  stats_.finish_s = since(t0);
  stats_.frames = pipe_->frames();
  // A run that ends early (path done, goal reached) renders fewer frames than its duration
  // promised: the last report says how many there are.
  if (progress_ && stats_.frames > 0 && last_progress_ != stats_.frames) progress_(stats_.frames, stats_.frames);
  renderer_.reset();
}

}  // namespace carbench::render
