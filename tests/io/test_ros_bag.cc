// ROS 1 bag writing and reading through io/ros_bag.h: every record type round-trips, bad input
// is a ConfigError naming the file, and an unfinished bag never appears under its name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "io/ros_bag.h"
#include "support/config_error.h"

namespace carbench::io {
namespace {

namespace fs = std::filesystem;
using test_support::errorOf;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("carbench_test_io_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(RosBag, EveryRecordRoundTrips) {
  const fs::path dir = tempDir("roundtrip");
  const std::string file = (dir / "a.bag").string();
  {
    BagWriter w(file);
    TwistRecord tw;
    tw.linear.x() = 0.4;
    tw.angular.z() = -0.25;
    w.write("/cmd_vel", 1'000'000'000, tw);
    ScanRecord sc;
    sc.stamp = 1.5;
    sc.frame = "laser";
    sc.angle_min = -3.1f;
    sc.angle_increment = 0.0174f;
    sc.range_max = 12.0f;
    sc.ranges = {1.0f, std::numeric_limits<float>::infinity(), 2.5f};
    w.write("/scan", 1'510'000'000, sc);
    ImuRecord imu;
    imu.stamp = 1.2;
    imu.frame = "imu_link";
    imu.orientation_covariance[0] = -1;
    imu.angular_velocity = {0.01, -0.02, 0.3};
    imu.linear_acceleration = {0.1, 0.0, 9.81};
    w.write("/imu/data", 1'202'000'000, imu);
    JointStateRecord js;
    js.stamp = 1.3;
    js.name = {"wheel_left_joint", "wheel_right_joint"};
    js.position = {1.0, 2.0};
    js.velocity = {3.0, 4.0};
    w.write("/joint_states", 1'300'000'000, js);
    OdometryRecord od;
    od.stamp = 2.0;
    od.frame = "odom";
    od.child_frame = "base_link";
    od.position = {1.0, 2.0, 0.0};
    od.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
    od.pose_covariance[0] = 0.01;
    od.linear.x() = 0.4;
    w.write("/odometry/filtered", 2'000'000'000, od);
    PathRecord p;
    p.frame = "map";
    p.poses.push_back({1.0, "map", {0, 0, 0}, Eigen::Quaterniond::Identity()});
    p.poses.push_back({2.0, "map", {0.4, 0, 0}, Eigen::Quaterniond::Identity()});
    w.write("/path", 0, p);
    TfRecord tf;
    tf.transforms.push_back({0.0, "base_link", "laser", {0.03, 0, 0.09}, Eigen::Quaterniond::Identity()});
    w.write("/tf_static", 0, tf, true);
    w.write("/note", 3'000'000'000, StringRecord{"{\"a\": 1}"});
    EXPECT_FALSE(fs::exists(file)) << "the bag must appear only when closed";
    w.close();
  }
  ASSERT_TRUE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file + ".tmp"));

  const auto topics = bagTopics(file);
  ASSERT_EQ(topics.size(), 8u);
  EXPECT_EQ(topics.at("/cmd_vel").type, "geometry_msgs/Twist");
  EXPECT_EQ(topics.at("/scan").type, "sensor_msgs/LaserScan");
  EXPECT_EQ(topics.at("/imu/data").type, "sensor_msgs/Imu");
  EXPECT_EQ(topics.at("/joint_states").type, "sensor_msgs/JointState");
  EXPECT_EQ(topics.at("/odometry/filtered").type, "nav_msgs/Odometry");
  EXPECT_EQ(topics.at("/path").type, "nav_msgs/Path");
  EXPECT_EQ(topics.at("/tf_static").type, "tf2_msgs/TFMessage");
  EXPECT_EQ(topics.at("/note").type, "std_msgs/String");

  const auto msgs = readBag(file);
  ASSERT_EQ(msgs.size(), 8u);
  // Bag-time order: /path and /tf_static at t = 0 (stored 1 ns later), then by time.
  EXPECT_EQ(msgs.back().topic, "/note");
  for (std::size_t i = 1; i < msgs.size(); ++i) EXPECT_LE(msgs[i - 1].time_ns, msgs[i].time_ns);
  for (const auto& m : msgs) {
    if (m.topic == "/cmd_vel") {
      const auto& r = std::get<TwistRecord>(m.payload);
      EXPECT_EQ(r.linear.x(), 0.4);
      EXPECT_EQ(r.angular.z(), -0.25);
      EXPECT_EQ(m.time_ns, 1'000'000'000);
    } else if (m.topic == "/scan") {
      const auto& r = std::get<ScanRecord>(m.payload);
      EXPECT_EQ(r.frame, "laser");
      EXPECT_DOUBLE_EQ(r.stamp, 1.5);
      ASSERT_EQ(r.ranges.size(), 3u);
      EXPECT_TRUE(std::isinf(r.ranges[1]));
      EXPECT_EQ(r.ranges[2], 2.5f);
    } else if (m.topic == "/imu/data") {
      const auto& r = std::get<ImuRecord>(m.payload);
      EXPECT_EQ(r.orientation_covariance[0], -1);
      EXPECT_EQ(r.angular_velocity.z(), 0.3);
      EXPECT_EQ(r.linear_acceleration.z(), 9.81);
    } else if (m.topic == "/joint_states") {
      const auto& r = std::get<JointStateRecord>(m.payload);
      ASSERT_EQ(r.name.size(), 2u);
      EXPECT_EQ(r.name[1], "wheel_right_joint");
      EXPECT_EQ(r.position[1], 2.0);
      EXPECT_EQ(r.velocity[0], 3.0);
    } else if (m.topic == "/odometry/filtered") {
      const auto& r = std::get<OdometryRecord>(m.payload);
      EXPECT_EQ(r.frame, "odom");
      EXPECT_EQ(r.child_frame, "base_link");
      EXPECT_EQ(r.position.y(), 2.0);
      EXPECT_NEAR(2 * std::atan2(r.orientation.z(), r.orientation.w()), 0.5, 1e-12);
      EXPECT_EQ(r.pose_covariance[0], 0.01);
    } else if (m.topic == "/path") {
      const auto& r = std::get<PathRecord>(m.payload);
      ASSERT_EQ(r.poses.size(), 2u);
      EXPECT_DOUBLE_EQ(r.poses[1].stamp, 2.0);
      EXPECT_EQ(r.poses[1].position.x(), 0.4);
    } else if (m.topic == "/tf_static") {
      const auto& r = std::get<TfRecord>(m.payload);
      ASSERT_EQ(r.transforms.size(), 1u);
      EXPECT_EQ(r.transforms[0].parent, "base_link");
      EXPECT_EQ(r.transforms[0].child, "laser");
    } else if (m.topic == "/note") {
      EXPECT_EQ(std::get<StringRecord>(m.payload).data, "{\"a\": 1}");
    }
  }
  // A topic filter.
  EXPECT_EQ(readBag(file, {"/scan", "/path"}).size(), 2u);
}

// The records of a localization run: the map-frame pose, a latched map and the clock.
TEST(RosBag, PoseMapAndClockRoundTrip) {
  const fs::path dir = tempDir("roundtrip_localization");
  const std::string file = (dir / "b.bag").string();
  {
    BagWriter w(file);
    PoseWithCovarianceRecord p;
    p.stamp = 1.02;
    p.frame = "map";
    p.position = {1.5, -0.5, 0.0};
    p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitZ()));
    p.covariance[0] = 0.004;
    p.covariance[35] = 0.001;
    w.write("/amcl_pose", 1'020'000'000, p);
    OccupancyGridRecord g;
    g.stamp = 0.001;
    g.frame = "map";
    g.resolution = 0.05f;
    g.width = 3;
    g.height = 2;
    g.origin_position = {-1.0, -2.0, 0.0};
    g.data = {-1, 0, 100, 0, 0, 100};
    w.write("/map", 1'000'000, g, /*latched=*/true);
    w.write("/clock", 10'000'000, ClockRecord{0.01});
    w.close();
  }
  const auto topics = bagTopics(file);
  EXPECT_EQ(topics.at("/amcl_pose").type, "geometry_msgs/PoseWithCovarianceStamped");
  EXPECT_EQ(topics.at("/map").type, "nav_msgs/OccupancyGrid");
  EXPECT_EQ(topics.at("/clock").type, "rosgraph_msgs/Clock");
  const auto msgs = readBag(file);
  ASSERT_EQ(msgs.size(), 3u);
  const auto& g = std::get<OccupancyGridRecord>(msgs[0].payload);
  EXPECT_EQ(g.width, 3u);
  EXPECT_EQ(g.height, 2u);
  EXPECT_EQ(g.resolution, 0.05f);
  EXPECT_DOUBLE_EQ(g.stamp, 0.001);
  EXPECT_EQ(g.origin_position.y(), -2.0);
  EXPECT_EQ(g.data, (std::vector<std::int8_t>{-1, 0, 100, 0, 0, 100}));
  EXPECT_DOUBLE_EQ(std::get<ClockRecord>(msgs[1].payload).clock, 0.01);
  const auto& p = std::get<PoseWithCovarianceRecord>(msgs[2].payload);
  EXPECT_EQ(p.frame, "map");
  EXPECT_DOUBLE_EQ(p.stamp, 1.02);
  EXPECT_EQ(p.position.x(), 1.5);
  EXPECT_NEAR(2 * std::atan2(p.orientation.z(), p.orientation.w()), -0.3, 1e-12);
  EXPECT_EQ(p.covariance[0], 0.004);
  EXPECT_EQ(p.covariance[35], 0.001);
}

TEST(RosBag, UnclosedWriterLeavesNothing) {
  const fs::path dir = tempDir("unclosed");
  const std::string file = (dir / "b.bag").string();
  {
    BagWriter w(file);
    w.write("/cmd_vel", 5, TwistRecord{});
  }
  EXPECT_FALSE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST(RosBag, BadInputNamesTheFile) {
  const fs::path dir = tempDir("bad");
  EXPECT_NE(errorOf([&] { bagTopics((dir / "missing.bag").string()); }).find("missing.bag: bag file not found"), std::string::npos);
  const std::string junk = (dir / "junk.bag").string();
  {
    std::FILE* f = std::fopen(junk.c_str(), "w");
    std::fputs("this is not a bag\n", f);
    std::fclose(f);
  }
  const std::string e = errorOf([&] { readBag(junk); });
  EXPECT_NE(e.find("junk.bag: not a readable ROS 1 bag"), std::string::npos) << e;
  const std::string e2 = errorOf([&] { BagWriter w((dir / "no" / "such" / "x.bag").string()); });
  EXPECT_NE(e2.find("does not exist"), std::string::npos) << e2;
}

}  // namespace
}  // namespace carbench::io
