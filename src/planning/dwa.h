// DWA local planner. Each control cycle it samples velocity pairs (v, omega), simulates each
// forward over the horizon with the acceleration limits (the car ramps from its current
// velocity to the sample), rejects samples whose footprint comes closer than the safety margin
// to an obstacle cell — over the horizon and over the braking distance after it, so an
// admissible sample can always stop — and scores the rest:
//   obstacle  * max(0, 1 - min clearance / clearance_ref_m)
// + path      * distance of the end pose from the global path (m)
// + progress  * (1 - progress along the path / (max_v * horizon))
// + heading   * |heading error to the path point lookahead_m beyond the end| / pi
// + velocity  * (max_v - v) / max_v
// + smoothness * (|v - v_cmd| / max_v + |omega - omega_cmd| / max_omega)
// (+ w_progress more for standing still) and returns the cheapest. Sampling:
//   "fan" (the field practice for narrow passages): v_samples linear speeds in
//     [v_cmd - fan_dv_mps, v_cmd + fan_dv_mps], and for each speed omega_samples turn
//     curvatures centred on the current command's curvature kappa_c = omega_cmd / v_cmd (the
//     centre itself is a sample): omega = v * (kappa_c + dk * u), u in [-1, 1), with
//     dk = min(fan_kappa_min + fan_kappa_gain * |kappa_path|, 2 fan_lateral_spread_m / (v horizon)^2)
//     and kappa_path the largest curvature of the global path over the next fan_lookahead_m:
//     the fan follows the path's curvature and its ends spread at most fan_lateral_spread_m
//     sideways over the horizon, so steering stays fine at speed in a narrow passage; when the
//     fan reaches standstill, four turn-on-the-spot samples (+-window, +-window/2) are added;
//   "rectangle" (classic): the same counts over the whole dynamic window
//     [v_cmd -+ acc_v * window_s] x [omega_cmd -+ acc_omega * window_s].
// Both are clipped to the velocity limits and the dynamic window. With path_samples (default),
// every linear speed also gets one path-tracking rollout: instead of holding a curvature, its
// yaw rate is steered at every step onto the global path (pure pursuit at track_lookahead_m,
// within the acceleration limits); the command is its first step. A constant-curvature arc
// cannot make the S-shaped correction a bend in a passage barely wider than the car needs, and
// a tracking rollout along a centred path can; it is scored and checked like every other sample.
// When the car already is within the safety margin (sensor noise, a tight bend), the margin of
// that cycle shrinks to its present clearance (never below 0): a sample may not get closer than
// now, so the planner can leave the margin band instead of finding nothing admissible.
// MuJoCo-free.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/params.h"
#include "core/path.h"
#include "core/se2.h"
#include "planning/costmap.h"

namespace carbench::planning {

// How the velocity grid is sampled (DwaParams::sampling).
enum class DwaSampling { kFan, kRectangle };
inline constexpr core::EnumName<DwaSampling> kDwaSamplingNames[] = {{DwaSampling::kFan, "fan"},
                                                                   {DwaSampling::kRectangle, "rectangle"}};

struct DwaParams {
  DwaSampling sampling = DwaSampling::kFan;
  int v_samples = 16;
  int omega_samples = 8;
  double max_v_mps = 0.5;
  double min_v_mps = 0.0;
  double max_omega_radps = 2.0;
  double acc_v_mps2 = 1.5;
  double acc_omega_radps2 = 4.0;
  double window_s = 0.25;
  double fan_dv_mps = 0.15;
  double fan_kappa_min = 0.5;
  double fan_kappa_gain = 1.0;
  double fan_lookahead_m = 1.5;
  double fan_lateral_spread_m = 0.3;
  bool path_samples = true;
  double track_lookahead_m = 0.4;
  double horizon_s = 1.5;
  double sim_dt_s = 0.1;
  double clearance_ref_m = 0.3;
  double lookahead_m = 1.0;
  double w_obstacle = 1.0;
  double w_path = 2.0;
  double w_progress = 2.0;
  double w_heading = 1.0;
  double w_velocity = 0.5;
  double w_smoothness = 0.2;

