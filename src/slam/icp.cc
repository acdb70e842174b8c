#include "slam/icp.h"

#include <cmath>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "slam/kdtree.h"

namespace carbench::slam {

Points2 scanToPoints(const core::LaserScan& scan, const ScanFilterParams& params, double v_mps, double w_radps,
                     ScanStats* stats) {
  Points2 out;
  out.reserve(scan.ranges.size());
  ScanStats st;
  st.beams = static_cast<int>(scan.ranges.size());
  const double lo = std::max(params.range_min_m, scan.range_min);
  const double hi = scan.range_max > 0.0 ? std::min(params.range_max_m, scan.range_max) : params.range_max_m;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (std::isnan(r)) {
      ++st.non_finite;
      continue;
    }
    // +-inf are REP-117 "no return" / "too close": not points, not errors.
    if (!std::isfinite(r) || r < lo || r > hi) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
    if (params.deskew && scan.time_increment > 0.0 && (v_mps != 0.0 || w_radps != 0.0)) {
      const double tau = static_cast<double>(i) * scan.time_increment;
      const double th = w_radps * tau;
      const double d = v_mps * tau;
      const core::Pose2 motion{d * std::cos(th / 2), d * std::sin(th / 2), th};
      const double c = std::cos(motion.yaw), s = std::sin(motion.yaw);
      p = Eigen::Vector2d(motion.x + c * p.x() - s * p.y(), motion.y + s * p.x() + c * p.y());
    }
    out.push_back(p);
  }
  if (params.voxel_m > 0.0) out = voxelFilter(out, params.voxel_m);
  st.kept = static_cast<int>(out.size());
  if (stats) *stats = st;
  return out;
}

Points2 voxelFilter(const Points2& points, double cell_m) {
  if (cell_m <= 0.0) return points;
  struct Acc {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int n = 0;
  };
  std::unordered_map<std::int64_t, std::size_t> slot;
  std::vector<Acc> acc;
  slot.reserve(points.size() * 2);
  for (const auto& p : points) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / cell_m));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / cell_m));
    const std::int64_t key = (ix << 32) ^ (iy & 0xffffffffLL);
    auto [it, fresh] = slot.try_emplace(key, acc.size());
    if (fresh) acc.emplace_back();
    acc[it->second].sum += p;
    ++acc[it->second].n;
  }
  Points2 out;
  out.reserve(acc.size());
  for (const auto& a : acc) out.push_back(a.sum / a.n);
  return out;
}

Points2 transformPoints(const Points2& points, const core::Pose2& pose) {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  Points2 out;
  out.reserve(points.size());
  for (const auto& p : points) out.emplace_back(pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y());
  return out;
}

struct IcpTarget::Impl {
  explicit Impl(std::vector<double> flat) : tree(std::move(flat), 2) {}
  KdTree tree;
};

IcpTarget::IcpTarget(Points2 points, int normal_neighbours) : points_(std::move(points)) {
  std::vector<double> flat;
  flat.reserve(points_.size() * 2);
  for (const auto& p : points_) {
    flat.push_back(p.x());
    flat.push_back(p.y());
  }
  impl_ = std::make_unique<Impl>(std::move(flat));
  normals_.assign(points_.size(), Eigen::Vector2d::Zero());
  const int k = std::max(3, normal_neighbours);
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
  std::vector<double> d2(static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const int n = impl_->tree.knn(points_[i].data(), k, idx.data(), d2.data());
    if (n < 3) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    int used = 0;
    for (int j = 0; j < n; ++j) {
      if (d2[j] > 0.3 * 0.3) break;  // neighbours across a gap are not the same surface
      mean += points_[idx[j]];
      ++used;
    }
    if (used < 3) continue;
    mean /= used;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int j = 0; j < used; ++j) {
      const Eigen::Vector2d d = points_[idx[j]] - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    // A line: one dominant direction. Scattered neighbourhoods give no reliable normal.
    if (es.eigenvalues()(0) > 0.1 * es.eigenvalues()(1)) continue;
    normals_[i] = es.eigenvectors().col(0);
  }
}

IcpTarget::~IcpTarget() = default;

