#include "io/tum.h"

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "io/bag_recorder.h"
#include "io/ros_bag.h"

namespace carbench::io {

std::string tumText(const std::vector<TumPose>& poses) {
  std::vector<TumPose> unit = poses;
  for (auto& p : unit) p.orientation = p.orientation.normalized();
  return core::formatTum(unit);
}

void writeTum(const std::string& file, const std::vector<TumPose>& poses) { core::writeFileAtomic(file, tumText(poses)); }

std::vector<TumPose> tumFromBag(const std::string& bag, const std::string& topic) {
  const auto info = bagTopics(bag);
  auto it = info.find(topic);
  if (it == info.end()) throw core::ConfigError(fmt::format("{}: --topic {}: topic not in the bag", bag, topic));
  if (it->second.type != "nav_msgs/Odometry") {
    throw core::ConfigError(fmt::format("{}: --topic {}: has type {}, expected nav_msgs/Odometry", bag, topic, it->second.type));
  }
  std::vector<TumPose> out;
  for (const auto& m : readBag(bag, {topic})) {
    const auto& r = std::get<OdometryRecord>(m.payload);
    out.push_back({r.stamp, r.position, r.orientation});
  }
  return out;
}

std::vector<TumPose> tumFromTrajectory(const std::vector<scenario::TrajectoryRow>& rows, bool estimate) {
  std::vector<TumPose> out;
  for (const auto& r : rows) {
    const core::Pose2& p = estimate ? r.estimate : r.truth;
    out.push_back({r.t, Eigen::Vector3d(p.x, p.y, 0.0), yawQuaternion(p.yaw)});
  }
  return out;
}

}  // namespace carbench::io
