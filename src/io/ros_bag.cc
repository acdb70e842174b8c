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

template <class A, class B>
void copyArray(const A& from, B& to) {
  for (std::size_t i = 0; i < from.size(); ++i) to[i] = from[i];
}

// fields(copy, message, record) names once which field of a ROS message holds which field of
// its record (one overload per message type, below); `copy` is ToRecord when reading a bag and
// ToRos when writing one, and is always called as copy(message field, record field).

// Reading: each record field from its message field.
struct ToRecord {
  void header(const std_msgs::Header& h, double& stamp, std::string& frame) const {
    stamp = seconds(h.stamp);
    frame = h.frame_id;
  }
  void stamp(const std_msgs::Header& h, double& stamp) const { stamp = seconds(h.stamp); }
  template <class T>
  void operator()(const T& from, T& to) const {
    to = from;
  }
  template <class T, std::size_t N>
  void operator()(const boost::array<T, N>& from, std::array<T, N>& to) const {
    copyArray(from, to);
  }
  void operator()(const geometry_msgs::Vector3& from, Eigen::Vector3d& to) const { to = Eigen::Vector3d(from.x, from.y, from.z); }
  void operator()(const geometry_msgs::Point& from, Eigen::Vector3d& to) const { to = Eigen::Vector3d(from.x, from.y, from.z); }
  void operator()(const geometry_msgs::Quaternion& from, Eigen::Quaterniond& to) const {
    to = Eigen::Quaterniond(from.w, from.x, from.y, from.z);
  }
  // A list of nested messages (path poses, transforms).
  template <class M, class R>
  void each(std::vector<M>& from, std::vector<R>& to) const {
    for (M& m : from) {
      R r;
      fields(*this, m, r);
      to.push_back(std::move(r));
    }
  }
};

// Writing: each message field from its record field.
struct ToRos {
  void header(std_msgs::Header& h, double stamp, const std::string& frame) const {
    h.stamp = rosTime(stamp);
    h.frame_id = frame;
  }
  void stamp(std_msgs::Header& h, double stamp) const { h.stamp = rosTime(stamp); }
  template <class T>
  void operator()(T& to, const T& from) const {
    to = from;
  }
  template <class T, std::size_t N>
  void operator()(boost::array<T, N>& to, const std::array<T, N>& from) const {
    copyArray(from, to);
  }
  template <class V>
  void xyz(V& to, const Eigen::Vector3d& from) const {
    to.x = from.x();
    to.y = from.y();
    to.z = from.z();
  }
  void operator()(geometry_msgs::Vector3& to, const Eigen::Vector3d& from) const { xyz(to, from); }
  void operator()(geometry_msgs::Point& to, const Eigen::Vector3d& from) const { xyz(to, from); }
  void operator()(geometry_msgs::Quaternion& to, const Eigen::Quaterniond& from) const {
    xyz(to, from.vec());
    to.w = from.w();
  }
  template <class M, class R>
  void each(std::vector<M>& to, const std::vector<R>& from) const {
    for (const R& r : from) {
      M m;
      fields(*this, m, r);
      to.push_back(m);
    }
  }
};

template <class C, class R>
void fields(const C& c, geometry_msgs::Twist& m, R& r) {
  c(m.linear, r.linear);
  c(m.angular, r.angular);
}

template <class C, class R>
void fields(const C& c, sensor_msgs::LaserScan& m, R& r) {
  c.header(m.header, r.stamp, r.frame);
  scanGeometry(m, r, c);
  c(m.ranges, r.ranges);
  c(m.intensities, r.intensities);
}

template <class C, class R>
void fields(const C& c, sensor_msgs::Imu& m, R& r) {
  c.header(m.header, r.stamp, r.frame);
  c(m.orientation, r.orientation);
  c(m.orientation_covariance, r.orientation_covariance);
  c(m.angular_velocity, r.angular_velocity);
  c(m.angular_velocity_covariance, r.angular_velocity_covariance);
  c(m.linear_acceleration, r.linear_acceleration);
  c(m.linear_acceleration_covariance, r.linear_acceleration_covariance);
}

