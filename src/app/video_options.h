// The render command and the --video options of run and sweep (app/render_commands.cc).
#pragma once

#include <cstdint>
#include <memory>

#include <CLI/CLI.hpp>

#include "scenario/runner.h"

namespace carbench::batch {
struct Sweep;
struct SweepRunReport;
}  // namespace carbench::batch

namespace carbench::app {

void addRenderCommands(CLI::App& app);  // render

// run: --video FILE.mp4; sweep: --video best|worst|all (+ --video-metric); both: --video-camera,
// --video-size, --video-fps, --video-crf, --video-preset.
struct VideoRequest;
std::shared_ptr<VideoRequest> addVideoOptions(CLI::App* cmd, bool sweep);
bool wantsVideo(const VideoRequest& request);
// Throws core::ConfigError naming the option (before anything runs).
void checkVideoRequest(const VideoRequest& request);
// runScenario with the video recorder attached after `run`'s observers; the same result as
// without it.
scenario::RunResult runWithVideo(const VideoRequest& request, const scenario::Scenario& scenario, std::int64_t seed,
                                 const scenario::RunOptions& run);
// Renders the chosen cases of a finished sweep to REPORT.out/videos/<id>.mp4.
void renderSweepVideos(const VideoRequest& request, const batch::Sweep& sweep, const batch::SweepRunReport& report,
                       bool quiet);

}  // namespace carbench::app
