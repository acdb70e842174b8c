#include "io/bag_scans.h"

#include <algorithm>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "io/bag_recorder.h"

namespace carbench::io {

core::LaserScan toLaserScan(const ScanRecord& r) {
  core::LaserScan s;
  s.stamp = r.stamp;
  s.angle_min = r.angle_min;
  s.angle_max = r.angle_max;
  s.angle_increment = r.angle_increment;
  s.time_increment = r.time_increment;
  s.scan_time = r.scan_time;
  s.range_min = r.range_min;
  s.range_max = r.range_max;
  s.ranges = r.ranges;
  return s;
}

BagScanLog readBagScans(const std::string& bag, const std::string& scan_topic, const std::string& odom_topic) {
  const auto info = bagTopics(bag);
  auto require = [&](const std::string& topic, const char* type) {
    const auto it = info.find(topic);
    if (it == info.end()) throw core::ConfigError(fmt::format("{}: topic {} is not in the bag", bag, topic));
    if (it->second.type != type) {
      throw core::ConfigError(fmt::format("{}: topic {} is {}, expected {}", bag, topic, it->second.type, type));
    }
  };
  require(scan_topic, "sensor_msgs/LaserScan");
  require(odom_topic, "nav_msgs/Odometry");
  std::vector<std::string> wanted{scan_topic, odom_topic};
  if (info.count("/tf_static") > 0) wanted.push_back("/tf_static");

  struct Odom {
    double t;
    core::Pose2 pose;
    double v, w;
  };
  std::vector<Odom> odom;
  std::vector<core::LaserScan> scans;
  std::string scan_frame;
  std::vector<TransformRecord> statics;
  for (const auto& m : readBag(bag, wanted)) {
    if (m.topic == odom_topic) {
      const auto& r = std::get<OdometryRecord>(m.payload);
      odom.push_back({r.stamp, {r.position.x(), r.position.y(), yawOf(r.orientation)}, r.linear.x(), r.angular.z()});
    } else if (m.topic == scan_topic) {
      const auto& r = std::get<ScanRecord>(m.payload);
      if (scan_frame.empty()) scan_frame = r.frame;
      scans.push_back(toLaserScan(r));
    } else if (const auto* tf = std::get_if<TfRecord>(&m.payload)) {
      statics.insert(statics.end(), tf->transforms.begin(), tf->transforms.end());
    }
  }
  std::stable_sort(odom.begin(), odom.end(), [](const Odom& a, const Odom& b) { return a.t < b.t; });
  std::stable_sort(scans.begin(), scans.end(), [](const auto& a, const auto& b) { return a.stamp < b.stamp; });

  BagScanLog log;
  for (const auto& t : statics) {
    if (t.parent == "base_link" && t.child == scan_frame) {
      log.laser_mount = {t.translation.x(), t.translation.y(), yawOf(t.rotation)};
      log.mount_from_tf = true;
    }
  }
  for (auto& s : scans) {
    const auto hi = std::lower_bound(odom.begin(), odom.end(), s.stamp, [](const Odom& o, double t) { return o.t < t; });
    if (hi == odom.end() || (hi == odom.begin() && hi->t > s.stamp)) {
      ++log.scans_outside_odometry;
      continue;
    }
    BagScan b;
    if (hi->t == s.stamp || hi == odom.begin()) {
      b.odom = hi->pose;
      b.v = hi->v;
      b.w = hi->w;
    } else {
      const Odom& lo = *(hi - 1);
      const double a = (s.stamp - lo.t) / (hi->t - lo.t);
      b.odom = {lo.pose.x + a * (hi->pose.x - lo.pose.x), lo.pose.y + a * (hi->pose.y - lo.pose.y),
                core::wrapAngle(lo.pose.yaw + a * core::angleDiff(hi->pose.yaw, lo.pose.yaw))};
      b.v = lo.v + a * (hi->v - lo.v);
      b.w = lo.w + a * (hi->w - lo.w);
    }
    b.scan = std::move(s);
    log.scans.push_back(std::move(b));
  }
  if (log.scans.empty()) {
    throw core::ConfigError(fmt::format("{}: no scan on {} falls inside the time span of {}", bag, scan_topic, odom_topic));
  }
  log.duration_s = log.scans.back().scan.stamp - log.scans.front().scan.stamp;
  return log;
}

}  // namespace carbench::io
