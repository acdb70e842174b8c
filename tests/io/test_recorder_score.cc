// The bag recorder on a real closed-loop run: the run's metrics are the same with and without
// it; Debian's rosbag Python tool reads the bag back with the right topics, types and counts;
// `score` of the bag equals the in-process score; TUM export.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/bag_recorder.h"
#include "io/bag_replay.h"
#include "io/bag_scans.h"
#include "io/bag_score.h"
#include "io/ros_bag.h"
#include "io/tum.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "support/config_error.h"
#include "tum_ape.h"

namespace carbench::io {
namespace {

namespace fs = std::filesystem;
using test_support::errorOf;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

// A short standard track (1 m line, a 90-degree arc of 1 m radius): about 9 s simulated.
class RecordedRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Per process: ctest runs each test of this suite in its own process, in parallel.
    dir_ = new fs::path(fs::temp_directory_path() / ("carbench_test_io_recorded_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    core::Json j = core::loadJsonFile(dataPath("scenarios/standard_track.json"));
    j["path"]["segments"] = core::Json::parse(R"([{"type": "line", "length_m": 1.0},
                                                  {"type": "arc", "radius_m": 1.0, "angle_rad": 1.5707963267948966}])");
    j["duration_s"] = 12;
    scenario_file_ = new std::string((*dir_ / "short_track.json").string());
    std::ofstream(*scenario_file_) << j.dump(2);
    const scenario::Scenario sc = scenario::loadScenario(*scenario_file_);
    plain_ = new scenario::RunResult(scenario::runScenario(sc, 1));
    bag_ = new std::string((*dir_ / "run.bag").string());
    BagRecorder recorder(*bag_);
    recorded_ = new scenario::RunResult(scenario::runScenario(sc, 1, scenario::RunOptions{{}, {&recorder}}));
    counts_ = new std::map<std::string, std::size_t>(recorder.counts());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete plain_;
    delete recorded_;
    delete counts_;
    delete bag_;
    delete scenario_file_;
    delete dir_;
  }
  static fs::path* dir_;
  static std::string* scenario_file_;
  static std::string* bag_;
  static scenario::RunResult* plain_;
  static scenario::RunResult* recorded_;
  static std::map<std::string, std::size_t>* counts_;
};
fs::path* RecordedRun::dir_ = nullptr;
std::string* RecordedRun::scenario_file_ = nullptr;
std::string* RecordedRun::bag_ = nullptr;
scenario::RunResult* RecordedRun::plain_ = nullptr;
scenario::RunResult* RecordedRun::recorded_ = nullptr;
std::map<std::string, std::size_t>* RecordedRun::counts_ = nullptr;

TEST_F(RecordedRun, RecordingDoesNotChangeTheRun) {
  ASSERT_TRUE(plain_->ok()) << plain_->reason;
  EXPECT_EQ(plain_->metrics, recorded_->metrics);  // bit-identical
  EXPECT_EQ(plain_->trajectory.size(), recorded_->trajectory.size());
  EXPECT_EQ(plain_->metrics.at("completed"), 1.0);
}

TEST_F(RecordedRun, BagHasTheFieldsTopicsAndCounts) {
  const auto topics = bagTopics(*bag_);
  const std::map<std::string, std::string> expected = {
      {"/cmd_vel", "geometry_msgs/Twist"},       {"/scan", "sensor_msgs/LaserScan"},
      {"/imu/data", "sensor_msgs/Imu"},          {"/jp61/imu", "sensor_msgs/Imu"},
      {"/joint_states", "sensor_msgs/JointState"}, {"/wheel_odom", "nav_msgs/Odometry"},
      {"/odometry/filtered", "nav_msgs/Odometry"}, {"/ground_truth/odom", "nav_msgs/Odometry"},
      {"/tf", "tf2_msgs/TFMessage"},             {"/tf_static", "tf2_msgs/TFMessage"},
      {"/path", "nav_msgs/Path"},                {"/carbench/run_info", "std_msgs/String"},
      {"/clock", "rosgraph_msgs/Clock"}};  // no /map, /amcl_pose or /slam_pose without localization
  ASSERT_EQ(topics.size(), expected.size());
  for (const auto& [topic, type] : expected) {
    SCOPED_TRACE(topic);
    ASSERT_EQ(topics.count(topic), 1u);
    EXPECT_EQ(topics.at(topic).type, type);
    EXPECT_EQ(topics.at(topic).count, counts_->at(topic));
  }
  // Rates over the ~8.7 s run: scan 10 Hz, IMU 200 Hz, encoders 100 Hz, estimator 100 Hz,
  // commands 50 Hz, truth and tf 50 Hz.
  const double t = recorded_->sim_time_s;
  EXPECT_NEAR(static_cast<double>(topics.at("/scan").count), 10 * t, 2);
  EXPECT_NEAR(static_cast<double>(topics.at("/imu/data").count), 200 * t, 3);
  EXPECT_NEAR(static_cast<double>(topics.at("/joint_states").count), 100 * t, 2);
  EXPECT_NEAR(static_cast<double>(topics.at("/wheel_odom").count), 100 * t, 2);
  EXPECT_NEAR(static_cast<double>(topics.at("/odometry/filtered").count), 100 * t, 2);
  EXPECT_NEAR(static_cast<double>(topics.at("/cmd_vel").count), 50 * t, 2);
  EXPECT_NEAR(static_cast<double>(topics.at("/ground_truth/odom").count), 50 * t, 2);
  EXPECT_NEAR(static_cast<double>(topics.at("/clock").count), 100 * t, 2);
  EXPECT_EQ(topics.at("/tf_static").count, 1u);
  EXPECT_EQ(topics.at("/path").count, 1u);
}

TEST_F(RecordedRun, DebianRosbagPythonToolReadsTheBag) {
  const std::string out = (*dir_ / "python.json").string();
  const std::string cmd = "/usr/bin/python3 " + dataPath("tests/io/read_bag.py") + " " + *bag_ + " > " + out;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const core::Json j = core::loadJsonFile(out);
  const auto topics = bagTopics(*bag_);
  ASSERT_EQ(j["topics"].size(), topics.size());
  for (const auto& [topic, info] : topics) {
    SCOPED_TRACE(topic);
    ASSERT_TRUE(j["topics"].contains(topic));
    EXPECT_EQ(j["topics"][topic]["type"], info.type);
    EXPECT_EQ(j["topics"][topic]["count"].get<std::size_t>(), info.count);
  }
  EXPECT_EQ(j["last_odom"][3], "odom");
  EXPECT_EQ(j["last_odom"][4], "base_link");
  EXPECT_EQ(j["tf_static"], core::Json::parse(R"(["imu_link", "jp61_link", "laser"])"));
}

TEST_F(RecordedRun, ScoreOfTheBagEqualsTheInProcessScore) {
  // With the scenario's own path: every metric a bag can show is equal.
  BagScoreOptions o;
  o.bag = *bag_;
  o.path = *scenario_file_;
  const BagScore s = scoreBag(o);
  EXPECT_FALSE(s.truth_from_odometry);
  EXPECT_EQ(s.result.trajectory.size(), recorded_->trajectory.size());
  EXPECT_EQ(s.result.metrics.count("collisions"), 0u);
  EXPECT_EQ(s.result.metrics.count("saturation_fraction"), 0u);
  int compared = 0;
  for (const auto& [k, v] : s.result.metrics) {
    SCOPED_TRACE(k);
    ASSERT_EQ(recorded_->metrics.count(k), 1u);
    EXPECT_NEAR(v, recorded_->metrics.at(k), 1e-9 * std::max(1.0, std::abs(v)));
    ++compared;
  }
  EXPECT_GE(compared, 12);
  EXPECT_EQ(s.result.criteria.size(), recorded_->criteria.size());

  // Without --path: the scenario the bag recorded (run_info "config"), so the run's own dense
  // path, scoring and criteria: every metric as in the run (the bag's /path alone would give
  // the curvature recomputed from its poses, cmd_jitter_excess_rad_s off by 4e-3 rad/s).
  BagScoreOptions from_bag;
  from_bag.bag = *bag_;
  const BagScore t = scoreBag(from_bag);
  EXPECT_NE(t.scenario.resolved["path"].get<std::string>().find("config"), std::string::npos);
  EXPECT_EQ(t.result.trajectory.size(), recorded_->trajectory.size());
  for (const auto& [k, v] : t.result.metrics) {
    SCOPED_TRACE(k);
    EXPECT_NEAR(v, recorded_->metrics.at(k), 1e-12 * std::max(1.0, std::abs(v)));
  }
  EXPECT_EQ(t.result.metrics.size(), s.result.metrics.size());
  EXPECT_EQ(t.result.criteria.size(), recorded_->criteria.size());
  EXPECT_GT(t.result.metrics.at("cmd_jitter_excess_rad_s"), 0.0);

  // Naming the /path topic still scores against it, within a fraction of a millimetre.
  BagScoreOptions from_topic;
  from_topic.bag = *bag_;
  from_topic.path_topic = "/path";
  from_topic.path = "";
  const BagScore u = scoreBag(from_topic);
  EXPECT_NEAR(u.result.metrics.at("lateral_rms_m"), recorded_->metrics.at("lateral_rms_m"), 1e-4);
}

// A recorded scenario that does not load where the bag is scored (here: a key this version does
// not know) leaves the bag's /path as the reference, and config.json says why.
TEST_F(RecordedRun, ScoreFallsBackToThePathTopicWhenTheRecordedScenarioDoesNotLoad) {
  const std::string copy = (*dir_ / "bad_config.bag").string();
  {
    BagWriter w(copy);
    for (const auto& m : readBag(*bag_, {topics::kCmdVel, topics::kFiltered, topics::kGroundTruth, topics::kPath})) {
      std::visit([&](const auto& r) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(r)>, UnknownRecord>) w.write(m.topic, m.time_ns, r);
      }, m.payload);
    }
    core::Json info = runInfo(bagTopics(*bag_), *bag_);
    info["config"]["not_a_key"] = 1;
    w.write(topics::kRunInfo, readBag(*bag_, {topics::kRunInfo}).back().time_ns, StringRecord{info.dump()}, true);
    w.close();
  }
  BagScoreOptions o;
  o.bag = copy;
  const BagScore s = scoreBag(o);
  const std::string source = s.scenario.resolved["path"];
  EXPECT_EQ(source.rfind(copy + ":/path (the recorded scenario does not load here:", 0), 0u) << source;
  EXPECT_NE(source.find("not_a_key"), std::string::npos) << source;
  EXPECT_NEAR(s.result.metrics.at("lateral_rms_m"), recorded_->metrics.at("lateral_rms_m"), 1e-4);
}

