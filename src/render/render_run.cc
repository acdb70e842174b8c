#include "render/render_run.h"

#include <chrono>

namespace carbench::render {

RenderedRun renderScenario(const scenario::Scenario& sc, std::int64_t seed, const std::string& out,
                           const RenderOptions& options, scenario::RunOptions run,
                           const RenderProgressFn& frame_progress) {
  const auto t0 = std::chrono::steady_clock::now();
  VideoRecorder recorder(out, options, frame_progress);
  run.observers.push_back(&recorder);
  RenderedRun r;
  r.result = scenario::runScenario(sc, seed, run);
  r.stats = recorder.stats();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace carbench::render
