// bench_render: off-screen rendering of the standard track (src/render/). BM_Frame times one
// video frame — state copy, scene and overlays, render, readback, colour conversion and H.264
// encoding — at a size and with one render set-up, the simulation being stepped to the next
// frame time outside the timed region. BM_StandardTrack renders the whole standard track and
// reports the wall time and how much faster than real time it was. The "cpu_ms_per_frame"
// counter is process CPU time (llvmpipe and x264 run their own threads).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>

#include "render/render_run.h"
#include "render/video_recorder.h"
#include "scenario/scenario.h"
#include "sim/simulator.h"

namespace carbench::render {
namespace {

namespace fs = std::filesystem;

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string scenarioFile() { return std::string(CARBENCH_BENCH_DATA_DIR) + "/scenarios/standard_track.json"; }
std::string outFile(const std::string& name) { return (fs::temp_directory_path() / ("carbench_bench_" + name)).string(); }

// The render set-ups compared (each one knob away from "tuned", the default).
enum Setup : int {
  kTuned = 0,         // defaults: no shadows, no reflection, no multisampling, nearest texels, async encode, superfast
  kMujocoDefaults,    // MuJoCo's own: shadows (4096 map), reflections, 4x multisampling, trilinear; sync encode
  kSyncEncode,        // tuned, encoding on the rendering thread
  kNoOverlays,        // tuned without overlays
  kShadows1024,       // tuned + shadows with a 1024 map
  kReflections,       // tuned + reflective floor
  kSamples4,          // tuned + 4x multisampling
  kUltrafast,         // tuned with x264 preset ultrafast
  kMedium,            // tuned with x264 preset medium
  kVeryfast,          // tuned with x264 preset veryfast
  kTrilinear,         // tuned with MuJoCo's trilinear texture sampling
  kLast = kTrilinear,
};

const char* setupName(int s) {
  static const char* const kNames[] = {"tuned", "mujoco_defaults", "sync_encode", "no_overlays", "shadows_1024",
                                       "reflections", "samples_4", "x264_ultrafast", "x264_medium", "x264_veryfast", "trilinear"};
  return kNames[s];
}

RenderOptions setupOptions(int setup, int w, int h) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  switch (setup) {
    case kMujocoDefaults:
      o.shadows = true;
      o.shadow_size = 4096;
      o.reflections = true;
      o.samples = 4;
      o.async_encode = false;
      o.texture_filter = TextureFilter::kTrilinear;
      break;
    case kTrilinear: o.texture_filter = TextureFilter::kTrilinear; break;
    case kSyncEncode: o.async_encode = false; break;
    case kNoOverlays: o.overlays = OverlayOptions{false, false, false, false, false, false}; break;
    case kShadows1024: o.shadows = true; break;
    case kReflections: o.reflections = true; break;
    case kSamples4: o.samples = 4; break;
    case kUltrafast: o.preset = "ultrafast"; break;
    case kMedium: o.preset = "medium"; break;
    case kVeryfast: o.preset = "veryfast"; break;
    default: break;
  }
  return o;
}

void BM_Frame(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const int setup = static_cast<int>(state.range(2));
  const scenario::Scenario sc = scenario::loadScenario(scenarioFile());
  sim::Simulator sim(sc.sim, static_cast<std::uint64_t>(sc.seed), sc.source);
  const std::string out = outFile("frame.mp4");
  VideoRecorder recorder(out, setupOptions(setup, w, h));
  core::Path path = planning::generatePath(sc.path);
  recorder.onStart(sc, sim, path);
  // The car drives an open-loop arc so that consecutive frames differ as in a real video.
  core::Twist cmd{0.0, 0.35, 0.2};
  core::Odometry estimate;
  core::LaserScan scan;
  bool have_scan = false;
  const core::Nanos frame_ns = core::kNanosPerSecond / 30;
  auto stepToNextFrame = [&] {
    const core::Nanos until = sim.now() + frame_ns;
    while (sim.now() < until) {
      if (sim.now() % (core::kNanosPerSecond / 50) == 0) sim.publish(cmd);
      sim.step();
      for (auto& m : sim.takeDelivered()) {
        if (auto* s = std::get_if<core::LaserScan>(&m)) {
          scan = *s;
          have_scan = true;
        }
      }
    }
    estimate.pose = sim.truth().pose;
  };
  stepToNextFrame();
  scenario::StackView view;
  view.estimate = &estimate;
  view.command = &cmd;
  // Warm up: the first frames compile llvmpipe's shaders.
  for (int i = 0; i < 5; ++i) {
    view.last_scan = have_scan ? &scan : nullptr;
    recorder.onStep(sim, view);
    stepToNextFrame();
  }
  const std::size_t frames_before = recorder.stats().frames;
  const double cpu0 = processCpuSeconds();
  double stepping_cpu = 0.0;
  for (auto _ : state) {
    view.last_scan = have_scan ? &scan : nullptr;
    view.lookahead = core::Pose2{estimate.pose.x + 0.3 * std::cos(estimate.pose.yaw),
                                 estimate.pose.y + 0.3 * std::sin(estimate.pose.yaw), 0.0};
    recorder.onStep(sim, view);  // renders exactly one frame: the frame clock is due
    state.PauseTiming();
    const double c0 = processCpuSeconds();
    stepToNextFrame();
    stepping_cpu += processCpuSeconds() - c0;
    state.ResumeTiming();
  }
  const double frames = static_cast<double>(recorder.stats().frames - frames_before);
  const double cpu = processCpuSeconds() - cpu0 - stepping_cpu;
  scenario::RunResult dummy;
  recorder.onFinish(dummy);
  const auto& s = recorder.stats();
  const double per = frames > 0 ? 1e3 / static_cast<double>(s.frames) : 0.0;
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.counters["fps"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = frames > 0 ? 1e3 * cpu / frames : 0.0;
  state.counters["render_ms"] = s.render_s * per;
  state.counters["read_ms"] = s.readback_s * per;
  state.counters["encode_wait_ms"] = s.submit_s * per;
  state.counters["scene_ms"] = s.scene_s * per;
  state.SetLabel(setupName(setup));
  fs::remove(out);
}

// The whole standard track at 1280x720, 30 fps, tuned set-up: wall time and real-time factor.
void BM_StandardTrack720p(benchmark::State& state) {
  const scenario::Scenario sc = scenario::loadScenario(scenarioFile());
  const std::string out = outFile("standard_track.mp4");
  RenderedRun r;
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) r = renderScenario(sc, sc.seed, out, setupOptions(kTuned, 1280, 720));
  const double cpu = processCpuSeconds() - cpu0;
  state.counters["wall_s"] = r.wall_s;
  state.counters["cpu_s"] = cpu / static_cast<double>(state.iterations());
  state.counters["frames"] = static_cast<double>(r.stats.frames);
  state.counters["video_s"] = static_cast<double>(r.stats.frames) / 30.0;
  state.counters["x_real_time"] = r.wall_s > 0 ? r.result.sim_time_s / r.wall_s : 0.0;
  state.counters["file_kb"] = static_cast<double>(fs::file_size(out)) / 1024.0;
  state.SetLabel(r.stats.gl_renderer);
  fs::remove(out);
}

}  // namespace
}  // namespace carbench::render

int main(int argc, char** argv) {
  setenv("CARBENCH_DATA_DIR", CARBENCH_BENCH_DATA_DIR, 0);
  using carbench::render::BM_Frame;
  auto* frame = benchmark::RegisterBenchmark("BM_Frame", BM_Frame)->Unit(benchmark::kMillisecond)->Iterations(60)->UseRealTime();
  frame->ArgNames({"w", "h", "setup"});
  for (int setup = 0; setup <= carbench::render::kLast; ++setup) {
    frame->Args({640, 480, setup});
    frame->Args({1280, 720, setup});
  }
  benchmark::RegisterBenchmark("BM_StandardTrack720p", carbench::render::BM_StandardTrack720p)
      ->Unit(benchmark::kSecond)
      ->Iterations(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
