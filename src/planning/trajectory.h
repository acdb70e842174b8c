// Trajectory generation: a timed reference path from waypoints or analytic segments, sampled
// every ds with arc length, heading, curvature and a time for every point. MuJoCo-free.
//
// Geometry. Every generated path has continuous heading and continuous curvature, so the
// yaw-rate reference v * kappa has no steps; the curvature rate dkappa/ds is continuous across
// every smoothed segment junction too (at waypoints it may step).
//
//  * Segments are turned into a curvature profile kappa(s) over arc length (line 0, arc
//    +-1/radius, sine the exact curvature of its curve); the heading is its integral (in closed
//    form, numerically only inside transitions) and the position the integral of the heading's
//    unit vector (Simpson, substeps of at most ds/10). Where the exact chain is not smooth the
//    profile is blended over a transition of length T = min(transition_m, half the shorter of
//    the two segments), centred on the junction: the two curvatures are cross-faded with a
//    quintic smoothstep, and a smooth bump (the smoothstep's derivative) absorbs any heading
//    kink, sized so that the heading after the transition is exactly the heading of the exact
//    chain. A line -> R = 2 m arc junction thus changes kappa by at most 0.15 1/m per 5 cm; a
//    sine's kink bump (up to 1.9 1/m for the standard sine) adds to the sine's own curvature
//    rate. Headings after a transition are exact; positions move a little:
//      - a curvature jump dk (line -> arc) shifts the rest of the path sideways, towards the
//        inside of the turn, by dk * T^2 / 56 (0.8 mm for a line -> R = 2 m arc with T = 0.3 m,
//        2 mm for a line -> R = 0.2 m arc, where T = 0.157 m); nowhere is it further from the
//        exact chain;
//      - a heading kink inside the path (a sine starts with slope atan(2 pi A / L) relative to
//        its axis) is smoothed symmetrically: it cuts the corner by about 0.08 * kink * T inside
//        the transition (7 mm for A = 0.05 m, L = 1 m, T = 0.3 m) and, to first order, does not
//        shift the rest of the path sideways; the rest moves along the path by about 2 mm.
//    A sine is entered and left along its axis: at the very start and end of the path the kink
//    is smoothed one-sidedly inside the sine (the path starts exactly at `start` with heading
//    start.yaw, and a final sine ends heading along its axis). That shifts the path sideways by
//    kink * T / 2: the standard track (3 m line, R = 2 m quarter circle, one sine period with
//    A = 0.05 m, L = 1 m) ends 4.6 cm to the right of and 8 mm beyond the exact end point.
//    Arc length is preserved exactly: the path length is the sum of the segment arc lengths.
//  * Waypoints are joined by quintic Hermite curves that match position, heading (tangent
//    magnitude = the chord length times (dpsi/2)/sin(dpsi/2), the length of the circular arc
//    joining the two poses) and curvature at both ends. The curvature at a waypoint is
//    estimated from the circular arcs through its legs (2 sin(dpsi/2) / chord for each leg,
//    averaged at interior waypoints), so points on a circle give a near-constant curvature; a
//    heading change of +-pi turns towards the side the next waypoint lies on.
//    Every waypoint is one of the samples, with exactly its heading.
//
// Sampling. Samples are uniformly spaced in arc length with spacing L / ceil(L / ds_m), i.e.
// ds_m or slightly less so that the last sample lies exactly at the end (for waypoints the
// spacing is uniform per leg, so every waypoint is a sample). The first sample has s = 0, t = 0.
//
// Speed profile (assignSpeedProfile). The reference speed is the steady-state speed: the
// target speed, reduced where |kappa| > max_curvature to target * max_curvature / |kappa| (a
// yaw-rate cap of target * max_curvature) and where v^2 * |kappa| would exceed
// max_lateral_accel_mps2, then limited by max_accel_mps2 (v_{i+1}^2 <= v_i^2 + 2 a ds, a
// forward and a backward pass) so that the car slows down before a tight curve and speeds up
// after it. The profile does NOT start or end at rest: the first and last samples carry the
// (curvature-limited) target speed, because a controller tracks a speed, not a position in
// time, and the runner decides when the car may go. t is integral ds / v (exact for the
// constant-acceleration ramps: dt = 2 ds / (v_i + v_{i+1})), so on a straight t = s / target.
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
  double transition_m = 0.3;

  template <class V>
  void visit(V& v) {
    v.num("ds_m", ds_m, {.unit = "m", .min = 0.005, .max = 1.0, .doc = "sample spacing along the path"});
    v.num("target_speed_mps", target_speed_mps, {.unit = "m/s", .min = 0.01, .max = 5.0, .doc = "reference speed"});
    v.num("max_curvature", max_curvature, {.unit = "1/m", .min = 0.01, .max = 100.0, .doc = "curvature above which the speed is reduced"});
    v.num("max_lateral_accel_mps2", max_lateral_accel_mps2, {.unit = "m/s^2", .min = 0.01, .max = 20.0, .doc = "speed is reduced so v^2 * kappa stays below this"});
    v.num("max_accel_mps2", max_accel_mps2, {.unit = "m/s^2", .min = 0.01, .max = 20.0, .doc = "limit on speed changes along the path (slowing down before and speeding up after a speed-limited curve; the path itself starts and ends at the target speed)"});
    v.num("transition_m", transition_m, {.unit = "m", .min = 0.01, .max = 5.0, .doc = "length over which curvature jumps and heading kinks between segments are smoothed (at most half the shorter segment)"});
  }
};

// One analytic piece: "line" (length_m), "arc" (radius_m, angle_rad: positive turns left),
// "sine" (length_m, amplitude_m, wavelength_m: lateral offset amplitude*sin(2*pi*x/wavelength)
// along the current heading, for x from 0 to length_m; the heading after it is the heading
// before it; 2*pi*amplitude/wavelength at most kMaxSineSlope = 20). Lengths and the amplitude are
// in m, the angle in rad.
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
// "start" is optional with segments (default: the origin, yaw 0) and not allowed with
// waypoints; a start or waypoint object needs all of x, y (m) and yaw (rad).
struct PathSpec {
  core::Pose2 start;
  std::vector<Segment> segments;
  std::vector<core::Pose2> waypoints;
  TrajectoryParams params;
};

// Parses and checks a "path" object; errors name `source` and the key (e.g. "path.segments[2].radius_m").
// Throws core::ConfigError for unknown keys, wrong types, missing or out-of-range values, both
// or neither of segments / waypoints, fewer than 2 waypoints, or two consecutive waypoints at
// the same position.
PathSpec readPathSpec(const core::Json& object, const std::string& source, const std::string& prefix = "path.");

// The arc length (m) of one valid segment (for a sine, the length of the curve, not length_m).
double segmentLength(const Segment& segment);

// The generators throw std::invalid_argument for input that readPathSpec would reject.
core::Path generateFromSegments(const core::Pose2& start, const std::vector<Segment>& segments, const TrajectoryParams& params);
core::Path generateFromWaypoints(const std::vector<core::Pose2>& waypoints, const TrajectoryParams& params);
core::Path generatePath(const PathSpec& spec);

// Fills v and t of every point of a path whose x, y, yaw, s and kappa are set, with the
// steady-state speed profile described at the top of this file.
void assignSpeedProfile(core::Path& path, const TrajectoryParams& params);

}  // namespace carbench::planning
