// BARN's files (the Benchmark for Autonomous Robot Navigation, data/barn/README.md) in the layouts
// world.generator.barn_dir may name:
//   CSV       world_N.csv ("x,y,radius") and path_N.csv ("x,y", start and goal included), as
//             carbench ships worlds 0-199 in data/barn/. No heights: BARN's 1 m long cylinders
//             centred on the floor.
//   original  world_N.world (Gazebo SDF, read with tinyxml2; world_N.world.xz through xz) and
//             path_files/path_N.npy (the planned path in grid cells, NumPy .npy), as the
//             the-barn-challenge repository keeps them in jackal_helper/worlds/BARN: barn_dir is
//             either that folder or the checkout's root.
// A folder with a path_files/ subfolder is BARN's folder; one with jackal_helper/worlds/BARN a
// checkout; anything else a CSV folder. The reference path is the benchmark's (run.py): start,
// every path cell converted to world coordinates, goal; its length sums the straight segments.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/se2.h"

namespace carbench::sim {

struct BarnCylinder {
  double x = 0.0, y = 0.0;  // centre, m (Gazebo world frame, z up)
  double radius = 0.0;      // m
  double z = 0.0;           // height of the centre, m: BARN's stand on their middle, half sunk
  double length = 1.0;      // m, along z
};

inline constexpr core::Pose2 kBarnStart{-2.25, 3.0, 1.5707963267948966};
inline constexpr core::Pose2 kBarnGoal{-2.25, 13.0, 1.5707963267948966};

// Reads a BARN world CSV ("x,y,radius" header, one cylinder per line; z = 0, length 1 m). Throws
// core::ConfigError naming the file and line for a missing, empty or malformed file.
std::vector<BarnCylinder> readBarnWorldCsv(const std::string& file);
// Reads a BARN path CSV ("x,y" header, at least two points). Same errors.
std::vector<core::Pose2> readBarnPathCsv(const std::string& file);

// The upright cylinders of a Gazebo SDF world (.world, or .world.xz): every <collision> of every
// <link> of every static <model> of the <world>, placed by the model, link and collision poses.
// Planes (the ground) are skipped. Throws core::ConfigError naming the file (and the model) for
// XML that does not parse, no <sdf><world>, a model that is not static or is included by URI, a
// tilted cylinder, any other shape (box, sphere, mesh ...: BARN's worlds have none, and dropping an
// obstacle silently would be wrong) and a world without a cylinder. The <state> block is ignored:
// in BARN's files it repeats the models' poses.
std::vector<BarnCylinder> readGazeboCylinders(const std::string& file);

// The rows of a NumPy .npy file holding an (n, 2) array, n >= 1, C order, of little-endian int64,
// int32 or float64 (format versions 1, 2 and 3). Throws core::ConfigError naming the file for
// anything else: no magic, another version, dtype or shape, Fortran order, too few or too many
// data bytes, a value that is not finite.
std::vector<std::array<double, 2>> readNpyPairs(const std::string& file);

// run.py's path_coord_to_gazebo_coord: the centre of BARN's grid cell (cx, cy), 0.15 m cells.
core::Pose2 barnCellToWorld(double cx, double cy);
// run.py's reference path: start, every cell converted, goal.
std::vector<core::Pose2> barnPathFromCells(const std::vector<std::array<double, 2>>& cells);
// Sum of the straight segments, sqrt(dx^2 + dy^2) as run.py computes them.
double barnPathLength(const std::vector<core::Pose2>& path);

enum class BarnLayout { kCsv, kOriginal };

struct BarnFiles {
  BarnLayout layout = BarnLayout::kCsv;
  std::string world;  // world_N.csv / world_N.world[.xz]
  std::string path;   // path_N.csv / path_files/path_N.npy
};

// The files of world `index` in `dir` (layout as above). Throws core::ConfigError naming the
// missing file, the layout it read `dir` as and what to set, when dir is not a folder or either
// file is missing.
BarnFiles findBarnFiles(const std::string& dir, std::uint64_t index);

struct BarnWorld {
  BarnFiles files;
  std::vector<BarnCylinder> cylinders;
  std::vector<core::Pose2> path;  // start ... goal
  double reference_length_m = 0.0;
};

// Reads world `index` from `dir`: findBarnFiles, then the readers of its layout. A path (CSV)
// must start at kBarnStart and end at kBarnGoal (1 mm); errors as the readers'.
BarnWorld loadBarnWorld(const std::string& dir, std::uint64_t index);

}  // namespace carbench::sim