  template <class V>
  void visit(V& v) {
    v.choice("sampling", sampling, kDwaSamplingNames, "velocity sampling: dynamic fan centred on the current command, or the classic rectangle over the dynamic window");
    v.integer("v_samples", v_samples, {.unit = "", .min = 1, .max = 200, .doc = "linear speed samples"});
    v.integer("omega_samples", omega_samples, {.unit = "", .min = 1, .max = 200, .doc = "angular speed samples"});
    v.num("max_v_mps", max_v_mps, {.unit = "m/s", .min = 0.01, .max = 10, .doc = "largest forward speed"});
    v.num("min_v_mps", min_v_mps, {.unit = "m/s", .min = -2, .max = 10, .doc = "smallest sampled speed (negative allows reversing)"});
    v.num("max_omega_radps", max_omega_radps, {.unit = "rad/s", .min = 0.01, .max = 20, .doc = "largest yaw rate"});
    v.num("acc_v_mps2", acc_v_mps2, {.unit = "m/s^2", .min = 0.01, .max = 50, .doc = "linear acceleration limit (forward simulation, braking, dynamic window)"});
    v.num("acc_omega_radps2", acc_omega_radps2, {.unit = "rad/s^2", .min = 0.01, .max = 100, .doc = "angular acceleration limit"});
    v.num("window_s", window_s, {.unit = "s", .min = 0.01, .max = 5, .doc = "dynamic window: the velocities reachable from the current command within this time"});
    v.num("fan_dv_mps", fan_dv_mps, {.unit = "m/s", .min = 0.001, .max = 5, .doc = "fan: half-range of linear speeds about the current command"});
    v.num("fan_kappa_min", fan_kappa_min, {.unit = "1/m", .min = 0, .max = 100, .doc = "fan: smallest curvature half-range (on a straight path)"});
    v.num("fan_kappa_gain", fan_kappa_gain, {.unit = "", .min = 0, .max = 100, .doc = "fan: the curvature half-range grows by this times the path curvature ahead"});
    v.num("fan_lateral_spread_m", fan_lateral_spread_m, {.unit = "m", .min = 0.01, .max = 10, .doc = "fan: the curvature half-range is capped at 2 * this / (v * horizon)^2: the fan's ends spread at most this far sideways"});
    v.num("fan_lookahead_m", fan_lookahead_m, {.unit = "m", .min = 0.05, .max = 20, .doc = "fan: path length ahead whose largest curvature sets the angular range"});
    v.flag("path_samples", path_samples, "add one path-tracking rollout per linear speed (pure pursuit onto the global path) to the sampled arcs");
    v.num("track_lookahead_m", track_lookahead_m, {.unit = "m", .min = 0.05, .max = 10, .doc = "path-tracking rollouts: pure-pursuit lookahead along the global path"});
    v.num("horizon_s", horizon_s, {.unit = "s", .min = 0.1, .max = 10, .doc = "forward simulation time of each sample"});
    v.num("sim_dt_s", sim_dt_s, {.unit = "s", .min = 0.005, .max = 1, .doc = "forward simulation step (collision checks at every step)"});
    v.num("clearance_ref_m", clearance_ref_m, {.unit = "m", .min = 0.01, .max = 5, .doc = "clearance beyond which the obstacle score is 0"});
    v.num("lookahead_m", lookahead_m, {.unit = "m", .min = 0, .max = 10, .doc = "heading score aims at the path point this far beyond the end pose's projection"});
    v.num("w_obstacle", w_obstacle, {.unit = "", .min = 0, .max = 1000, .doc = "weight of the clearance score"});
    v.num("w_path", w_path, {.unit = "1/m", .min = 0, .max = 1000, .doc = "weight of the end pose's distance from the global path"});
    v.num("w_progress", w_progress, {.unit = "", .min = 0, .max = 1000, .doc = "weight of the progress along the global path"});
    v.num("w_heading", w_heading, {.unit = "", .min = 0, .max = 1000, .doc = "weight of the heading error to the path ahead"});
    v.num("w_velocity", w_velocity, {.unit = "", .min = 0, .max = 1000, .doc = "weight of driving slower than max_v_mps"});
    v.num("w_smoothness", w_smoothness, {.unit = "", .min = 0, .max = 1000, .doc = "weight of changes in v and omega against the current command"});
  }
  // min_v_mps <= max_v_mps, and a simulation step no longer than the horizon.
  void validate(const core::ParamCheck& check) const {
    check.notAbove("min_v_mps", min_v_mps, "max_v_mps", max_v_mps);
    check.notAbove("sim_dt_s", sim_dt_s, "horizon_s", horizon_s);
  }
};

struct DwaSample {
  double v = 0.0, omega = 0.0;
  bool tracking = false;  // a path-tracking rollout (omega is its first step)
  bool admissible = false;
  double min_clearance = 0.0;  // m, over the horizon
  double cost = 0.0;
  core::Pose2 end;
};

struct DwaResult {
  bool ok = false;               // an admissible sample was found
  double v = 0.0, omega = 0.0;   // the chosen command (0, 0 when !ok)
  DwaSample best;
  int evaluated = 0, admissible = 0;
  double path_progress_s = 0.0;  // arc length of the robot's projection on the path
  double margin_m = 0.0;         // this cycle's safety margin (less than the footprint's inside it)
};

struct DwaRolloutOptions {
  const core::Path* track = nullptr;
  std::size_t track_hint = 0;
  double* first_w = nullptr;
  double margin = -1.0;
};

class DwaPlanner {
 public:
  DwaPlanner(const DwaParams& params, const FootprintParams& footprint) : params_(params), footprint_(footprint) {}

