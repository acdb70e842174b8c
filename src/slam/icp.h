// 2D lidar odometry building blocks: scan preprocessing (range gate, NaN sanitizing, deskew,
// voxel grid) and an SE(2) point-to-line ICP against a target whose KD-tree and normals are
// built once and reused for every scan matched against it.
//
// Why not stock pcl::IterativeClosestPoint: it rebuilds the target tree per call and estimates
// a full point-to-point transform (about 4.7 ms per 360-point scan here); point-to-line in SE(2)
// converges in fewer iterations, and a keyframe target is shared by many scans. PCL's ICP is
// kept as the compared baseline in bench/bench_slam.cc (slam/pcl_icp.h).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/messages.h"
#include "core/se2.h"

namespace carbench::slam {

using Points2 = std::vector<Eigen::Vector2d>;

struct ScanFilterParams {
  double range_min_m = 0.15;
  double range_max_m = 12.0;
  double voxel_m = 0.05;
  bool deskew = true;
  template <class V>
  void visit(V& v) {
    v.num("range_min_m", range_min_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "ranges below are dropped"});
    v.num("range_max_m", range_max_m, {.unit = "m", .min = 0.1, .max = 200.0, .doc = "ranges above are dropped"});
    v.num("voxel_m", voxel_m, {.unit = "m", .min = 0.0, .max = 1.0, .doc = "voxel grid cell (0: off)"});
    v.flag("deskew", deskew, "undo the motion during the scan with the odometry twist");
  }
};

struct ScanStats {
  int beams = 0;
  int kept = 0;
  int non_finite = 0;  // NaN ranges (REP-117 invalid), sanitized away and counted
};

// Scan -> points in the laser frame at the scan's start time. With deskew, beam i (measured
// at i * time_increment) is moved by the motion (v, w) over that time.
Points2 scanToPoints(const core::LaserScan& scan, const ScanFilterParams& params, double v_mps = 0.0,
                     double w_radps = 0.0, ScanStats* stats = nullptr);

// Voxel grid: one point (the centroid) per occupied cell, in first-seen order (deterministic).
Points2 voxelFilter(const Points2& points, double cell_m);

Points2 transformPoints(const Points2& points, const core::Pose2& pose);

struct IcpParams {
  int max_iterations = 20;
  double translation_eps_m = 0.01;  // converged when a step moves less than this ...
  double rotation_eps_rad = 0.005;  // ... and turns less than this
  double max_correspondence_m = 0.5;
  int min_correspondences = 30;
  double min_inlier_fraction = 0.3;
  double max_rmse_m = 0.15;
  double degeneracy_ratio = 0.02;  // min eigenvalue of the translation Hessian / correspondences
  bool point_to_point = false;     // target points with no line through their neighbours still match, point to point
  template <class V>
  void visit(V& v) {
    v.integer("max_iterations", max_iterations, {.unit = "", .min = 1, .max = 200, .doc = "Gauss-Newton iterations"});
    v.num("translation_eps_m", translation_eps_m, {.unit = "m", .min = 0.0, .max = 1.0, .doc = "convergence: step translation"});
    v.num("rotation_eps_rad", rotation_eps_rad, {.unit = "rad", .min = 0.0, .max = 1.0, .doc = "convergence: step rotation"});
    v.num("max_correspondence_m", max_correspondence_m, {.unit = "m", .min = 0.01, .max = 10.0, .doc = "correspondence gate"});
    v.integer("min_correspondences", min_correspondences, {.unit = "", .min = 3, .max = 100000, .doc = "fewer: failure"});
    v.num("min_inlier_fraction", min_inlier_fraction, {.unit = "", .min = 0.0, .max = 1.0, .doc = "matched share of source points below which the match fails"});
    v.num("max_rmse_m", max_rmse_m, {.unit = "m", .min = 0.0, .max = 10.0, .doc = "RMS residual (distance to the line, or to the point for clutter) above which the match fails"});
    v.flag("point_to_point", point_to_point, "match source points whose nearest target point lies on no line (clutter) point to point instead of dropping them");
    v.num("degeneracy_ratio", degeneracy_ratio, {.unit = "", .min = 0.0, .max = 1.0, .doc = "weakest translation direction's share of the constraint below which the match is degenerate"});
  }
};

struct IcpResult {
  core::Pose2 pose;      // source -> target frame
  bool ok = false;       // enough correspondences, small residual, not degenerate
  bool converged = false;
  bool degenerate = false;
  int iterations = 0;
  int correspondences = 0;
  double inlier_fraction = 0.0;
  double rmse_m = 0.0;
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();  // J^T J at the solution (x, y, yaw)
  const char* reason = "";  // why ok is false
};

// A target point set with its normals and KD-tree, built once.
class IcpTarget {
 public:
  explicit IcpTarget(Points2 points, int normal_neighbours = 6);
  ~IcpTarget();
  IcpTarget(const IcpTarget&) = delete;
  IcpTarget& operator=(const IcpTarget&) = delete;

  // Aligns `source` (in its own frame) to the target, starting at `guess`.
  IcpResult align(const Points2& source, const core::Pose2& guess, const IcpParams& params) const;
  const Points2& points() const { return points_; }
  int size() const { return static_cast<int>(points_.size()); }

 private:
  struct Impl;
  struct NormalEquations {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    int count = 0;     // matched source points
    double sse = 0.0;  // sum of squared residuals
  };
  NormalEquations linearize(const Points2& source, double x, double y, double th, const IcpParams& params) const;
  Points2 points_;
  std::vector<Eigen::Vector2d> normals_;  // zero where the neighbourhood is not a line
  std::unique_ptr<Impl> impl_;
};

}  // namespace carbench::slam
