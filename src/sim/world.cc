#include "sim/world.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "core/map_io.h"
#include "core/random.h"
#include "sim/map_world.h"
#include "sim/urdf_import.h"

#ifndef CARBENCH_DEFAULT_DATA_DIR
#define CARBENCH_DEFAULT_DATA_DIR "."
#endif

namespace carbench::sim {

namespace fs = std::filesystem;

std::string dataDir() {
  if (const char* env = std::getenv("CARBENCH_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return CARBENCH_DEFAULT_DATA_DIR;
}

std::string resolveWorldFile(const std::string& name_or_path) {
  fs::path p(name_or_path);
  if (name_or_path.find('/') == std::string::npos && p.extension() != ".xml" && p.extension() != ".yaml") {
    p = fs::path(dataDir()) / "worlds" / (name_or_path + ".xml");
    // A ROS map_server map shipped as worlds/NAME.yaml (see sim/map_world.h).
    const fs::path map = fs::path(dataDir()) / "worlds" / (name_or_path + ".yaml");
    if (!core::isFile(p) && core::isFile(map)) p = map;
  }
  if (!core::isFile(p)) {
    std::string known;
    const fs::path dir = fs::path(dataDir()) / "worlds";
    if (core::isFolder(dir)) {
      for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() == ".xml") known += (known.empty() ? "" : ", ") + e.path().stem().string();
      }
    }
    throw core::ConfigError(fmt::format("world.file: '{}' not found ({}); shipped worlds: {}", name_or_path,
                                        p.string(), known));
  }
  return fs::absolute(p).lexically_normal().string();
}

void fillCobblestones(mjModel* m, int hfield_id, double stone_size_m, std::uint64_t seed) {
  const int nrow = m->hfield_nrow[hfield_id];
  const int ncol = m->hfield_ncol[hfield_id];
  const double sx = m->hfield_size[4 * hfield_id + 0];  // half extents
  const double sy = m->hfield_size[4 * hfield_id + 1];
  float* data = m->hfield_data + m->hfield_adr[hfield_id];
  // Stones on a jittered grid; each cell's height is a smooth dome of the nearest stone
  // (a Voronoi pattern), mortar lines between stones are low.
  const int gx = std::max(1, static_cast<int>(std::ceil(2 * sx / stone_size_m)));
  const int gy = std::max(1, static_cast<int>(std::ceil(2 * sy / stone_size_m)));
  core::RandomStream rng(seed, "terrain.cobblestone");
  std::vector<double> cx(gx * gy), cy(gx * gy), ch(gx * gy);
  for (int j = 0; j < gy; ++j) {
    for (int i = 0; i < gx; ++i) {
      const int k = j * gx + i;
      cx[k] = -sx + (i + rng.uniform(0.2, 0.8)) * stone_size_m;
      cy[k] = -sy + (j + rng.uniform(0.2, 0.8)) * stone_size_m;
      ch[k] = rng.uniform(0.6, 1.0);
    }
  }
  for (int r = 0; r < nrow; ++r) {
    const double y = -sy + 2 * sy * r / std::max(1, nrow - 1);
    for (int c = 0; c < ncol; ++c) {
      const double x = -sx + 2 * sx * c / std::max(1, ncol - 1);
      const int ci = std::clamp(static_cast<int>((x + sx) / stone_size_m), 0, gx - 1);
      const int cj = std::clamp(static_cast<int>((y + sy) / stone_size_m), 0, gy - 1);
      double best = 1e9, second = 1e9;
      int best_k = 0;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const int i = ci + di, j = cj + dj;
          if (i < 0 || j < 0 || i >= gx || j >= gy) continue;
          const int k = j * gx + i;
          const double d = std::hypot(x - cx[k], y - cy[k]);
          if (d < best) {
            second = best;
            best = d;
            best_k = k;
          } else if (d < second) {
            second = d;
          }
        }
      }
      // Distance to the mortar line ~ (second - best) / 2; domes fall off towards it.
      const double edge = std::clamp((second - best) / (0.5 * stone_size_m), 0.0, 1.0);
      data[r * ncol + c] = static_cast<float>(ch[best_k] * std::sqrt(edge));
    }
  }
}