  // One control cycle. `pose` and (v, omega) are the estimated state; (cmd_v, cmd_omega) the
  // last command; `path` the global path; `path_hint` the last projection index (updated).
  // `max_v` caps the speed (e.g. approaching the goal). Keeps every sample when `samples` is set.
  DwaResult compute(const Costmap& costmap, const core::Path& path, std::size_t* path_hint, const core::Pose2& pose,
                    double v, double omega, double cmd_v, double cmd_omega, double max_v,
                    std::vector<DwaSample>* samples = nullptr) const;

  // The velocity grid for this cycle (exposed for tests).
  void sampleVelocities(double cmd_v, double cmd_omega, double path_kappa, double max_v,
                        std::vector<std::pair<double, double>>* out) const;

  // Simulates (v, omega) from the state; returns false when the footprint comes closer than
  // the margin to an obstacle (also in the braking tail). Fills the minimum clearance over the
  // horizon and the end pose. Options: `track` set steers omega onto that path at every step
  // (w is ignored) and `first_w` receives the first step's yaw-rate target; `margin` >= 0
  // replaces the footprint's safety margin.
  bool rollout(const Costmap& costmap, const core::Pose2& pose, double v0, double w0, double v, double w,
               double* min_clearance, core::Pose2* end, const DwaRolloutOptions& options = {}) const;

  const DwaParams& params() const { return params_; }
  const FootprintParams& footprint() const { return footprint_; }

 private:
  // What every sample of one cycle is scored against.
  struct Cycle {
    const Costmap* costmap;
    const core::Path* path;
    std::size_t index;   // the robot's projection on the path
    core::Pose2 pose;    // the estimated state ...
    double v, omega;     // ... and velocity
    double cmd_v, cmd_omega;
    double reach;        // m, the distance max_v covers over the horizon
    double margin;       // m, this cycle's safety margin
  };
  // The safety margin of this cycle: the footprint's, or the present clearance when the car
  // already is inside it.
  double cycleMargin(const Costmap& costmap, const core::Pose2& pose) const;
  // The velocity grid of `attempt` (1: everything the limits allow), with the path-tracking
  // speeds appended; `n_arcs` receives the number of sampled arcs before them.
  void sampleGrid(int attempt, double cmd_v, double cmd_omega, double path_kappa, double max_v,
                  std::vector<std::pair<double, double>>* grid, std::size_t* n_arcs) const;
  // Rolls out one sample and scores it when it is admissible.
  DwaSample evaluate(const Cycle& cycle, double v, double w, bool tracking) const;
  double cost(const Cycle& cycle, const DwaSample& sample, double w) const;

  DwaParams params_;
  FootprintParams footprint_;
};

// Nearest point of `path` to (x, y), searching from `hint` back 20 and ahead 200 points.
std::size_t nearestPathIndex(const core::Path& path, double x, double y, std::size_t hint);

// The first point of `path` at least `distance_m` of arc length beyond point `from` (the last
// point when the path is shorter); `from` itself when the path has no point after it.
std::size_t pathIndexAhead(const core::Path& path, std::size_t from, double distance_m);

// The largest |curvature| of `path` from point `from` over the next `distance_m` of arc length.
double maxCurvatureAhead(const core::Path& path, std::size_t from, double distance_m);

}  // namespace carbench::planning
