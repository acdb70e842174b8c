#include "estimation/odometry_calibration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <ceres/ceres.h>

#include "core/angles.h"

namespace carbench::estimation {
namespace {

// One window: wheel angle increments at each reference step, and the reference motion.
struct Window {
  std::vector<std::pair<double, double>> steps;  // (d_left, d_right) rad
  core::Pose2 motion;                            // reference pose at the end seen from the start
};

template <class T>
T sincT(const T& x) {
  using std::abs;
  using std::sin;
  if (abs(x) < T(1e-6)) return T(1.0) - x * x / T(6.0);
  return sin(x) / x;
}

struct WindowCost {
  const Window* w;
  double sigma_xy, sigma_yaw;

  template <class T>
  bool operator()(const T* const p, T* residual) const {
    using std::cos;
    using std::sin;
    T x(0.0), y(0.0), yaw(0.0);
    for (const auto& [dl, dr] : w->steps) {
      const T l = p[0] * dl, r = p[1] * dr;
      const T d = (l + r) / T(2.0);
      const T dyaw = (r - l) / p[2];
      const T chord = d * sincT(dyaw / T(2.0));
      const T mid = yaw + dyaw / T(2.0);
      x += chord * cos(mid);
      y += chord * sin(mid);
      yaw += dyaw;
    }
    residual[0] = (x - T(w->motion.x)) / T(sigma_xy);
    residual[1] = (y - T(w->motion.y)) / T(sigma_xy);
    // The window's yaw change is small (well inside +-pi), so no wrap is needed on the Jet.
    residual[2] = (yaw - T(w->motion.yaw)) / T(sigma_yaw);
    return true;
  }
};

// Wheel angles at time t, linearly interpolated (clamped at the ends).
std::pair<double, double> wheelsAt(const std::vector<WheelAngleSample>& w, double t) {
  auto it = std::lower_bound(w.begin(), w.end(), t, [](const WheelAngleSample& s, double x) { return s.t < x; });
  if (it == w.begin()) return {w.front().left, w.front().right};
  if (it == w.end()) return {w.back().left, w.back().right};
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = b.t > a.t ? (t - a.t) / (b.t - a.t) : 1.0;
  return {a.left + f * (b.left - a.left), a.right + f * (b.right - a.right)};
}

// The reference cut into windows of o.window_s, with the wheel increments at each reference
// step; windows with less than o.min_travel_m of nominal wheel travel are dropped. Throws
// when fewer than three are left or the car hardly turned in them.
std::vector<Window> calibrationWindows(const std::vector<WheelAngleSample>& wheels, const std::vector<ReferencePose>& ref,
                                       double nominal_radius_m, const CalibrationOptions& o) {
  // Reference poses inside the encoders' time span only.
  std::vector<ReferencePose> poses;
  for (const auto& p : ref) {
    if (p.t >= wheels.front().t && p.t <= wheels.back().t) poses.push_back(p);
  }
  std::vector<Window> windows;
  double turned = 0.0;
  std::size_t i = 0;
  while (i + 1 < poses.size()) {
    std::size_t j = i;
    while (j + 1 < poses.size() && poses[j + 1].t - poses[i].t <= o.window_s + 1e-9) ++j;
    if (j == i) {
      ++i;
      continue;
    }
    Window w;
    auto prev = wheelsAt(wheels, poses[i].t);
    double travel = 0.0;
    for (std::size_t k = i + 1; k <= j; ++k) {
      const auto cur = wheelsAt(wheels, poses[k].t);
      w.steps.emplace_back(cur.first - prev.first, cur.second - prev.second);
      travel += nominal_radius_m * (std::abs(cur.first - prev.first) + std::abs(cur.second - prev.second)) / 2.0;
      prev = cur;
    }
    w.motion = poses[i].pose.between(poses[j].pose);
    if (travel >= o.min_travel_m) {
      turned += std::abs(w.motion.yaw);
      windows.push_back(std::move(w));
    }
    i = j;
  }
  if (windows.size() < 3) throw std::invalid_argument("calibration: fewer than three windows in which the car moved");
  if (turned < 0.5) throw std::invalid_argument("calibration: the car hardly turned (track width unobservable); drive curves too");
  return windows;
}

ceres::Solver::Summary solve(ceres::Problem& problem, const CalibrationOptions& o) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return summary;
}

// The unweighted residual RMS of the fit at `p`.
void residualRms(const std::vector<Window>& windows, const double* p, CalibrationResult& r) {
  double ss_xy = 0.0, ss_yaw = 0.0;
  for (const auto& w : windows) {
    double res[3];
    WindowCost{&w, 1.0, 1.0}(p, res);
    ss_xy += res[0] * res[0] + res[1] * res[1];
    ss_yaw += res[2] * res[2];
  }
  const double n = static_cast<double>(windows.size());
  r.rms_xy_m = std::sqrt(ss_xy / (2.0 * n));
  r.rms_yaw_rad = std::sqrt(ss_yaw / n);
}

// Ceres' covariance of `p` scaled by the reduced chi-square; left zero when it cannot be
// computed.
void scaledCovariance(ceres::Problem& problem, double* p, const ceres::Solver::Summary& summary, std::size_t windows,
                      CalibrationResult& r) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  ceres::Covariance covariance(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{p, p}};
  if (!covariance.Compute(blocks, &problem)) return;
  double c[9];
  covariance.GetCovarianceBlock(p, p, c);
  const double dof = std::max(1.0, 3.0 * static_cast<double>(windows) - 3.0);
  const double chi2 = 2.0 * summary.final_cost / dof;  // final_cost = 1/2 sum r^2
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) r.covariance(a, b) = c[a * 3 + b] * chi2;
  }
}

}  // namespace

double CalibrationResult::stddev(int i) const { return std::sqrt(std::max(0.0, covariance(i, i))); }

CalibrationResult calibrateOdometry(const std::vector<WheelAngleSample>& wheels, const std::vector<ReferencePose>& ref,
                                    double nominal_radius_m, double nominal_track_m, const CalibrationOptions& o) {
  if (wheels.size() < 2 || ref.size() < 2) throw std::invalid_argument("calibration needs wheel angles and reference poses");
  const std::vector<Window> windows = calibrationWindows(wheels, ref, nominal_radius_m, o);

  double p[3] = {nominal_radius_m, nominal_radius_m, nominal_track_m};
  ceres::Problem problem;
  for (const auto& w : windows) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<WindowCost, 3, 3>(new WindowCost{&w, o.sigma_xy_m, o.sigma_yaw_rad}),
                             nullptr, p);
  }
  const ceres::Solver::Summary summary = solve(problem, o);

  CalibrationResult r;
  r.left_radius_m = p[0];
  r.right_radius_m = p[1];
  r.track_m = p[2];
  r.windows = static_cast<int>(windows.size());
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.report = summary.BriefReport();
  residualRms(windows, p, r);
  scaledCovariance(problem, p, summary, windows.size(), r);
  return r;
}

}  // namespace carbench::estimation
