#include "slam/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/error.h"
#include "core/tum.h"

namespace carbench::slam {

core::Pose2 alignSe2(const std::vector<core::Pose2>& estimate, const std::vector<core::Pose2>& truth) {
  const std::size_t n = std::min(estimate.size(), truth.size());
  if (n == 0) return {};
  double mex = 0, mey = 0, mtx = 0, mty = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mex += estimate[i].x;
    mey += estimate[i].y;
    mtx += truth[i].x;
    mty += truth[i].y;
  }
  mex /= n; mey /= n; mtx /= n; mty /= n;
  // Cross-covariance terms of the centred point sets give the optimal rotation in closed form.
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ex = estimate[i].x - mex, ey = estimate[i].y - mey;
    const double tx = truth[i].x - mtx, ty = truth[i].y - mty;
    sxx += ex * tx + ey * ty;
    sxy += ex * ty - ey * tx;
  }
  const double th = (n == 1) ? 0.0 : std::atan2(sxy, sxx);
  const double c = std::cos(th), s = std::sin(th);
  return {mtx - (c * mex - s * mey), mty - (s * mex + c * mey), th};
}

double ateRmse(const std::vector<core::Pose2>& estimate, const std::vector<core::Pose2>& truth) {
  const std::size_t n = std::min(estimate.size(), truth.size());
  if (n == 0) return 0.0;
  const core::Pose2 T = alignSe2(estimate, truth);
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const core::Pose2 p = T.compose(estimate[i]);
    sum += (p.x - truth[i].x) * (p.x - truth[i].x) + (p.y - truth[i].y) * (p.y - truth[i].y);
  }
  return std::sqrt(sum / n);
}

RpeResult relativePoseError(const std::vector<core::Pose2>& estimate, const std::vector<core::Pose2>& truth,
                            double delta_m) {
  RpeResult r;
  const std::size_t n = std::min(estimate.size(), truth.size());
  if (n < 2 || delta_m <= 0.0) return r;
  std::vector<double> dist(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) dist[i] = dist[i - 1] + std::hypot(truth[i].x - truth[i - 1].x, truth[i].y - truth[i - 1].y);
  double st = 0.0, sr = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    j = std::max(j, i);
    while (j < n && dist[j] - dist[i] < delta_m) ++j;
    if (j >= n) break;
    const core::Pose2 dt = truth[i].between(truth[j]);
    const core::Pose2 de = estimate[i].between(estimate[j]);
    const core::Pose2 err = dt.between(de);
    const double len = dist[j] - dist[i];
    st += (err.x * err.x + err.y * err.y) / (len * len) * (delta_m * delta_m);
    sr += err.yaw * err.yaw;
    ++r.pairs;
  }
  if (r.pairs > 0) {
    r.trans_rmse_m = std::sqrt(st / r.pairs);
    r.rot_rmse_rad = std::sqrt(sr / r.pairs);
  }
  return r;
}

bool interpolatePose(const std::vector<StampedPose>& traj, double t, core::Pose2* out, double max_gap_s) {
  if (traj.empty() || t < traj.front().t - 1e-9 || t > traj.back().t + 1e-9) return false;
  auto it = std::lower_bound(traj.begin(), traj.end(), t, [](const StampedPose& p, double v) { return p.t < v; });
  if (it == traj.end()) it = traj.end() - 1;
  if (it == traj.begin() || std::abs(it->t - t) < 1e-9) {
    if (std::abs(it->t - t) > max_gap_s) return false;
    *out = it->pose;
    return true;
  }
  const auto& a = *(it - 1);
  const auto& b = *it;
  if (b.t - a.t > max_gap_s) return false;
  const double u = (t - a.t) / (b.t - a.t);
  *out = {a.pose.x + u * (b.pose.x - a.pose.x), a.pose.y + u * (b.pose.y - a.pose.y),
          core::wrapAngle(a.pose.yaw + u * core::angleDiff(b.pose.yaw, a.pose.yaw))};
  return true;
}

RelationError evaluateRelations(const std::vector<StampedPose>& trajectory, const std::vector<Relation>& relations,
                                double max_gap_s) {
  RelationError r;
  std::vector<double> et, er;
  for (const auto& rel : relations) {
    core::Pose2 a, b;
    if (!interpolatePose(trajectory, rel.t1, &a, max_gap_s) || !interpolatePose(trajectory, rel.t2, &b, max_gap_s)) {
      ++r.skipped;
      continue;
    }
    const core::Pose2 err = rel.motion.between(a.between(b));
    et.push_back(std::hypot(err.x, err.y));
    er.push_back(std::abs(err.yaw));
  }
  r.used = static_cast<int>(et.size());
  if (et.empty()) return r;
  auto stats = [](const std::vector<double>& v, double* mean, double* sd, double* sq) {
    double s = 0, s2 = 0;
    for (double x : v) {
      s += x;
      s2 += x * x;
    }
    *mean = s / v.size();
    *sq = s2 / v.size();
    *sd = std::sqrt(std::max(0.0, *sq - *mean * *mean));
  };
  stats(et, &r.trans_mean_m, &r.trans_std_m, &r.trans_sq_mean_m2);
  stats(er, &r.rot_mean_rad, &r.rot_std_rad, &r.rot_sq_mean_rad2);
  return r;
}

