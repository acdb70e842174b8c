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

void MotionHistory::add(double dt_s, const core::Pose2& step) {
  if (window_s_ <= 0.0 || !(dt_s >= 0.0)) return;
  steps_.emplace_back(dt_s, step);
  span_s_ += dt_s;
  while (steps_.size() > 1 && span_s_ - steps_.front().first >= window_s_) {
    span_s_ -= steps_.front().first;
    steps_.pop_front();
  }
}

core::Pose2 MotionHistory::predict(double dt_s) const {
  if (span_s_ <= 1e-3) return {};
  core::Pose2 total;
  for (const auto& s : steps_) total = total.compose(s.second);
  const double k = dt_s / span_s_;
  return {total.x * k, total.y * k, total.yaw * k};
}

LidarSlam::LidarSlam(SlamParams params)
    : params_(params), motion_(params.motion_window_s), db_(std::make_unique<ScanContextDatabase>(params.scan_context)) {}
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
    last_stamp_ = scan.stamp;
    if (static_cast<int>(points.size()) < params_.icp.min_correspondences) {
      scans_.push_back({scan.stamp, -1, pose_});
      return;
    }
    addKeyframe(scan.stamp, points);
    scans_.push_back({scan.stamp, 0, {}});
    return;
  }
  const double dt = scan.stamp - last_stamp_;
  last_stamp_ = scan.stamp;
  core::Pose2 guess = pose_.compose(last_odom_.between(odom));
  last_odom_ = odom;
  const core::Pose2 before = pose_;
  const auto t0 = Clock::now();
  IcpResult r;
  core::Pose2 start = guess;
  if (submap_grid_) start = correlativeStart(points, &guess, before.compose(motion_.predict(dt))).pose;
  if (submap_) {
    r = submap_->align(points, start, params_.icp);
    if (!r.ok && params_.point_to_point_fallback && !params_.icp.point_to_point) {
      // Clutter leaves too few points on lines: match those point to point as well.
      IcpParams all = params_.icp;
      all.point_to_point = true;
      r = submap_->align(points, start, all);
    }
    if (r.ok && submap_grid_ && leftCorrelativeMatch(start, r.pose)) {
      // The correlative match is the window's best; an ICP that slides far from it found a
      // different, local optimum (sparse scans in a doorway, a corridor's long axis).
      r.ok = false;
      r.reason = "ICP left the correlative match";
    }
  }
  stats_.icp_ms += msSince(t0);
  // A failed or degenerate match falls back to the guess (odometry, or the front end's own
  // prediction when that scored better) instead of jumping.
  if (r.ok) {
    pose_ = r.pose;
  } else {
    pose_ = guess;
    ++stats_.icp_failures;
    ++stats_.icp_failure_reasons[submap_ ? r.reason : "no submap"];
  }
  motion_.add(dt, before.between(pose_));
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

// The correlative match around the odometry guess, and around the front end's own prediction
// when the two disagree by more than half the window (odometry that stalled, then jumped): the
// better-scoring one wins and becomes the guess a failed match falls back to.
CorrelativeResult LidarSlam::correlativeStart(const Points2& points, core::Pose2* guess, const core::Pose2& predicted) const {
  const SearchWindow window{params_.match_window_m, params_.match_window_rad};
  CorrelativeResult best = submap_grid_->match(points, *guess, window);
  if (params_.motion_window_s <= 0.0) return best;
  const bool apart = std::hypot(predicted.x - guess->x, predicted.y - guess->y) > 0.5 * window.linear_m ||
                     std::abs(core::angleDiff(predicted.yaw, guess->yaw)) > 0.5 * window.angular_rad;
  if (!apart) return best;
  const CorrelativeResult other = submap_grid_->match(points, predicted, window);
  if (other.score > best.score) {
    *guess = predicted;
    best = other;
  }
  return best;
}

bool LidarSlam::leftCorrelativeMatch(const core::Pose2& match, const core::Pose2& refined) const {
  return std::hypot(refined.x - match.x, refined.y - match.y) > params_.match_max_refine_m ||
         std::abs(core::angleDiff(refined.yaw, match.yaw)) > params_.match_max_refine_rad;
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
    travel_since_loop_m_ += std::hypot(keyframes_.back().pose.x - pose_.x, keyframes_.back().pose.y - pose_.y);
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
  auto target = voxelFilter(pts, params_.filter.voxel_m);
  if (params_.match_window_m > 0.0 || params_.match_window_rad > 0.0) {
    const int levels = CorrelativeGrid::levelsFor(params_.match_window_m, params_.correlative.resolution_m);
    submap_grid_ = std::make_unique<CorrelativeGrid>(target, params_.correlative, levels);
  }
  submap_ = std::make_unique<IcpTarget>(std::move(target));
}

// How far the current estimate may have drifted from an old keyframe: the search radius grows
// with the travel since the last accepted closure (odometry drift is a share of the distance).
SearchWindow LidarSlam::loopWindow() const {
  SearchWindow w;
  w.linear_m = std::min(params_.loop_search_radius_max_m,
                        params_.loop_search_radius_m + params_.loop_search_growth * travel_since_loop_m_);
  w.angular_rad = std::min(core::kPi, params_.loop_window_rad + params_.loop_window_growth_rad_per_m * travel_since_loop_m_);
  return w;
}

