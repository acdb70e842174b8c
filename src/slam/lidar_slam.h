// Online 2D lidar SLAM: scan-to-submap ICP odometry (wheel odometry / EKF as the initial guess,
// falling back to it when a match fails), keyframes by distance / angle, Scan Context and
// proximity loop-closure candidates each verified by ICP, and a Ceres pose graph optimized on
// every accepted loop closure and at the end. MuJoCo-free: fed with core messages, the same
// from the simulator, a CARMEN log or a unit test.
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/messages.h"
#include "slam/correlative_matcher.h"
#include "slam/grid_mapper.h"
#include "slam/icp.h"
#include "slam/pose_graph.h"
#include "slam/scan_context.h"
#include "slam/trajectory_metrics.h"

namespace carbench::slam {

struct SlamParams {
  ScanFilterParams filter;
  IcpParams icp;
  ScanContextParams scan_context;
  GridMapParams map;
  CorrelativeParams correlative{.translation_cost_per_m = 1.0, .rotation_cost_per_rad = 1.0};  // the front end's prior on the odometry guess
  double match_window_m = 0.3;      // correlative search around the odometry guess before ICP (0: ICP only)
  double match_window_rad = 0.35;
  double match_max_refine_m = 0.1;  // ICP may move at most this far from the correlative match ...
  double match_max_refine_rad = 0.1;  // ... and turn at most this much, else the scan falls back
  double motion_window_s = 0.5;  // constant-velocity prediction from the front end's motion over this long (0: odometry only)
  bool point_to_point_fallback = true;  // a scan whose point-to-line ICP fails is matched again with clutter point to point
  double keyframe_distance_m = 0.3;
  double keyframe_angle_rad = 0.2;
  int submap_keyframes = 8;
  double loop_search_radius_m = 2.0;  // proximity candidates around the current estimate (0: off)
  int loop_check_every = 1;           // keyframes between loop-closure searches
  double loop_max_rmse_m = 0.05;
  double loop_min_inlier_fraction = 0.6;
  double loop_max_correspondence_m = 0.3;
  double odom_sigma_m = 0.02;
  double odom_sigma_rad = 0.01;
  double loop_sigma_m = 0.05;
  double loop_sigma_rad = 0.02;
  std::string loop_loss = "cauchy";  // robust loss on loop edges: a wrong closure's pull fades
  double loop_loss_scale = 1.0;
  double loop_max_offset_m = 0.4;       // the two keyframes of a closure must be at most this far apart (as measured)
  double loop_search_radius_max_m = 8.0;  // the proximity radius grows with travel since the last closure up to this
  double loop_search_growth = 0.05;       // m of radius per m travelled since the last closure
  double loop_window_rad = 0.3;           // correlative verification: +- turn searched
  double loop_window_growth_rad_per_m = 0.005;
  double loop_match_resolution_m = 0.1;
  double loop_min_score = 0.55;           // correlative verification: min mean likelihood
  int loop_submap_keyframes = 5;          // keyframes either side of the candidate in the verification target
  template <class V>
  void visit(V& v) {
    v.section("filter", filter);
    v.section("icp", icp);
    v.section("scan_context", scan_context);
    v.section("map", map);
    v.section("correlative", correlative);
    v.num("match_window_m", match_window_m, {.unit = "m", .min = 0.0, .max = 10.0, .doc = "front end: correlative search +- this far around the odometry guess before ICP (0: ICP from the guess)"});
    v.num("match_window_rad", match_window_rad, {.unit = "rad", .min = 0.0, .max = 3.2, .doc = "front end: correlative search +- this turn around the odometry guess"});
    v.num("match_max_refine_m", match_max_refine_m, {.unit = "m", .min = 0.0, .max = 10.0, .doc = "front end: an ICP result farther than this from the correlative match is a fallback (ICP slid to another optimum)"});
    v.num("match_max_refine_rad", match_max_refine_rad, {.unit = "rad", .min = 0.0, .max = 3.2, .doc = "front end: ... or turned more than this from it"});
    v.num("motion_window_s", motion_window_s, {.unit = "s", .min = 0.0, .max = 10.0, .doc = "front end: a second guess, the scan-matched velocity over this long, is searched too when odometry disagrees with it by more than half the window (stalled or jumping odometry); 0: odometry only"});
    v.flag("point_to_point_fallback", point_to_point_fallback, "front end: a scan whose point-to-line match fails is matched again with the points off lines (clutter) point to point");
    v.num("keyframe_distance_m", keyframe_distance_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "travel that makes a new keyframe"});
    v.num("keyframe_angle_rad", keyframe_angle_rad, {.unit = "rad", .min = 0.0, .max = 6.3, .doc = "turn that makes a new keyframe"});
    v.integer("submap_keyframes", submap_keyframes, {.unit = "", .min = 1, .max = 1000, .doc = "recent keyframes in the ICP target"});
    v.num("loop_search_radius_m", loop_search_radius_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "keyframes this close to the estimate are loop candidates too (0: Scan Context only)"});
    v.integer("loop_check_every", loop_check_every, {.unit = "", .min = 1, .max = 1000, .doc = "keyframes between loop searches"});
    v.num("loop_max_rmse_m", loop_max_rmse_m, {.unit = "m", .min = 0.0, .max = 1.0, .doc = "ICP verification: max RMS residual"});
    v.num("loop_min_inlier_fraction", loop_min_inlier_fraction, {.unit = "", .min = 0.0, .max = 1.0, .doc = "ICP verification: min matched share"});
    v.num("loop_max_correspondence_m", loop_max_correspondence_m, {.unit = "m", .min = 0.01, .max = 5.0, .doc = "ICP verification: correspondence gate of the final pass"});
    v.num("odom_sigma_m", odom_sigma_m, {.unit = "m", .min = 1e-6, .max = 10.0, .doc = "std dev of an odometry edge, translation"});
    v.num("odom_sigma_rad", odom_sigma_rad, {.unit = "rad", .min = 1e-6, .max = 10.0, .doc = "std dev of an odometry edge, yaw"});
    v.num("loop_sigma_m", loop_sigma_m, {.unit = "m", .min = 1e-6, .max = 10.0, .doc = "std dev of a loop edge, translation"});
    v.num("loop_sigma_rad", loop_sigma_rad, {.unit = "rad", .min = 1e-6, .max = 10.0, .doc = "std dev of a loop edge, yaw"});
    v.num("loop_max_offset_m", loop_max_offset_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "max measured distance between the two keyframes of a closure"});
    v.num("loop_search_radius_max_m", loop_search_radius_max_m, {.unit = "m", .min = 0.0, .max = 100.0, .doc = "cap of the proximity search radius, which grows with travel since the last closure"});
    v.num("loop_search_growth", loop_search_growth, {.unit = "m/m", .min = 0.0, .max = 1.0, .doc = "growth of the proximity search radius per metre travelled since the last closure (odometry drift)"});
    v.num("loop_window_rad", loop_window_rad, {.unit = "rad", .min = 0.0, .max = 3.2, .doc = "correlative verification: +- turn searched around the guess"});
    v.num("loop_window_growth_rad_per_m", loop_window_growth_rad_per_m, {.unit = "rad/m", .min = 0.0, .max = 1.0, .doc = "growth of that turn per metre travelled since the last closure"});
    v.num("loop_match_resolution_m", loop_match_resolution_m, {.unit = "m", .min = 0.01, .max = 1.0, .doc = "correlative verification: likelihood grid cell"});
    v.num("loop_min_score", loop_min_score, {.unit = "", .min = 0.0, .max = 1.0, .doc = "correlative verification: min mean likelihood of the scan in the candidate's submap"});
    v.integer("loop_submap_keyframes", loop_submap_keyframes, {.unit = "", .min = 0, .max = 1000, .doc = "keyframes either side of the candidate in the verification submap"});
    v.choice("loop_loss", loop_loss, {"huber", "cauchy"}, "robust loss on loop-closure edges in the pose graph (cauchy: a wrong closure's pull fades; huber: grows linearly)");
    v.num("loop_loss_scale", loop_loss_scale, {.unit = "", .min = 0.0, .max = 100.0, .doc = "scale of that loss, in whitened residual units (0: plain least squares)"});
  }
};