TEST_F(RecordedRun, ScoreWithoutGroundTruthUsesTheOdometry) {
  BagScoreOptions o;
  o.bag = *bag_;
  o.path = *scenario_file_;
  o.truth_topic = "/not_there";
  const BagScore s = scoreBag(o);
  EXPECT_TRUE(s.truth_from_odometry);
  EXPECT_EQ(s.result.metrics.at("est_position_rms_m"), 0.0);
  EXPECT_NEAR(s.result.metrics.at("lateral_rms_m"), recorded_->metrics.at("lateral_rms_est_m"), 1e-9);
}

TEST_F(RecordedRun, ScoreBadInputNamesTheTopic) {
  BagScoreOptions o;
  o.bag = *bag_;
  o.odom_topic = "/odom";
  EXPECT_NE(errorOf([&] { scoreBag(o); }).find("--odom-topic /odom: topic not in the bag"), std::string::npos);
  o.odom_topic = "/cmd_vel";
  EXPECT_NE(errorOf([&] { scoreBag(o); }).find("has type geometry_msgs/Twist, expected nav_msgs/Odometry"), std::string::npos);
}

TEST_F(RecordedRun, TumExport) {
  const auto poses = tumFromBag(*bag_, topics::kGroundTruth);
  ASSERT_EQ(poses.size(), counts_->at(topics::kGroundTruth));
  const std::string text = tumText(poses);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::istringstream first(line);
  std::vector<double> v;
  double x;
  while (first >> x) v.push_back(x);
  ASSERT_EQ(v.size(), 8u);  // timestamp tx ty tz qx qy qz qw
  EXPECT_NEAR(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7], 1.0, 1e-6);
  const std::string file = (*dir_ / "truth.tum").string();
  writeTum(file, tumFromTrajectory(recorded_->trajectory, false));
  std::ifstream f(file);
  std::size_t lines = 0;
  while (std::getline(f, line)) ++lines;
  EXPECT_EQ(lines, recorded_->trajectory.size());
  EXPECT_NE(errorOf([&] { tumFromBag(*bag_, "/scan"); }).find("expected nav_msgs/Odometry"), std::string::npos);
}