template <class C, class R>
void fields(const C& c, sensor_msgs::JointState& m, R& r) {
  c.stamp(m.header, r.stamp);
  c(m.name, r.name);
  c(m.position, r.position);
  c(m.velocity, r.velocity);
  c(m.effort, r.effort);
}

template <class C, class R>
void fields(const C& c, nav_msgs::Odometry& m, R& r) {
  c.header(m.header, r.stamp, r.frame);
  c(m.child_frame_id, r.child_frame);
  c(m.pose.pose.position, r.position);
  c(m.pose.pose.orientation, r.orientation);
  c(m.pose.covariance, r.pose_covariance);
  c(m.twist.twist.linear, r.linear);
  c(m.twist.twist.angular, r.angular);
  c(m.twist.covariance, r.twist_covariance);
}

template <class C, class R>
void fields(const C& c, geometry_msgs::PoseStamped& m, R& r) {
  c.header(m.header, r.stamp, r.frame);
  c(m.pose.position, r.position);
  c(m.pose.orientation, r.orientation);
}

template <class C, class R>
void fields(const C& c, nav_msgs::Path& m, R& r) {
  c.header(m.header, r.stamp, r.frame);
  c.each(m.poses, r.poses);
}

template <class C, class R>
void fields(const C& c, geometry_msgs::TransformStamped& m, R& r) {
  c.header(m.header, r.stamp, r.parent);
  c(m.child_frame_id, r.child);
  c(m.transform.translation, r.translation);
  c(m.transform.rotation, r.rotation);
}

template <class C, class R>
void fields(const C& c, tf2_msgs::TFMessage& m, R& r) {
  c.each(m.transforms, r.transforms);
}

template <class C, class R>
void fields(const C& c, std_msgs::String& m, R& r) {
  c(m.data, r.data);
}

template <class M, class R>
M toMessage(const R& record) {
  M m;
  fields(ToRos{}, m, record);
  return m;
}

// Decodes `m` into `out` when it is a message of type M.
template <class M, class R>
bool decodeAs(const rosbag::MessageInstance& m, BagPayload& out) {
  if (m.getDataType() != ros::message_traits::datatype<M>()) return false;
  R r;
  fields(ToRecord{}, *m.instantiate<M>(), r);
  out = std::move(r);
  return true;
}

BagPayload decode(const rosbag::MessageInstance& m) {
  BagPayload out;  // UnknownRecord unless a decoder takes it
  (void)(decodeAs<geometry_msgs::Twist, TwistRecord>(m, out) || decodeAs<sensor_msgs::LaserScan, ScanRecord>(m, out) ||
         decodeAs<sensor_msgs::Imu, ImuRecord>(m, out) || decodeAs<sensor_msgs::JointState, JointStateRecord>(m, out) ||
         decodeAs<nav_msgs::Odometry, OdometryRecord>(m, out) || decodeAs<nav_msgs::Path, PathRecord>(m, out) ||
         decodeAs<tf2_msgs::TFMessage, TfRecord>(m, out) || decodeAs<std_msgs::String, StringRecord>(m, out));
  return out;
}

ros::Time bagTime(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(ns, 0)));
  // rosbag rejects time 0 (it marks "unset"); the first instant of a run is stored 1 ns later.
  if (t.isZero()) t.fromNSec(1);
  return t;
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
  impl_->put(path_, topic, ns, toMessage<geometry_msgs::Twist>(m));
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const ScanRecord& m) {
  impl_->put(path_, topic, ns, toMessage<sensor_msgs::LaserScan>(m));
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const ImuRecord& m) {
  impl_->put(path_, topic, ns, toMessage<sensor_msgs::Imu>(m));
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const JointStateRecord& m) {
  impl_->put(path_, topic, ns, toMessage<sensor_msgs::JointState>(m));
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const OdometryRecord& m) {
  impl_->put(path_, topic, ns, toMessage<nav_msgs::Odometry>(m));
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const PathRecord& m) {
  impl_->put(path_, topic, ns, toMessage<nav_msgs::Path>(m));
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const TfRecord& m, bool latched) {
  impl_->put(path_, topic, ns, toMessage<tf2_msgs::TFMessage>(m), latched);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const StringRecord& m, bool latched) {
  impl_->put(path_, topic, ns, toMessage<std_msgs::String>(m), latched);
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
