// Hand-made reference paths and a kinematic unicycle for the control tests (no simulator).
#pragma once

#include <cmath>
#include <deque>
#include <utility>
#include <vector>

#include "control/control_laws.h"
#include "control/controller.h"
#include "control/limiter.h"
#include "core/angles.h"
#include "core/path.h"
#include "core/path_geometry.h"

namespace carbench::control::testing {

// A path through the given points at constant speed v: arc length from the chords, heading and
// curvature from central differences.
inline core::Path pathFromPoints(const std::vector<std::pair<double, double>>& xy, double v) {
  core::Path path;
  const std::size_t n = xy.size();
  path.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& p = path.points[i];
    p.x = xy[i].first;
    p.y = xy[i].second;
    p.s = i == 0 ? 0.0 : path.points[i - 1].s + std::hypot(p.x - path.points[i - 1].x, p.y - path.points[i - 1].y);
    p.v = v;
    p.t = p.s / v;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 == n ? n - 1 : i + 1;
    path.points[i].yaw = std::atan2(xy[b].second - xy[a].second, xy[b].first - xy[a].first);
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const auto& a = path.points[i - 1];
    const auto& b = path.points[i + 1];
    path.points[i].kappa = core::angleDiff(b.yaw, a.yaw) / (b.s - a.s);
  }
  if (n >= 3) {
    path.points.front().kappa = path.points[1].kappa;
    path.points.back().kappa = path.points[n - 2].kappa;
  }
  return path;
}

// A straight line from the origin along +x.
inline core::Path straightPath(double length, double v, double ds = 0.05) {
  std::vector<std::pair<double, double>> xy;
  const int n = static_cast<int>(std::round(length / ds));
  for (int i = 0; i <= n; ++i) xy.emplace_back(i * ds, 0.0);
  return pathFromPoints(xy, v);
}

// A counter-clockwise circle of radius r through the origin, heading +x there (centre (0, r)),
// over `angle` radians.
inline core::Path circlePath(double r, double angle, double v, double ds = 0.05) {
  std::vector<std::pair<double, double>> xy;
  const int n = static_cast<int>(std::round(angle * r / ds));
  for (int i = 0; i <= n; ++i) {
    const double a = angle * i / n;
    xy.emplace_back(r * std::sin(a), r - r * std::cos(a));
  }
  core::Path p = pathFromPoints(xy, v);
  for (auto& q : p.points) q.kappa = 1.0 / r;  // exact
  return p;
}

// y = amplitude * sin(2 pi x / wavelength) for x in [0, length].
inline core::Path sinePath(double length, double amplitude, double wavelength, double v, double dx = 0.02) {
  std::vector<std::pair<double, double>> xy;
  const int n = static_cast<int>(std::round(length / dx));
  for (int i = 0; i <= n; ++i) {
    const double x = i * dx;
    xy.emplace_back(x, amplitude * std::sin(2.0 * core::kPi * x / wavelength));
  }
  return pathFromPoints(xy, v);
}

// A figure eight (lemniscate of Gerono, x = a sin t, y = a sin t cos t) starting at the
// crossing, heading up and to the right, over `loops` full eights; it crosses itself at the
// origin at t = 0, pi, 2 pi, ...
inline core::Path figureEightPath(double a, int loops, double v, int samples_per_eight = 400) {
  std::vector<std::pair<double, double>> xy;
  const int n = samples_per_eight * loops;
  for (int i = 0; i <= n; ++i) {
    const double t = 2.0 * core::kPi * loops * i / n;
    xy.emplace_back(a * std::sin(t), a * std::sin(t) * std::cos(t));
  }
  return pathFromPoints(xy, v);
}

// A unicycle that executes velocity commands after a pure delay of `delay_ticks` control ticks.
struct Unicycle {
  core::Pose2 pose;
  double v = 0.0;
  double omega = 0.0;
  double omega_bias = 0.0;  // rad/s added to every yaw rate (like a wheel-radius calibration error)
  std::deque<VelocityCommand> queue;

  Unicycle(const core::Pose2& start, int delay_ticks, double bias = 0.0)
      : pose(start), omega_bias(bias), queue(static_cast<std::size_t>(delay_ticks)) {}

  void step(const core::Twist& cmd, double dt) {
    queue.push_back({cmd.linear_x, cmd.angular_z});
    const VelocityCommand applied = queue.front();
    queue.pop_front();
    v = applied.v;
    omega = applied.omega + (applied.v != 0.0 ? omega_bias : 0.0);
    pose = predictPose(pose, v, omega, dt);  // exact for a zero-order hold
  }
};

struct Run {
  std::vector<double> t;
  std::vector<double> lateral;  // m, of the true pose, from an independent windowed projection
  std::vector<double> v_cmd;
  std::vector<double> omega_cmd;
  std::vector<double> progress_s;  // the controller's own progress
  double finished_at = -1.0;
  core::Pose2 final_pose;

  double maxAbsLateralAfter(double t0) const {
    double m = 0.0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= t0) m = std::max(m, std::abs(lateral[i]));
    }
    return m;
  }
  double rmsLateralAfter(double t0) const {
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= t0) {
        sum += lateral[i] * lateral[i];
        ++n;
      }
    }
    return n > 0 ? std::sqrt(sum / n) : 0.0;
  }
};

// Closed loop at dt without a simulator: the controller sees the true pose and twist.
template <class C>
Run simulate(C& controller, const core::Path& path, const core::Pose2& start, double duration, int delay_ticks,
             double dt = 0.02, double omega_bias = 0.0) {
  controller.setPath(path);
  Unicycle car(start, delay_ticks, omega_bias);
  Run run;
  core::Twist last;
  std::size_t hint = 0;
  bool first = true;
  const int steps = static_cast<int>(std::round(duration / dt));
  for (int k = 0; k < steps; ++k) {
    ControllerInput in;
    in.stamp = k * dt;
    in.pose = car.pose;
    in.v = car.v;
    in.omega = car.omega;
    in.last_cmd_v = last.linear_x;
    in.last_cmd_omega = last.angular_z;
    const core::Twist cmd = controller.compute(in, dt);
    if (controller.finished() && run.finished_at < 0.0) run.finished_at = in.stamp;
    const auto proj = core::projectOntoPath(path, car.pose.x, car.pose.y, hint, first ? 0 : 20, 100);
    hint = proj.segment;
    first = false;
    run.t.push_back(in.stamp);
    run.lateral.push_back(proj.lateral);
    run.v_cmd.push_back(cmd.linear_x);
    run.omega_cmd.push_back(cmd.angular_z);
    if constexpr (requires { controller.progress(); }) run.progress_s.push_back(controller.progress().s);
    car.step(cmd, dt);
    last = cmd;
  }
  run.final_pose = car.pose;
  return run;
}

}  // namespace carbench::control::testing
