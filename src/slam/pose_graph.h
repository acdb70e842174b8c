// 2D pose graphs: SE(2) vertices and relative-pose edges with information matrices, the g2o
// text format (VERTEX_SE2 / EDGE_SE2) and a Ceres optimizer.
//
// Residual of an edge i -> j with measurement z = (x, y, yaw) and information Omega:
//   e = [R_i^T (t_j - t_i) - t_z ; wrap(yaw_j - yaw_i - yaw_z)],  r = L e with L^T L = Omega,
// and the cost is 0.5 * sum ||r||^2 (Ceres' convention, the figure g2o and Ceres print).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/se2.h"

namespace carbench::slam {

struct PoseGraphEdge {
  int from = 0;  // index into PoseGraph::poses
  int to = 0;
  core::Pose2 measurement;  // pose of `to` in the frame of `from`
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // x, y, yaw
  bool loop = false;  // a loop-closure edge (gets the robust loss)
};

struct PoseGraph {
  std::vector<int> ids;             // the file's vertex ids, by index
  std::vector<core::Pose2> poses;   // by index
  std::vector<PoseGraphEdge> edges;
  bool vertices_from_file = false;  // false: the file had edges only; poses were left at zero
};

// Reads a g2o file. Comments (#) and blank lines are skipped; other known g2o tags that are not
// SE(2) (FIX, VERTEX_XY ...) are counted in `*skipped`; a malformed VERTEX_SE2 / EDGE_SE2 line, an
// edge to an unknown vertex when the file has vertices, or a non-finite / non-positive-definite
// information matrix throws core::ConfigError naming the file and line. Edges whose vertex ids
// differ by one are odometry, the rest loop closures.
PoseGraph readG2o(const std::string& file, int* skipped = nullptr);
PoseGraph parseG2o(const std::string& text, const std::string& source, int* skipped = nullptr);
// Writes a g2o file through a temporary file renamed into place.
void writeG2o(const PoseGraph& graph, const std::string& file);
std::string formatG2o(const PoseGraph& graph);

struct PoseGraphOptions {
  // "file": start from the poses as given; "spanning_tree": compose edges outward from pose 0
  // (odometry edges first, then a breadth-first tree over the rest); "lago": linear
  // orientation then position solves (Carlone et al.); "auto": the lowest-cost of all three.
  std::string initial_guess = "auto";
  int max_iterations = 100;
  double function_tolerance = 1e-6;
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  // Huber loss on loop-closure edges (0: none). Scale in units of the whitened residual.
  double loop_huber = 0.0;
  int threads = 1;
};

struct PoseGraphSummary {
  double initial_cost = 0.0;  // of the start point the solver used
  double final_cost = 0.0;
  int iterations = 0;
  double time_ms = 0.0;  // wall clock of the solve (timing only)
  bool converged = false;
  std::string initial_guess;  // the guess used
  std::string message;        // the solver's termination message
};

// The cost of `graph` at its current poses (0.5 * sum of squared whitened residuals).
double poseGraphCost(const PoseGraph& graph);

// Poses from composing edges outward from pose 0 (odometry chain first, then breadth-first).
// Vertices not reached keep their value.
std::vector<core::Pose2> spanningTreeGuess(const PoseGraph& graph);

// LAGO-style linear initialization: orientations from one sparse solve (2 pi ambiguities fixed
// by the spanning tree), then positions from a second.
std::vector<core::Pose2> lagoGuess(const PoseGraph& graph);

// Optimizes the poses of `graph` in place; pose 0 is held fixed. Angles are wrapped to [-pi, pi).
PoseGraphSummary optimizePoseGraph(PoseGraph& graph, const PoseGraphOptions& options = {});

}  // namespace carbench::slam