std::vector<Relation> relationsFromTruth(const std::vector<StampedPose>& truth, int step, int span) {
  std::vector<Relation> out;
  if (step < 1 || span < 1) return out;
  for (std::size_t i = 0; i + span < truth.size(); i += step) {
    out.push_back({truth[i].t, truth[i + span].t, truth[i].pose.between(truth[i + span].pose)});
  }
  return out;
}

namespace {

std::vector<std::vector<double>> readNumbers(const std::string& file, std::size_t columns, const char* what) {
  std::ifstream in(file);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot open the {} file", file, what));
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string first;
    if (!(ls >> first) || first[0] == '#') continue;
    std::istringstream all(line);
    std::vector<double> v;
    std::string tok;
    while (all >> tok) {
      char* end = nullptr;
      const double d = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(d)) {
        throw core::ConfigError(fmt::format("{}:{}: '{}' is not a finite number", file, line_no, tok));
      }
      v.push_back(d);
    }
    if (v.size() != columns) {
      throw core::ConfigError(fmt::format("{}:{}: expected {} numbers ({}), found {}", file, line_no, columns, what, v.size()));
    }
    rows.push_back(std::move(v));
  }
  return rows;
}

}  // namespace

std::vector<StampedPose> readTum(const std::string& file) {
  std::vector<StampedPose> out;
  for (const auto& v : readNumbers(file, 8, "TUM trajectory: t x y z qx qy qz qw")) {
    // Yaw of the quaternion (the planar part).
    const double yaw = std::atan2(2.0 * (v[7] * v[6] + v[4] * v[5]), 1.0 - 2.0 * (v[5] * v[5] + v[6] * v[6]));
    out.push_back({v[0], {v[1], v[2], yaw}});
  }
  std::stable_sort(out.begin(), out.end(), [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
  return out;
}

std::string formatTum(const std::vector<StampedPose>& traj) {
  std::vector<core::TumPose> poses;
  poses.reserve(traj.size());
  for (const auto& p : traj) {
    const Eigen::Quaterniond yaw(std::cos(p.pose.yaw / 2), 0.0, 0.0, std::sin(p.pose.yaw / 2));
    poses.push_back({p.t, Eigen::Vector3d(p.pose.x, p.pose.y, 0.0), yaw});
  }
  return core::formatTum(poses, {.decimals = 6, .rotation_decimals = 9, .header = true, .planar = true});
}

std::vector<Relation> readRelations(const std::string& file) {
  std::vector<Relation> out;
  for (const auto& v : readNumbers(file, 8, "relations: t1 t2 x y z roll pitch yaw")) out.push_back({v[0], v[1], {v[2], v[3], v[7]}});
  return out;
}

std::string formatRelations(const std::vector<Relation>& relations) {
  std::string out;
  for (const auto& r : relations) {
    out += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} 0 0 0 {:.6f}\n", r.t1, r.t2, r.motion.x, r.motion.y, r.motion.yaw);
  }
  return out;
}

std::string formatLoops(const std::vector<LoopRecord>& loops) {
  std::string out = "# t_from\tt_to\tx\ty\tyaw\trmse_m\tscan_context\n";
  for (const auto& l : loops) {
    out += fmt::format("{:.6f}\t{:.6f}\t{:.6f}\t{:.6f}\t{:.9f}\t{:.6f}\t{}\n", l.t_from, l.t_to, l.measurement.x,
                       l.measurement.y, l.measurement.yaw, l.rmse_m, l.scan_context ? 1 : 0);
  }
  return out;
}

std::vector<LoopRecord> readLoops(const std::string& file) {
  std::vector<LoopRecord> out;
  for (const auto& v : readNumbers(file, 7, "loop closures: t_from t_to x y yaw rmse_m scan_context")) {
    out.push_back({v[0], v[1], {v[2], v[3], v[4]}, v[5], v[6] != 0.0});
  }
  return out;
}

std::vector<core::Pose2> readPoseList(const std::string& file) {
  std::vector<core::Pose2> out;
  for (const auto& v : readNumbers(file, 3, "poses: x y theta")) out.push_back({v[0], v[1], v[2]});
  return out;
}

}  // namespace carbench::slam
