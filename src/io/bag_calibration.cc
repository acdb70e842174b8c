#include "io/bag_calibration.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "core/error.h"
#include "io/bag_recorder.h"
#include "io/ros_bag.h"
#include "slam/trajectory_metrics.h"

namespace carbench::io {

estimation::CalibrationResult calibrateFromBag(const BagCalibrationOptions& o) {
  const auto info = bagTopics(o.bag);
  requireTopic(info, o.bag, o.joint_topic, "sensor_msgs/JointState", "--joint-topic");
  requireTopic(info, o.bag, o.reference_topic, "nav_msgs/Odometry", "--reference-topic");

  std::vector<estimation::WheelAngleSample> wheels;
  for (const auto& m : readBag(o.bag, {o.joint_topic})) {
    const auto& js = std::get<JointStateRecord>(m.payload);
    auto index = [&](const std::string& name) {
      auto it = std::find(js.name.begin(), js.name.end(), name);
      if (it == js.name.end()) {
        throw core::ConfigError(fmt::format("{}: {}: joint {} not in the message (joints: {})", o.bag, o.joint_topic, name,
                                            fmt::join(js.name, ", ")));
      }
      const auto i = static_cast<std::size_t>(it - js.name.begin());
      if (i >= js.position.size()) throw core::ConfigError(fmt::format("{}: {}: joint {} has no position", o.bag, o.joint_topic, name));
      return i;
    };
    wheels.push_back({js.stamp, js.position[index(o.left_joint)], js.position[index(o.right_joint)]});
  }
  std::sort(wheels.begin(), wheels.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  std::vector<estimation::ReferencePose> reference;
  if (!o.reference_tum.empty()) {
    for (const auto& p : slam::readTum(o.reference_tum)) reference.push_back({p.t, p.pose});
  } else {
    for (const auto& m : readBag(o.bag, {o.reference_topic})) {
      const auto& r = std::get<OdometryRecord>(m.payload);
      reference.push_back({r.stamp, planarPose(r)});
    }
  }
  std::sort(reference.begin(), reference.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  try {
    return estimation::calibrateOdometry(wheels, reference, o.nominal_radius_m, o.nominal_track_m, o.fit);
  } catch (const std::invalid_argument& e) {
    throw core::ConfigError(fmt::format("{}: {}", o.bag, e.what()));
  }
}

}  // namespace carbench::io
