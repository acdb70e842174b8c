// carbench render, and the video options of carbench run and carbench sweep: off-screen
// rendering of a run (src/render/) to an H.264 MP4, a PNG sequence or one PNG snapshot.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "app/cli.h"
#include "app/video_options.h"
#include "batch/sweep.h"
#include "batch/sweep_run.h"
#include "core/error.h"
#include "render/render_run.h"
#include "scenario/scenario.h"
#include "scenario/results.h"

namespace carbench::app {

namespace fs = std::filesystem;

// What --size / --camera / --fps (and the rest) asked for, before validation.
struct VideoRequest {
  std::string target;  // run: the MP4 file; sweep: best | worst | all
  std::string metric = "lateral_rms_m";
  std::string size = "1280x720";
  std::string camera = "follow";
  std::string texture_filter = "nearest";
  render::RenderOptions options;

  render::RenderOptions resolved() const {
    render::RenderOptions o = options;
    render::parseSize(size, o.width, o.height);
    o.camera = render::parseCamera(camera);
    o.texture_filter = render::parseTextureFilter(texture_filter);
    render::validateRenderOptions(o);
    return o;
  }
};

namespace {

// The options that say what the picture looks like; `prefix` is "--" for render and "--video-"
// for run and sweep.
void addLookOptions(CLI::App* cmd, VideoRequest& r, const std::string& prefix) {
  cmd->add_option(prefix + "camera", r.camera,
                  "follow (behind and above the car, smoothed), top (the whole world from above) or fixed:NAME "
                  "(a camera in the world file); default follow");
  cmd->add_option(prefix + "size", r.size, "WIDTHxHEIGHT in pixels, even, 16..4096; default 1280x720");
  cmd->add_option(prefix + "fps", r.options.fps, "frames per second of simulated time, 1..120; default 30");
  cmd->add_option(prefix + "crf", r.options.crf, "H.264 quality: constant rate factor 0 (lossless) .. 51; default 23");
  cmd->add_option(prefix + "preset", r.options.preset, "x264 preset ultrafast .. veryslow (slower: smaller file, more CPU); default superfast");
}

// A flag that turns a default-on setting off. (CLI11's "!--flag" form shows "{false}" in --help.)
void addOffSwitch(CLI::App* cmd, const std::string& name, bool* setting, const std::string& what) {
  cmd->add_flag_callback(name, [setting] { *setting = false; }, what);
}

void addDetailOptions(CLI::App* cmd, VideoRequest& r) {
  auto& o = r.options;
  cmd->add_option("--codec", o.codec, "H.264 encoder of libavcodec; default libx264");
  cmd->add_option("--encoder-threads", o.encoder_threads, "x264 threads, 0..64 (0: automatic); default 0");
  addOffSwitch(cmd, "--sync-encode", &o.async_encode, "encode on the rendering thread (default: a second thread overlaps encoding and rendering)");
  cmd->add_flag("--shadows", o.shadows, "draw shadows (slow in a software renderer); default off");
  cmd->add_option("--shadow-size", o.shadow_size, "shadow map size in pixels, 128..8192; default 1024");
  cmd->add_flag("--reflections", o.reflections, "reflective floor (draws the scene twice); default off");
  cmd->add_option("--texture-filter", r.texture_filter, "nearest, bilinear or trilinear (MuJoCo's; about 1.5x the CPU per frame); default nearest");
  cmd->add_option("--samples", o.samples, "multisampling (anti-aliasing) samples, 0..16; default 0");
  cmd->add_option("--follow-distance", o.follow_distance_m, "follow camera distance to the car, m, 0.2..50; default 2.5");
  cmd->add_option("--follow-elevation", o.follow_elevation_deg, "follow camera pitch, degrees, -89..-1; default -35");
  cmd->add_option("--follow-smoothing", o.follow_smoothing_s, "follow camera smoothing time constant, s, 0..10; default 0.5");
  auto& ov = o.overlays;
  addOffSwitch(cmd, "--no-path", &ov.path, "do not draw the reference path (green)");
  addOffSwitch(cmd, "--no-truth", &ov.truth, "do not draw the true trajectory (blue)");
  addOffSwitch(cmd, "--no-estimate", &ov.estimate, "do not draw the estimated trajectory (orange)");
  addOffSwitch(cmd, "--no-lidar", &ov.lidar, "do not draw the lidar beams and hits (red)");
  addOffSwitch(cmd, "--no-lookahead", &ov.lookahead, "do not draw the controller's lookahead point (magenta)");
  addOffSwitch(cmd, "--no-text", &ov.text, "do not write time, speed, lateral error and scenario name, nor the colour legend");
}

bool onTerminal() { return isatty(fileno(stderr)) != 0; }

// Frames on a terminal in place; otherwise a line every quarter.
render::RenderProgressFn frameProgress(const std::string& label, bool quiet) {
  if (quiet) return {};
  const bool tty = onTerminal();
  auto last_quarter = std::make_shared<std::size_t>(0);
  return [label, tty, last_quarter](std::size_t frame, std::size_t total) {
    if (tty) {
      std::fprintf(stderr, "\r%s: frame %zu / %zu", label.c_str(), frame, total);
    } else {
      const std::size_t quarter = total > 0 ? 4 * frame / total : 0;
      if (quarter == *last_quarter) return;
      *last_quarter = quarter;
      std::fprintf(stderr, "%s: frame %zu / %zu\n", label.c_str(), frame, total);
    }
    std::fflush(stderr);
  };
}

void clearLine(bool quiet) {
  if (!quiet && onTerminal()) std::fprintf(stderr, "\r\033[K");
}

void printSummary(const render::RenderedRun& r, const std::string& out, const render::RenderOptions& o) {
  const auto& s = r.stats;
  printRunStatus(r.result);
  for (const char* k : {"lateral_rms_m", "yaw_rms_rad", "cmd_jitter_std_rad_s"}) {
    if (auto it = r.result.metrics.find(k); it != r.result.metrics.end()) fmt::print("  {:<26} {:.4f}\n", k, it->second);
  }
  const double per_frame = s.frames > 0 ? 1e3 / static_cast<double>(s.frames) : 0.0;
  fmt::print("  {} frame{} {}x{} at {} fps ({:.1f} s of video) -> {}\n", s.frames, s.frames == 1 ? "" : "s", o.width,
             o.height, o.fps, static_cast<double>(s.frames) / o.fps, out);
  fmt::print("  {:.2f} s wall ({:.1f} frames/s); per frame: scene {:.2f} ms, render {:.2f} ms, read {:.2f} ms, encode wait {:.2f} ms; {}\n",
             r.wall_s, r.wall_s > 0 ? static_cast<double>(s.frames) / r.wall_s : 0.0, s.scene_s * per_frame,
             s.render_s * per_frame, s.readback_s * per_frame, s.submit_s * per_frame, s.gl_renderer);
}

struct RenderCommand {
  std::string file;
  std::string out;
  std::string png_dir;
  std::int64_t seed = -1;
  std::vector<std::string> sets;
  double frame = -1.0;
  bool quiet = false;
  VideoRequest video;
};

int runRender(const RenderCommand& c) {
  render::RenderOptions o = c.video.resolved();
  if (c.frame >= 0 && !c.png_dir.empty()) throw core::ConfigError("--frame and --png-dir: choose one");
  if (c.frame >= 0) {
    o.format = render::OutputFormat::kPngFrame;
    o.frame_time_s = c.frame;
  } else if (!c.png_dir.empty()) {
    o.format = render::OutputFormat::kPngSequence;
  }
  render::validateRenderOptions(o);
  const scenario::Scenario sc = scenario::loadScenario(c.file, c.sets);
  if (c.frame > sc.duration_s) {
    throw core::ConfigError(fmt::format("--frame {}: after the end of the run (duration_s = {} s)", c.frame, sc.duration_s));
  }
  const std::int64_t seed = c.seed >= 0 ? c.seed : sc.seed;
  std::string out = o.format == render::OutputFormat::kPngSequence ? c.png_dir : c.out;
  if (out.empty()) {
    const fs::path dir = fs::path("results") / sc.name / fmt::format("seed_{}", seed);
    createOutFolder(dir.string());
    out = (dir / (o.format == render::OutputFormat::kPngFrame ? fmt::format("frame_{:g}s.png", c.frame) : "video.mp4")).string();
  }
  if (o.format != render::OutputFormat::kPngSequence) prepareOutputFile(out);
  const auto r = render::renderScenario(sc, seed, out, o, {}, frameProgress(sc.name, c.quiet));
  clearLine(c.quiet);
  if (!c.quiet) printSummary(r, out, o);
  return r.result.pass ? 0 : 1;
}

void addRender(CLI::App& app) {
  auto c = std::make_shared<RenderCommand>();
  auto* cmd = app.add_subcommand("render", "Run a scenario and render it off-screen to an MP4 video (or PNGs)");
  cmd->add_option("scenario", c->file, "scenario JSON file (see scenarios/)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", c->out, "the MP4 file, or the PNG file with --frame (default: results/<scenario>/seed_<seed>/video.mp4)");
  cmd->add_option("--png-dir", c->png_dir, "write a PNG sequence DIR/frame_000000.png ... instead of an MP4 (DIR must not exist, or be empty)");
  cmd->add_option("--frame", c->frame, "write one PNG snapshot at this simulated time, s (>= 0)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", c->seed, "seed of every noise stream (default: the scenario's)")->check(CLI::Range(INT64_C(0), INT64_MAX));
  cmd->add_option("--set", c->sets, "override a scenario key, e.g. --set duration_s=10 (repeatable)");
  cmd->add_flag("--quiet", c->quiet, "print nothing; the exit code tells pass (0) / fail (1) / bad input (2)");
  addLookOptions(cmd, c->video, "--");
  addDetailOptions(cmd, c->video);
  cmd->footer(
      "Renders at video time: one frame every 1/fps of simulated time. The run is the same as `carbench run`\n"
      "with the same seed (same metrics). H.264 (yuv420p) in MP4, written to FILE.tmp and renamed at the end.\n"
      "Overlays: reference path (green), true trajectory (blue band under the estimate), estimate (orange),\n"
      "lidar beams and hits (red, each beam from the true lidar pose at its own time), lookahead point (magenta),\n"
      "text (scenario, time, speed, lateral error) and a colour legend; each has a --no-... switch (--no-text: both).\n"
      "Examples:\n"
      "  carbench render scenarios/standard_track.json --out track.mp4\n"
      "  carbench render scenarios/standard_track.json --camera top --size 640x480 --fps 15\n"
      "  carbench render scenarios/figure_eight.json --frame 12 --out frame.png\n"
      "  carbench render scenarios/standard_track.json --png-dir frames --size 320x240 --no-lidar");
  commands().push_back({cmd, [c] { return runRender(*c); }});
}

}  // namespace

std::shared_ptr<VideoRequest> addVideoOptions(CLI::App* cmd, bool sweep) {
  auto r = std::make_shared<VideoRequest>();
  if (sweep) {
    cmd->add_option("--video", r->target, "also render cases to DIR/videos/<id>.mp4: best or worst (by --video-metric), or all")
        ->check(CLI::IsMember({"best", "worst", "all"}));
    cmd->add_option("--video-metric", r->metric, "the metric that ranks cases for --video best|worst (lower is better); default lateral_rms_m")
        ->check(CLI::Validator(
            [](std::string& name) -> std::string {
              const auto names = scenario::criterionMetrics();
              if (std::find(names.begin(), names.end(), name) != names.end()) return "";
              return fmt::format("{} is not a metric; metrics: {}", name, fmt::join(names, ", "));
            },
            ""));
  } else {
    cmd->add_option("--video", r->target, "also render the run to this MP4 file (see `carbench render` for more options)");
  }
  addLookOptions(cmd, *r, "--video-");
  return r;
}

bool wantsVideo(const VideoRequest& r) { return !r.target.empty(); }

void checkVideoRequest(const VideoRequest& r) {
  if (r.target.empty()) return;
  (void)r.resolved();
}

scenario::RunResult runWithVideo(const VideoRequest& r, const scenario::Scenario& sc, std::int64_t seed,
                                 const scenario::RunOptions& run) {
  const render::RenderOptions o = r.resolved();
  prepareOutputFile(r.target);
  auto rendered = render::renderScenario(sc, seed, r.target, o, run);
  return std::move(rendered.result);
}

void renderSweepVideos(const VideoRequest& r, const batch::Sweep& sweep, const batch::SweepRunReport& report,
                       bool quiet) {
  if (r.target.empty() || report.records.empty()) return;
  const render::RenderOptions o = r.resolved();
  // Failed runs rank worst; then by the metric (lower is better); ties by id.
  auto score = [&](const batch::CaseRecord& c) -> double {
    constexpr double kWorst = std::numeric_limits<double>::infinity();
    if (scenario::runStatusOf(c.result) != scenario::RunStatus::kOk) return kWorst;
    const auto m = c.result.value("metrics", core::Json::object());
    return m.contains(r.metric) && m[r.metric].is_number() ? m[r.metric].get<double>() : kWorst;
  };
  std::vector<const batch::CaseRecord*> chosen;
  for (const auto& c : report.records) chosen.push_back(&c);
  std::stable_sort(chosen.begin(), chosen.end(), [&](const auto* a, const auto* b) { return score(*a) < score(*b); });
  if (r.target == "best") chosen.resize(1);
  if (r.target == "worst") chosen.erase(chosen.begin(), chosen.end() - 1);
  const fs::path dir = fs::path(report.out) / "videos";
  createOutFolder(dir.string());
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const auto& rec = *chosen[i];
    auto it = std::find_if(sweep.cases.begin(), sweep.cases.end(), [&](const auto& c) { return c.id == rec.id; });
    if (it == sweep.cases.end()) continue;
    const std::string out = (dir / (rec.id + ".mp4")).string();
    // Runs are pure functions of (scenario, seed): rendering again gives the recorded case.
    const auto rendered = render::renderScenario(batch::loadCaseScenario(*it), it->seed, out, o, {},
                                                 frameProgress(fmt::format("[{}/{}] {}", i + 1, chosen.size(), rec.id), quiet));
    clearLine(quiet);
    if (!quiet) {
      fmt::print("video {} ({} {} = {:.4g}): {} frames -> {}\n", rec.id, r.target, r.metric, score(rec),
                 rendered.stats.frames, out);
    }
  }
}

void addRenderCommands(CLI::App& app) { addRender(app); }

}  // namespace carbench::app