ModelPtr composeModel(const PhysicsParams& physics, const WorldParams& world, const CarParams& car,
                      const SensorMounts& mounts, const std::string& source) {
  car.validate(source);
  // A generated world is a virtual file in worlds/ (it has no relative assets).
  const bool generated = isGeneratedWorld(world.file);
  const std::string world_file = generated ? (fs::path(dataDir()) / "worlds" / "carbench_generated_world.xml").string()
                                           : resolveWorldFile(world.file);
  // A map_server map (.yaml + image) becomes a generated MJCF world beside it.
  const bool is_map = !generated && fs::path(world_file).extension() == ".yaml";
  const std::string included = is_map ? "carbench_map_world.xml" : fs::path(world_file).filename().string();
  // The composed document sits (virtually) beside the world so that the world's relative
  // asset paths resolve; the car is a second virtual file.
  const std::string top = fmt::format(R"(<mujoco model="carbench">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{}" integrator="{}" cone="{}"><flag warmstart="{}"/></option>
  <include file="{}"/>
  <include file="carbench_car.xml"/>
</mujoco>
)",
                                      physics.timestep_s, physics.integrator, physics.cone,
                                      physics.warmstart ? "enable" : "disable", included);
  installMujocoWarningHandler();
  // The VFS owns copies of the virtual files: freed on every path out (a bad map or URDF throws).
  struct VfsDeleter {
    void operator()(mjVFS* v) const {
      mj_deleteVFS(v);
      delete v;
    }
  };
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  auto add = [&](const std::string& name, const std::string& text) {
    mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(text.size()));
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name.c_str())], text.data(), text.size());
  };
  add("carbench_composed.xml", top);
  if (car.urdf.empty()) {
    add("carbench_car.xml", generateCarMjcf(car, mounts));
  } else {
    // A URDF car; its converted meshes go to a scratch folder (absolute paths in the MJCF).
    fs::path urdf(car.urdf);
    if (!core::pathExists(urdf) && urdf.is_relative() && core::pathExists(fs::path(dataDir()) / urdf)) urdf = fs::path(dataDir()) / urdf;
    UrdfImportOptions options;
    options.left_wheel_joint = car.urdf_left_joint;
    options.right_wheel_joint = car.urdf_right_joint;
    options.mesh_dir = (fs::temp_directory_path() / "carbench_urdf_meshes").string();
    add("carbench_car.xml", importUrdf(urdf.string(), car, options).mjcf);
  }
  if (is_map) add(included, mapWorldMjcf(core::readMapYaml(world_file), fs::path(world_file).stem().string()));
  if (generated) add("carbench_generated_world.xml", generateWorld(world.file, world.generator, source).mjcf);
  const std::string virtual_path = (fs::path(world_file).parent_path() / "carbench_composed.xml").string();
  char error[1024] = "";
  mjModel* raw = mj_loadXML(virtual_path.c_str(), vfs.get(), error, sizeof(error));
  if (raw == nullptr) {
    throw core::ConfigError(fmt::format("{}: world {} with the car does not compile: {}", source, world_file, error));
  }
  ModelPtr m(raw);
  if (mj_name2id(m.get(), mjOBJ_BODY, "base_link") < 0 || m->nu < 2) {
    throw core::ConfigError(fmt::format("{}: composed model lacks the car", source));
  }
  for (int h = 0; h < m->nhfield; ++h) {
    const char* name = mj_id2name(m.get(), mjOBJ_HFIELD, h);
    if (name != nullptr && std::string_view(name).starts_with("cobblestone")) {
      m->hfield_size[4 * h + 2] = world.terrain_amplitude_m;
      fillCobblestones(m.get(), h, world.terrain_stone_size_m, static_cast<std::uint64_t>(world.terrain_seed));
    }
  }
  if (world.floor_mu >= 0.0) {
    for (int g = 0; g < m->ngeom; ++g) {
      const char* name = mj_id2name(m.get(), mjOBJ_GEOM, g);
      if (name != nullptr && std::string_view(name).starts_with("floor")) {
        m->geom_friction[3 * g] = world.floor_mu;
        m->geom_priority[g] = 3;  // above the tyre's priority 1: the floor sets the friction
      }
    }
  }
  return m;
}

}  // namespace carbench::sim
