#include "slam/carmen.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/files.h"

namespace carbench::slam {
namespace {

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw core::ConfigError(fmt::format("{}:{}: {}", source, line, what));
}

}  // namespace

CarmenLog parseCarmen(const std::string& text, const std::string& source, int max_lines) {
  CarmenLog log;
  std::istringstream in(text);
  std::string line;
  int n_line = 0;
  while (std::getline(in, line)) {
    ++n_line;
    if (max_lines > 0 && n_line > max_lines) break;
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') {
      ++log.skipped_lines;
      continue;
    }
    if (tag == "ODOM") {
      CarmenOdom o;
      double accel;
      if (!(ls >> o.pose.x >> o.pose.y >> o.pose.yaw >> o.tv >> o.rv >> accel >> o.stamp)) {
        fail(source, n_line, "ODOM needs: x y theta tv rv accel ipc_timestamp host logger_timestamp");
      }
      if (!std::isfinite(o.pose.x) || !std::isfinite(o.pose.y) || !std::isfinite(o.pose.yaw) || !std::isfinite(o.stamp)) {
        fail(source, n_line, "ODOM has a non-finite value");
      }
      log.odom.push_back(o);
    } else if (tag == "FLASER") {
      int n = 0;
      if (!(ls >> n) || n <= 0 || n > 100000) fail(source, n_line, "FLASER needs a positive beam count");
      CarmenScan s;
      s.scan.ranges.resize(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        std::string tok;
        if (!(ls >> tok)) fail(source, n_line, fmt::format("FLASER announces {} ranges but has only {}", n, i));
        char* end = nullptr;
        const double r = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0') fail(source, n_line, fmt::format("range {} '{}' is not a number", i + 1, tok));
        // CARMEN marks no return with the maximum range; a NaN or inf range is a broken log (in a
        // ROS bag it is REP-117's invalid / out of range, and the scan filter drops it).
        if (!std::isfinite(r)) fail(source, n_line, fmt::format("range {} '{}' is not finite (CARMEN logs mark no return with the maximum range)", i + 1, tok));
        s.scan.ranges[static_cast<std::size_t>(i)] = static_cast<float>(r);
      }
      if (!(ls >> s.laser_pose.x >> s.laser_pose.y >> s.laser_pose.yaw >> s.odom.x >> s.odom.y >> s.odom.yaw >>
            s.scan.stamp)) {
        fail(source, n_line, "FLASER needs after the ranges: x y theta odom_x odom_y odom_theta ipc_timestamp host logger_timestamp");
      }
      if (!std::isfinite(s.odom.x) || !std::isfinite(s.odom.y) || !std::isfinite(s.odom.yaw) || !std::isfinite(s.scan.stamp)) {
        fail(source, n_line, "FLASER has a non-finite pose or time");
      }
      std::string host;
      double logger = 0.0;
      if (ls >> host >> logger && std::isfinite(logger)) s.logger_stamp = logger;
      s.scan.angle_min = -core::kPi / 2;
      // 361 beams span 180 degrees end to end (0.5 degree); 180 beams are 1 degree apart from -90.
      s.scan.angle_increment = (n % 2 == 1) ? core::kPi / (n - 1) : core::kPi / n;
      s.scan.angle_max = s.scan.angle_min + (n - 1) * s.scan.angle_increment;
      s.scan.range_min = 0.0;
      s.scan.range_max = 81.0;  // SICK LMS: 81.9 m is no return
      s.scan.frame = core::Frame::kLaser;
      log.scans.push_back(std::move(s));
    } else {
      ++log.skipped_lines;
    }
  }
  // Some logs (Intel: 631 times) step back in time by a few ms; order by stamp, counted.
  for (std::size_t i = 1; i < log.scans.size(); ++i) log.reordered += log.scans[i].scan.stamp < log.scans[i - 1].scan.stamp ? 1 : 0;
  std::stable_sort(log.scans.begin(), log.scans.end(),
                   [](const CarmenScan& a, const CarmenScan& b) { return a.scan.stamp < b.scan.stamp; });
  std::stable_sort(log.odom.begin(), log.odom.end(), [](const CarmenOdom& a, const CarmenOdom& b) { return a.stamp < b.stamp; });
  log.lines = std::min(n_line, max_lines > 0 ? max_lines : n_line);
  return log;
}

CarmenLog readCarmen(const std::string& file, int max_lines) {
  return parseCarmen(core::readTextFile(file, "log", max_lines), file, max_lines);
}

}  // namespace carbench::slam