struct Keyframe {
  int index = 0;
  double stamp = 0.0;
  core::Pose2 pose;  // map frame (optimized)
  Points2 points;    // sensor frame
};

struct LoopClosure {
  int from = 0;  // older keyframe
  int to = 0;    // newer keyframe
  double stamp = 0.0;
  core::Pose2 measurement;
  double rmse_m = 0.0;
  bool scan_context = false;  // found by Scan Context (else by proximity)
};

struct SlamStats {
  int scans = 0;
  int icp_failures = 0;      // scans that fell back to odometry
  std::map<std::string, int> icp_failure_reasons;  // IcpResult::reason -> scans
  int non_finite_ranges = 0; // NaN ranges sanitized away
  int loop_candidates = 0;
  int loop_rejected = 0;
  int optimizations = 0;
  double icp_ms = 0.0;       // wall clock, timing only
  double loop_ms = 0.0;      // Scan Context and loop verification, without the graph solves it triggers
  double optimize_ms = 0.0;  // every pose-graph solve
  PoseGraphSummary last_optimization;
};

// The front end's own recent motion (KISS-ICP's constant-velocity model): the body-frame steps
// of the last `window_s`, so odometry that stalls or jumps has a second opinion.
class MotionHistory {
 public:
  explicit MotionHistory(double window_s) : window_s_(window_s) {}
  void add(double dt_s, const core::Pose2& step);
  // The motion over the next dt_s at the window's mean velocity (identity with no history).
  core::Pose2 predict(double dt_s) const;

