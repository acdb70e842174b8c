#include "slam/lidar_slam.h"

#include <chrono>
#include <cmath>

namespace carbench::slam {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

Eigen::Matrix3d information(double sigma_m, double sigma_rad) {
  return Eigen::Vector3d(1.0 / (sigma_m * sigma_m), 1.0 / (sigma_m * sigma_m), 1.0 / (sigma_rad * sigma_rad)).asDiagonal();
}

}  // namespace

LidarSlam::LidarSlam(SlamParams params)
    : params_(params), db_(std::make_unique<ScanContextDatabase>(params.scan_context)) {}
LidarSlam::~LidarSlam() = default;

void LidarSlam::addScan(const core::LaserScan& scan, const core::Pose2& odom, double v_mps, double w_radps) {
  ScanStats st;
  Points2 points = scanToPoints(scan, params_.filter, v_mps, w_radps, &st);
  if (mount_.x != 0.0 || mount_.y != 0.0 || mount_.yaw != 0.0) points = transformPoints(points, mount_);
  stats_.non_finite_ranges += st.non_finite;
  ++stats_.scans;
  if (keyframes_.empty()) {
    // The map frame starts at the first odometry pose: map -> odom is the identity until a
    // loop closure or a match moves it.
    pose_ = odom;
    last_odom_ = odom;
    if (static_cast<int>(points.size()) < params_.icp.min_correspondences) {
      scans_.push_back({scan.stamp, -1, pose_});
      return;
    }
    addKeyframe(scan.stamp, points);
    scans_.push_back({scan.stamp, 0, {}});
    return;
  }
  const core::Pose2 guess = pose_.compose(last_odom_.between(odom));
  last_odom_ = odom;
  const auto t0 = Clock::now();
  IcpResult r;
  if (submap_) r = submap_->align(points, guess, params_.icp);
  stats_.icp_ms += msSince(t0);
  // A failed or degenerate match falls back to odometry instead of jumping.
  if (r.ok) {
    pose_ = r.pose;
  } else {
    pose_ = guess;
    ++stats_.icp_failures;
  }
  const Keyframe& last = keyframes_.back();
  const core::Pose2 rel = last.pose.between(pose_);
  if (std::hypot(rel.x, rel.y) >= params_.keyframe_distance_m || std::abs(rel.yaw) >= params_.keyframe_angle_rad) {
    if (static_cast<int>(points.size()) >= params_.icp.min_correspondences) {
      addKeyframe(scan.stamp, points);
      scans_.push_back({scan.stamp, static_cast<int>(keyframes_.size()) - 1, {}});
      return;
    }
  }
  scans_.push_back({scan.stamp, static_cast<int>(keyframes_.size()) - 1, rel});
}

void LidarSlam::addKeyframe(double stamp, const Points2& points) {
  Keyframe kf;
  kf.index = static_cast<int>(keyframes_.size());
  kf.stamp = stamp;
  kf.pose = pose_;
  kf.points = points;
  graph_.ids.push_back(kf.index);
  graph_.poses.push_back(pose_);
  graph_.vertices_from_file = true;
  if (kf.index > 0) {
    PoseGraphEdge e;
    e.from = kf.index - 1;
    e.to = kf.index;
    e.measurement = keyframes_.back().pose.between(pose_);
    e.information = information(params_.odom_sigma_m, params_.odom_sigma_rad);
    graph_.edges.push_back(e);
  }
  keyframes_.push_back(std::move(kf));
  const auto t0 = Clock::now();
  const double optimize_before = stats_.optimize_ms;
  contexts_.push_back(makeScanContext(points, params_.scan_context));
  if (++since_loop_check_ >= params_.loop_check_every) {
    since_loop_check_ = 0;
    searchLoop(keyframes_.back().index);
  }
  db_->add(keyframes_.back().index, stamp, contexts_.back());
  stats_.loop_ms += msSince(t0) - (stats_.optimize_ms - optimize_before);  // the graph solve is counted once, in optimize_ms
  rebuildSubmap();
}

void LidarSlam::rebuildSubmap() {
  Points2 pts;
  const int n = static_cast<int>(keyframes_.size());
  for (int i = std::max(0, n - params_.submap_keyframes); i < n; ++i) {
    const auto moved = transformPoints(keyframes_[i].points, keyframes_[i].pose);
    pts.insert(pts.end(), moved.begin(), moved.end());
  }
  submap_ = std::make_unique<IcpTarget>(voxelFilter(pts, params_.filter.voxel_m));
}

