#include "slam/pose_graph.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <ceres/ceres.h>
#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"

namespace carbench::slam {
namespace {

// Upper-triangular square root of the information: L^T L = Omega.
Eigen::Matrix3d sqrtInformation(const Eigen::Matrix3d& info) {
  Eigen::LLT<Eigen::Matrix3d> llt(info);
  return llt.matrixL().transpose();
}

// The error in the frame of pose a: [R_a^T (t_b - t_a) - t_z; wrap(yaw_b - yaw_a - yaw_z)].
Eigen::Vector3d frameError(const core::Pose2& a, const core::Pose2& b, const core::Pose2& z) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy - z.x, -s * dx + c * dy - z.y, core::wrapAngle(b.yaw - a.yaw - z.yaw)};
}

// blockdiag(R_z^T, 1): takes the error from pose a's frame into the measurement's frame.
Eigen::Matrix3d toMeasurementFrame(const core::Pose2& z) {
  const double c = std::cos(z.yaw), s = std::sin(z.yaw);
  Eigen::Matrix3d m;
  m << c, s, 0, -s, c, 0, 0, 0, 1;
  return m;
}

// g2o's EdgeSE2 error t2v(Z^-1 (X_a^-1 X_b)): the translation in the measurement's frame.
Eigen::Vector3d edgeError(const core::Pose2& a, const core::Pose2& b, const core::Pose2& z) {
  return toMeasurementFrame(z) * frameError(a, b, z);
}

// Analytic SE(2) edge: parameter blocks are [x, y, yaw] of the two poses. The residual is
// L M e_a with e_a the error in pose a's frame and M = toMeasurementFrame(z), a constant, so the
// Jacobians are L M times those of e_a.
class Se2EdgeCost final : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  Se2EdgeCost(const core::Pose2& z, const Eigen::Matrix3d& sqrt_info) : z_(z), l_(sqrt_info * toMeasurementFrame(z)) {}

  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const core::Pose2 a{p[0][0], p[0][1], p[0][2]};
    const core::Pose2 b{p[1][0], p[1][1], p[1][2]};
    const Eigen::Vector3d e = frameError(a, b, z_);
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = l_ * e;
    if (jacobians == nullptr) return true;
    const double c = std::cos(a.yaw), s = std::sin(a.yaw);
    const double dx = b.x - a.x, dy = b.y - a.y;
    if (jacobians[0] != nullptr) {
      Eigen::Matrix3d ja;
      ja << -c, -s, -s * dx + c * dy,
             s, -c, -c * dx - s * dy,
             0, 0, -1;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jacobians[0]);
      j = l_ * ja;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Matrix3d jb;
      jb << c, s, 0,
           -s, c, 0,
            0, 0, 1;
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jacobians[1]);
      j = l_ * jb;
    }
    return true;
  }

 private:
  core::Pose2 z_;
  Eigen::Matrix3d l_;
};

[[noreturn]] void failLine(const std::string& source, int line, const std::string& what) {
  throw core::ConfigError(fmt::format("{}:{}: {}", source, line, what));
}

}  // namespace

namespace {

// What a g2o file says, before vertex ids become indices.
struct G2oLines {
  struct Edge {
    int a, b, line;
    PoseGraphEdge e;
  };
  PoseGraph graph;               // vertices so far, by index
  std::map<int, int> index_of;   // file id -> index
  std::vector<Edge> edges;
  std::vector<std::pair<int, int>> fix;  // (file id, line)
  int skipped = 0;
};

void readVertexLine(std::istringstream& ls, const std::string& source, int line_no, G2oLines* out) {
  int id;
  double x, y, th;
  if (!(ls >> id >> x >> y >> th)) failLine(source, line_no, "VERTEX_SE2 needs: id x y theta");
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(th)) failLine(source, line_no, "non-finite pose");
  if (out->index_of.count(id)) failLine(source, line_no, fmt::format("vertex {} defined twice", id));
  out->index_of[id] = static_cast<int>(out->graph.poses.size());
  out->graph.ids.push_back(id);
  out->graph.poses.push_back({x, y, th});
}