 private:
  double window_s_;
  std::deque<std::pair<double, core::Pose2>> steps_;  // (dt, body-frame step), oldest first
  double span_s_ = 0.0;
};

class LidarSlam {
 public:
  explicit LidarSlam(SlamParams params);
  ~LidarSlam();

  // One scan with the odometry pose at its stamp and the odometry twist (for deskewing).
  void addScan(const core::LaserScan& scan, const core::Pose2& odom, double v_mps = 0.0, double w_radps = 0.0);
  // Pose of the laser in base_link (scans are moved into base_link before matching).
  void setLaserMount(const core::Pose2& mount) { mount_ = mount; }
  // Final pose-graph optimization (call once at the end).
  void finish();

  core::Pose2 pose() const { return pose_; }  // latest map-frame pose
  core::Pose2 mapToOdom() const { return pose_.compose(last_odom_.inverse()); }
  bool initialized() const { return !keyframes_.empty(); }
  // Map-frame pose of every scan, after the latest optimization.
  std::vector<StampedPose> trajectory() const;
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  const std::vector<LoopClosure>& loops() const { return loops_; }
  const SlamStats& stats() const { return stats_; }
  PoseGraph graph() const { return graph_; }
  core::OccupancyGrid buildMap() const;
  core::OccupancyGrid buildMap(const core::OccupancyGrid& geometry) const;

 private:
  void addKeyframe(double stamp, const Points2& points);
  void rebuildSubmap();
  bool leftCorrelativeMatch(const core::Pose2& match, const core::Pose2& refined) const;
  CorrelativeResult correlativeStart(const Points2& points, core::Pose2* guess, const core::Pose2& predicted) const;
  struct LoopCandidate {
    int id;
    core::Pose2 guess;  // current keyframe in the candidate's frame
    SearchWindow window;  // searched when wide
    bool scan_context;
    bool wide;  // correlative search over the window (else coarse ICP from the guess)
  };
  SearchWindow loopWindow() const;
  std::vector<LoopCandidate> loopCandidates(int kf, const SearchWindow& window) const;
  Points2 loopTarget(int id, int kf) const;
  bool loopStart(const Points2& scan, const LoopCandidate& c, const Points2& target, const IcpTarget& icp_target,
                 core::Pose2* start) const;
  bool verifyLoop(int kf, const LoopCandidate& c, const SearchWindow& drift, LoopClosure* out) const;
  void searchLoop(int kf);
  void optimize(bool final);

  SlamParams params_;
  MotionHistory motion_;
  double last_stamp_ = 0.0;
  std::vector<Keyframe> keyframes_;
  std::vector<ScanContext> contexts_;
  std::unique_ptr<ScanContextDatabase> db_;
  std::unique_ptr<IcpTarget> submap_;
  std::unique_ptr<CorrelativeGrid> submap_grid_;
  PoseGraph graph_;
  std::vector<LoopClosure> loops_;
  struct ScanRecord {
    double stamp;
    int keyframe;         // keyframe the pose is expressed against
    core::Pose2 relative;
  };
  std::vector<ScanRecord> scans_;
  core::Pose2 pose_;
  core::Pose2 last_odom_;
  SlamStats stats_;
  int since_loop_check_ = 0;
  double travel_since_loop_m_ = 0.0;
  core::Pose2 mount_;
};

}  // namespace carbench::slam
