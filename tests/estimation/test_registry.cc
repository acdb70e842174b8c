#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "core/error.h"
#include "estimation/ekf.h"
#include "estimation/estimator.h"
#include "estimation/truth.h"
#include "estimation/unicycle_sim.h"
#include "estimation/wheel_odometry.h"
#include "support/config_error.h"

namespace carbench::estimation {
namespace {

using core::Json;

std::string errorOf(const Json& j) {
  return test_support::errorOf([&] { makeEstimator(&j, "scenario.json", CarNominal{}); });
}

// The runner queues for the estimator only what deliver() would hand on: no scan (the one
// message whose copy allocates) to an estimator that does not use scans, ground truth only to
// "truth".
TEST(Registry, AcceptsWhatDeliverHandsOn) {
  for (const std::string& type : estimatorTypes()) {
    const Json j = {{"type", type}};
    const auto est = makeEstimator(&j, "x", CarNominal{});
    EXPECT_EQ(accepts(*est, core::LaserScan{}), est->wantsScans()) << type;
    EXPECT_FALSE(est->wantsScans()) << type;
    EXPECT_EQ(accepts(*est, core::GroundTruth{}), type == "truth") << type;
    EXPECT_TRUE(accepts(*est, core::Imu{})) << type;
    EXPECT_TRUE(accepts(*est, core::WheelEncoders{})) << type;
    EXPECT_TRUE(accepts(*est, core::YawAngle{})) << type;
  }
}

TEST(Registry, TypesAndDefault) {
  const auto& types = estimatorTypes();
  for (const char* t : {"ekf", "ekf_jp61", "wheel_odometry", "truth"}) {
    EXPECT_NE(std::find(types.begin(), types.end(), t), types.end()) << t;
  }
  auto def = makeEstimator(nullptr, "x", CarNominal{});
  auto* ekf = dynamic_cast<EkfEstimator*>(def.get());
  ASSERT_NE(ekf, nullptr);
  EXPECT_EQ(ekf->params().jp61_fusion, "none");
  const Json j = Json::parse(R"({"type": "ekf_jp61"})");
  auto jp = makeEstimator(&j, "x", CarNominal{});
  EXPECT_EQ(dynamic_cast<EkfEstimator&>(*jp).params().jp61_fusion, "adaptive");
  const Json w = Json::parse(R"({"type": "wheel_odometry", "wheel_variance_per_m": 2e-4})");
  EXPECT_NE(dynamic_cast<WheelOdometryEstimator*>(makeEstimator(&w, "x", CarNominal{}).get()), nullptr);
  const Json t = Json::parse(R"({"type": "truth"})");
  auto truth = makeEstimator(&t, "x", CarNominal{});
  EXPECT_TRUE(truth->wantsGroundTruth());
  EXPECT_FALSE(def->wantsGroundTruth());
}

TEST(Registry, ReadsParamsAndMasks) {
  const Json j = Json::parse(R"({"type": "ekf", "process_noise_v": 0.3, "gyro_bias": "state",
      "complementary": {"stationary_window_s": 1.0},
      "odom0_config": [true, true, false, false, false, true, true, false, false, false, false, true, false, false, false],
      "imu0_config": "[false, false, false, false, false, false, false, false, false, false, false, false, false, false, false]"})");
  auto e = makeEstimator(&j, "x", CarNominal{});
  const EkfParams& p = dynamic_cast<EkfEstimator&>(*e).params();
  EXPECT_EQ(p.process_noise_v, 0.3);
  EXPECT_EQ(p.gyro_bias, "state");
  EXPECT_EQ(p.complementary.stationary_window_s, 1.0);
  EXPECT_TRUE(p.odom0_config[RlField::kX] && p.odom0_config[RlField::kY] && p.odom0_config[RlField::kYaw]);
  EXPECT_FALSE(p.imu0_config.any());
}

TEST(Registry, DefaultMasksAreTheField) {
  const EkfParams p;
  EXPECT_EQ(formatSensorConfig(p.odom0_config),
            "[false, false, false, false, false, false, true, false, false, false, false, true, false, false, false]");
  EXPECT_EQ(formatSensorConfig(p.imu0_config),
            "[false, false, false, false, false, false, false, false, false, false, false, true, false, false, false]");
  // The effective configuration round-trips (a mask is written as its text).
  const Json written = core::toJson(p);
  Json back = written;
  back["type"] = "ekf";
  auto e = makeEstimator(&back, "x", CarNominal{});
  EXPECT_EQ(dynamic_cast<EkfEstimator&>(*e).params().odom0_config, p.odom0_config);
}

TEST(Registry, UnknownKeyNamesFileAndKey) {
  for (const char* type : {"ekf", "ekf_jp61", "wheel_odometry", "truth"}) {
    Json j = Json::parse(R"({"procces_noise_v": 0.3})");
    j["type"] = type;
    const std::string e = errorOf(j);
    EXPECT_NE(e.find("scenario.json"), std::string::npos) << e;
    EXPECT_NE(e.find("estimator.procces_noise_v"), std::string::npos) << e;
  }
  const std::string nested = errorOf(Json::parse(R"({"complementary": {"windw_s": 1}})"));
  EXPECT_NE(nested.find("estimator.complementary.windw_s"), std::string::npos) << nested;
}

TEST(Registry, BadValuesNameTheKey) {
  auto expectError = [](const char* json, const char* key, const char* what = "") {
    const std::string e = errorOf(Json::parse(json));
    EXPECT_NE(e.find("scenario.json"), std::string::npos) << e;
    EXPECT_NE(e.find(key), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  expectError(R"({"type": "kalman"})", "estimator.type", "not one of");
  expectError(R"({"reorder_window_s": -1})", "estimator.reorder_window_s", "out of range");
  expectError(R"({"jp61_fusion": "maybe"})", "estimator.jp61_fusion", "not one of");
  expectError(R"({"odom0_config": [true, false]})", "estimator.odom0_config", "2 elements");
  expectError(R"({"odom0_config": {"vx": true}})", "estimator.odom0_config", "array of 15 booleans");
  expectError(R"({"imu0_config": [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0]})", "estimator.imu0_config", "element 0");
  expectError(R"({"imu0_config": "nonsense"})", "estimator.imu0_config", "array of 15 booleans");
  // Fields this filter cannot fuse.
  expectError(R"({"imu0_config": [false, false, false, false, false, true, false, false, false, false, false, true, false, false, false]})",
              "estimator.imu0_config", "yaw (element 5)");
  expectError(R"({"odom0_config": [false, false, false, false, false, false, true, false, false, false, false, true, true, false, false]})",
              "estimator.odom0_config", "ax (element 12)");
  // two_d_mode fields are ignored, as robot_localization does.
  EXPECT_EQ(errorOf(Json::parse(
                R"({"imu0_config": [false, false, true, true, true, false, false, false, true, true, true, true, false, false, true]})")),
            "(no error)");
}

TEST(Registry, DescribeListsEveryType) {
  // One table: the type row, then every estimator's rows under estimator.<type>.<key>.
  const auto rows = describeEstimators();
  auto has = [&](const std::string& key) {
    return std::any_of(rows.begin(), rows.end(), [&](const core::ParamDoc& r) { return r.key == key; });
  };
  EXPECT_EQ(rows.front().key, "estimator.type");
  for (const auto& t : estimatorTypes()) EXPECT_NE(rows.front().doc.find(t + " ("), std::string::npos) << t;
  EXPECT_TRUE(has("estimator.ekf.process_noise_v"));
  EXPECT_TRUE(has("estimator.ekf.odom0_config"));
  EXPECT_TRUE(has("estimator.ekf.complementary.stationary_window_s"));
  EXPECT_TRUE(has("estimator.ekf_jp61.jp61_fusion"));
  EXPECT_TRUE(has("estimator.wheel_odometry.wheel_variance_per_m"));
  EXPECT_TRUE(has("estimator.truth.predict"));
  for (const auto& r : rows) {
    EXPECT_FALSE(r.doc.empty()) << r.key;
    if (r.key.ends_with("_config")) {
      EXPECT_EQ(r.type, "bool[15]");
    }
  }
}

TEST(Truth, ReturnsTheGroundTruthPredictedToNow) {
  testing::SimOptions o;
  o.duration_s = 2.0;
  const auto run = testing::simulate(o, [](double) { return std::pair{0.5, 1.0}; });
  auto est = makeEstimator(nullptr, "x", CarNominal{});
  const Json t = Json::parse(R"({"type": "truth"})");
  auto truth = makeEstimator(&t, "x", CarNominal{});
  truth->reset({}, 0.0);
  EXPECT_DOUBLE_EQ(truth->estimate(0.0).pose.x, 0.0);
  double max_err = 0.0;
  // Probes at 40 Hz fall between the 100 Hz truth samples: predicted up to 5 ms.
  testing::replay(run, *truth, 40.0, [&](double now, const core::Odometry& e) {
    const core::Pose2 p = run.truthAt(now);
    max_err = std::max(max_err, std::hypot(e.pose.x - p.x, e.pose.y - p.y));
    EXPECT_EQ(e.linear_x, 0.5);
    EXPECT_EQ(e.angular_z, 1.0);
  });
  EXPECT_LT(max_err, 1e-9);
}

}  // namespace
}  // namespace carbench::estimation
