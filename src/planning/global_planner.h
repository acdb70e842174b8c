// Global planner: A* on the costmap, 8-connected, with an admissible octile heuristic. A cell
// is traversable when its distance to the nearest obstacle is at least the robot's inscribed
// radius; the step cost is its length times (1 + cost_weight * cost / 252), so paths keep away
// from obstacles where there is room. The raw cell path is smoothed by shortcutting (a
// shortcut is taken only when it stays on traversable cells and never passes a cell costlier
// than the worst of the stretch it replaces) and resampled every ds_m. Then a refinement (the
// idea of Nav2's constrained smoother) moves every inner point, over refine_iterations, along
// the distance field's gradient while its clearance is below refine_clearance_m (so in a
// passage narrower than twice that the path settles on the centre line, which shortcuts and the
// weak cost gradient far from walls do not give) and towards the mean of its neighbours
// (smoothness); a point never moves onto a cell that is not traversable. MuJoCo-free.
#pragma once

#include <string>
#include <vector>

#include "core/params.h"
#include "core/path.h"
#include "core/se2.h"
#include "planning/costmap.h"

namespace carbench::planning {

struct GlobalPlannerParams {
  double cost_weight = 3.0;
  double ds_m = 0.05;
  double start_escape_m = 0.5;
  bool smooth = true;
  int refine_iterations = 100;
  double refine_clearance_m = 0.6;
  double refine_smoothing = 0.3;
  std::int64_t max_expansions = 5000000;

  template <class V>
  void visit(V& v) {
    v.num("cost_weight", cost_weight, {.unit = "", .min = 0, .max = 1000, .doc = "weight of the inflation cost against path length"});
    v.num("ds_m", ds_m, {.unit = "m", .min = 0.01, .max = 1, .doc = "spacing of the smoothed path's points"});
    v.num("start_escape_m", start_escape_m, {.unit = "m", .min = 0, .max = 5, .doc = "within this distance of the start, cells too close to obstacles may be crossed (the robot may start in the inflated band)"});
    v.flag("smooth", smooth, "shortcut the 8-connected cell path");
    v.integer("refine_iterations", refine_iterations, {.unit = "", .min = 0, .max = 10000, .doc = "iterations of the clearance + smoothness refinement of the path (0: off)"});
    v.num("refine_clearance_m", refine_clearance_m, {.unit = "m", .min = 0, .max = 10, .doc = "refinement: points with less clearance (distance from the path point to the nearest obstacle) than this are pushed away from obstacles"});
    v.num("refine_smoothing", refine_smoothing, {.unit = "", .min = 0, .max = 0.5, .doc = "refinement: fraction of the way each point moves towards its neighbours' mean per iteration"});
    v.integer("max_expansions", max_expansions, {.unit = "cells", .min = 1, .max = INT64_MAX, .doc = "A* gives up (no path) after expanding this many cells"});
  }
};

enum class PlanStatus { kOk, kStartOutsideMap, kGoalOutsideMap, kGoalInObstacle, kNoPath };
const char* planStatusName(PlanStatus s);

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  core::Path path;                       // x, y, yaw, s, kappa set (v, t zero)
  std::vector<std::pair<int, int>> cells;  // the raw A* cell path, start to goal
  std::int64_t expansions = 0;
  bool ok() const { return status == PlanStatus::kOk; }
};

class GlobalPlanner {
 public:
  explicit GlobalPlanner(const GlobalPlannerParams& params) : params_(params) {}
  PlanResult plan(const Costmap& costmap, const core::Pose2& start, const core::Pose2& goal);
  const GlobalPlannerParams& params() const { return params_; }

 private:
  static PlanStatus checkEndpoints(const Costmap& costmap, int sx, int sy, int gx, int gy);
  // Sizes the scratch to `n` cells and starts a new search stamp.
  void prepareScratch(std::size_t n);
  // A* from cell (sx, sy) to (gx, gy); fills out->cells and out->expansions, false when no path.
  bool search(const Costmap& costmap, int sx, int sy, int gx, int gy, PlanResult* out);

  GlobalPlannerParams params_;
  // Scratch reused between plans (sized to the costmap).
  std::vector<float> g_;
  std::vector<int> parent_;
  std::vector<std::uint32_t> closed_stamp_, open_stamp_;
  std::uint32_t stamp_ = 0;
};

// Length of the polyline through the path's points (m).
double polylineLength(const core::Path& path);

// Fills yaw, s and kappa of points whose x, y are set (yaw from the neighbours' chord,
// curvature from the heading change per arc length).
void fillPathGeometry(core::Path& path);

// True when `path` from point index `from` onwards passes a cell closer than the inscribed
// radius to an obstacle (within `horizon_m` of arc length).
bool pathBlocked(const Costmap& costmap, const core::Path& path, std::size_t from, double horizon_m);

}  // namespace carbench::planning
