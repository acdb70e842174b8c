// ROS 1 bag files (format 2.0) through Debian's rosbag_storage, behind plain structs so that no
// ROS header leaks into the rest of carbench. The records mirror the ROS messages field by field
// (geometry_msgs/Twist, sensor_msgs/LaserScan, sensor_msgs/Imu, sensor_msgs/JointState,
// nav_msgs/Odometry, nav_msgs/Path, tf2_msgs/TFMessage, std_msgs/String,
// geometry_msgs/PoseWithCovarianceStamped, nav_msgs/OccupancyGrid, rosgraph_msgs/Clock); stamps are seconds of
// (simulated or recorded) time, bag times integer nanoseconds.
//
// This header is also compiled as C++17: the Debian ROS message headers need
// std::allocator<void>::rebind, which C++20 removed, so ros_bag.cc alone is built as C++17.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace carbench::io {

using Covariance3 = std::array<double, 9>;
using Covariance6 = std::array<double, 36>;

struct TwistRecord {  // geometry_msgs/Twist
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
};

struct ScanRecord {  // sensor_msgs/LaserScan
  double stamp = 0.0;
  std::string frame;
  float angle_min = 0, angle_max = 0, angle_increment = 0, time_increment = 0, scan_time = 0;
  float range_min = 0, range_max = 0;
  std::vector<float> ranges;
  std::vector<float> intensities;
};

// Calls f(a.field, b.field) for each number that describes a scan's geometry and timing (all
// but the stamp, the frame and the readings), for any two LaserScan-like types: one list for
// the ROS message, ScanRecord and core::LaserScan.
template <class A, class B, class F>
void scanGeometry(A& a, B& b, F f) {
  f(a.angle_min, b.angle_min);
  f(a.angle_max, b.angle_max);
  f(a.angle_increment, b.angle_increment);
  f(a.time_increment, b.time_increment);
  f(a.scan_time, b.scan_time);
  f(a.range_min, b.range_min);
  f(a.range_max, b.range_max);
}

struct ImuRecord {  // sensor_msgs/Imu; a covariance[0] of -1 marks a field that is not provided
  double stamp = 0.0;
  std::string frame;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Covariance3 orientation_covariance{};
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Covariance3 angular_velocity_covariance{};
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
  Covariance3 linear_acceleration_covariance{};
};

struct JointStateRecord {  // sensor_msgs/JointState
  double stamp = 0.0;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

struct OdometryRecord {  // nav_msgs/Odometry
  double stamp = 0.0;
  std::string frame, child_frame;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Covariance6 pose_covariance{};
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
  Covariance6 twist_covariance{};
};

struct PoseStampedRecord {  // geometry_msgs/PoseStamped
  double stamp = 0.0;
  std::string frame;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

struct PoseWithCovarianceRecord {  // geometry_msgs/PoseWithCovarianceStamped
  double stamp = 0.0;
  std::string frame;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Covariance6 covariance{};
};

struct OccupancyGridRecord {  // nav_msgs/OccupancyGrid (info.map_load_time = the header stamp)
  double stamp = 0.0;
  std::string frame;
  float resolution = 0.0f;  // m per cell
  std::uint32_t width = 0, height = 0;
  Eigen::Vector3d origin_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond origin_orientation = Eigen::Quaterniond::Identity();
  std::vector<std::int8_t> data;  // row-major, -1 unknown, 0 free .. 100 occupied
};

struct ClockRecord {  // rosgraph_msgs/Clock
  double clock = 0.0;
};

struct PathRecord {  // nav_msgs/Path
  double stamp = 0.0;
  std::string frame;
  std::vector<PoseStampedRecord> poses;
};

struct TransformRecord {  // geometry_msgs/TransformStamped
  double stamp = 0.0;
  std::string parent, child;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

struct TfRecord {  // tf2_msgs/TFMessage
  std::vector<TransformRecord> transforms;
};

struct StringRecord {  // std_msgs/String
  std::string data;
};

// A message of a type carbench does not decode (kept so counts and types stay complete).
struct UnknownRecord {};

using BagPayload = std::variant<UnknownRecord, TwistRecord, ScanRecord, ImuRecord, JointStateRecord, OdometryRecord,
                                PathRecord, TfRecord, StringRecord, PoseWithCovarianceRecord, OccupancyGridRecord,
                                ClockRecord>;

struct BagMessage {
  std::string topic;
  std::string type;      // ROS data type, e.g. "nav_msgs/Odometry"
  std::int64_t time_ns;  // bag (receive) time
  BagPayload payload;
};

struct TopicInfo {
  std::string type;
  std::size_t count = 0;
};

// Writes a bag. Nothing is written under `path` until close(): the file grows under
// path + ".tmp" and is renamed on close(); the destructor of an unclosed writer removes it.
// Errors throw core::ConfigError naming the file.
class BagWriter {
 public:
  explicit BagWriter(const std::string& path);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  void write(const std::string& topic, std::int64_t time_ns, const TwistRecord& m);
  void write(const std::string& topic, std::int64_t time_ns, const ScanRecord& m);
  void write(const std::string& topic, std::int64_t time_ns, const ImuRecord& m);
  void write(const std::string& topic, std::int64_t time_ns, const JointStateRecord& m);
  void write(const std::string& topic, std::int64_t time_ns, const OdometryRecord& m);
  void write(const std::string& topic, std::int64_t time_ns, const PathRecord& m);
  void write(const std::string& topic, std::int64_t time_ns, const TfRecord& m, bool latched = false);
  void write(const std::string& topic, std::int64_t time_ns, const StringRecord& m, bool latched = false);
  void write(const std::string& topic, std::int64_t time_ns, const PoseWithCovarianceRecord& m);
  // `latched`: a latching=1 connection header, as rosbag record writes for a latched /map.
  void write(const std::string& topic, std::int64_t time_ns, const OccupancyGridRecord& m, bool latched = false);
  void write(const std::string& topic, std::int64_t time_ns, const ClockRecord& m);
  // Finishes the bag and renames it into place.
  void close();
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

// Checks the framing of a bag before rosbag_storage, which trusts it, reads it: every record
// inside the file and its chunk, every offset pointing to a record (see BagFraming in
// ros_bag.cc). Compressed chunks are refused. Throws core::ConfigError naming the file and the
// byte. bagTopics and readBag call it.
void checkBagFraming(const std::string& path);

// Topics of a bag with their types and message counts. Throws core::ConfigError naming the
// file when it is missing or not a bag.
std::map<std::string, TopicInfo> bagTopics(const std::string& path);

// Every message on `topics` (all topics when empty), in bag-time order, decoded when the type
// is one of the records above.
std::vector<BagMessage> readBag(const std::string& path, const std::vector<std::string>& topics = {});

}  // namespace carbench::io
