// Scan Context (Kim & Kim, IROS 2018) adapted to a planar scan, for loop-closure candidates.
//
// The descriptor is a rings x sectors polar grid around the sensor (default 20 x 60 out to
// 12 m). A planar scan has no height, which is what the 3D original stores; here a bin holds
// occupancy (1 when any return falls in it, else 0). Occupancy, unlike a point count, does not
// change with how close the robot is to a wall or with the voxel size, and a column (sector)
// still encodes the range profile in that direction. The ring key (mean of each ring over
// sectors) is rotation invariant and is searched in a KD-tree; the sector key (mean of each
// sector) gives the column shift coarsely, refined by the full column-wise cosine distance.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "slam/icp.h"

namespace carbench::slam {

struct ScanContextParams {
  int rings = 20;
  int sectors = 60;
  double max_radius_m = 12.0;
  int candidates = 10;           // ring-key nearest neighbours examined per query
  double distance_threshold = 0.35;  // column cosine distance (0 same .. 1 unrelated) to accept
  double min_time_gap_s = 5.0;   // keyframes younger than this (relative to the query) are skipped
  int shift_window = 3;          // sectors searched either side of the sector-key shift
  int rebuild_every = 50;        // entries added before the KD-tree is rebuilt
  template <class V>
  void visit(V& v) {
    v.integer("rings", rings, {.unit = "", .min = 2, .max = 200, .doc = "radial bins"});
    v.integer("sectors", sectors, {.unit = "", .min = 4, .max = 720, .doc = "angular bins over 360 deg"});
    v.num("max_radius_m", max_radius_m, {.unit = "m", .min = 0.5, .max = 100.0, .doc = "outer radius of the descriptor"});
    v.integer("candidates", candidates, {.unit = "", .min = 1, .max = 100, .doc = "ring-key neighbours checked"});
    v.num("distance_threshold", distance_threshold, {.unit = "", .min = 0.0, .max = 1.0, .doc = "max Scan Context distance of a candidate"});
    v.num("min_time_gap_s", min_time_gap_s, {.unit = "s", .min = 0.0, .max = 1e6, .doc = "a candidate must be at least this much older"});
    v.integer("shift_window", shift_window, {.unit = "", .min = 0, .max = 360, .doc = "column shifts searched around the coarse one"});
    v.integer("rebuild_every", rebuild_every, {.unit = "", .min = 1, .max = 100000, .doc = "database entries between KD-tree rebuilds"});
  }
};

struct ScanContext {
  Eigen::MatrixXf desc;  // rings x sectors
  Eigen::VectorXf ring_key;
  Eigen::VectorXf sector_key;
};

// Points in the sensor frame -> descriptor.
ScanContext makeScanContext(const Points2& points, const ScanContextParams& params);

// Column-wise cosine distance minimized over shifts (all when window < 0). `*shift` is the k
// for which query column (s + k) mod S matches candidate column s: the query sees the scene
// rotated by +k sectors, i.e. the query pose is yawed by -k * 2 pi / S against the candidate.
double scanContextDistance(const ScanContext& query, const ScanContext& candidate, int window, int* shift);

struct LoopCandidate {
  int id = -1;
  double distance = 1.0;
  int shift = 0;
  double yaw_rad = 0.0;  // query yaw relative to the candidate implied by the shift
};

class ScanContextDatabase {
 public:
  explicit ScanContextDatabase(ScanContextParams params);
  ~ScanContextDatabase();
  void add(int id, double stamp, ScanContext sc);
  // The best candidates (distance below the threshold, old enough), best first.
  std::vector<LoopCandidate> query(const ScanContext& sc, double stamp, int max_results = 1) const;
  int size() const { return static_cast<int>(entries_.size()); }

 private:
  void rebuild();
  struct Entry {
    int id;
    double stamp;
    ScanContext sc;
  };
  struct Index;
  ScanContextParams params_;
  std::vector<Entry> entries_;
  std::unique_ptr<Index> index_;
  int indexed_ = 0;
};

}  // namespace carbench::slam
