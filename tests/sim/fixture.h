// Test fixture under which any MuJoCo warning fails the test (after MuJoCo's test/fixture.h),
// plus small helpers shared by the simulator tests.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/mujoco_util.h"
#include "sim/simulator.h"

namespace carbench::sim::testing {

class MujocoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    installMujocoWarningHandler();
    takeMujocoWarnings();
  }
  void TearDown() override {
    const auto warnings = takeMujocoWarnings();
    for (const auto& w : warnings) ADD_FAILURE() << "MuJoCo warning: " << w;
  }
  // Fails the test if the simulation's mjData counted any warning.
  static void expectNoDataWarnings(const Simulator& s) {
    for (const auto& w : dataWarnings(s.data())) ADD_FAILURE() << "MuJoCo data warning: " << w;
  }
};

// Parameters for tests: the defaults with the sensors a test does not need switched off,
// so each test pays only for what it measures.
inline SimParams quietParams(const std::string& world = "flat") {
  SimParams p;
  p.world.file = world;
  p.lidar.timing.enabled = false;
  return p;
}

// Publishes a constant command at 50 Hz while stepping for `seconds`.
inline void driveFor(Simulator& s, double v, double omega, double seconds) {
  core::PeriodicSchedule cmd(50.0, s.time());
  const core::Nanos end = s.now() + core::toNanos(seconds);
  while (s.now() < end) {
    if (cmd.due(s.now())) {
      cmd.advance();
      s.publish({s.time(), v, omega});
    }
    s.step();
  }
}

}  // namespace carbench::sim::testing
