// The only file that sees ROS headers (compiled as C++17, see ros_bag.h).
#include "io/ros_bag.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <type_traits>
#include <vector>

#include <fmt/format.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include "core/error.h"
#include "core/files.h"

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
  void operator()(const ros::Time& from, double& to) const { to = seconds(from); }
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
  void operator()(ros::Time& to, double from) const { to = rosTime(from); }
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
void fields(const C& c, geometry_msgs::PoseWithCovarianceStamped& m, R& r) {
  c.header(m.header, r.stamp, r.frame);
  c(m.pose.pose.position, r.position);
  c(m.pose.pose.orientation, r.orientation);
  c(m.pose.covariance, r.covariance);
}

template <class C, class R>
void fields(const C& c, nav_msgs::OccupancyGrid& m, R& r) {
  c.header(m.header, r.stamp, r.frame);
  c(m.info.map_load_time, r.stamp);
  c(m.info.resolution, r.resolution);
  c(m.info.width, r.width);
  c(m.info.height, r.height);
  c(m.info.origin.position, r.origin_position);
  c(m.info.origin.orientation, r.origin_orientation);
  c(m.data, r.data);
}

template <class C, class R>
void fields(const C& c, rosgraph_msgs::Clock& m, R& r) {
  c(m.clock, r.clock);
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

// ROS's deserializer sizes a vector from its length field before it checks that the message
// holds that many bytes, so one corrupt length allocates gigabytes. This input stream checks the
// length against the bytes left first (a StreamOverrunException, as ROS throws for a short read).
class BoundedStream : public ros::serialization::IStream {
 public:
  using IStream::IStream;
  template <class T>
  void next(T& t) {
    read(t);
  }

 private:
  template <class T>
  void read(T& t) {
    ros::serialization::deserialize(*this, t);  // messages call next() for their fields: back here
  }
  template <class T, class A>
  void read(std::vector<T, A>& v) {
    std::uint32_t len = 0;
    read(len);
    const std::uint64_t least = static_cast<std::uint64_t>(len) * (std::is_arithmetic_v<T> ? sizeof(T) : 1);
    if (least > getLength()) {
      throw ros::serialization::StreamOverrunException(
          fmt::format("an array of {} elements needs at least {} bytes, {} are left", len, least, getLength()));
    }
    v.resize(len);
    for (auto& e : v) read(e);
  }
};

// Decodes `m` into `out` when it is a message of type M. A message that names M's type with
// another definition (its md5sum differs) cannot be decoded as M: an error naming the topic.
template <class M, class R>
bool decodeAs(const rosbag::MessageInstance& m, BagPayload& out) {
  if (m.getDataType() != ros::message_traits::datatype<M>()) return false;
  if (m.getMD5Sum() != ros::message_traits::md5sum<M>()) {
    throw core::ConfigError(fmt::format("topic {}: type {} with md5sum {}, but this definition of {} has md5sum {}",
                                        m.getTopic(), m.getDataType(), m.getMD5Sum(), m.getDataType(),
                                        ros::message_traits::md5sum<M>()));
  }
  std::vector<std::uint8_t> bytes(m.size());
  ros::serialization::OStream raw(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(raw);
  BoundedStream in(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  M message;
  ros::serialization::deserialize(in, message);
  R r;
  fields(ToRecord{}, message, r);
  out = std::move(r);
  return true;
}

BagPayload decode(const rosbag::MessageInstance& m) {
  BagPayload out;  // UnknownRecord unless a decoder takes it
  (void)(decodeAs<geometry_msgs::Twist, TwistRecord>(m, out) || decodeAs<sensor_msgs::LaserScan, ScanRecord>(m, out) ||
         decodeAs<sensor_msgs::Imu, ImuRecord>(m, out) || decodeAs<sensor_msgs::JointState, JointStateRecord>(m, out) ||
         decodeAs<nav_msgs::Odometry, OdometryRecord>(m, out) || decodeAs<nav_msgs::Path, PathRecord>(m, out) ||
         decodeAs<tf2_msgs::TFMessage, TfRecord>(m, out) || decodeAs<std_msgs::String, StringRecord>(m, out) ||
         decodeAs<geometry_msgs::PoseWithCovarianceStamped, PoseWithCovarianceRecord>(m, out) ||
         decodeAs<nav_msgs::OccupancyGrid, OccupancyGridRecord>(m, out) || decodeAs<rosgraph_msgs::Clock, ClockRecord>(m, out));
  return out;
}

ros::Time bagTime(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(std::max<std::int64_t>(ns, 0)));
  // rosbag rejects time 0 (it marks "unset"); the first instant of a run is stored 1 ns later.
  if (t.isZero()) t.fromNSec(1);
  return t;
}

// One record's header fields ("op", "size", "compression" ...), name -> raw bytes. Each field is
// a 4-byte length and "name=value"; `*problem` says what is wrong when they do not tile the
// header exactly (ros::Header::parse reads past the header then).
std::map<std::string, std::string> recordFields(const std::string& header, std::string* problem) {
  std::map<std::string, std::string> fields;
  std::size_t pos = 0;
  while (pos < header.size()) {
    std::uint32_t len = 0;
    if (header.size() - pos < 4) {
      *problem = fmt::format("has a header field cut off at header byte {}", pos);
      return fields;
    }
    std::memcpy(&len, header.data() + pos, 4);  // little-endian, as the format and x86 are
    pos += 4;
    if (len > header.size() - pos) {
      *problem = fmt::format("has a {}-byte header field past the end of its {}-byte header", len, header.size());
      return fields;
    }
    const std::string field = header.substr(pos, len);
    pos += len;
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos) {
      *problem = "has a header field without '='";
      return fields;
    }
    fields[field.substr(0, eq)] = field.substr(eq + 1);
  }
  return fields;
}

template <class T>
T fieldValue(const std::map<std::string, std::string>& fields, const char* name) {
  const auto it = fields.find(name);
  T v = 0;
  if (it != fields.end() && it->second.size() == sizeof v) std::memcpy(&v, it->second.data(), sizeof v);
  return v;
}

bool isOp(const std::map<std::string, std::string>& fields, char op) {
  const auto it = fields.find("op");
  return it != fields.end() && it->second == std::string(1, op);
}

// rosbag_storage trusts the lengths and offsets a bag declares: a corrupt length makes it
// allocate up to 4 GiB and assert, a corrupt offset makes it read outside its buffers. BagFraming
// walks the file first and turns such a bag into an error naming the byte where it goes wrong:
// every record (a 4-byte header length, the header, a 4-byte data length, the data) lies inside
// the file, every record of a chunk inside the chunk, every header (and a connection's data, a
// header too) exactly tiled by its "name=value" fields, the offsets rosbag seeks to (the bag
// header's index_pos, each chunk info's chunk_pos) are where a record starts, and each index
// entry points to a record of the chunk before it. Compressed chunks cannot be walked without
// unpacking them and are refused (`rosbag decompress` makes an uncompressed copy).
class BagFraming {
 public:
  // Reads the file piece by piece (a bag of several GB is never held in memory for this).
  explicit BagFraming(std::string path)
      : path_(std::move(path)), in_(path_, std::ios::binary), size_(fs::file_size(path_)) {}

  void check() {
    const std::string magic = "#ROSBAG V2.0\n";
    if (size_ < magic.size() || bytes(0, magic.size()) != magic) {
      throw core::ConfigError(path_ + ": not a readable ROS 1 bag (no '#ROSBAG V2.0' line)");
    }
    for (std::uint64_t pos = magic.size(); pos < size_;) pos = record(pos, size_, true);
    for (const auto& [from, to] : seeks_) {
      if (to != 0 && starts_.count(to) == 0) fail(from, fmt::format("points to byte {}, where no record starts", to));
    }
  }

 private:
  [[noreturn]] void fail(std::uint64_t at, const std::string& what) const {
    throw core::ConfigError(fmt::format("{}: not a readable ROS 1 bag: the record at byte {} {}", path_, at, what));
  }

  std::uint32_t u32(std::uint64_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes(at, 4).data(), 4);  // little-endian, as the format and x86 are
    return v;
  }

  // `len` bytes of the file from `at` (callers keep at + len within the file).
  std::string bytes(std::uint64_t at, std::uint64_t len) {
    std::string s(len, '\0');
    in_.seekg(static_cast<std::streamoff>(at));
    in_.read(s.data(), static_cast<std::streamsize>(len));
    if (!in_) throw core::ConfigError(fmt::format("{}: cannot read {} bytes at byte {}", path_, len, at));
    return s;
  }

  // Checks the record at `pos` (ending by `end`); returns where the next one starts.
  std::uint64_t record(std::uint64_t pos, std::uint64_t end, bool top_level) {
    if (end - pos < 4) fail(pos, "is cut off");
    const std::uint32_t header_len = u32(pos);
    if (header_len > end - pos - 4) fail(pos, fmt::format("declares a {}-byte header past its end", header_len));
    const std::uint64_t data_at = pos + 8 + header_len;
    if (end - pos - 4 - header_len < 4) fail(pos, "is cut off after its header");
    const std::uint32_t data_len = u32(data_at - 4);
    if (data_len > end - data_at) fail(pos, fmt::format("declares {} bytes of data past its end", data_len));
    std::string problem;
    const auto fields = recordFields(bytes(pos + 4, header_len), &problem);
    if (!problem.empty()) fail(pos, problem);
    if (isOp(fields, '\x07')) {  // a connection: its data is a header too (topic, type, md5sum ...)
      recordFields(bytes(data_at, data_len), &problem);
      if (!problem.empty()) fail(pos, "is a connection whose data " + problem);
    }
    if (!top_level) return data_at + data_len;
    starts_.insert(pos);
    if (isOp(fields, '\x03')) seeks_.emplace_back(pos, fieldValue<std::uint64_t>(fields, "index_pos"));
    if (isOp(fields, '\x06')) seeks_.emplace_back(pos, fieldValue<std::uint64_t>(fields, "chunk_pos"));
    if (isOp(fields, '\x05')) chunk(pos, fields, data_at, data_len);
    if (isOp(fields, '\x04')) index(pos, fields, data_at, data_len);
    return data_at + data_len;
  }

  void chunk(std::uint64_t pos, const std::map<std::string, std::string>& fields, std::uint64_t data_at,
             std::uint32_t data_len) {
    const auto compression = fields.find("compression");
    if (compression != fields.end() && compression->second != "none") {
      fail(pos, fmt::format("is a {}-compressed chunk: carbench reads uncompressed bags (`rosbag decompress {}` "
                            "writes one)", compression->second, path_));
    }
    const auto size = fieldValue<std::uint32_t>(fields, "size");
    if (size != data_len) fail(pos, fmt::format("is a chunk of {} bytes claiming {}", data_len, size));
    chunk_records_.clear();
    for (std::uint64_t p = data_at; p < data_at + data_len;) {
      chunk_records_.insert(p - data_at);
      p = record(p, data_at + data_len, false);
    }
  }

  // An index data record (op 0x04): `count` entries of (time, offset) into the chunk before it.
  void index(std::uint64_t pos, const std::map<std::string, std::string>& fields, std::uint64_t data_at,
             std::uint32_t data_len) {
    const auto count = fieldValue<std::uint32_t>(fields, "count");
    if (static_cast<std::uint64_t>(count) * 12 != data_len) fail(pos, fmt::format("holds {} bytes for {} index entries", data_len, count));
    const std::string entries = bytes(data_at, data_len);
    for (std::uint32_t i = 0; i < count; ++i) {
      std::uint32_t offset = 0;
      std::memcpy(&offset, entries.data() + 12 * i + 8, 4);
      if (chunk_records_.count(offset) == 0) fail(pos, fmt::format("has an entry at offset {}, where its chunk holds no record", offset));
    }
  }

  std::string path_;
  std::ifstream in_;
  std::uint64_t size_;
  std::set<std::uint64_t> starts_;                                // where each top-level record starts
  std::vector<std::pair<std::uint64_t, std::uint64_t>> seeks_;    // (record, offset it points to)
  std::set<std::uint64_t> chunk_records_;                         // record offsets inside the last chunk
};

}  // namespace

void checkBagFraming(const std::string& path) {
  if (!core::isFile(path)) throw core::ConfigError(path + ": bag file not found");
  BagFraming(path).check();
}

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
  if (target.has_parent_path() && !core::isFolder(target.parent_path())) {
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

void BagWriter::write(const std::string& topic, std::int64_t ns, const PoseWithCovarianceRecord& m) {
  impl_->put(path_, topic, ns, toMessage<geometry_msgs::PoseWithCovarianceStamped>(m));
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const OccupancyGridRecord& m, bool latched) {
  impl_->put(path_, topic, ns, toMessage<nav_msgs::OccupancyGrid>(m), latched);
}

void BagWriter::write(const std::string& topic, std::int64_t ns, const ClockRecord& m) {
  impl_->put(path_, topic, ns, toMessage<rosgraph_msgs::Clock>(m));
}

std::map<std::string, TopicInfo> bagTopics(const std::string& path) {
  checkBagFraming(path);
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
  checkBagFraming(path);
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
  } catch (const core::ConfigError& e) {
    throw core::ConfigError(path + ": " + e.what());
  }
  return out;
}

}  // namespace carbench::io
