// The skid-steer drive (car.geometry.drive = skid_steer) and the jackal preset built on it: it
// drives straight like a differential car, turns on the spot, and scuffs in turns so that its
// effective track (wheel speed difference over yaw rate) exceeds the physical one, as a real
// Jackal's does (jackal_control tells its odometry 1.5 x the track).
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "core/angles.h"
#include "core/error.h"
#include "fixture.h"
#include "sim/car_presets.h"
#include "support/config_error.h"

namespace carbench::sim {
namespace {

using test_support::errorOf;
using testing::driveFor;

class SkidSteerTest : public testing::MujocoTest {};

// The jackal preset with the lidar off (the drive tests do not read it).
SimParams jackal(const std::string& world = "flat") {
  core::Json j = {{"car", {{"preset", "jackal"}}}, {"world", {{"file", world}}}};
  SimParams p = readSimParams(&j, "test");
  p.lidar.timing.enabled = false;
  return p;
}

struct Turn {
  double yaw_rate;        // rad/s, mean over the window
  double wheel_diff_mps;  // right minus left wheel surface speed, mean over the window
  double drift_m;         // how far base_link moved over the window
};

// Drives (v, omega) for `settle` seconds, then measures over `window` seconds.
Turn measureTurn(Simulator& s, double v, double omega, double settle, double window) {
  driveFor(s, v, omega, settle);
  const auto start = s.truth();
  double diff = 0.0, yaw = 0.0;
  int n = 0;
  const double r = s.params().car.geometry.wheel_radius_m;
  core::PeriodicSchedule cmd(50.0, s.time());
  const core::Nanos end = s.now() + core::toNanos(window);
  double last_yaw = start.pose.yaw;
  while (s.now() < end) {
    if (cmd.due(s.now())) {
      cmd.advance();
      s.publish({s.time(), v, omega});
    }
    s.step();
    const auto w = s.wheelSpeeds();
    diff += r * (w[1] - w[0]);
    const double y = s.truth().pose.yaw;
    yaw += core::angleDiff(y, last_yaw);
    last_yaw = y;
    ++n;
  }
  const auto stop = s.truth();
  return {yaw / window, diff / n, std::hypot(stop.pose.x - start.pose.x, stop.pose.y - start.pose.y)};
}

TEST_F(SkidSteerTest, DrivesStraightLikeADifferentialCar) {
  Simulator s(jackal(), 1);
  const double v = 1.0;
  driveFor(s, v, 0.0, 5.0);
  const auto gt = s.truth();
  EXPECT_GT(gt.pose.x, 4.5);
  EXPECT_LT(std::abs(gt.pose.y), 0.01);
  EXPECT_LT(std::abs(gt.pose.yaw), 0.005);
  EXPECT_NEAR(gt.linear_velocity.x(), v, 0.02);
  // Straight, the wheels roll: their surface speed is the car's speed.
  const auto w = s.wheelSpeeds();
  EXPECT_NEAR(0.098 * w[0], gt.linear_velocity.x(), 0.01);
  EXPECT_NEAR(0.098 * w[1], gt.linear_velocity.x(), 0.01);
  expectNoDataWarnings(s);
}

TEST_F(SkidSteerTest, TurnsOnTheSpotWithTheEffectiveTrackAboveThePhysicalOne) {
  Simulator s(jackal(), 1);
  const Turn t = measureTurn(s, 0.0, 1.0, 1.0, 3.0);
  const double physical = 0.37559;
  const double effective = t.wheel_diff_mps / t.yaw_rate;
  EXPECT_GT(t.yaw_rate, 0.6);
  EXPECT_LT(t.drift_m, 0.12) << "a turn on the spot stays near the spot";
  EXPECT_GT(effective, 1.3 * physical) << "the wheels scuff: it turns slower than a differential car would";
  EXPECT_LT(effective, 2.4 * physical);
  expectNoDataWarnings(s);
}

TEST_F(SkidSteerTest, ArcsSlipAsASkidSteerDoes) {
  for (const double omega : {0.5, -1.0}) {
    Simulator s(jackal(), 1);
    const Turn t = measureTurn(s, 0.6, omega, 1.5, 3.0);
    const double effective = t.wheel_diff_mps / t.yaw_rate;
    EXPECT_GT(effective, 1.2 * 0.37559) << "omega " << omega;
    EXPECT_LT(effective, 2.4 * 0.37559) << "omega " << omega;
    // The driver is told 1.9 x the track (the preset), near its effective track, so it turns at
    // about the commanded rate.
    EXPECT_GT(t.yaw_rate / omega, 0.5) << "omega " << omega;
    EXPECT_LT(t.yaw_rate / omega, 1.1) << "omega " << omega;
    expectNoDataWarnings(s);
  }
}

TEST_F(SkidSteerTest, EachSideTurnsAsOneAndReportsOneEncoder) {
  Simulator s(jackal(), 1);
  driveFor(s, 0.3, 1.2, 2.0);
  const mjModel* m = s.model();
  const mjData* d = s.data();
  for (const char* side : {"left", "right"}) {
    const int front = mj_name2id(m, mjOBJ_JOINT, (std::string("wheel_") + side).c_str());
    const int rear = mj_name2id(m, mjOBJ_JOINT, (std::string("wheel_") + side + "_rear").c_str());
    ASSERT_GE(rear, 0) << side;
    EXPECT_NEAR(d->qpos[m->jnt_qposadr[front]], d->qpos[m->jnt_qposadr[rear]], 0.005) << side;
  }
  EXPECT_EQ(m->nu, 2) << "one motor per side, as the Jackal";
  EXPECT_EQ(mj_name2id(m, mjOBJ_GEOM, "caster_front"), -1);
}

// The car's collision extent in base_link from the MuJoCo model's geoms at the start pose.
Eigen::Vector2d footprint(const Simulator& s) {
  const mjModel* m = s.model();
  const mjData* d = s.data();
  const int base = mj_name2id(m, mjOBJ_BODY, "base_link");
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->body_rootid[m->geom_bodyid[g]] != base) continue;
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
    const mjtNum* sz = m->geom_size + 3 * g;
    Eigen::Vector3d half;
    if (m->geom_type[g] == mjGEOM_BOX) {
      half = R.cwiseAbs() * Eigen::Vector3d(sz[0], sz[1], sz[2]);
    } else {
      EXPECT_EQ(m->geom_type[g], mjGEOM_CYLINDER) << "geom " << g;
      // A disc of radius sz[0] about the local z axis, sz[1] thick on each side of it.
      const Eigen::Vector3d axis = R.col(2).cwiseAbs();
      for (int k = 0; k < 3; ++k) half[k] = sz[0] * std::sqrt(std::max(0.0, 1 - axis[k] * axis[k])) + sz[1] * axis[k];
    }
    const Eigen::Vector3d c = Eigen::Vector3d(d->geom_xpos + 3 * g) - Eigen::Vector3d(d->xpos + 3 * base);
    lo = lo.cwiseMin((c - half).head<2>());
    hi = hi.cwiseMax((c + half).head<2>());
  }
  return hi - lo;
}

