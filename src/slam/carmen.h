// CARMEN log reader (.clf): ODOM and FLASER messages turned into the stack's own messages.
// One message a line; `#` comments, blank lines and other message types (PARAM, SYNC, RLASER,
// TRUEPOS ...) are skipped and counted. A malformed ODOM / FLASER line throws
// core::ConfigError naming the file and the line number. Scans are returned in stamp order.
//   ODOM x y theta tv rv accel ipc_timestamp host logger_timestamp
//   FLASER n r_1 ... r_n x y theta odom_x odom_y odom_theta ipc_timestamp host logger_timestamp
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "core/messages.h"

namespace carbench::slam {

struct CarmenOdom {
  double stamp = 0.0;  // ipc_timestamp, s
  core::Pose2 pose;
  double tv = 0.0;  // m/s
  double rv = 0.0;  // rad/s
};

struct CarmenScan {
  core::LaserScan scan;   // 180 degrees front laser: angle_min -pi/2, n beams over pi
  core::Pose2 laser_pose;  // the pose the log gives for the laser
  core::Pose2 odom;        // raw odometry at the scan
  // The line's last field (logger_timestamp, s; often relative to the log's start); NaN when the
  // line ends after ipc_timestamp. scan.stamp is the ipc_timestamp.
  double logger_stamp = std::numeric_limits<double>::quiet_NaN();
};

struct CarmenLog {
  std::vector<CarmenOdom> odom;
  std::vector<CarmenScan> scans;
  int skipped_lines = 0;  // comments, blank lines and unknown messages
  int lines = 0;
  int reordered = 0;  // scans whose stamp was earlier than the previous one's (sorted by stamp)
};

// `max_lines` > 0 reads only that many lines (tests use the start of a log).
CarmenLog parseCarmen(const std::string& text, const std::string& source, int max_lines = 0);
// Reads a .clf file (or a compressed one: .xz through `xz -dc`, .gz through `gzip -dc`).
CarmenLog readCarmen(const std::string& file, int max_lines = 0);

}  // namespace carbench::slam
