// Progress along the path: a self-crossing path never makes the projection jump branches, and
// finished() comes at the end (not at the start of a closed loop).
#include <gtest/gtest.h>

#include <cmath>

#include "control/pid.h"
#include "control/pure_pursuit.h"
#include "control/stanley.h"
#include "paths.h"

namespace carbench::control {
namespace {

using testing::circlePath;
using testing::figureEightPath;
using testing::simulate;
using testing::straightPath;

TEST(Progress, FigureEightNeverJumpsBranches) {
  // Two full eights: the origin is crossed at t = 0, pi, 2 pi, 3 pi (four passes).
  const core::Path path = figureEightPath(1.5, 2, 0.4);
  PurePursuit pp;
  pp.setPath(path);
  double previous_s = 0.0;
  int crossings = 0;
  // Feed poses along the path, slightly off it (1 cm to the left), at every sample.
  for (std::size_t i = 0; i + 1 < path.points.size(); ++i) {
    const auto& p = path.points[i];
    if (p.s > path.length() - 0.15) break;  // the goal tolerance would finish it
    ControllerInput in;
    in.stamp = p.t;
    in.pose = {p.x - 0.01 * std::sin(p.yaw), p.y + 0.01 * std::cos(p.yaw), p.yaw};
    in.v = 0.4;
    in.last_cmd_v = 0.4;
    pp.compute(in, 0.02);
    ASSERT_FALSE(pp.finished()) << "sample " << i;
    const double s = pp.progress().s;
    EXPECT_GE(s, previous_s - 1e-9) << "sample " << i;
    EXPECT_NEAR(s, p.s, 0.02) << "sample " << i << " of " << path.points.size();
    if (std::hypot(p.x, p.y) < 1e-9 && i > 0) {
      ++crossings;
      // An unwindowed projection cannot tell the branches apart here: it takes the first one.
      const auto global = core::projectOntoPath(path, in.pose.x, in.pose.y, 0, 0, path.points.size());
      EXPECT_GT(std::abs(global.s - p.s), 1.0) << "the test would not notice a jump at sample " << i;
    }
    previous_s = s;
  }
  EXPECT_EQ(crossings, 3);
}

TEST(Progress, ClosedLoopFigureEight) {
  const core::Path path = figureEightPath(1.5, 2, 0.4);
  PurePursuit pp;
  const auto run = simulate(pp, path, {0.0, 0.0, path.points.front().yaw}, path.duration() + 10.0, 4);
  ASSERT_GT(run.finished_at, 0.0) << "never finished";
  for (std::size_t i = 1; i < run.progress_s.size(); ++i) {
    EXPECT_GE(run.progress_s[i], run.progress_s[i - 1] - 0.01) << "t " << run.t[i];
    EXPECT_LT(run.progress_s[i] - run.progress_s[i - 1], 0.05) << "t " << run.t[i];
  }
  EXPECT_LT(run.maxAbsLateralAfter(0.0), 0.1);
  EXPECT_NEAR(run.final_pose.x, path.points.back().x, 0.1);
  EXPECT_NEAR(run.final_pose.y, path.points.back().y, 0.1);
}

TEST(Progress, FinishesAtTheEndAndThenCommandsZero) {
  const core::Path path = straightPath(2.0, 0.4);
  PurePursuit pp;
  const auto run = simulate(pp, path, {0.0, 0.0, 0.0}, 15.0, 0);
  ASSERT_GT(run.finished_at, 0.0);
  EXPECT_GT(run.finished_at, 2.0 / 0.4);  // not before the reference time of arrival
  EXPECT_LT(run.finished_at, 9.0);
  EXPECT_NEAR(run.final_pose.x, 2.0, 0.06);
  EXPECT_NEAR(run.final_pose.y, 0.0, 0.01);
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    if (run.t[i] >= run.finished_at) {
      EXPECT_EQ(run.v_cmd[i], 0.0) << run.t[i];
      EXPECT_EQ(run.omega_cmd[i], 0.0) << run.t[i];
    }
  }
  // The speed comes down before the end (end_decel_mps2): the car arrives at min_speed_mps, so
  // the final step to zero is small.
  const auto finish_tick = static_cast<std::size_t>(std::round(run.finished_at / 0.02));
  EXPECT_LE(run.v_cmd[finish_tick - 1], 0.06);
  EXPECT_GT(run.v_cmd[finish_tick - 1], 0.0);
  EXPECT_LT(run.v_cmd[finish_tick - 25], 0.3);  // 0.5 s before: already braking from 0.4 m/s
  EXPECT_LE(pp.progress().s, 2.0 + 1e-9);

  // reset() and setPath() start over.
  pp.reset();
  EXPECT_FALSE(pp.finished());
}

TEST(Progress, FinishesWhenThePathEndIsPassed) {
  const core::Path path = straightPath(1.0, 0.4);
  Stanley st;
  st.setPath(path);
  ControllerInput in;
  in.pose = {0.5, 0.0, 0.0};
  st.compute(in, 0.02);
  EXPECT_FALSE(st.finished());
  in.pose = {1.2, 0.3, 0.0};  // beyond the end, outside the goal tolerance
  const core::Twist t = st.compute(in, 0.02);
  EXPECT_TRUE(st.finished());
  EXPECT_EQ(t.linear_x, 0.0);

  // Also when the last segment has zero length (a repeated last point).
  core::Path repeated = path;
  repeated.points.push_back(repeated.points.back());
  st.setPath(repeated);
  in.pose = {0.5, 0.0, 0.0};
  st.compute(in, 0.02);
  EXPECT_FALSE(st.finished());
  in.pose = {1.1, 0.2, 0.0};
  st.compute(in, 0.02);
  EXPECT_TRUE(st.finished());

  // A path with fewer than two points is finished at once.
  core::Path single;
  single.points.push_back({});
  st.setPath(single);
  EXPECT_TRUE(st.finished());
  st.setPath({});
  EXPECT_TRUE(st.finished());
}

TEST(Progress, ClosedLoopPathDoesNotFinishAtItsStart) {
  // A full circle ends where it starts.
  const core::Path path = circlePath(1.0, 2.0 * core::kPi, 0.4);
  Pid pid;
  const auto run = simulate(pid, path, {0.0, 0.0, 0.0}, 30.0, 0);
  ASSERT_GT(run.finished_at, 0.0);
  EXPECT_GT(run.finished_at, path.duration() - 0.5);
  EXPECT_LT(run.maxAbsLateralAfter(0.0), 0.02);
}

}  // namespace
}  // namespace carbench::control
