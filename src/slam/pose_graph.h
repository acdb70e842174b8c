// 2D pose graphs: SE(2) vertices and relative-pose edges with information matrices, the g2o
// text format (VERTEX_SE2 / EDGE_SE2) and a Ceres optimizer.
//
// The error of an edge i -> j with measurement Z = (x, y, yaw) and information Omega is g2o's
// (EdgeSE2::computeError): e = t2v(Z^-1 (X_i^-1 X_j)), i.e.
//   e = [R_z^T (R_i^T (t_j - t_i) - t_z) ; wrap(yaw_j - yaw_i - yaw_z)],
// the translation in the *measurement's* frame, where Omega applies. (The Ceres pose_graph_2d
// example leaves it in pose i's frame; the two agree only for isotropic translation information.)
// Two figures of the same sum: g2o's chi2 = sum e^T Omega e, and Ceres' cost = 0.5 * chi2.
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
  std::vector<int> fixed;           // indices held fixed (g2o FIX lines); none: pose 0
};

// Reads a g2o file. Comments (#) and blank lines are skipped; `FIX id ...` holds those vertices
// fixed; other g2o tags that are not SE(2) (VERTEX_XY, EDGE_SE2_XY ...) are counted in `*skipped`; a malformed VERTEX_SE2 / EDGE_SE2 line, an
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
  // Robust loss on loop-closure edges, scale in units of the whitened residual (0: none).
  // "huber" grows linearly past the scale; "cauchy" levels off, so a wrong closure's pull fades.
  std::string loop_loss = "huber";
  double loop_loss_scale = 0.0;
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

// At the graph's current poses: g2o's chi2 (sum e^T Omega e) and Ceres' cost (0.5 * chi2).
double poseGraphChi2(const PoseGraph& graph);
double poseGraphCost(const PoseGraph& graph);

// Poses from composing edges outward from pose 0 (odometry chain first, then breadth-first).
// Vertices not reached keep their value.
std::vector<core::Pose2> spanningTreeGuess(const PoseGraph& graph);

// LAGO-style linear initialization: orientations from one sparse solve (2 pi ambiguities fixed
// by the spanning tree), then positions from a second.
std::vector<core::Pose2> lagoGuess(const PoseGraph& graph);

// Optimizes the poses of `graph` in place; the FIX vertices (pose 0 when there are none) are held
// where the file has them (a computed start is moved rigidly onto the first). Angles are wrapped
// to [-pi, pi).
PoseGraphSummary optimizePoseGraph(PoseGraph& graph, const PoseGraphOptions& options = {});

}  // namespace carbench::slam
