#include "io/tum.h"

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "io/bag_recorder.h"
#include "io/ros_bag.h"

namespace carbench::io {

std::string tumText(const std::vector<TumPose>& poses) {
  std::vector<TumPose> planar = poses;
  for (auto& p : planar) {
    p.position.z() = 0.0;
    p.orientation = yawQuaternion(yawOf(p.orientation));
  }
  return core::formatTum(planar, {.planar = true});
}

void writeTum(const std::string& file, const std::vector<TumPose>& poses) { core::writeFileAtomic(file, tumText(poses)); }

std::vector<TumPose> tumFromBag(const std::string& bag, const std::string& topic) {
  const auto info = bagTopics(bag);
  auto it = info.find(topic);
  if (it == info.end()) throw core::ConfigError(fmt::format("{}: --topic {}: topic not in the bag", bag, topic));
  if (it->second.type != "nav_msgs/Odometry" && it->second.type != "geometry_msgs/PoseWithCovarianceStamped") {
    throw core::ConfigError(fmt::format("{}: --topic {}: has type {}, expected nav_msgs/Odometry or "
                                        "geometry_msgs/PoseWithCovarianceStamped", bag, topic, it->second.type));
  }
  std::vector<TumPose> out;
  for (const auto& m : readBag(bag, {topic})) {
    if (const auto* r = std::get_if<OdometryRecord>(&m.payload)) out.push_back({r->stamp, r->position, r->orientation});
    if (const auto* p = std::get_if<PoseWithCovarianceRecord>(&m.payload)) out.push_back({p->stamp, p->position, p->orientation});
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
