// Laser scans of a bag with the odometry pose at each scan's stamp, for offline SLAM
// (`carbench slam FILE.bag`): a carbench run recorded with `--bag`, or a real car's bag with a
// sensor_msgs/LaserScan topic and a nav_msgs/Odometry topic. The laser's mount comes from
// /tf_static (base_link -> the scan's frame) when the bag has it.
#pragma once

#include <string>
#include <vector>

#include "core/messages.h"
#include "io/ros_bag.h"

namespace carbench::io {

struct BagScan {
  core::LaserScan scan;
  core::Pose2 odom;   // odometry pose at scan.stamp (linear interpolation, yaw along the short way)
  double v = 0.0;     // m/s, odometry twist at the scan (for deskewing)
  double w = 0.0;     // rad/s
};

struct BagScanLog {
  std::vector<BagScan> scans;  // in stamp order
  core::Pose2 laser_mount;     // base_link -> laser
  bool mount_from_tf = false;
  int scans_outside_odometry = 0;  // scans before the first or after the last odometry message (dropped)
  double duration_s = 0.0;         // last scan stamp - first
};

core::LaserScan toLaserScan(const ScanRecord& record);

// Throws core::ConfigError naming the bag and the topic when a topic is missing or has the
// wrong type, or when no scan falls inside the odometry's time span.
BagScanLog readBagScans(const std::string& bag, const std::string& scan_topic = "/scan",
                        const std::string& odom_topic = "/wheel_odom");

}  // namespace carbench::io
