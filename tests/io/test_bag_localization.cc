// The bag of an AMCL run follows REP-105 and ROS practice, read back with Debian's rosbag Python
// package (tests/io/read_bag_rep105.py): map -> odom is the localization's (not identity: AMCL
// starts 0.3 m off) and equals /amcl_pose * inverse(odom -> base_link); /amcl_pose is a
// PoseWithCovarianceStamped in map with AMCL's covariance; /map is latched; /clock is there and
// monotonic; nothing the recorder stamps is at t = 0; /wheel_odom has non-zero covariances.
// `score` of the bag reproduces the in-process localization metrics; the TUM export of
// /amcl_pose gives the in-process map-frame error as evo's APE without alignment.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "io/bag_recorder.h"
#include "io/bag_score.h"
#include "io/ros_bag.h"
#include "io/tum.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "tum_ape.h"

namespace carbench::io {
namespace {

namespace fs = std::filesystem;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

// scenarios/amcl_office.json on a 3 m line: about 11 s simulated.
class AmclBag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("carbench_test_io_amcl_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    core::Json j = core::loadJsonFile(dataPath("scenarios/amcl_office.json"));
    j["path"]["segments"] = core::Json::parse(R"([{"type": "line", "length_m": 3.0}])");
    j["duration_s"] = 14;
    const std::string file = (*dir_ / "amcl_short.json").string();
    std::ofstream(file) << j.dump(2);
    const scenario::Scenario sc = scenario::loadScenario(file);
    plain_ = new scenario::RunResult(scenario::runScenario(sc, 1));
    bag_ = new std::string((*dir_ / "amcl.bag").string());
    BagRecorder recorder(*bag_);
    recorded_ = new scenario::RunResult(scenario::runScenario(sc, 1, scenario::RunOptions{{}, {&recorder}}));
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(*dir_, ec);
    delete plain_;
    delete recorded_;
    delete bag_;
    delete dir_;
  }
  static core::Json readWithRosbag() {
    const std::string out = (*dir_ / "rep105.json").string();
    const std::string cmd = "/usr/bin/python3 " + dataPath("tests/io/read_bag_rep105.py") + " " + *bag_ + " /amcl_pose > " + out;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return core::loadJsonFile(out);
  }
  static fs::path* dir_;
  static std::string* bag_;
  static scenario::RunResult* plain_;
  static scenario::RunResult* recorded_;
};
fs::path* AmclBag::dir_ = nullptr;
std::string* AmclBag::bag_ = nullptr;
scenario::RunResult* AmclBag::plain_ = nullptr;
scenario::RunResult* AmclBag::recorded_ = nullptr;

TEST_F(AmclBag, RecordingDoesNotChangeTheRun) {
  ASSERT_TRUE(plain_->ok()) << plain_->reason;
  EXPECT_EQ(plain_->metrics, recorded_->metrics);
  EXPECT_EQ(plain_->metrics.at("completed"), 1.0);
  EXPECT_GT(plain_->metrics.count("amcl_position_rms_m"), 0u);
}

TEST_F(AmclBag, MapToOdomIsTheLocalizationsAndComposesWithThePose) {
  const core::Json j = readWithRosbag();
  const core::Json& m = j["map_to_odom"];
  // AMCL is given a start 0.3 m off the truth: map -> odom carries that correction.
  EXPECT_GT(m["largest"].get<double>(), 0.1);
  EXPECT_LT(m["worst_vs_composition"].get<double>(), 1e-9);
  EXPECT_EQ(m["matched"], m["tf"]);  // a pose at every /tf stamp
  EXPECT_GT(m["matched"].get<int>(), 400);
}

TEST_F(AmclBag, AmclPoseMapClockAndStamps) {
  const core::Json j = readWithRosbag();
  EXPECT_EQ(j["types"]["/amcl_pose"], "geometry_msgs/PoseWithCovarianceStamped");
  EXPECT_EQ(j["types"]["/map"], "nav_msgs/OccupancyGrid");
  EXPECT_EQ(j["types"]["/clock"], "rosgraph_msgs/Clock");
  EXPECT_EQ(j["pose"]["frame"], "map");
  const auto cov = j["pose"]["last_covariance"].get<std::vector<double>>();
  ASSERT_EQ(cov.size(), 36u);
  for (int i : {0, 7, 35}) EXPECT_GT(cov[static_cast<std::size_t>(i)], 0.0) << i;
  EXPECT_EQ(cov[1], cov[6]);
  EXPECT_LT(cov[0], 0.05);  // converged: a few centimetres

  EXPECT_EQ(j["latching"]["/map"], "1");
  EXPECT_EQ(j["latching"]["/tf_static"], "1");
  EXPECT_EQ(j["latching"]["/scan"], "0");

  const auto clock = j["clock"].get<std::vector<std::array<double, 2>>>();
  EXPECT_NEAR(static_cast<double>(clock.size()), 100.0 * recorded_->sim_time_s, 2.0);
  for (std::size_t i = 0; i < clock.size(); ++i) {
    EXPECT_GT(clock[i][0], 0.0);
    EXPECT_NEAR(clock[i][0], clock[i][1], 1e-9);  // the clock is the bag time
    if (i > 0) {
      EXPECT_GT(clock[i][0], clock[i - 1][0]);
    }
  }

  // Stamp 0.0 only on sensor samples measured at t = 0, once per sensor topic.
  const std::set<std::string> measured_at_zero = {"/imu/data", "/joint_states", "/jp61/imu", "/scan"};
  for (const auto& [topic, stamp] : j["first_stamp"].items()) {
    SCOPED_TRACE(topic);
    if (measured_at_zero.count(topic) > 0) {
      EXPECT_LE(j["zero_stamps"].value(topic, 0), 1);
    } else {
      EXPECT_GT(stamp.get<double>(), 0.0);
    }
  }
  for (const char* t : {"/tf", "/tf_static", "/path", "/map", "/amcl_pose", "/ground_truth/odom", "/clock", "/wheel_odom"}) {
    EXPECT_TRUE(j["first_stamp"].contains(t)) << t;
  }
}

TEST_F(AmclBag, WheelOdometryCovarianceIsNeverZeroAndGrowsWithDistance) {
  const core::Json j = readWithRosbag();
  const auto first_pose = j["wheel_odom"]["first"][0].get<std::vector<double>>();
  const auto first_twist = j["wheel_odom"]["first"][1].get<std::vector<double>>();
  const auto last_pose = j["wheel_odom"]["last"][0].get<std::vector<double>>();
  for (std::size_t i : {0u, 7u, 35u}) {
    EXPECT_GT(first_pose[i], 0.0) << i;  // standing still at the start
    EXPECT_GT(last_pose[i], 100 * first_pose[i]) << i;  // after 3 m
  }
  for (std::size_t i : {0u, 7u, 35u}) EXPECT_GT(first_twist[i], 0.0) << i;
}

TEST_F(AmclBag, MapIsAmclsKnownMap) {
  const auto msgs = readBag(*bag_, {topics::kMap});
  ASSERT_EQ(msgs.size(), 1u);
  const auto& map = std::get<OccupancyGridRecord>(msgs[0].payload);
  EXPECT_EQ(map.frame, "map");
  EXPECT_GT(map.width, 50u);
  EXPECT_GT(map.height, 50u);
  EXPECT_EQ(map.data.size(), static_cast<std::size_t>(map.width) * map.height);
  EXPECT_GT(std::count(map.data.begin(), map.data.end(), 100), 100);  // the office's walls
}

TEST_F(AmclBag, ScoreReproducesTheLocalizationMetrics) {
  BagScoreOptions o;
  o.bag = *bag_;
  const BagScore s = scoreBag(o);
  EXPECT_EQ(s.scenario.resolved["estimate_topic"], "/amcl_pose");
  EXPECT_EQ(s.result.trajectory.size(), recorded_->trajectory.size());
  int compared = 0;
  for (const auto& [k, v] : s.result.metrics) {
    SCOPED_TRACE(k);
    ASSERT_EQ(recorded_->metrics.count(k), 1u);
    EXPECT_NEAR(v, recorded_->metrics.at(k), 1e-12 * std::max(1.0, std::abs(v)));
    ++compared;
  }
  for (const char* k : {"est_position_rms_m", "est_yaw_rms_rad", "amcl_position_rms_m", "amcl_yaw_rms_rad", "amcl_converged_s",
                        "ate_rmse_m", "rpe_trans_rmse_m"}) {
    EXPECT_EQ(s.result.metrics.count(k), 1u) << k;
  }
  EXPECT_GE(compared, 20);
  EXPECT_EQ(s.result.criteria.size(), recorded_->criteria.size());

  // --pose-topic none: the odometry topic in the odom frame, which is not what the run scored.
  o.pose_topic = "none";
  const BagScore odom = scoreBag(o);
  EXPECT_GT(std::abs(odom.result.metrics.at("est_position_rms_m") - recorded_->metrics.at("est_position_rms_m")), 1e-3);
}

TEST_F(AmclBag, TumOfTheAmclPoseGivesTheMapFrameErrorAsApe) {
  const std::string truth = (*dir_ / "ground_truth_odom.tum").string(), est = (*dir_ / "amcl_pose.tum").string();
  writeTum(truth, tumFromBag(*bag_, topics::kGroundTruth));
  writeTum(est, tumFromBag(*bag_, topics::kAmclPose));
  const auto ape = carbench::test_support::apeWithoutAlignment(truth, est, recorded_->trajectory.front().t, recorded_->trajectory.back().t);
  EXPECT_EQ(ape.pairs, recorded_->trajectory.size());
  EXPECT_EQ(ape.max_abs_z, 0.0);
  EXPECT_NEAR(ape.rmse, recorded_->metrics.at("est_position_rms_m"), 1e-8);
  std::printf("APE (no alignment) of amcl_pose.tum: %.6f m, in-process est_position_rms_m %.6f m\n", ape.rmse,
              recorded_->metrics.at("est_position_rms_m"));
}

}  // namespace
}  // namespace carbench::io
