// Ownership and diagnostics for MuJoCo objects. Only src/sim (and render) include MuJoCo.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace carbench::sim {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// MuJoCo reports warnings through one global callback. carbench installs a handler that
// collects them per thread (so parallel sweep workers do not mix their warnings) and logs them.
void installMujocoWarningHandler();
// Returns and clears the warnings this thread has collected since the last call.
std::vector<std::string> takeMujocoWarnings();

// The warnings MuJoCo counted in `d` (d->warning), e.g. "Nan, Inf or huge value in QACC (x3)".
std::vector<std::string> dataWarnings(const mjData* d);

// Loads an MJCF document held in memory. `virtual_path` places it on disk for resolving
// <include> and asset files relative to it. Throws core::ConfigError naming `display_name`.
ModelPtr loadModelFromString(const std::string& xml, const std::string& virtual_path,
                             const std::string& display_name);

// Loads an MJCF or URDF file. Throws core::ConfigError naming the file.
ModelPtr loadModelFile(const std::string& path);

int requireId(const mjModel* m, mjtObj type, const char* name, const std::string& context);

}  // namespace carbench::sim
