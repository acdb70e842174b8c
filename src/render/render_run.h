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

// Runs `scenario` with `seed`, rendering to `out` (see VideoRecorder). `run` carries the progress
// callback and any other observers (a bag recorder, say); the video recorder is added last.
// Throws core::ConfigError on bad options or when the file cannot be written; no file is left
// under `out` then.
RenderedRun renderScenario(const scenario::Scenario& scenario, std::int64_t seed, const std::string& out,
                           const RenderOptions& options, scenario::RunOptions run = {},
                           const RenderProgressFn& frame_progress = {});

}  // namespace carbench::render
