#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/random.h"
#include "slam/pose_graph.h"
#include "slam/trajectory_metrics.h"
#include "support/config_error.h"

namespace carbench::slam {
namespace {

// A 4 x 4 m square loop driven twice, odometry edges with noise plus one loop edge per lap.
TEST(PoseGraph, RecoversSquareLoopFromNoisyEdges) {
  std::vector<core::Pose2> truth;
  for (int lap = 0; lap < 2; ++lap) {
    for (int side = 0; side < 4; ++side) {
      for (int k = 0; k < 4; ++k) {
        const double yaw = side * core::kPi / 2;
        const double corner[4][2] = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
        truth.push_back({corner[side][0] + k * std::cos(yaw), corner[side][1] + k * std::sin(yaw), core::wrapAngle(yaw)});
      }
    }
  }
  core::RandomStream rng(7, "pose_graph_test");
  PoseGraph g;
  core::Pose2 dead = truth[0];
  for (std::size_t i = 0; i < truth.size(); ++i) {
    g.ids.push_back(static_cast<int>(i));
    if (i > 0) {
      core::Pose2 z = truth[i - 1].between(truth[i]);
      z.x += rng.normal(0, 0.05);
      z.y += rng.normal(0, 0.05);
      z.yaw += rng.normal(0, 0.03);
      dead = dead.compose(z);
      PoseGraphEdge e{static_cast<int>(i - 1), static_cast<int>(i), z, Eigen::Vector3d(400, 400, 1000).asDiagonal(), false};
      g.edges.push_back(e);
    }
    g.poses.push_back(dead);
  }
  for (std::size_t i = 16; i < truth.size(); ++i) {
    g.edges.push_back({static_cast<int>(i - 16), static_cast<int>(i), truth[i - 16].between(truth[i]),
                       Eigen::Vector3d(1e4, 1e4, 1e4).asDiagonal(), true});
  }
  g.vertices_from_file = true;
  const double before = ateRmse(g.poses, truth);
  const auto s = optimizePoseGraph(g);
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_DOUBLE_EQ(g.poses[0].x, truth[0].x);  // pose 0 held fixed
  const double after = ateRmse(g.poses, truth);
  EXPECT_LT(after, 0.1);
  EXPECT_LT(after, before);
}

TEST(PoseGraph, G2oRoundTrip) {
  const std::string text =
      "# a comment\n"
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1.5 0.1 0.2\nVERTEX_SE2 2 2.5 1 1.4\n"
      "FIX 0\n"
      "EDGE_SE2 0 1 1.5 0.1 0.2 100 0 0 100 0 400\n"
      "EDGE_SE2 1 2 1.0 0.8 1.2 50 1 2 60 3 300\n"
      "EDGE_SE2 0 2 2.5 1 1.4 10 0 0 10 0 10\n";
  int skipped = 0;
  const PoseGraph g = parseG2o(text, "mem.g2o", &skipped);
  EXPECT_EQ(skipped, 1);
  ASSERT_EQ(g.poses.size(), 3u);
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_TRUE(g.edges[2].loop);
  EXPECT_FALSE(g.edges[0].loop);
  EXPECT_DOUBLE_EQ(g.edges[1].information(0, 2), 2.0);
  EXPECT_DOUBLE_EQ(g.edges[1].information(2, 1), 3.0);
  const PoseGraph back = parseG2o(formatG2o(g), "back.g2o");
  ASSERT_EQ(back.poses.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(back.poses[i].yaw, g.poses[i].yaw, 1e-9);
    EXPECT_NEAR(back.poses[i].x, g.poses[i].x, 1e-9);
  }
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(back.edges[i].information.isApprox(g.edges[i].information));
  EXPECT_NEAR(poseGraphCost(back), poseGraphCost(g), 1e-9);
}

TEST(PoseGraph, MalformedG2oNamesTheLine) {
  const auto expectError = [](const std::string& text, const std::string& needle) {
    const std::string e = test_support::errorOf([&] { parseG2o(text, "bad.g2o"); });
    EXPECT_NE(e.find(needle), std::string::npos) << text << ": " << e;
  };
  expectError("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 x 0 0\n", "bad.g2o:2");
  expectError("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0\n", "bad.g2o:3");
  expectError("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 5 1 0 0 1 0 0 1 0 1\n", "unknown vertex 5");
  expectError("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0 0 0\nEDGE_SE2 0 1 1 0 0 -1 0 0 1 0 1\n", "positive definite");
  expectError("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 0 0 0\n", "defined twice");
  EXPECT_THROW(readG2o("/nonexistent/file.g2o"), core::ConfigError);
}

TEST(PoseGraph, EdgesOnlyFileGetsSpanningTreeGuess) {
  const PoseGraph g = parseG2o("EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 1.5707963 1 0 0 1 0 1\n", "e.g2o");
  EXPECT_FALSE(g.vertices_from_file);
  const auto p = spanningTreeGuess(g);
  EXPECT_NEAR(p[2].x, 2.0, 1e-9);
  EXPECT_NEAR(p[2].yaw, 1.5707963, 1e-9);
}

// The shipped Manhattan graph: the target is Ceres' pose_graph_2d figure (68.96) or better.
TEST(PoseGraph, M3500ReachesReferenceCost) {
  const std::string file = std::string(CARBENCH_SLAM_DATA_DIR) + "/posegraph/input_M3500_g2o.g2o";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not present";
  PoseGraph g = readG2o(file);
  const auto s = optimizePoseGraph(g);
  EXPECT_TRUE(s.converged);
  EXPECT_LE(s.final_cost, 68.96);
}

}  // namespace
}  // namespace carbench::slam
