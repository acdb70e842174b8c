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
  scanGeometry(r, s, [](float from, double& to) { to = from; });
  s.ranges = r.ranges;
  return s;
}

namespace {

struct Odom {
  double t;
  core::Pose2 pose;
  double v, w;
};

// What a scan log is made of, each list sorted by time.
struct ScanInputs {
  std::vector<Odom> odom;
  std::vector<core::LaserScan> scans;
  std::string scan_frame;  // of the first scan
  std::vector<TransformRecord> statics;
};

ScanInputs readScanInputs(const std::string& bag, const std::vector<std::string>& wanted, const std::string& scan_topic,
                          const std::string& odom_topic) {
  ScanInputs in;
  for (const auto& m : readBag(bag, wanted)) {
    if (m.topic == odom_topic) {
      const auto& r = std::get<OdometryRecord>(m.payload);
      in.odom.push_back({r.stamp, planarPose(r), r.linear.x(), r.angular.z()});
    } else if (m.topic == scan_topic) {
      const auto& r = std::get<ScanRecord>(m.payload);
      if (in.scan_frame.empty()) in.scan_frame = r.frame;
      in.scans.push_back(toLaserScan(r));
    } else if (const auto* tf = std::get_if<TfRecord>(&m.payload)) {
      in.statics.insert(in.statics.end(), tf->transforms.begin(), tf->transforms.end());
    }
  }
  std::stable_sort(in.odom.begin(), in.odom.end(), [](const Odom& a, const Odom& b) { return a.t < b.t; });
  std::stable_sort(in.scans.begin(), in.scans.end(), [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  return in;
}

// Odometry pose and twist at `t`, interpolated; false when t is outside the odometry's span.
bool odometryAt(const std::vector<Odom>& odom, double t, BagScan& b) {
  const auto hi = std::lower_bound(odom.begin(), odom.end(), t, [](const Odom& o, double x) { return o.t < x; });
  if (hi == odom.end() || (hi == odom.begin() && hi->t > t)) return false;
  if (hi->t == t || hi == odom.begin()) {
    b.odom = hi->pose;
    b.v = hi->v;
    b.w = hi->w;
    return true;
  }
  const Odom& lo = *(hi - 1);
  const double a = (t - lo.t) / (hi->t - lo.t);
  b.odom = {lo.pose.x + a * (hi->pose.x - lo.pose.x), lo.pose.y + a * (hi->pose.y - lo.pose.y),
            core::wrapAngle(lo.pose.yaw + a * core::angleDiff(hi->pose.yaw, lo.pose.yaw))};
  b.v = lo.v + a * (hi->v - lo.v);
  b.w = lo.w + a * (hi->w - lo.w);
  return true;
}

}  // namespace

BagScanLog readBagScans(const std::string& bag, const std::string& scan_topic, const std::string& odom_topic) {
  const auto info = bagTopics(bag);
  requireTopic(info, bag, scan_topic, "sensor_msgs/LaserScan");
  requireTopic(info, bag, odom_topic, "nav_msgs/Odometry");
  std::vector<std::string> wanted{scan_topic, odom_topic};
  if (info.count("/tf_static") > 0) wanted.push_back("/tf_static");
  ScanInputs in = readScanInputs(bag, wanted, scan_topic, odom_topic);

  BagScanLog log;
  for (const auto& t : in.statics) {
    if (t.parent == "base_link" && t.child == in.scan_frame) {
      log.laser_mount = {t.translation.x(), t.translation.y(), yawOf(t.rotation)};
      log.mount_from_tf = true;
    }
  }
  for (auto& s : in.scans) {
    BagScan b;
    if (!odometryAt(in.odom, s.stamp, b)) {
      ++log.scans_outside_odometry;
      continue;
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