std::vector<LidarSlam::LoopCandidate> LidarSlam::loopCandidates(int kf, const SearchWindow& window) const {
  const Keyframe& cur = keyframes_[kf];
  std::vector<LoopCandidate> cands;
  for (const auto& c : db_->query(contexts_[kf], cur.stamp, 1)) {
    // Scan Context gives the yaw; the coarse ICP starts at the candidate's origin.
    cands.push_back({c.id, {0.0, 0.0, c.yaw_rad}, {}, true, false});
  }
  if (params_.loop_search_radius_m > 0.0) {
    int best = -1;
    double best_d = window.linear_m;
    for (const auto& k : keyframes_) {
      if (cur.stamp - k.stamp < params_.scan_context.min_time_gap_s) break;  // ordered by time
      const double d = std::hypot(k.pose.x - cur.pose.x, k.pose.y - cur.pose.y);
      if (d < best_d) {
        best_d = d;
        best = k.index;
      }
    }
    // Past the base radius the estimate is not trusted: the search is wide (correlative).
    const bool wide = window.linear_m > params_.loop_search_radius_m + 1e-9;
    if (best >= 0) cands.push_back({best, keyframes_[best].pose.between(cur.pose), window, false, wide});
  }
  return cands;
}

Points2 LidarSlam::loopTarget(int id, int kf) const {
  Points2 pts;
  const Keyframe& cur = keyframes_[kf];
  const core::Pose2 inv = keyframes_[id].pose.inverse();
  const int n = params_.loop_submap_keyframes;
  for (int i = std::max(0, id - n); i <= std::min(kf - 1, id + n); ++i) {
    if (cur.stamp - keyframes_[i].stamp < params_.scan_context.min_time_gap_s) continue;
    const auto moved = transformPoints(keyframes_[i].points, inv.compose(keyframes_[i].pose));
    pts.insert(pts.end(), moved.begin(), moved.end());
  }
  return voxelFilter(pts, params_.filter.voxel_m);
}

// Where the verification's fine ICP starts. While the drift bound is the base radius the
// estimate is trusted: a coarse ICP from the guess. Past it, the correlative search over the
// whole window; its best must score more than loop_min_score.
bool LidarSlam::loopStart(const Points2& scan, const LoopCandidate& c, const Points2& target, const IcpTarget& icp_target,
                          core::Pose2* start) const {
  if (c.wide) {
    CorrelativeParams cp = params_.correlative;
    cp.resolution_m = params_.loop_match_resolution_m;
    cp.translation_cost_per_m = cp.rotation_cost_per_rad = 0.0;  // past the drift bound the guess is not a prior
    const CorrelativeResult m = CorrelativeGrid(target, cp, CorrelativeGrid::levelsFor(c.window.linear_m, cp.resolution_m)).match(scan, c.guess, c.window, params_.loop_min_score);
    *start = m.pose;
    return m.found;
  }
  IcpParams coarse = params_.icp;
  coarse.point_to_point = false;
  coarse.max_correspondence_m = std::max(1.0, params_.icp.max_correspondence_m);
  coarse.max_iterations = 30;
  coarse.max_rmse_m = 1e9;
  coarse.min_inlier_fraction = 0.0;
  *start = icp_target.align(scan, c.guess, coarse).pose;
  return true;
}

// A candidate becomes a closure when the fine point-to-line ICP from loopStart's pose matches
// well, the two keyframes are close, and the correction fits the drift bound.
bool LidarSlam::verifyLoop(int kf, const LoopCandidate& c, const SearchWindow& drift, LoopClosure* out) const {
  const Keyframe& cur = keyframes_[kf];
  const Points2 target = loopTarget(c.id, kf);
  const IcpTarget icp_target(target);
  core::Pose2 start;
  if (!loopStart(cur.points, c, target, icp_target, &start)) return false;
  IcpParams fine = params_.icp;
  fine.point_to_point = false;  // verification counts only line matches: clutter must not vouch for a closure
  fine.max_correspondence_m = params_.loop_max_correspondence_m;
  fine.max_iterations = 30;
  fine.translation_eps_m = 1e-4;
  fine.rotation_eps_rad = 1e-4;
  const IcpResult r = icp_target.align(cur.points, start, fine);
  const bool close = std::hypot(r.pose.x, r.pose.y) <= params_.loop_max_offset_m;
  // The closure may move the current pose at most as far as it can have drifted: a Scan Context
  // match of a look-alike place across the building is rejected here.
  const core::Pose2 implied = keyframes_[c.id].pose.compose(r.pose);
  if (std::hypot(implied.x - cur.pose.x, implied.y - cur.pose.y) > drift.linear_m ||
      std::abs(core::angleDiff(implied.yaw, cur.pose.yaw)) > drift.angular_rad) return false;
  if (!(close && r.ok && r.rmse_m <= params_.loop_max_rmse_m && r.inlier_fraction >= params_.loop_min_inlier_fraction)) return false;
  *out = {c.id, kf, cur.stamp, r.pose, r.rmse_m, c.scan_context};
  return true;
}

void LidarSlam::searchLoop(int kf) {
  const SearchWindow drift = loopWindow();
  for (const auto& c : loopCandidates(kf, drift)) {
    ++stats_.loop_candidates;
    LoopClosure loop;
    if (!verifyLoop(kf, c, drift, &loop)) {
      ++stats_.loop_rejected;
      continue;
    }
    PoseGraphEdge e;
    e.from = c.id;
    e.to = kf;
    e.measurement = loop.measurement;
    e.information = information(params_.loop_sigma_m, params_.loop_sigma_rad);
    e.loop = true;
    graph_.edges.push_back(e);
    loops_.push_back(loop);
    travel_since_loop_m_ = 0.0;
    optimize(false);
    return;  // one closure per keyframe is enough to pull the graph
  }
}

void LidarSlam::optimize(bool final) {
  if (loops_.empty()) return;
  PoseGraphOptions o;
  o.initial_guess = "file";  // the running estimate is the best start
  o.loop_loss = params_.loop_loss;
  o.loop_loss_scale = params_.loop_loss_scale;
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