// EDGE_SE2 id1 id2 dx dy dtheta I11 I12 I13 I22 I23 I33 (the information's upper triangle).
void readEdgeLine(std::istringstream& ls, const std::string& source, int line_no, G2oLines* out) {
  G2oLines::Edge r{};
  double v[9];
  if (!(ls >> r.a >> r.b)) failLine(source, line_no, "EDGE_SE2 needs: id1 id2 dx dy dtheta and 6 information values");
  for (double& d : v) {
    if (!(ls >> d)) failLine(source, line_no, "EDGE_SE2 needs: id1 id2 dx dy dtheta and 6 information values");
    if (!std::isfinite(d)) failLine(source, line_no, "non-finite value");
  }
  r.e.measurement = {v[0], v[1], v[2]};
  Eigen::Matrix3d& I = r.e.information;
  I << v[3], v[4], v[5], v[4], v[6], v[7], v[5], v[7], v[8];
  if (Eigen::LLT<Eigen::Matrix3d>(I).info() != Eigen::Success) failLine(source, line_no, "information matrix is not positive definite");
  r.line = line_no;
  out->edges.push_back(r);
}

G2oLines readG2oLines(const std::string& text, const std::string& source) {
  G2oLines out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag) || tag[0] == '#') continue;
    if (tag == "VERTEX_SE2") {
      readVertexLine(ls, source, line_no, &out);
    } else if (tag == "EDGE_SE2") {
      readEdgeLine(ls, source, line_no, &out);
    } else if (tag == "FIX") {
      int id;
      if (!(ls >> id)) failLine(source, line_no, "FIX needs: id [id ...]");
      do out.fix.push_back({id, line_no});
      while (ls >> id);
    } else {
      ++out.skipped;
    }
  }
  return out;
}

}  // namespace

PoseGraph parseG2o(const std::string& text, const std::string& source, int* skipped) {
  G2oLines lines = readG2oLines(text, source);
  PoseGraph& g = lines.graph;
  auto& index_of = lines.index_of;
  g.vertices_from_file = !g.poses.empty();
  for (const auto& r : lines.edges) {
    for (int id : {r.a, r.b}) {
      if (!index_of.count(id)) {
        if (g.vertices_from_file) failLine(source, r.line, fmt::format("edge refers to unknown vertex {}", id));
        index_of[id] = -1;  // assigned below, in id order
      }
    }
  }
  if (!g.vertices_from_file) {
    for (auto& [id, idx] : index_of) {
      idx = static_cast<int>(g.poses.size());
      g.ids.push_back(id);
      g.poses.push_back({});
    }
  }
  for (const auto& [id, fix_line] : lines.fix) {
    if (!index_of.count(id)) failLine(source, fix_line, fmt::format("FIX of unknown vertex {}", id));
    g.fixed.push_back(index_of.at(id));
  }
  for (auto& r : lines.edges) {
    r.e.from = index_of.at(r.a);
    r.e.to = index_of.at(r.b);
    if (r.e.from == r.e.to) failLine(source, r.line, "edge from a vertex to itself");
    r.e.loop = std::abs(r.b - r.a) != 1;
    g.edges.push_back(r.e);
  }
  if (skipped) *skipped = lines.skipped;
  return g;
}

PoseGraph readG2o(const std::string& file, int* skipped) {
  if (core::isFolder(file)) throw core::ConfigError(fmt::format("{}: is a folder, expected a g2o file", file));
  std::ifstream in(file);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot open the pose graph file", file));
  std::stringstream ss;
  ss << in.rdbuf();
  int other = 0;
  PoseGraph g = parseG2o(ss.str(), file, &other);
  if (g.poses.empty()) {
    // An empty file, text that is not g2o, or a 3-D graph (VERTEX_SE3:QUAT): nothing to optimize.
    throw core::ConfigError(fmt::format("{}: no VERTEX_SE2 or EDGE_SE2 line ({} other lines skipped; carbench reads 2-D graphs)", file, other));
  }
  if (skipped) *skipped = other;
  return g;
}

