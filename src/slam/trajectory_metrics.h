// Trajectory accuracy: absolute trajectory error after SE(2) alignment (as evo's APE with
// --align, no scale), relative pose error per metre travelled, and the relation-based error of
// Kuemmerle et al., "On measuring the accuracy of SLAM algorithms" (Autonomous Robots, 2009).
// Pure functions over matched pose lists; no file or simulator knowledge.
#pragma once

#include <string>
#include <vector>

#include "core/se2.h"

namespace carbench::slam {

struct StampedPose {
  double t = 0.0;
  core::Pose2 pose;
};

// The rigid SE(2) transform T minimizing sum |T * estimate_i - truth_i|^2 (positions only,
// closed form, Umeyama without scale). Sizes must match.
core::Pose2 alignSe2(const std::vector<core::Pose2>& estimate, const std::vector<core::Pose2>& truth);

// RMS position error after alignSe2 (m). 0 for fewer than one pair.
double ateRmse(const std::vector<core::Pose2>& estimate, const std::vector<core::Pose2>& truth);

struct RpeResult {
  double trans_rmse_m = 0.0;   // per metre: RMS of the translation error of 1 m segments
  double rot_rmse_rad = 0.0;   // RMS of the rotation error of the same segments
  int pairs = 0;
};
// Relative pose error over pose pairs `delta_m` metres of true travel apart.
RpeResult relativePoseError(const std::vector<core::Pose2>& estimate, const std::vector<core::Pose2>& truth,
                            double delta_m = 1.0);

// One relation: the true motion from the pose at t1 to the pose at t2 (in t1's frame).
struct Relation {
  double t1 = 0.0;
  double t2 = 0.0;
  core::Pose2 motion;
};

struct RelationError {
  double trans_mean_m = 0.0;
  double trans_std_m = 0.0;
  double rot_mean_rad = 0.0;
  double rot_std_rad = 0.0;
  double trans_sq_mean_m2 = 0.0;    // the squared-error form of the paper
  double rot_sq_mean_rad2 = 0.0;
  int used = 0;     // relations evaluated
  int skipped = 0;  // relations with a time outside the trajectory (or beyond max_dt of a pose)
};

// Pose at time t by linear interpolation (yaw along the shortest arc); false when t is outside
// the trajectory or the nearest poses are more than max_gap_s apart.
bool interpolatePose(const std::vector<StampedPose>& traj, double t, core::Pose2* out, double max_gap_s = 1.0);

// The error of each relation: |trans(inv(true) * estimated)| and |yaw(inv(true) * estimated)|.
RelationError evaluateRelations(const std::vector<StampedPose>& trajectory, const std::vector<Relation>& relations,
                                double max_gap_s = 1.0);

// Relations from a ground-truth trajectory: pairs of poses every `step` samples, each paired
// with the pose `span` samples later (for simulated runs, where the truth is known).
std::vector<Relation> relationsFromTruth(const std::vector<StampedPose>& truth, int step, int span);

// Files. TUM: `t x y z qx qy qz qw` per line (# comments). Relations: `t1 t2 x y z roll pitch yaw`.
// Malformed lines throw core::ConfigError naming the file and line.
std::vector<StampedPose> readTum(const std::string& file);
// The TUM lines of a planar trajectory (core::formatTum): a "# t x y z qx qy qz qw" header, time
// and position with 6 decimals, z qx qy as 0, the yaw quaternion's qz qw with 9.
std::string formatTum(const std::vector<StampedPose>& traj);
std::vector<Relation> readRelations(const std::string& file);
std::string formatRelations(const std::vector<Relation>& relations);

// An accepted loop closure as `carbench slam` writes it (loops.tsv): the stamps of its two
// keyframes, the measured pose of the newer in the older's frame, the ICP RMSE and whether Scan
// Context found it.
struct LoopRecord {
  double t_from = 0.0;
  double t_to = 0.0;
  core::Pose2 measurement;
  double rmse_m = 0.0;
  bool scan_context = false;
};
// loops.tsv: a "# t_from t_to x y yaw rmse_m scan_context" header, then one tab-separated line a
// closure (times and positions with 6 decimals, yaw 9, scan_context 0 / 1).
std::string formatLoops(const std::vector<LoopRecord>& loops);
std::vector<LoopRecord> readLoops(const std::string& file);
// Plain `x y theta` per line (manhattanOlson3500_nodes_groundTruth.dat).
std::vector<core::Pose2> readPoseList(const std::string& file);

}  // namespace carbench::slam
