// Scoring: the metrics of a run, as pure functions of the sampled run and the reference path,
// so they are tested with hand-made inputs. All tracking metrics are against ground truth;
// the *_est_* variants use the estimate, as the field practice measured.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/params.h"
#include "core/path.h"
#include "core/se2.h"

namespace carbench::scenario {

// One sample of a run at the scoring rate (default 50 Hz).
struct Sample {
  double t = 0.0;                                              // s, simulated time
  core::Pose2 truth;                                           // true planar pose
  Eigen::Quaterniond truth_q = Eigen::Quaterniond::Identity();  // true 3D orientation
  core::Pose2 estimate;                                        // the stack's estimate
  double cmd_v = 0.0;                                          // m/s, last published command
  double cmd_omega = 0.0;                                      // rad/s
  bool saturated = false;                                      // a motor at its torque limit
  // Chassis/wheel contacts with non-floor geoms: the most at any physics step since the previous
  // sample (so a contact shorter than a sample period is seen), and how many contacts began in
  // that time (checked at every physics step; 0 where unknown, e.g. a recorded bag).
  int obstacle_contacts = 0;
  int contact_starts = 0;
};

// One published command, at the control rate (for the command-rate metric).
struct CommandSample {
  double t = 0.0;
  double v = 0.0;
  double omega = 0.0;
};

struct ScoringParams {
  double sample_rate_hz = 50.0;
  double completion_tolerance_m = 0.10;
  int window_back = 20;
  int window_ahead = 60;

  template <class V>
  void visit(V& v) {
    v.num("sample_rate_hz", sample_rate_hz, {.unit = "Hz", .min = 1, .max = 1000, .doc = "rate at which the run is sampled for scoring"});
    v.num("completion_tolerance_m", completion_tolerance_m, {.unit = "m", .min = 0.001, .max = 5, .doc = "the run completed when the car came this close to the path's end"});
    v.integer("window_back", window_back, {.unit = "segments", .min = 0, .max = 100000, .doc = "projection search window behind the last projection"});
    v.integer("window_ahead", window_ahead, {.unit = "segments", .min = 1, .max = 100000, .doc = "projection search window ahead of the last projection"});
  }
};

// Per-sample errors against the path (also written to trajectory.csv).
struct SampleErrors {
  double lateral = 0.0;      // m, signed, truth
  double lateral_est = 0.0;  // m, signed, estimate
  double yaw = 0.0;          // rad, >= 0, quaternion angle between truth and path heading
  double ref_omega = 0.0;    // rad/s, cmd_v * path curvature at the projection
  double s = 0.0;            // m, progress along the path (truth)
  core::Pose2 reference;     // the projection point with the path heading
};

// Follows progress along a path: each call searches a window around the previous projection.
class PathFollower {
 public:
  PathFollower(const core::Path& path, int back, int ahead) : path_(path), back_(back), ahead_(ahead) {}
  SampleErrors errors(const Sample& s);

 private:
  const core::Path& path_;
  int back_, ahead_;
  std::size_t hint_ = 0, hint_est_ = 0;
};

// The shortest rotation angle between two orientations: 2 * atan2(|v|, |w|) of q_a^-1 * q_b.
// Never jumps at +-pi.
double quaternionAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// Population standard deviation; 0 for fewer than two values.
double stddev(const std::vector<double>& v);
double rms(const std::vector<double>& v);

using MetricMap = std::map<std::string, double>;

// Every metric named in result.json. `samples` cover the tracked part of the run.
MetricMap computeMetrics(const core::Path& path, const std::vector<Sample>& samples,
                         const std::vector<CommandSample>& commands, const ScoringParams& params,
                         std::vector<SampleErrors>* per_sample = nullptr);

// The metric names a run produces (criteria may name only these). computeMetrics fills all
// but the driver's two (cmd_dropped_fraction, cmd_age_mean_s), which the runner adds.
const std::vector<std::string>& metricNames();

// The metrics of a goal-mode run (the navigation stage adds them; criteria may name them):
// nav_success, nav_collision, nav_timeout (0/1, exactly one is 1: BARN's outcomes);
// nav_stuck, nav_no_path (0/1 diagnostics: the navigator gave up, stuck after its recoveries or
// without a path; such a run is a timeout), nav_recoveries (progress recoveries run);
// nav_time_s (from the clock's start, planner.clock_start_m of motion, to success or the end),
// nav_score_2ot and nav_score_4ot (the BARN formula, planning::barnScore, on BARN's run.py
// scale, at most 0.5, and on the published baselines' 4 OT scale, at most 0.25),
// nav_reference_length_m, path_length_m (driven, truth), min_clearance_m (footprint to the
// nearest obstacle of the ground-truth map).
const std::vector<std::string>& navMetricNames();

}  // namespace carbench::scenario