std::string formatG2o(const PoseGraph& graph) {
  std::string out;
  for (std::size_t i = 0; i < graph.poses.size(); ++i) {
    const auto& p = graph.poses[i];
    out += fmt::format("VERTEX_SE2 {} {:.9g} {:.9g} {:.9g}\n", graph.ids.empty() ? static_cast<int>(i) : graph.ids[i],
                       p.x, p.y, p.yaw);
  }
  auto id = [&](int idx) { return graph.ids.empty() ? idx : graph.ids[static_cast<std::size_t>(idx)]; };
  for (int i : graph.fixed) out += fmt::format("FIX {}\n", id(i));
  for (const auto& e : graph.edges) {
    const auto& I = e.information;
    out += fmt::format("EDGE_SE2 {} {} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", id(e.from),
                       id(e.to), e.measurement.x, e.measurement.y, e.measurement.yaw, I(0, 0), I(0, 1), I(0, 2),
                       I(1, 1), I(1, 2), I(2, 2));
  }
  return out;
}

void writeG2o(const PoseGraph& graph, const std::string& file) { core::writeFileAtomic(file, formatG2o(graph)); }

double poseGraphChi2(const PoseGraph& graph) {
  double chi2 = 0.0;
  for (const auto& e : graph.edges) {
    const Eigen::Vector3d err = edgeError(graph.poses[e.from], graph.poses[e.to], e.measurement);
    chi2 += err.dot(e.information * err);
  }
  return chi2;
}

double poseGraphCost(const PoseGraph& graph) { return 0.5 * poseGraphChi2(graph); }

