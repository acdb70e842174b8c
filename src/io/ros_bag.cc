// The only file that sees ROS headers (compiled as C++17, see ros_bag.h).
#include "io/ros_bag.h"

#include <cstdio>
#include <filesystem>

#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include "core/error.h"

namespace carbench::io {
namespace {

namespace fs = std::filesystem;

ros::Time rosTime(double stamp) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(std::llround(std::max(0.0, stamp) * 1e9)));
  return t;
}
double seconds(const ros::Time& t) { return static_cast<double>(t.toNSec()) * 1e-9; }

geometry_msgs::Vector3 toRos(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 r;
  r.x = v.x();
  r.y = v.y();
  r.z = v.z();
  return r;
}
geometry_msgs::Point toPoint(const Eigen::Vector3d& v) {
  geometry_msgs::Point r;
  r.x = v.x();
  r.y = v.y();
  r.z = v.z();
  return r;
}
geometry_msgs::Quaternion toRos(const Eigen::Quaterniond& q) {
  geometry_msgs::Quaternion r;
  r.x = q.x();
  r.y = q.y();
  r.z = q.z();
  r.w = q.w();
  return r;
}
template <class V>
Eigen::Vector3d fromRos(const V& v) {
  return {v.x, v.y, v.z};
}
Eigen::Quaterniond fromRos(const geometry_msgs::Quaternion& q) { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }
template <class A, class B>
void copyArray(const A& from, B& to) {
  for (std::size_t i = 0; i < from.size(); ++i) to[i] = from[i];
}
std_msgs::Header header(double stamp, const std::string& frame) {
  std_msgs::Header h;
  h.stamp = rosTime(stamp);
  h.frame_id = frame;
  return h;
}

geometry_msgs::PoseStamped toRos(const PoseStampedRecord& p) {
  geometry_msgs::PoseStamped r;
  r.header = header(p.stamp, p.frame);
  r.pose.position = toPoint(p.position);
  r.pose.orientation = toRos(p.orientation);
  return r;
}

ros::Time bagTime(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(ns, 0)));
  // rosbag rejects time 0 (it marks "unset"); the first instant of a run is stored 1 ns later.
  if (t.isZero()) t.fromNSec(1);
  return t;
}

BagPayload decode(const rosbag::MessageInstance& m) {
  const std::string& type = m.getDataType();
  if (type == "geometry_msgs/Twist") {
    auto p = m.instantiate<geometry_msgs::Twist>();
    return TwistRecord{fromRos(p->linear), fromRos(p->angular)};
  }
  if (type == "sensor_msgs/LaserScan") {
    auto p = m.instantiate<sensor_msgs::LaserScan>();
    ScanRecord r;
    r.stamp = seconds(p->header.stamp);
    r.frame = p->header.frame_id;
    r.angle_min = p->angle_min;
    r.angle_max = p->angle_max;
    r.angle_increment = p->angle_increment;
    r.time_increment = p->time_increment;
    r.scan_time = p->scan_time;
    r.range_min = p->range_min;
    r.range_max = p->range_max;
    r.ranges.assign(p->ranges.begin(), p->ranges.end());
    r.intensities.assign(p->intensities.begin(), p->intensities.end());
    return r;
  }
  if (type == "sensor_msgs/Imu") {
    auto p = m.instantiate<sensor_msgs::Imu>();
    ImuRecord r;
    r.stamp = seconds(p->header.stamp);
    r.frame = p->header.frame_id;
    r.orientation = fromRos(p->orientation);
    copyArray(p->orientation_covariance, r.orientation_covariance);
    r.angular_velocity = fromRos(p->angular_velocity);
    copyArray(p->angular_velocity_covariance, r.angular_velocity_covariance);
    r.linear_acceleration = fromRos(p->linear_acceleration);
    copyArray(p->linear_acceleration_covariance, r.linear_acceleration_covariance);
    return r;
  }
  if (type == "sensor_msgs/JointState") {
    auto p = m.instantiate<sensor_msgs::JointState>();
    JointStateRecord r;
    r.stamp = seconds(p->header.stamp);
    r.name.assign(p->name.begin(), p->name.end());
    r.position.assign(p->position.begin(), p->position.end());
    r.velocity.assign(p->velocity.begin(), p->velocity.end());
    r.effort.assign(p->effort.begin(), p->effort.end());
    return r;
  }
  if (type == "nav_msgs/Odometry") {
    auto p = m.instantiate<nav_msgs::Odometry>();
    OdometryRecord r;
    r.stamp = seconds(p->header.stamp);
    r.frame = p->header.frame_id;
    r.child_frame = p->child_frame_id;
    r.position = fromRos(p->pose.pose.position);
    r.orientation = fromRos(p->pose.pose.orientation);
    copyArray(p->pose.covariance, r.pose_covariance);
    r.linear = fromRos(p->twist.twist.linear);
    r.angular = fromRos(p->twist.twist.angular);
    copyArray(p->twist.covariance, r.twist_covariance);
    return r;
  }
  if (type == "nav_msgs/Path") {
    auto p = m.instantiate<nav_msgs::Path>();
    PathRecord r;
    r.stamp = seconds(p->header.stamp);
    r.frame = p->header.frame_id;
    for (const auto& ps : p->poses) {
      r.poses.push_back({seconds(ps.header.stamp), ps.header.frame_id, fromRos(ps.pose.position),
                         fromRos(ps.pose.orientation)});
    }
    return r;
  }
  if (type == "tf2_msgs/TFMessage") {
    auto p = m.instantiate<tf2_msgs::TFMessage>();
    TfRecord r;
    for (const auto& t : p->transforms) {
      r.transforms.push_back({seconds(t.header.stamp), t.header.frame_id, t.child_frame_id,
                              fromRos(t.transform.translation), fromRos(t.transform.rotation)});
    }
    return r;
  }
  if (type == "std_msgs/String") {
    auto p = m.instantiate<std_msgs::String>();
    return StringRecord{p->data};
  }
  return UnknownRecord{};
}

}  // namespace

