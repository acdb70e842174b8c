// Odometry calibration end to end: a simulated car with known calibration errors (+1.5 mm on the
// left wheel radius, +3 mm track) drives a figure eight; its bag goes through
// calibrateFromBag, which must recover the errors (0.3 mm radius, 0.5 mm track) and report a
// covariance.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include <Eigen/Core>
#include <fmt/format.h>

#include "core/error.h"
#include "io/bag_calibration.h"
#include "io/bag_recorder.h"
#include "io/tum.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "support/config_error.h"

namespace carbench::io {
namespace {

namespace fs = std::filesystem;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

// Runs a 1 m line and a figure eight of two 1 m circles on the flat floor (no lidar: faster)
// with the given calibration errors, records it and calibrates from the bag.
estimation::CalibrationResult calibratedRun(const fs::path& dir, double left_error, double track_error,
                                            BagCalibrationOptions* options, std::int64_t seed = 1,
                                            const std::vector<std::string>& tyre = {}) {
  std::vector<std::string> sets = {
      "world.file=\"flat\"",
      "sensors.lidar.enabled=false",
      "car.calibration.left_radius_error_m=" + std::to_string(left_error),
      "car.calibration.track_error_m=" + std::to_string(track_error),
      R"(path.segments=[{"type": "line", "length_m": 1.0}, {"type": "arc", "radius_m": 1.0, "angle_rad": 6.283185307179586}, {"type": "arc", "radius_m": 1.0, "angle_rad": -6.283185307179586}])",
      "duration_s=40"};
  sets.insert(sets.end(), tyre.begin(), tyre.end());
  const scenario::Scenario sc = scenario::loadScenario(dataPath("scenarios/figure_eight.json"), sets);
  const std::string bag = (dir / fmt::format("fig8_{}_{}_{}.bag", left_error, seed, tyre.size())).string();
  BagRecorder recorder(bag);
  const auto run = scenario::runScenario(sc, seed, scenario::RunOptions{{}, {&recorder}});
  EXPECT_TRUE(run.ok()) << run.reason;
  options->bag = bag;
  options->nominal_radius_m = sc.sim.car.geometry.wheel_radius_m;
  options->nominal_track_m = sc.sim.car.geometry.track_m;
  return calibrateFromBag(*options);
}

TEST(CalibrationFromSimulatedBag, RecoversKnownErrors) {
  const fs::path dir = fs::temp_directory_path() / ("carbench_test_io_calibration_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  BagCalibrationOptions o;
  const auto r = calibratedRun(dir, 0.0015, 0.003, &o);
  const double left_err = r.left_radius_m - o.nominal_radius_m;
  const double right_err = r.right_radius_m - o.nominal_radius_m;
  const double track_err = r.track_m - o.nominal_track_m;
  std::printf("calibration: left %+.4f mm (sd %.4f), right %+.4f mm (sd %.4f), track %+.4f mm (sd %.4f), %d windows\n",
              left_err * 1e3, r.stddev(0) * 1e3, right_err * 1e3, r.stddev(1) * 1e3, track_err * 1e3, r.stddev(2) * 1e3,
              r.windows);
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_NEAR(left_err, 0.0015, 0.0003);
  EXPECT_NEAR(right_err, 0.0, 0.0003);
  EXPECT_NEAR(track_err, 0.003, 0.0005);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(r.stddev(i), 0.0);
    EXPECT_LT(r.stddev(i), 0.0003);
  }

  // The simulated car's effective geometry differs slightly from its nominal one even without
  // errors (the tyre's torsional friction scrubs in turns, its compliant contact sinks: see
  // PerfectTyreHasNoBias): against that baseline the injected errors come back much closer.
  BagCalibrationOptions base_options;
  const auto base = calibratedRun(dir, 0.0, 0.0, &base_options);
  std::printf("baseline (no errors): left %+.4f mm, right %+.4f mm, track %+.4f mm\n",
              (base.left_radius_m - o.nominal_radius_m) * 1e3, (base.right_radius_m - o.nominal_radius_m) * 1e3,
              (base.track_m - o.nominal_track_m) * 1e3);
  EXPECT_NEAR(r.left_radius_m - base.left_radius_m, 0.0015, 0.0001);
  EXPECT_NEAR(r.right_radius_m - base.right_radius_m, 0.0, 0.0001);
  EXPECT_NEAR(r.track_m - base.track_m, 0.003, 0.0002);

  // The reference may come from a TUM trajectory (what `carbench slam` writes): the same
  // reference as a file gives the same fit.
  const std::string tum = (dir / "reference.tum").string();
  writeTum(tum, tumFromBag(o.bag, o.reference_topic));
  BagCalibrationOptions from_tum = o;
  from_tum.reference_tum = tum;
  const auto t = calibrateFromBag(from_tum);
  EXPECT_NEAR(t.left_radius_m, r.left_radius_m, 2e-5);
  EXPECT_NEAR(t.right_radius_m, r.right_radius_m, 2e-5);
  EXPECT_NEAR(t.track_m, r.track_m, 5e-5);

  // Bad input names the bag and the joint.
  BagCalibrationOptions bad = o;
  bad.left_joint = "left_wheel";
  const std::string e = test_support::errorOf([&] { calibrateFromBag(bad); });
  EXPECT_NE(e.find("joint left_wheel not in the message"), std::string::npos) << e;
}

// A car without calibration errors: over 10 seeds the mean fitted error of each parameter lies
// within one (mean) standard deviation of zero when the tyre is ideal (no torsional friction, a
// stiff contact). The default tyre's torsional friction (car.tyre.torsional_m, 5 mm) scrubs in
// turns, so the car turns less than its wheels say: an effective track about 0.5 mm wider,
// which calibrate rightly reports (the physics, not the estimator: it goes with the friction).
TEST(CalibrationFromSimulatedBag, PerfectTyreHasNoBias) {
  const fs::path dir = fs::temp_directory_path() / ("carbench_test_io_calibration_bias_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<std::string> ideal = {"car.tyre.torsional_m=0", "car.tyre.stiffness=1000000"};
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sd = Eigen::Vector3d::Zero();
  const int seeds = 10;
  for (int seed = 1; seed <= seeds; ++seed) {
    BagCalibrationOptions o;
    const auto r = calibratedRun(dir, 0.0, 0.0, &o, seed, ideal);
    ASSERT_TRUE(r.converged) << r.report;
    mean += Eigen::Vector3d(r.left_radius_m - o.nominal_radius_m, r.right_radius_m - o.nominal_radius_m, r.track_m - o.nominal_track_m) / seeds;
    sd += Eigen::Vector3d(r.stddev(0), r.stddev(1), r.stddev(2)) / seeds;
  }
  std::printf("ideal tyre, %d seeds: mean error left %+.4f mm, right %+.4f mm, track %+.4f mm (mean sd %.4f, %.4f, %.4f mm)\n", seeds,
              mean(0) * 1e3, mean(1) * 1e3, mean(2) * 1e3, sd(0) * 1e3, sd(1) * 1e3, sd(2) * 1e3);
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(mean(i)), sd(i)) << "parameter " << i;

  // The default tyre: the track comes out wider by more than 3 sd, and the torsional friction
  // alone is the cause.
  BagCalibrationOptions o;
  const auto scrub = calibratedRun(dir, 0.0, 0.0, &o, 1);
  std::printf("default tyre, seed 1: track %+.4f mm (sd %.4f mm)\n", (scrub.track_m - o.nominal_track_m) * 1e3, scrub.stddev(2) * 1e3);
  EXPECT_GT(scrub.track_m - o.nominal_track_m, 3 * scrub.stddev(2));
  const auto no_torsion = calibratedRun(dir, 0.0, 0.0, &o, 1, {"car.tyre.torsional_m=0"});
  EXPECT_LT(std::abs(no_torsion.track_m - o.nominal_track_m), 0.25 * (scrub.track_m - o.nominal_track_m));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace carbench::io
