// One call for the command line, the tests and the benchmark: run a scenario with a
// VideoRecorder attached and return the run's result with the recording's figures.
#pragma once

#include <cstdint>
#include <string>

#include "render/video_recorder.h"
#include "scenario/runner.h"

namespace carbench::render {

struct RenderedRun {
  scenario::RunResult result;
  RecorderStats stats;
  double wall_s = 0.0;  // whole call, wall clock (report only)
};

// Runs `scenario` with `seed`, rendering to `out` (see VideoRecorder). Throws core::ConfigError
// on bad options or when the file cannot be written; no file is left under `out` then.
RenderedRun renderScenario(const scenario::Scenario& scenario, std::int64_t seed, const std::string& out,
                           const RenderOptions& options, const scenario::ProgressFn& run_progress = {},
                           const RenderProgressFn& frame_progress = {});

}  // namespace carbench::render