std::vector<core::Pose2> spanningTreeGuess(const PoseGraph& graph) {
  const std::size_t n = graph.poses.size();
  std::vector<core::Pose2> out = graph.poses;
  if (n == 0) return out;
  std::vector<std::vector<std::pair<int, int>>> adj(n);  // (neighbour, edge index)
  for (std::size_t k = 0; k < graph.edges.size(); ++k) {
    adj[graph.edges[k].from].push_back({graph.edges[k].to, static_cast<int>(k)});
    adj[graph.edges[k].to].push_back({graph.edges[k].from, static_cast<int>(k)});
  }
  std::vector<char> done(n, 0);
  auto expand = [&](int from, int k) -> std::pair<int, core::Pose2> {
    const auto& e = graph.edges[static_cast<std::size_t>(k)];
    if (e.from == from) return {e.to, out[from].compose(e.measurement)};
    return {e.from, out[from].compose(e.measurement.inverse())};
  };
  std::deque<int> queue;
  out[0] = graph.poses[0];
  done[0] = 1;
  queue.push_back(0);
  // Breadth-first, preferring odometry edges: a node first reached through an odometry edge
  // accumulates far less error than one reached through a long loop closure.
  for (int pass = 0; pass < 2; ++pass) {
    while (!queue.empty()) {
      const int u = queue.front();
      queue.pop_front();
      for (const auto& [v, k] : adj[u]) {
        if (done[v]) continue;
        if (pass == 0 && graph.edges[k].loop) continue;
        auto [w, pose] = expand(u, k);
        out[w] = pose;
        done[w] = 1;
        queue.push_front(w);  // depth-first along the chain keeps it an odometry walk
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (done[i]) queue.push_back(static_cast<int>(i));
    }
  }
  return out;
}

std::vector<core::Pose2> lagoGuess(const PoseGraph& graph) {
  // LAGO (Carlone et al. 2014): with the orientations known the problem is linear in the
  // positions, and the orientations are linear once each edge's 2 pi ambiguity is fixed from
  // the spanning tree. Both are sparse least-squares solves; pose 0 stays where it is.
  const int n = static_cast<int>(graph.poses.size());
  std::vector<core::Pose2> out = graph.poses;
  if (n < 2) return out;
  const std::vector<core::Pose2> tree = spanningTreeGuess(graph);
  using Sparse = Eigen::SparseMatrix<double>;
  using Triplet = Eigen::Triplet<double>;
  // Orientations: unknowns theta_1 .. theta_{n-1}.
  {
    std::vector<Triplet> t;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n - 1);
    for (const auto& e : graph.edges) {
      const double w = std::max(e.information(2, 2), 1e-12);
      const double k = std::round((tree[e.to].yaw - tree[e.from].yaw - e.measurement.yaw) / (2.0 * core::kPi));
      const double z = e.measurement.yaw + 2.0 * core::kPi * k;  // theta_to - theta_from = z
      const int i = e.from - 1, j = e.to - 1;
      if (i >= 0) t.emplace_back(i, i, w);
      if (j >= 0) t.emplace_back(j, j, w);
      if (i >= 0 && j >= 0) {
        t.emplace_back(i, j, -w);
        t.emplace_back(j, i, -w);
      }
      if (j >= 0) b(j) += w * (z + (i < 0 ? tree[0].yaw : 0.0));
      if (i >= 0) b(i) -= w * (z - (j < 0 ? tree[0].yaw : 0.0));
    }
    Sparse H(n - 1, n - 1);
    H.setFromTriplets(t.begin(), t.end());
    Eigen::SimplicialLDLT<Sparse> solver(H);
    if (solver.info() != Eigen::Success) return tree;
    const Eigen::VectorXd th = solver.solve(b);
    out[0] = tree[0];
    for (int i = 1; i < n; ++i) out[i].yaw = th(i - 1);
  }
  // Positions: t_to - t_from = R(theta_from) z_t, weighted by the translation information
  // rotated from the measurement's frame (g2o's convention) into the world: R(theta_from + z_yaw).
  {
    std::vector<Triplet> t;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * (n - 1));
    const Eigen::Vector2d t0(out[0].x, out[0].y);
    for (const auto& e : graph.edges) {
      const Eigen::Matrix2d R = Eigen::Rotation2Dd(out[e.from].yaw).toRotationMatrix();
      const Eigen::Matrix2d Rm = Eigen::Rotation2Dd(out[e.from].yaw + e.measurement.yaw).toRotationMatrix();
      const Eigen::Matrix2d W = Rm * e.information.topLeftCorner<2, 2>() * Rm.transpose();
      const Eigen::Vector2d z = R * Eigen::Vector2d(e.measurement.x, e.measurement.y);
      const int i = e.from - 1, j = e.to - 1;
      auto addBlock = [&](int r, int col, const Eigen::Matrix2d& m) {
        for (int a = 0; a < 2; ++a)
          for (int bb = 0; bb < 2; ++bb) t.emplace_back(2 * r + a, 2 * col + bb, m(a, bb));
      };
      if (i >= 0) addBlock(i, i, W);
      if (j >= 0) addBlock(j, j, W);
      if (i >= 0 && j >= 0) {
        addBlock(i, j, -W);
        addBlock(j, i, -W);
      }
      if (j >= 0) b.segment<2>(2 * j) += W * (z + (i < 0 ? t0 : Eigen::Vector2d::Zero()));
      if (i >= 0) b.segment<2>(2 * i) -= W * (z - (j < 0 ? t0 : Eigen::Vector2d::Zero()));
    }
    Sparse H(2 * (n - 1), 2 * (n - 1));
    H.setFromTriplets(t.begin(), t.end());
    Eigen::SimplicialLDLT<Sparse> solver(H);
    if (solver.info() != Eigen::Success) return tree;
    const Eigen::VectorXd x = solver.solve(b);
    for (int i = 1; i < n; ++i) {
      out[i].x = x(2 * (i - 1));
      out[i].y = x(2 * (i - 1) + 1);
    }
  }
  for (auto& p : out) p.yaw = core::wrapAngle(p.yaw);
  return out;
}

