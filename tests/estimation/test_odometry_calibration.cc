// calibrateOdometry on synthetic data: wheel angles of a car whose true geometry differs from the
// nominal, with the exact reference motion, are fitted back to the true geometry; straight
// driving alone is refused (the track is unobservable).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "estimation/kinematics.h"
#include "estimation/odometry_calibration.h"

namespace carbench::estimation {
namespace {

struct Synthetic {
  std::vector<WheelAngleSample> wheels;
  std::vector<ReferencePose> reference;
};

// Wheel speeds (rad/s) as a function of time, integrated with the true geometry at 100 Hz.
template <class F>
Synthetic drive(double r_left, double r_right, double track, double duration, F wheel_speeds) {
  Synthetic s;
  core::Pose2 pose;
  double left = 0.0, right = 0.0;
  const double dt = 0.01;
  for (int k = 0; k * dt <= duration + 1e-9; ++k) {
    const double t = k * dt;
    s.wheels.push_back({t, left, right});
    if (k % 2 == 0) s.reference.push_back({t, pose});
    const auto [wl, wr] = wheel_speeds(t);
    const BodyIncrement inc = bodyIncrement(r_left * wl * dt, r_right * wr * dt, track);
    pose = integrateArc(pose, inc.distance_m, inc.yaw_rad);
    left += wl * dt;
    right += wr * dt;
  }
  return s;
}

TEST(OdometryCalibration, RecoversTheTrueGeometryFromExactData) {
  const double nominal_r = 0.0325, nominal_b = 0.165;
  const double r_left = nominal_r + 0.0015, r_right = nominal_r - 0.0005, track = nominal_b + 0.003;
  const auto data = drive(r_left, r_right, track, 30.0, [](double t) {
    // Straight, left turn, straight, right turn, repeated.
    const double phase = std::fmod(t, 8.0);
    if (phase < 2.0 || (phase >= 4.0 && phase < 6.0)) return std::pair{10.0, 10.0};
    return phase < 4.0 ? std::pair{6.0, 12.0} : std::pair{12.0, 6.0};
  });
  const CalibrationResult r = calibrateOdometry(data.wheels, data.reference, nominal_r, nominal_b);
  EXPECT_TRUE(r.converged) << r.report;
  EXPECT_NEAR(r.left_radius_m, r_left, 1e-7);
  EXPECT_NEAR(r.right_radius_m, r_right, 1e-7);
  EXPECT_NEAR(r.track_m, track, 1e-6);
  EXPECT_LT(r.rms_xy_m, 1e-6);
  EXPECT_GE(r.windows, 25);
}

TEST(OdometryCalibration, CovarianceGrowsWithReferenceNoise) {
  const double nominal_r = 0.0325, nominal_b = 0.165;
  auto speeds = [](double t) { return std::pair{8.0 + 4.0 * std::sin(0.5 * t), 8.0 - 4.0 * std::sin(0.5 * t)}; };
  auto data = drive(nominal_r, nominal_r, nominal_b, 40.0, speeds);
  // Deterministic pseudo-noise of about 1 mm on the reference positions.
  for (std::size_t i = 0; i < data.reference.size(); ++i) {
    data.reference[i].pose.x += 0.001 * std::sin(12.9898 * static_cast<double>(i));
    data.reference[i].pose.y += 0.001 * std::cos(78.233 * static_cast<double>(i));
  }
  const CalibrationResult r = calibrateOdometry(data.wheels, data.reference, nominal_r, nominal_b);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(r.stddev(i), 0.0);
    EXPECT_LT(r.stddev(i), 0.001);
  }
  EXPECT_NEAR(r.left_radius_m, nominal_r, 5 * r.stddev(0) + 1e-5);
  EXPECT_NEAR(r.track_m, nominal_b, 5 * r.stddev(2) + 1e-4);
  EXPECT_NEAR(r.covariance(0, 1), r.covariance(1, 0), 1e-15);
}

TEST(OdometryCalibration, StraightDrivingAloneIsRefused) {
  const auto data = drive(0.0325, 0.0325, 0.165, 10.0, [](double) { return std::pair{10.0, 10.0}; });
  EXPECT_THROW(calibrateOdometry(data.wheels, data.reference, 0.0325, 0.165), std::invalid_argument);
  EXPECT_THROW(calibrateOdometry({}, {}, 0.0325, 0.165), std::invalid_argument);
}

}  // namespace
}  // namespace carbench::estimation
