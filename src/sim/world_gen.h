// Generated worlds, named in world.file:
//   "corridor:SEED"  a walled corridor: an entry of corridor_entry_width_m, a 1 m taper, then
//                    corridor_segments narrow segments of corridor_width_m with random bends;
//                    the car starts at the origin facing +x, the goal is near the far end.
//   "clutter:SEED"   a walled field clutter_length_m x clutter_width_m of random cylinders and
//                    boxes at clutter_density obstacles per m^2, the car starts at the origin
//                    facing +x, the goal is clutter_length_m - 1 m ahead; obstacles keep
//                    clutter_keep_clear_m away from start and goal.
//   "barn:N"         BARN world N from barn_dir (sim/barn_files.h): a folder of BARN CSV files
//                    (world_N.csv, path_N.csv; the shipped data/barn has N = 0..199), a checkout
//                    of the-barn-challenge, or its jackal_helper/worlds/BARN (world_N.world,
//                    path_files/path_N.npy; N = 0..299). Cylinders as BARN's: 1 m long centred at
//                    z = 0 (0.5 m above the floor) from the CSVs, length and z from a .world.
//                    Start (-2.25, 3.0) facing +y, goal (-2.25, 13.0); the reference length is
//                    run.py's (start, the path's cells, goal). Obstacles and path must lie on the
//                    40 x 40 m floor.
// Every generated world has sites "start" and "goal" (group 3, no collision), so a world written
// to a file with `carbench world` keeps its goal. Deterministic in the seed (core::RandomStream).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/params.h"
#include "core/se2.h"
#include "sim/barn_files.h"
#include "sim/mujoco_util.h"

namespace carbench::sim {

struct WorldGenParams {
  double corridor_width_m = 0.645;
  double corridor_entry_width_m = 1.5;
  int corridor_segments = 4;
  double corridor_segment_length_m = 2.0;
  double corridor_max_bend_rad = 0.35;
  double clutter_length_m = 10.0;
  double clutter_width_m = 6.0;
  double clutter_density = 0.25;
  double clutter_min_size_m = 0.1;
  double clutter_max_size_m = 0.5;
  double clutter_keep_clear_m = 1.0;
  double wall_thickness_m = 0.1;
  double wall_height_m = 0.5;
  std::string barn_dir;

  template <class V>
  void visit(V& v) {
    v.num("corridor_width_m", corridor_width_m, {.unit = "m", .min = 0.1, .max = 10, .doc = "corridor: free width of the narrow part (1.5 x the Jackal's 0.43 m by default)"});
    v.num("corridor_entry_width_m", corridor_entry_width_m, {.unit = "m", .min = 0.1, .max = 20, .doc = "corridor: free width of the entry, before the taper"});
    v.integer("corridor_segments", corridor_segments, {.unit = "", .min = 1, .max = 50, .doc = "corridor: number of narrow segments (a random bend between two)"});
    v.num("corridor_segment_length_m", corridor_segment_length_m, {.unit = "m", .min = 0.5, .max = 50, .doc = "corridor: mean length of a narrow segment (uniform in 0.75 .. 1.25 x)"});
    v.num("corridor_max_bend_rad", corridor_max_bend_rad, {.unit = "rad", .min = 0, .max = 1.2, .doc = "corridor: largest heading change between two segments (uniform in +-)"});
    v.num("clutter_length_m", clutter_length_m, {.unit = "m", .min = 2, .max = 200, .doc = "clutter: field length along x"});
    v.num("clutter_width_m", clutter_width_m, {.unit = "m", .min = 1, .max = 200, .doc = "clutter: field width along y"});
    v.num("clutter_density", clutter_density, {.unit = "1/m^2", .min = 0, .max = 10, .doc = "clutter: obstacles per square metre"});
    v.num("clutter_min_size_m", clutter_min_size_m, {.unit = "m", .min = 0.02, .max = 5, .doc = "clutter: smallest obstacle diameter / side"});
    v.num("clutter_max_size_m", clutter_max_size_m, {.unit = "m", .min = 0.02, .max = 5, .doc = "clutter: largest obstacle diameter / side"});
    v.num("clutter_keep_clear_m", clutter_keep_clear_m, {.unit = "m", .min = 0, .max = 10, .doc = "clutter: no obstacle within this distance of the start and the goal"});
    v.num("wall_thickness_m", wall_thickness_m, {.unit = "m", .min = 0.01, .max = 2, .doc = "corridor and clutter walls: thickness"});
    v.num("wall_height_m", wall_height_m, {.unit = "m", .min = 0.05, .max = 5, .doc = "corridor and clutter walls and obstacles: height"});
    v.text("barn_dir", barn_dir, "BARN's files: a folder of CSVs (world_N.csv, path_N.csv), a checkout of the-barn-challenge or its jackal_helper/worlds/BARN (world_N.world, path_files/path_N.npy); empty: $CARBENCH_BARN_DIR, else the shipped CSVs in data/barn (worlds 0-199)");
  }
};

struct GeneratedWorld {
  std::string mjcf;
  core::Pose2 start;
  core::Pose2 goal;
  double reference_length_m = 0.0;  // BARN: length of the reference path (run.py's); 0 otherwise
};

// True for "corridor:..", "clutter:..", "barn:..".
bool isGeneratedWorld(const std::string& name);
// Generates the world `name` names. Throws core::ConfigError (naming `source` and world.file)
// for a bad name, seed or number, or bad BARN files.
GeneratedWorld generateWorld(const std::string& name, const WorldGenParams& params, const std::string& source);
std::string barnDir(const WorldGenParams& params);

// The goal a world defines: its site named "goal" (yaw from the site's orientation), if any.
std::optional<core::Pose2> worldGoal(const mjModel* model);

}  // namespace carbench::sim
