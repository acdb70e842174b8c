#include "render/scan_pose.h"

#include <algorithm>
#include <cmath>

namespace carbench::render {

Pose3 carPose(const core::GroundTruth& gt) {
  Pose3 c;
  c.p = {gt.position.x(), gt.position.y(), gt.position.z()};
  const Eigen::Matrix3d R = gt.orientation.toRotationMatrix();
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c.R[static_cast<std::size_t>(3 * r + k)] = R(r, k);
  }
  return c;
}

Pose3 relativePose(const Pose3& car, const Pose3& site) {
  // car^-1 * site: R_c^T (p_s - p_c), R_c^T R_s.
  Pose3 out;
  const double d[3] = {site.p.x - car.p.x, site.p.y - car.p.y, site.p.z - car.p.z};
  double p[3] = {0, 0, 0};
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) p[r] += car.R[static_cast<std::size_t>(3 * k + r)] * d[k];
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += car.R[static_cast<std::size_t>(3 * k + r)] * site.R[static_cast<std::size_t>(3 * k + c)];
      out.R[static_cast<std::size_t>(3 * r + c)] = s;
    }
  }
  out.p = {p[0], p[1], p[2]};
  return out;
}

Pose3 compose(const Pose3& a, const Pose3& b) {
  Pose3 out;
  out.p = a.apply(b.p.x, b.p.y, b.p.z);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a.R[static_cast<std::size_t>(3 * r + k)] * b.R[static_cast<std::size_t>(3 * k + c)];
      out.R[static_cast<std::size_t>(3 * r + c)] = s;
    }
  }
  return out;
}

void LidarTrack::add(core::Nanos now, const core::GroundTruth& truth) {
  poses_.emplace_back(now, compose(carPose(truth), mount_));
  while (!poses_.empty() && poses_.front().first < now - keep_) poses_.pop_front();
}

std::optional<Pose3> LidarTrack::at(core::Nanos t) const {
  if (poses_.empty() || t < poses_.front().first) return std::nullopt;
  // The first entry after t, then one back.
  const auto it = std::upper_bound(poses_.begin(), poses_.end(), t,
                                   [](core::Nanos v, const auto& e) { return v < e.first; });
  return std::prev(it)->second;
}

std::optional<PlacedScan> placeScan(const core::LaserScan& scan, const LidarTrack& track) {
  const core::Nanos start = core::toNanos(scan.stamp);
  const auto first = track.at(start);
  if (!first) return std::nullopt;
  PlacedScan out;
  out.origin = first->p;
  out.hits.reserve(scan.ranges.size());
  const double beam_ns = scan.time_increment * 1e9;  // as the lidar times its beams
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r)) continue;
    const auto pose = track.at(start + static_cast<core::Nanos>(std::llround(static_cast<double>(i) * beam_ns)));
    if (!pose) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    out.hits.push_back(pose->apply(r * std::cos(a), r * std::sin(a), 0.0));
  }
  return out;
}

}  // namespace carbench::render
