// The MPC tracker on hand-made paths, without a simulator: convergence from an offset, the
// constraints of every solution, warm start and reset.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>

#include "control/controller.h"
#include "control/mpc.h"
#include "paths.h"

namespace carbench::control {
namespace {

using core::Json;
using testing::sinePath;
using testing::straightPath;

// A unicycle behind a pure delay of `delay_ticks` ticks and a first-order lag tau on v and omega
// (the plant the MPC models), sampled at the control period.
struct LaggedCar {
  core::Pose2 pose;
  double v = 0.0, omega = 0.0, tau, bias = 0.0;  // bias: rad/s added to the yaw rate while moving
  std::deque<VelocityCommand> queue;
  LaggedCar(const core::Pose2& start, int delay_ticks, double tau_s, double bias_radps = 0.0)
      : pose(start), tau(tau_s), bias(bias_radps), queue(static_cast<std::size_t>(delay_ticks)) {}
  void step(const core::Twist& cmd, double dt) {
    queue.push_back({cmd.linear_x, cmd.angular_z});
    const VelocityCommand u = queue.front();
    queue.pop_front();
    const int sub = 10;
    for (int i = 0; i < sub; ++i) {
      const double h = dt / sub, b = 1.0 - std::exp(-h / tau);
      v += b * (u.v - v);
      omega += b * (u.omega + (u.v != 0.0 ? bias : 0.0) - omega);
      pose = predictPose(pose, v, omega, h);
    }
  }
};

struct Trace {
  std::vector<double> lateral, omega_cmd;
  std::vector<MpcSolution> solutions;
};

Trace drive(Mpc& mpc, const core::Path& path, const core::Pose2& start, double duration, int delay_ticks, double tau,
            double bias = 0.0) {
  const double dt = 0.02;
  mpc.setPath(path);
  LaggedCar car(start, delay_ticks, tau, bias);
  core::Twist last;
  Trace tr;
  std::size_t hint = 0;
  for (int k = 0; k < static_cast<int>(duration / dt); ++k) {
    ControllerInput in{k * dt, car.pose, car.v, car.omega, last.linear_x, last.angular_z};
    const core::Twist cmd = mpc.compute(in, dt);
    const auto proj = core::projectOntoPath(path, car.pose.x, car.pose.y, hint, k == 0 ? 0 : 20, 100);
    hint = proj.segment;
    tr.lateral.push_back(proj.lateral);
    tr.omega_cmd.push_back(cmd.angular_z);
    if (!mpc.finished()) tr.solutions.push_back(mpc.lastSolution());
    car.step(cmd, dt);
    last = cmd;
  }
  return tr;
}

TEST(Mpc, ConvergesToStraightLineWithoutOvershoot) {
  MpcParams p;
  p.tracking.delay_s = 0.08;  // 4 ticks of pure delay, modelled
  Mpc mpc(p);
  const auto tr = drive(mpc, straightPath(8.0, 0.4), {0.0, 0.2, 0.0}, 12.0, 4, 0.08);
  double most_negative = 0.0;
  for (const double l : tr.lateral) most_negative = std::min(most_negative, l);
  // Overshoot to the other side at most 2% of the initial 0.2 m.
  EXPECT_GT(most_negative, -0.004);
  // Settled within 5 s to a millimetre.
  for (std::size_t k = 250; k < tr.lateral.size(); ++k) ASSERT_LT(std::abs(tr.lateral[k]), 1e-3) << k;
  RecordProperty("overshoot_mm", std::to_string(-most_negative * 1000));
}

TEST(Mpc, NeverViolatesTheConstraints) {
  // Tight limits and a large offset make the box and rate constraints active for seconds.
  MpcParams p;
  p.tracking.limits.max_angular = 0.8;
  p.tracking.limits.max_angular_accel = 2.0;
  Mpc mpc(p);
  const auto tr = drive(mpc, straightPath(10.0, 0.5), {0.0, -0.5, 0.8}, 14.0, 4, 0.08);
  int constrained = 0;
  for (const auto& s : tr.solutions) {
    ASSERT_FALSE(s.u.empty());
    constrained += s.iterations > 0 ? 1 : 0;
    double prev = s.previous_u;
    for (std::size_t k = 0; k < s.u.size(); ++k) {
      ASSERT_LE(std::abs(s.u[k]), s.u_max[k] + 1e-12);
      ASSERT_LE(std::abs(s.u[k] - prev), s.rate_max + 1e-12);
      prev = s.u[k];
    }
  }
  EXPECT_GT(constrained, 10);  // the constrained solver really ran
  if (std::getenv("MPC_TRACE") != nullptr) {
    for (std::size_t k = 0; k < tr.solutions.size(); k += 10) {
      std::printf("%zu lat %.4f u0 %.3f it %d conv %d\n", k, tr.lateral[k], tr.solutions[k].u[0], tr.solutions[k].iterations, tr.solutions[k].converged);
    }
  }
  for (std::size_t k = 1; k < tr.omega_cmd.size(); ++k) {
    ASSERT_LE(std::abs(tr.omega_cmd[k]), 0.8 + 1e-12);
    ASSERT_LE(std::abs(tr.omega_cmd[k] - tr.omega_cmd[k - 1]), 2.0 * 0.02 + 1e-12);
  }
  // And it still converges once the constraints let go.
  double late = 0.0;
  for (std::size_t k = tr.lateral.size() - 150; k < tr.lateral.size(); ++k) late = std::max(late, std::abs(tr.lateral[k]));
  EXPECT_LT(late, 0.02);
}

TEST(Mpc, ConstrainedSolveMatchesTheUnconstrainedOneWhenInactive) {
  // With the default limits the constraints do not bind on a gentle path started on it: ADMM
  // never runs.
  Mpc mpc;
  const core::Path path = sinePath(6.0, 0.05, 2.0, 0.4);
  const auto tr = drive(mpc, path, {0.0, 0.0, path.points.front().yaw}, 8.0, 4, 0.08);
  for (std::size_t k = 0; k < tr.solutions.size(); ++k) EXPECT_EQ(tr.solutions[k].iterations, 0) << k;
}

TEST(Mpc, DisturbanceEstimateRemovesAYawRateBias) {
  // A 0.1 rad/s yaw-rate bias (a wheel-radius error) leaves a steady offset without the
  // disturbance estimate; with it the offset goes (as with an integrator).
  MpcParams with, without;
  without.disturbance_cutoff_hz = 0.0;
  Mpc a(with), b(without);
  const core::Path path = straightPath(8.0, 0.4);
  const auto ta = drive(a, path, {0.0, 0.0, 0.0}, 14.0, 4, 0.08, 0.1);
  const auto tb = drive(b, path, {0.0, 0.0, 0.0}, 14.0, 4, 0.08, 0.1);
  auto worstAfter = [](const Trace& t, std::size_t k0) {
    double m = 0.0;
    for (std::size_t k = k0; k < t.lateral.size(); ++k) m = std::max(m, std::abs(t.lateral[k]));
    return m;
  };
  EXPECT_GT(worstAfter(tb, 400), 0.004);
  EXPECT_LT(worstAfter(ta, 400), 0.001);
}

TEST(Mpc, ResetReplaysIdentically) {
  Mpc mpc;
  const core::Path path = sinePath(6.0, 0.2, 2.0, 0.5);
  const auto a = drive(mpc, path, {0.0, 0.1, 0.0}, 6.0, 4, 0.08);
  const auto b = drive(mpc, path, {0.0, 0.1, 0.0}, 6.0, 4, 0.08);  // setPath() resets
  ASSERT_EQ(a.omega_cmd.size(), b.omega_cmd.size());
  for (std::size_t k = 0; k < a.omega_cmd.size(); ++k) ASSERT_EQ(a.omega_cmd[k], b.omega_cmd[k]) << k;
}

TEST(Mpc, RegistryNameAndParameters) {
  const Json j = Json::parse(R"({"type": "mpc", "horizon_s": 0.6, "lateral_weight": 1000})");
  auto c = makeController(&j, "x");
  auto* mpc = dynamic_cast<Mpc*>(c.get());
  ASSERT_NE(mpc, nullptr);
  EXPECT_DOUBLE_EQ(mpc->params().horizon_s, 0.6);
  EXPECT_TRUE(mpc->params().tracking.delay_compensation);
  mpc->setPath(straightPath(3.0, 0.4));
  ControllerInput in;
  in.last_cmd_v = 0.4;
  mpc->compute(in, 0.02);
  EXPECT_EQ(mpc->lastSolution().u.size(), 30u);  // 0.6 s at 50 Hz
}

}  // namespace
}  // namespace carbench::control