// The Gauss-Newton normal equations of every source point matched at pose (x, y, th).
IcpTarget::NormalEquations IcpTarget::linearize(const Points2& source, double x, double y, double th,
                                                const IcpParams& params) const {
  NormalEquations ne;
  const double gate2 = params.max_correspondence_m * params.max_correspondence_m;
  const double c = std::cos(th), s = std::sin(th);
  const double k = 0.05;  // Huber weight: a few wrong correspondences must not pull the solution
  for (const auto& p : source) {
    const double qx = x + c * p.x() - s * p.y();
    const double qy = y + s * p.x() + c * p.y();
    const double q[2] = {qx, qy};
    std::uint32_t j;
    double d2;
    if (!impl_->tree.nearest(q, &j, &d2) || d2 > gate2) continue;
    // d(R p)/d(yaw) = (-s px - c py, c px - s py)
    const double dyaw_x = -s * p.x() - c * p.y(), dyaw_y = c * p.x() - s * p.y();
    const Eigen::Vector2d& n = normals_[j];
    if (n.x() != 0.0 || n.y() != 0.0) {
      // On a line: point-to-line, the residual along the normal only.
      const double r = n.x() * (qx - points_[j].x()) + n.y() * (qy - points_[j].y());
      const Eigen::Vector3d J(n.x(), n.y(), n.x() * dyaw_x + n.y() * dyaw_y);
      const double w = std::abs(r) <= k ? 1.0 : k / std::abs(r);
      ne.H += w * J * J.transpose();
      ne.b += w * J * r;
      ne.sse += r * r;
    } else if (params.point_to_point) {
      // Clutter (no line through the neighbours): point-to-point, both axes.
      const double rx = qx - points_[j].x(), ry = qy - points_[j].y();
      const double d = std::hypot(rx, ry);
      const double w = d <= k ? 1.0 : k / d;
      const Eigen::Vector3d Jx(1.0, 0.0, dyaw_x), Jy(0.0, 1.0, dyaw_y);
      ne.H += w * (Jx * Jx.transpose() + Jy * Jy.transpose());
      ne.b += w * (Jx * rx + Jy * ry);
      ne.sse += d * d;
    } else {
      continue;
    }
    ++ne.count;
  }
  return ne;
}

namespace {

// ok, or the reason the match is not trusted.
void judge(IcpResult& res, const IcpParams& params) {
  if (res.correspondences < params.min_correspondences) {
    res.reason = "too few correspondences";
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(res.hessian.topLeftCorner<2, 2>());
  res.degenerate = es.eigenvalues()(0) / res.correspondences < params.degeneracy_ratio;
  if (res.degenerate) {
    res.reason = "degenerate geometry (one translation direction unconstrained)";
  } else if (res.inlier_fraction < params.min_inlier_fraction) {
    res.reason = "too few inliers";
  } else if (res.rmse_m > params.max_rmse_m) {
    res.reason = "large residual";
  } else {
    res.ok = true;
  }
}

}  // namespace

IcpResult IcpTarget::align(const Points2& source, const core::Pose2& guess, const IcpParams& params) const {
  IcpResult res;
  res.pose = guess;
  if (source.empty() || points_.empty()) {
    res.reason = "empty scan";
    return res;
  }
  double x = guess.x, y = guess.y, th = guess.yaw;
  for (int it = 0; it < params.max_iterations; ++it) {
    const NormalEquations ne = linearize(source, x, y, th, params);
    res.iterations = it + 1;
    if (ne.count < params.min_correspondences) break;
    const Eigen::Vector3d delta = -(ne.H + 1e-9 * Eigen::Matrix3d::Identity()).ldlt().solve(ne.b);
    if (!delta.allFinite()) break;
    x += delta(0);
    y += delta(1);
    th += delta(2);
    if (std::hypot(delta(0), delta(1)) < params.translation_eps_m && std::abs(delta(2)) < params.rotation_eps_rad) {
      res.converged = true;
      break;
    }
  }
  const NormalEquations ne = linearize(source, x, y, th, params);
  res.pose = {x, y, core::wrapAngle(th)};
  res.correspondences = ne.count;
  res.inlier_fraction = static_cast<double>(ne.count) / static_cast<double>(source.size());
  res.rmse_m = ne.count > 0 ? std::sqrt(ne.sse / ne.count) : 0.0;
  res.hessian = ne.H;
  judge(res, params);
  return res;
}

}  // namespace carbench::slam