TEST_F(SkidSteerTest, JackalPresetHasBarnsGeometryMassAndLaser) {
  const SimParams p = jackal();
  Simulator s(p, 1);
  const Eigen::Vector2d size = footprint(s);
  EXPECT_NEAR(size.x(), 0.458, 0.003);
  EXPECT_NEAR(size.y(), 0.416, 0.003);
  const mjModel* m = s.model();
  double mass = 0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, 16.523 + 4 * 0.477, 1e-9);
  EXPECT_NEAR(mass, p.car.totalMassKg(), 1e-9);
  const int base = mj_name2id(m, mjOBJ_BODY, "base_link");
  EXPECT_NEAR(m->body_inertia[3 * base + 2], 0.4485, 1e-9);
  // Chassis bottom 0.0635 m above the floor, top 0.2475 m.
  const int chassis = mj_name2id(m, mjOBJ_GEOM, "chassis");
  const double bottom = s.data()->geom_xpos[3 * chassis + 2] - m->geom_size[3 * chassis + 2];
  EXPECT_NEAR(bottom, 0.0635, 0.002);
  // The Hokuyo UST-10 of jackal_description's hokuyo_ust10.urdf.xacro.
  EXPECT_EQ(p.lidar.beams, 720);
  EXPECT_NEAR(p.lidar.fov_rad, 1.5 * core::kPi, 1e-9);
  EXPECT_DOUBLE_EQ(p.lidar.range_min_m, 0.1);
  EXPECT_DOUBLE_EQ(p.lidar.range_max_m, 30.0);
  EXPECT_DOUBLE_EQ(p.lidar.timing.rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(p.lidar.noise_std_m, 0.001);
  EXPECT_NEAR(p.lidar.mount.x_m, 0.055, 1e-12);
  EXPECT_NEAR(p.lidar.mount.z_m + 0.098, 0.3049, 1e-9) << "laser 0.3049 m above the floor";
  EXPECT_DOUBLE_EQ(p.car.nominalTrack(), 0.37559 * 1.9);
}

TEST_F(SkidSteerTest, ContactsStaySane) {
  Simulator s(jackal(), 1);
  driveFor(s, 0.5, 0.8, 1.0);
  // Four cylinder wheels on a plane: MuJoCo makes at most 2 contacts each (the rim's ends).
  EXPECT_LE(s.data()->ncon, 8);
  EXPECT_LE(s.data()->nefc, 8 * 10 + 2) << "condim-6 pyramidal contacts + the two side couplings";
  EXPECT_EQ(s.model()->neq, 2);
  EXPECT_EQ(s.model()->ntendon, 2);
}

TEST_F(SkidSteerTest, BadSkidSteerGeometryIsAClearError) {
  SimParams p = jackal();
  p.car.geometry.wheelbase_m = 0.15;
  EXPECT_NE(errorOf([&] { p.car.validate("car.json"); }).find("wheelbase_m"), std::string::npos);
  p = jackal();
  p.car.urdf = "models/some.urdf";
  EXPECT_NE(errorOf([&] { p.car.validate("car.json"); }).find("skid_steer"), std::string::npos);
}

}  // namespace
}  // namespace carbench::sim
