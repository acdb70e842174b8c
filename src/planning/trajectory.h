// Trajectory generation: a timed reference path from waypoints or analytic segments, sampled
// every ds with arc length, heading, curvature and a time for every point. MuJoCo-free.
#pragma once

#include <string>
#include <vector>

#include "core/params.h"
#include "core/path.h"
#include "core/se2.h"

namespace carbench::planning {

struct TrajectoryParams {
  double ds_m = 0.05;
  double target_speed_mps = 0.4;
  double max_curvature = 2.5;
  double max_lateral_accel_mps2 = 0.5;
  double max_accel_mps2 = 0.5;

  template <class V>
  void visit(V& v) {
    v.num("ds_m", ds_m, {.unit = "m", .min = 0.005, .max = 1.0, .doc = "sample spacing along the path"});
    v.num("target_speed_mps", target_speed_mps, {.unit = "m/s", .min = 0.01, .max = 5.0, .doc = "reference speed"});
    v.num("max_curvature", max_curvature, {.unit = "1/m", .min = 0.01, .max = 100.0, .doc = "curvature above which the speed is reduced"});
    v.num("max_lateral_accel_mps2", max_lateral_accel_mps2, {.unit = "m/s^2", .min = 0.01, .max = 20.0, .doc = "speed is reduced so v^2 * kappa stays below this"});
    v.num("max_accel_mps2", max_accel_mps2, {.unit = "m/s^2", .min = 0.01, .max = 20.0, .doc = "limit on speed changes along the path (start, end, slow-downs)"});
  }
};

// One analytic piece: "line" (length_m), "arc" (radius_m, angle_rad: positive turns left),
// "sine" (length_m, amplitude_m, wavelength_m: lateral offset amplitude*sin(2*pi*x/wavelength)
// along the current heading).
struct Segment {
  std::string type;
  double length_m = 0.0;
  double radius_m = 0.0;
  double angle_rad = 0.0;
  double amplitude_m = 0.0;
  double wavelength_m = 0.0;
};

// The scenario's "path" object:
//   {"start": {"x": 0, "y": 0, "yaw": 0}, "segments": [{"type": "line", "length_m": 3}, ...]}
// or {"waypoints": [{"x": 0, "y": 0, "yaw": 0}, ...]}, plus TrajectoryParams keys.
struct PathSpec {
  core::Pose2 start;
  std::vector<Segment> segments;
  std::vector<core::Pose2> waypoints;
  TrajectoryParams params;
};

// Parses and checks a "path" object; errors name `source` and the key (e.g. "path.segments[2].radius_m").
PathSpec readPathSpec(const core::Json& object, const std::string& source, const std::string& prefix = "path.");

core::Path generateFromSegments(const core::Pose2& start, const std::vector<Segment>& segments, const TrajectoryParams& params);
core::Path generateFromWaypoints(const std::vector<core::Pose2>& waypoints, const TrajectoryParams& params);
core::Path generatePath(const PathSpec& spec);

}  // namespace carbench::planning