struct BagWriter::Impl {
  rosbag::Bag bag;
  std::string tmp;
  bool open = false;

  template <class M>
  void put(const std::string& path, const std::string& topic, std::int64_t ns, const M& m, bool latched = false) {
    if (!open) throw core::ConfigError(path + ": bag already closed");
    try {
      if (latched) {
        // rosbag marks latched topics (tf_static) through the connection header, as rosbag record does.
        auto hdr = boost::make_shared<ros::M_string>();
        // With an explicit header rosbag stores exactly that header: it must carry the type too.
        (*hdr)["topic"] = topic;
        (*hdr)["type"] = ros::message_traits::datatype(m);
        (*hdr)["md5sum"] = ros::message_traits::md5sum(m);
        (*hdr)["message_definition"] = ros::message_traits::definition(m);
        (*hdr)["latching"] = "1";
        (*hdr)["callerid"] = "/carbench";
        bag.write(topic, bagTime(ns), m, hdr);
      } else {
        bag.write(topic, bagTime(ns), m);
      }
    } catch (const rosbag::BagException& e) {
      throw core::ConfigError(path + ": cannot write topic " + topic + ": " + e.what());
    }
  }
};

BagWriter::BagWriter(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  const fs::path target(path);
  if (target.has_parent_path() && !fs::is_directory(target.parent_path())) {
    throw core::ConfigError(path + ": folder " + target.parent_path().string() + " does not exist");
  }
  impl_->tmp = path + ".tmp";
  try {
    impl_->bag.open(impl_->tmp, rosbag::bagmode::Write);
    impl_->bag.setCompression(rosbag::compression::Uncompressed);
  } catch (const rosbag::BagException& e) {
    throw core::ConfigError(path + ": cannot create the bag: " + e.what());
  }
  impl_->open = true;
}

BagWriter::~BagWriter() {
  if (impl_ && impl_->open) {
    try {
      impl_->bag.close();
    } catch (...) {
    }
    std::error_code ec;
    fs::remove(impl_->tmp, ec);
  }
}

