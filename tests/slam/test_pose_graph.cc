#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/random.h"
#include "slam/pose_graph.h"
#include "slam/trajectory_metrics.h"
#include "support/config_error.h"
#include "support/test_data.h"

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
  EXPECT_EQ(skipped, 0);
  EXPECT_EQ(g.fixed, std::vector<int>{0});
  ASSERT_EQ(g.poses.size(), 3u);
  ASSERT_EQ(g.edges.size(), 3u);
  EXPECT_TRUE(g.edges[2].loop);
  EXPECT_FALSE(g.edges[0].loop);
  EXPECT_DOUBLE_EQ(g.edges[1].information(0, 2), 2.0);
  EXPECT_DOUBLE_EQ(g.edges[1].information(2, 1), 3.0);
  const PoseGraph back = parseG2o(formatG2o(g), "back.g2o");
  ASSERT_EQ(back.poses.size(), 3u);
  EXPECT_EQ(back.fixed, g.fixed);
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

// g2o's EdgeSE2 error, written independently of pose_graph.cc with homogeneous matrices:
// e = t2v(Z^-1 * X_a^-1 * X_b), and chi2 = sum e^T Omega e.
Eigen::Matrix3d homogeneous(const core::Pose2& p) {
  Eigen::Matrix3d m;
  m << std::cos(p.yaw), -std::sin(p.yaw), p.x, std::sin(p.yaw), std::cos(p.yaw), p.y, 0, 0, 1;
  return m;
}

double g2oChi2(const PoseGraph& g, const std::vector<core::Pose2>& poses) {
  double chi2 = 0.0;
  for (const auto& e : g.edges) {
    const Eigen::Matrix3d d = homogeneous(e.measurement).inverse() * homogeneous(poses[e.from]).inverse() * homogeneous(poses[e.to]);
    const Eigen::Vector3d err(d(0, 2), d(1, 2), std::atan2(d(1, 0), d(0, 0)));
    chi2 += err.dot(e.information * err);
  }
  return chi2;
}

// Three poses, four inconsistent edges whose information is strongly anisotropic in x / y and
// whose measurements turn: the two conventions (error in the measurement's frame, as g2o; or in
// pose i's frame, as Ceres' pose_graph_2d example) then have different optima.
PoseGraph anisotropicGraph() {
  PoseGraph g;
  g.ids = {0, 1, 2};
  g.poses = {{0, 0, 0}, {1.1, 0.2, 0.9}, {1.3, 1.4, 2.0}};
  g.vertices_from_file = true;
  const Eigen::Matrix3d info = Eigen::Vector3d(1e4, 1.0, 50.0).asDiagonal();
  g.edges = {{0, 1, {1.0, 0.0, 1.0}, info, false},
             {1, 2, {1.0, 0.3, 1.2}, info, false},
             {0, 2, {1.0, 1.5, 2.0}, info, true},
             {0, 2, {1.4, 1.1, 2.3}, Eigen::Vector3d(10.0, 1e3, 20.0).asDiagonal(), true}};
  return g;
}

TEST(PoseGraph, CostIsG2osChi2AndHalfOfItForCeres) {
  const PoseGraph g = anisotropicGraph();
  const double chi2 = g2oChi2(g, g.poses);
  EXPECT_NEAR(poseGraphChi2(g), chi2, 1e-9 * chi2);
  EXPECT_NEAR(poseGraphCost(g), 0.5 * chi2, 1e-9 * chi2);
}

TEST(PoseGraph, OptimumIsTheG2oConventionsOptimum) {
  PoseGraph g = anisotropicGraph();
  const auto s = optimizePoseGraph(g, {.initial_guess = "file"});
  ASSERT_TRUE(s.converged) << s.message;
  // The gradient of the independent g2o cost over the free poses vanishes at the optimum.
  const double at_optimum = g2oChi2(g, g.poses);
  for (int i = 1; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      std::vector<core::Pose2> plus = g.poses, minus = g.poses;
      const double h = 1e-6;
      double* p = k == 0 ? &plus[i].x : k == 1 ? &plus[i].y : &plus[i].yaw;
      double* m = k == 0 ? &minus[i].x : k == 1 ? &minus[i].y : &minus[i].yaw;
      *p += h;
      *m -= h;
      EXPECT_NEAR((g2oChi2(g, plus) - g2oChi2(g, minus)) / (2 * h), 0.0, 1e-3) << "pose " << i << " coordinate " << k;
    }
  }
  // The other convention's optimum: the same edges with the error left in pose i's frame, which
  // is this convention with the information rotated into the measurement's frame (M Omega M^T).
  PoseGraph other = anisotropicGraph();
  for (auto& e : other.edges) {
    const Eigen::Matrix3d m = homogeneous({0, 0, e.measurement.yaw}).transpose();  // blockdiag(R_z^T, 1)
    e.information = m * e.information * m.transpose();
  }
  ASSERT_TRUE(optimizePoseGraph(other, {.initial_guess = "file"}).converged);
  const double at_other = g2oChi2(g, other.poses);
  EXPECT_LT(at_optimum, 0.9 * at_other) << "the conventions must differ on this graph for the test to mean anything";
}

TEST(PoseGraph, FixHoldsTheNamedVertices) {
  const std::string text =
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nVERTEX_SE2 2 2 0.5 0\nFIX 2\n"
      "EDGE_SE2 0 1 1 0 0 100 0 0 100 0 100\nEDGE_SE2 1 2 1 0 0 100 0 0 100 0 100\n";
  int skipped = -1;
  PoseGraph g = parseG2o(text, "fix.g2o", &skipped);
  EXPECT_EQ(skipped, 0);
  ASSERT_EQ(g.fixed, std::vector<int>{2});
  for (const char* guess : {"file", "spanning_tree", "lago", "auto"}) {
    PoseGraph h = g;
    ASSERT_TRUE(optimizePoseGraph(h, {.initial_guess = guess}).converged) << guess;
    EXPECT_EQ(h.poses[2].x, 2.0) << guess;
    EXPECT_EQ(h.poses[2].y, 0.5) << guess;
    EXPECT_NEAR(h.poses[0].y, 0.5, 1e-6) << guess << ": pose 0 is free and follows the chain";
  }
  EXPECT_EQ(test_support::errorOf([] { parseG2o("VERTEX_SE2 0 0 0 0\nFIX 7\n", "f.g2o"); }), "f.g2o:2: FIX of unknown vertex 7");
}

// The shipped Manhattan graph: the target is Ceres' pose_graph_2d figure (68.96) or better.
TEST(PoseGraph, M3500ReachesReferenceCost) {
  const std::string file = test_support::sharedDataDir() + "/slam/posegraph/input_M3500_g2o.g2o";
  REQUIRE_DATA(file);
  PoseGraph g = readG2o(file);
  const auto s = optimizePoseGraph(g);
  EXPECT_TRUE(s.converged);
  EXPECT_LE(s.final_cost, 68.96);
}

}  // namespace
}  // namespace carbench::slam