void LidarSlam::searchLoop(int kf) {
  const Keyframe& cur = keyframes_[kf];
  struct Cand {
    int id;
    core::Pose2 guess;  // current keyframe in the candidate's frame
    bool sc;
  };
  std::vector<Cand> cands;
  for (const auto& c : db_->query(contexts_[kf], cur.stamp, 1)) {
    // Scan Context gives the yaw; the position guess is the candidate's origin.
    cands.push_back({c.id, {0.0, 0.0, c.yaw_rad}, true});
  }
  if (params_.loop_search_radius_m > 0.0) {
    int best = -1;
    double best_d = params_.loop_search_radius_m;
    for (const auto& k : keyframes_) {
      if (cur.stamp - k.stamp < params_.scan_context.min_time_gap_s) break;  // ordered by time
      const double d = std::hypot(k.pose.x - cur.pose.x, k.pose.y - cur.pose.y);
      if (d < best_d) {
        best_d = d;
        best = k.index;
      }
    }
    if (best >= 0) cands.push_back({best, keyframes_[best].pose.between(cur.pose), false});
  }
  for (const auto& c : cands) {
    ++stats_.loop_candidates;
    // Target: the candidate keyframe and its neighbours, in the candidate's frame.
    Points2 pts;
    const core::Pose2 inv = keyframes_[c.id].pose.inverse();
    for (int i = std::max(0, c.id - 2); i <= std::min(kf - 1, c.id + 2); ++i) {
      if (cur.stamp - keyframes_[i].stamp < params_.scan_context.min_time_gap_s) continue;
      const auto moved = transformPoints(keyframes_[i].points, inv.compose(keyframes_[i].pose));
      pts.insert(pts.end(), moved.begin(), moved.end());
    }
    IcpTarget target(voxelFilter(pts, params_.filter.voxel_m));
    IcpParams coarse = params_.icp;
    coarse.max_correspondence_m = std::max(1.0, params_.icp.max_correspondence_m);
    coarse.max_iterations = 30;
    coarse.max_rmse_m = 1e9;
    coarse.min_inlier_fraction = 0.0;
    IcpResult r = target.align(cur.points, c.guess, coarse);
    IcpParams fine = params_.icp;
    fine.max_correspondence_m = params_.loop_max_correspondence_m;
    fine.max_iterations = 30;
    fine.translation_eps_m = 1e-4;
    fine.rotation_eps_rad = 1e-4;
    r = target.align(cur.points, r.pose, fine);
    const core::Pose2 implied = keyframes_[c.id].pose.compose(r.pose);
    const bool plausible = std::hypot(implied.x - cur.pose.x, implied.y - cur.pose.y) <= params_.loop_max_correction_m &&
                           std::abs(core::angleDiff(implied.yaw, cur.pose.yaw)) <= params_.loop_max_correction_rad;
    const bool close = std::hypot(r.pose.x, r.pose.y) <= params_.loop_max_offset_m;
    const bool accept = plausible && close && r.ok && r.rmse_m <= params_.loop_max_rmse_m &&
                        r.inlier_fraction >= params_.loop_min_inlier_fraction;
    if (!accept) {
      ++stats_.loop_rejected;
      continue;
    }
    PoseGraphEdge e;
    e.from = c.id;
    e.to = kf;
    e.measurement = r.pose;
    e.information = information(params_.loop_sigma_m, params_.loop_sigma_rad);
    e.loop = true;
    graph_.edges.push_back(e);
    loops_.push_back({c.id, kf, cur.stamp, r.pose, r.rmse_m, c.sc});
    optimize(false);
    return;  // one closure per keyframe is enough to pull the graph
  }
}

void LidarSlam::optimize(bool final) {
  if (loops_.empty()) return;
  PoseGraphOptions o;
  o.initial_guess = "file";  // the running estimate is the best start
  o.loop_huber = params_.loop_huber;
  o.max_iterations = final ? 100 : 20;
  const auto t0 = Clock::now();
  stats_.last_optimization = optimizePoseGraph(graph_, o);
  stats_.optimize_ms += msSince(t0);
  ++stats_.optimizations;
  // Keep the current pose attached to the last keyframe it was tracked against.
  const core::Pose2 rel = keyframes_.back().pose.between(pose_);
  for (std::size_t i = 0; i < keyframes_.size(); ++i) keyframes_[i].pose = graph_.poses[i];
  pose_ = keyframes_.back().pose.compose(rel);
  rebuildSubmap();
}

void LidarSlam::finish() { optimize(true); }

std::vector<StampedPose> LidarSlam::trajectory() const {
  std::vector<StampedPose> out;
  out.reserve(scans_.size());
  for (const auto& s : scans_) {
    out.push_back({s.stamp, s.keyframe < 0 ? s.relative : keyframes_[s.keyframe].pose.compose(s.relative)});
  }
  return out;
}

core::OccupancyGrid LidarSlam::buildMap() const {
  std::vector<MapScan> scans;
  for (const auto& k : keyframes_) scans.push_back({k.pose, k.points});
  return GridMapper(params_.map).build(scans);
}

core::OccupancyGrid LidarSlam::buildMap(const core::OccupancyGrid& geometry) const {
  std::vector<MapScan> scans;
  for (const auto& k : keyframes_) scans.push_back({k.pose, k.points});
  return GridMapper(params_.map).build(scans, geometry);
}

}  // namespace carbench::slam