// One planar convention for every TUM file (z = 0, yaw only): evo's APE without alignment
// between the truth and the estimate `carbench tum` writes from the bag is the run's planar
// position error (the truth's 3.25 cm axle height used to add itself to it).
TEST_F(RecordedRun, TumApeWithoutAlignmentIsThePlanarPositionError) {
  const std::string truth = (*dir_ / "ground_truth_odom.tum").string(), est = (*dir_ / "odometry_filtered.tum").string();
  writeTum(truth, tumFromBag(*bag_, topics::kGroundTruth));
  writeTum(est, tumFromBag(*bag_, topics::kFiltered));
  const auto ape = carbench::test_support::apeWithoutAlignment(truth, est, recorded_->trajectory.front().t, recorded_->trajectory.back().t);
  EXPECT_EQ(ape.pairs, recorded_->trajectory.size());
  EXPECT_EQ(ape.max_abs_z, 0.0);
  EXPECT_NEAR(ape.rmse, recorded_->metrics.at("est_position_rms_m"), 1e-8);
  std::printf("APE (no alignment): %.6f m, in-process est_position_rms_m %.6f m\n", ape.rmse,
              recorded_->metrics.at("est_position_rms_m"));
  // The run folder's truth.tum / estimate.tum follow the same convention.
  const std::string run_truth = (*dir_ / "truth.tum").string(), run_est = (*dir_ / "estimate.tum").string();
  writeTum(run_truth, tumFromTrajectory(recorded_->trajectory, false));
  writeTum(run_est, tumFromTrajectory(recorded_->trajectory, true));
  const auto run_ape = carbench::test_support::apeWithoutAlignment(run_truth, run_est, -1e9, 1e9);
  EXPECT_NEAR(run_ape.rmse, recorded_->metrics.at("est_position_rms_m"), 1e-8);
}