namespace {

// Moves a computed start rigidly so the first fixed vertex is at its pose in `file`, and puts
// every fixed vertex at its file pose (the guesses already keep pose 0, the default anchor).
void anchorToFixed(const std::vector<int>& fixed, const std::vector<core::Pose2>& file, std::vector<core::Pose2>* poses) {
  if (fixed.empty()) return;
  const int anchor = fixed.front();
  const core::Pose2 move = file[anchor].compose((*poses)[anchor].inverse());
  for (auto& p : *poses) p = move.compose(p);
  for (int i : fixed) (*poses)[i] = file[i];
}

// Sets the graph's poses to the start `options.initial_guess` asks for ("auto": the lowest-cost
// of the file's poses, LAGO and the spanning tree) and returns its name.
std::string chooseStart(PoseGraph& graph, const PoseGraphOptions& options) {
  const std::string guess = options.initial_guess;
  if (guess == "file") return guess;
  std::vector<std::pair<std::string, std::vector<core::Pose2>>> cands;
  if (guess == "auto" || guess == "lago") cands.push_back({"lago", lagoGuess(graph)});
  if (guess == "auto" || guess == "spanning_tree") cands.push_back({"spanning_tree", spanningTreeGuess(graph)});
  const bool file_too = guess == "auto" && graph.vertices_from_file;
  double best = file_too ? poseGraphCost(graph) : 1e300;
  std::string chosen = file_too ? "file" : cands.front().first;
  const std::vector<core::Pose2> original = graph.poses;
  std::vector<core::Pose2> best_poses = original;
  for (auto& [name, poses] : cands) {
    anchorToFixed(graph.fixed, original, &poses);
    graph.poses = poses;
    const double c = poseGraphCost(graph);
    if (c < best) {
      best = c;
      chosen = name;
      best_poses = poses;
    }
  }
  graph.poses = best_poses;
  return chosen;
}

// The loss of a loop-closure edge (nullptr: plain least squares).
ceres::LossFunction* loopLoss(const PoseGraphOptions& options) {
  if (options.loop_loss_scale <= 0.0) return nullptr;
  if (options.loop_loss == "cauchy") return new ceres::CauchyLoss(options.loop_loss_scale);
  return new ceres::HuberLoss(options.loop_loss_scale);
}

}  // namespace

PoseGraphSummary optimizePoseGraph(PoseGraph& graph, const PoseGraphOptions& options) {
  PoseGraphSummary summary;
  const auto t0 = std::chrono::steady_clock::now();
  if (graph.poses.size() < 2 || graph.edges.empty()) {
    summary.converged = true;
    summary.initial_guess = "file";
    summary.initial_cost = summary.final_cost = poseGraphCost(graph);
    return summary;
  }
  summary.initial_guess = chooseStart(graph, options);

  std::vector<std::array<double, 3>> params(graph.poses.size());
  for (std::size_t i = 0; i < graph.poses.size(); ++i) params[i] = {graph.poses[i].x, graph.poses[i].y, graph.poses[i].yaw};
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const auto& e : graph.edges) {
    ceres::LossFunction* loss = e.loop ? loopLoss(options) : nullptr;
    problem.AddResidualBlock(new Se2EdgeCost(e.measurement, sqrtInformation(e.information)), loss,
                             params[e.from].data(), params[e.to].data());
  }
  if (graph.fixed.empty()) problem.SetParameterBlockConstant(params[0].data());
  for (int i : graph.fixed) problem.SetParameterBlockConstant(params[i].data());

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // From a LAGO start the problem is nearly linear: begin with (almost) Gauss-Newton steps.
  so.initial_trust_region_radius = 1e8;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = options.gradient_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.num_threads = options.threads;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary s;
  ceres::Solve(so, &problem, &s);
  for (std::size_t i = 0; i < graph.poses.size(); ++i) {
    graph.poses[i] = {params[i][0], params[i][1], core::wrapAngle(params[i][2])};
  }
  summary.initial_cost = s.initial_cost;
  summary.final_cost = s.final_cost;
  summary.iterations = static_cast<int>(s.iterations.size()) - 1;  // iteration 0 is the start point
  summary.converged = s.termination_type == ceres::CONVERGENCE;
  summary.message = s.message;
  summary.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace carbench::slam
