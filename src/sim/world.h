// Worlds and the composed simulation model: one world file (worlds/NAME.xml) plus the car
// generated from its parameters, with the physics options carbench runs at.
#pragma once

#include <string>

#include "core/params.h"
#include "sim/car_params.h"
#include "sim/mujoco_util.h"
#include "sim/world_gen.h"

namespace carbench::sim {

struct PhysicsParams {
  double timestep_s = 0.001;
  std::string integrator = "Euler";
  std::string cone = "pyramidal";
  bool warmstart = true;

  template <class V>
  void visit(V& v) {
    v.num("timestep_s", timestep_s, {.unit = "s", .min = 1e-4, .max = 0.01, .doc = "physics step"});
    v.choice("integrator", integrator, {"Euler", "implicit"}, "MuJoCo integrator: semi-implicit Euler, or implicit in velocity (for stiff joint damping)");
    v.choice("cone", cone, {"pyramidal", "elliptic"}, "MuJoCo friction cone: pyramidal (2 (condim - 1) constraint rows per contact) or elliptic (condim rows; exact isotropic friction)");
    v.flag("warmstart", warmstart, "start MuJoCo's constraint solver from the previous step's accelerations (it keeps whichever start costs less)");
  }
};

struct WorldParams {
  std::string file = "flat";
  double floor_mu = -1.0;
  double start_x_m = 0.0;
  double start_y_m = 0.0;
  double start_yaw_rad = 0.0;
  std::int64_t terrain_seed = 1;
  double terrain_amplitude_m = 0.005;
  double terrain_stone_size_m = 0.06;
  WorldGenParams generator;

  template <class V>
  void visit(V& v) {
    v.text("file", file, "world name in worlds/ (flat, track_hall, office, loop_corridor, rough, ...), a path to an MJCF file, a ROS map_server map (.yaml: occupied cells become 0.5 m walls), or a generated world: corridor:SEED, clutter:SEED, barn:N (see world.generator)");
    v.num("floor_mu", floor_mu, {.unit = "", .min = -1.0, .max = 5.0, .doc = "if >= 0: friction of geoms named floor*, overriding the tyre's mu (a slippery floor); -1 keeps the world as it is"});
    v.num("start_x_m", start_x_m, {.unit = "m", .min = -1000, .max = 1000, .doc = "initial x of base_link in the world"});
    v.num("start_y_m", start_y_m, {.unit = "m", .min = -1000, .max = 1000, .doc = "initial y of base_link"});
    v.num("start_yaw_rad", start_yaw_rad, {.unit = "rad", .min = -7, .max = 7, .doc = "initial yaw"});
    v.integer("terrain_seed", terrain_seed, {.unit = "", .min = 0, .max = INT64_MAX, .doc = "seed of generated cobblestone height fields (hfields named cobblestone*)"});
    v.num("terrain_amplitude_m", terrain_amplitude_m, {.unit = "m", .min = 0.0, .max = 0.05, .doc = "height of generated cobblestones"});
    v.num("terrain_stone_size_m", terrain_stone_size_m, {.unit = "m", .min = 0.01, .max = 1.0, .doc = "size of one generated cobblestone"});
    v.section("generator", generator);
  }
};

// Folder holding models/, worlds/, scenarios/: $CARBENCH_DATA_DIR, else the source tree.
std::string dataDir();
// Resolves a world name ("flat") or path to an existing file; throws ConfigError otherwise.
std::string resolveWorldFile(const std::string& name_or_path);

// Builds the MJCF of world + car and compiles it. Height fields named cobblestone* are
// filled with generated stones; floor_mu is applied. Throws ConfigError on bad files.
ModelPtr composeModel(const PhysicsParams& physics, const WorldParams& world, const CarParams& car,
                      const SensorMounts& mounts, const std::string& source);

// Fills an hfield's data with rounded stones of `stone_size_m` (heights normalised to 0..1,
// scaled by the hfield's size[2] = amplitude). Deterministic in `seed`.
void fillCobblestones(mjModel* m, int hfield_id, double stone_size_m, std::uint64_t seed);

}  // namespace carbench::sim