TEST_F(RecordedRun, ReplayReproducesTheRecordedEstimates) {
  const scenario::Scenario sc = scenario::loadScenario(*scenario_file_);
  ReplayOptions o;
  o.bag = *bag_;
  const ReplayResult r = replayBag(sc, o);
  std::vector<OdometryRecord> recorded;
  for (const auto& m : readBag(*bag_, {topics::kFiltered})) recorded.push_back(std::get<OdometryRecord>(m.payload));
  ASSERT_GE(r.estimates.size(), recorded.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    const auto& e = r.estimates[i];
    ASSERT_NEAR(e.stamp, recorded[i].stamp, 1e-9) << i;
    worst = std::max(worst, std::hypot(e.pose.x - recorded[i].position.x(), e.pose.y - recorded[i].position.y()));
  }
  std::printf("replay: %zu estimates, largest position difference to the recorded ones %.3g m\n", recorded.size(), worst);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(r.messages, 1000u);
}

// Offline SLAM input: every recorded scan with the wheel-odometry pose at its stamp and the
// laser mount from /tf_static; missing topics are named.
TEST_F(RecordedRun, ScansWithOdometryForOfflineSlam) {
  const BagScanLog log = readBagScans(*bag_);
  const std::size_t recorded = counts_->at("/scan");
  EXPECT_EQ(log.scans.size() + static_cast<std::size_t>(log.scans_outside_odometry), recorded);
  EXPECT_GE(log.scans.size() + 1, recorded);  // at most the first scan precedes the odometry
  EXPECT_TRUE(log.mount_from_tf);
  const scenario::Scenario sc = scenario::loadScenario(*scenario_file_);
  EXPECT_NEAR(log.laser_mount.x, sc.sim.lidar.mount.x_m, 1e-6);
  for (std::size_t i = 1; i < log.scans.size(); ++i) EXPECT_GT(log.scans[i].scan.stamp, log.scans[i - 1].scan.stamp);
  // The car ends near the end of the arc: (1 + 1, 1) from a start at the origin facing +x.
  const auto& last = log.scans.back().odom;
  EXPECT_NEAR(last.x, 2.0, 0.1);
  EXPECT_NEAR(last.y, 1.0, 0.1);
  EXPECT_GT(log.duration_s, 5.0);
  EXPECT_NE(errorOf([&] { readBagScans(*bag_, "/nope"); }).find("/nope"), std::string::npos);
  EXPECT_NE(errorOf([&] { readBagScans(*bag_, "/scan", "/cmd_vel"); }).find("nav_msgs/Odometry"), std::string::npos);
}

}  // namespace
}  // namespace carbench::io