void BagWriter::close() {
  if (!impl_->open) return;
  try {
    impl_->bag.close();
  } catch (const rosbag::BagException& e) {
    throw core::ConfigError(path_ + ": cannot finish the bag: " + e.what());
  }
  impl_->open = false;
  std::error_code ec;
  fs::rename(impl_->tmp, path_, ec);
  if (ec) {
    fs::remove(impl_->tmp, ec);
    throw core::ConfigError(path_ + ": cannot rename the finished bag into place");
  }
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const TwistRecord& m) {
  geometry_msgs::Twist r;
  r.linear = toRos(m.linear);
  r.angular = toRos(m.angular);
  impl_->put(path_, topic, ns, r);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const ScanRecord& m) {
  sensor_msgs::LaserScan r;
  r.header = header(m.stamp, m.frame);
  r.angle_min = m.angle_min;
  r.angle_max = m.angle_max;
  r.angle_increment = m.angle_increment;
  r.time_increment = m.time_increment;
  r.scan_time = m.scan_time;
  r.range_min = m.range_min;
  r.range_max = m.range_max;
  r.ranges.assign(m.ranges.begin(), m.ranges.end());
  r.intensities.assign(m.intensities.begin(), m.intensities.end());
  impl_->put(path_, topic, ns, r);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const ImuRecord& m) {
  sensor_msgs::Imu r;
  r.header = header(m.stamp, m.frame);
  r.orientation = toRos(m.orientation);
  copyArray(m.orientation_covariance, r.orientation_covariance);
  r.angular_velocity = toRos(m.angular_velocity);
  copyArray(m.angular_velocity_covariance, r.angular_velocity_covariance);
  r.linear_acceleration = toRos(m.linear_acceleration);
  copyArray(m.linear_acceleration_covariance, r.linear_acceleration_covariance);
  impl_->put(path_, topic, ns, r);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const JointStateRecord& m) {
  sensor_msgs::JointState r;
  r.header = header(m.stamp, "");
  r.name.assign(m.name.begin(), m.name.end());
  r.position.assign(m.position.begin(), m.position.end());
  r.velocity.assign(m.velocity.begin(), m.velocity.end());
  r.effort.assign(m.effort.begin(), m.effort.end());
  impl_->put(path_, topic, ns, r);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const OdometryRecord& m) {
  nav_msgs::Odometry r;
  r.header = header(m.stamp, m.frame);
  r.child_frame_id = m.child_frame;
  r.pose.pose.position = toPoint(m.position);
  r.pose.pose.orientation = toRos(m.orientation);
  copyArray(m.pose_covariance, r.pose.covariance);
  r.twist.twist.linear = toRos(m.linear);
  r.twist.twist.angular = toRos(m.angular);
  copyArray(m.twist_covariance, r.twist.covariance);
  impl_->put(path_, topic, ns, r);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const PathRecord& m) {
  nav_msgs::Path r;
  r.header = header(m.stamp, m.frame);
  for (const auto& p : m.poses) r.poses.push_back(toRos(p));
  impl_->put(path_, topic, ns, r);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const TfRecord& m, bool latched) {
  tf2_msgs::TFMessage r;
  for (const auto& t : m.transforms) {
    geometry_msgs::TransformStamped ts;
    ts.header = header(t.stamp, t.parent);
    ts.child_frame_id = t.child;
    ts.transform.translation = toRos(t.translation);
    ts.transform.rotation = toRos(t.rotation);
    r.transforms.push_back(ts);
  }
  impl_->put(path_, topic, ns, r, latched);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const StringRecord& m, bool latched) {
  std_msgs::String r;
  r.data = m.data;
  impl_->put(path_, topic, ns, r, latched);
}

std::map<std::string, TopicInfo> bagTopics(const std::string& path) {
  if (!fs::is_regular_file(path)) throw core::ConfigError(path + ": bag file not found");
  std::map<std::string, TopicInfo> out;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag);
    for (const rosbag::ConnectionInfo* c : view.getConnections()) out[c->topic].type = c->datatype;
    for (const auto& m : view) ++out[m.getTopic()].count;
  } catch (const rosbag::BagException& e) {
    throw core::ConfigError(path + ": not a readable ROS 1 bag: " + e.what());
  }
  return out;
}

std::vector<BagMessage> readBag(const std::string& path, const std::vector<std::string>& topics) {
  if (!fs::is_regular_file(path)) throw core::ConfigError(path + ": bag file not found");
  std::vector<BagMessage> out;
  try {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    std::unique_ptr<rosbag::View> view =
        topics.empty() ? std::make_unique<rosbag::View>(bag) : std::make_unique<rosbag::View>(bag, rosbag::TopicQuery(topics));
    for (const auto& m : *view) {
      out.push_back({m.getTopic(), m.getDataType(), static_cast<std::int64_t>(m.getTime().toNSec()), decode(m)});
    }
  } catch (const rosbag::BagException& e) {
    throw core::ConfigError(path + ": not a readable ROS 1 bag: " + e.what());
  } catch (const ros::Exception& e) {
    throw core::ConfigError(path + ": a message does not decode: " + e.what());
  }
  return out;
}

}  // namespace carbench::io
