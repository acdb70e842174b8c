#include "planning/waypoint_spline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "core/angles.h"

namespace carbench::planning {
namespace {

// Two waypoints closer than this are the same position.
constexpr double kMinChord = 1e-6;  // m
// Resolution of the arc-length tables (each interval is integrated with 5-point Gauss-Legendre).
constexpr double kTableStep = 0.005;  // m

// Integral of |r'(u)| over [u0, u1], 5-point Gauss-Legendre.
double arcLength(const QuinticCurve& c, double u0, double u1) {
  static constexpr double kNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                       0.9061798459386640};
  static constexpr double kWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                         0.4786286704993665, 0.2369268850561891};
  const double mid = 0.5 * (u0 + u1), half = 0.5 * (u1 - u0);
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) sum += kWeights[i] * c.speed(mid + half * kNodes[i]);
  return sum * half;
}

// (dpsi / 2) / sin(dpsi / 2): the length of the circular arc joining two poses with heading
// change dpsi, per unit of chord.
double arcPerChord(double dpsi) {
  const double h = 0.5 * dpsi;
  return std::abs(h) < 1e-6 ? 1.0 + h * h / 6.0 : h / std::sin(h);
}

}  // namespace

WaypointSpline::WaypointSpline(const std::vector<core::Pose2>& waypoints) {
  const std::size_t n = waypoints.size();
  if (n < 2) throw std::invalid_argument(fmt::format("generateFromWaypoints: needs at least 2 waypoints, got {}", n));
  for (std::size_t i = 0; i < n; ++i) {
    const auto& w = waypoints[i];
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.yaw)) {
      throw std::invalid_argument(fmt::format("generateFromWaypoints: waypoints[{}] is not finite", i));
    }
  }
  // Per leg: chord, heading change and the curvature of the circular arc joining the two poses.
  std::vector<double> chord(n - 1), turn(n - 1), leg_kappa(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    chord[i] = std::hypot(waypoints[i + 1].x - waypoints[i].x, waypoints[i + 1].y - waypoints[i].y);
    if (chord[i] < kMinChord) {
      throw std::invalid_argument(
          fmt::format("generateFromWaypoints: waypoints[{}] is at the same position as waypoints[{}]", i + 1, i));
    }
    // The heading change, with the direction of a half turn (+-pi) taken from the chord: on a
    // circular arc the chord points halfway between the two headings.
    const double chord_yaw = std::atan2(waypoints[i + 1].y - waypoints[i].y, waypoints[i + 1].x - waypoints[i].x);
    const double turn_by_chord = 2.0 * core::angleDiff(chord_yaw, waypoints[i].yaw);
    turn[i] = core::angleDiff(waypoints[i + 1].yaw, waypoints[i].yaw);
    if (std::abs(turn[i]) > 0.5 * core::kPi) {
      const double other = turn[i] - std::copysign(2.0 * core::kPi, turn[i]);
      if (std::abs(other - turn_by_chord) < std::abs(turn[i] - turn_by_chord)) turn[i] = other;
    }
    leg_kappa[i] = 2.0 * std::sin(0.5 * turn[i]) / chord[i];
  }
  waypoint_kappa_.resize(n);
  waypoint_kappa_.front() = leg_kappa.front();
  waypoint_kappa_.back() = leg_kappa.back();
  for (std::size_t i = 1; i + 1 < n; ++i) waypoint_kappa_[i] = 0.5 * (leg_kappa[i - 1] + leg_kappa[i]);

  for (std::size_t i = 0; i + 1 < n; ++i) {
    const auto& a = waypoints[i];
    const auto& b = waypoints[i + 1];
    // Tangent magnitude m = the arc-length estimate of the leg, the same at both ends, so u
    // runs at about unit speed; r'' = kappa m^2 n (no tangential acceleration) then gives
    // curvature kappa at the ends.
    const double m = chord[i] * arcPerChord(turn[i]);
    const Vec2 ta{std::cos(a.yaw), std::sin(a.yaw)}, tb{std::cos(b.yaw), std::sin(b.yaw)};
    const double ka = waypoint_kappa_[i] * m * m, kb = waypoint_kappa_[i + 1] * m * m;
    Leg leg;
    leg.curve = QuinticCurve::hermite({a.x, a.y}, {m * ta.x, m * ta.y}, {-ka * ta.y, ka * ta.x}, {b.x, b.y},
                                      {m * tb.x, m * tb.y}, {-kb * tb.y, kb * tb.x});
    const auto intervals = static_cast<std::size_t>(std::max(64.0, std::ceil(m / kTableStep)));
    leg.cumulative.resize(intervals + 1, 0.0);
    for (std::size_t j = 0; j < intervals; ++j) {
      const double u0 = static_cast<double>(j) / static_cast<double>(intervals);
      const double u1 = static_cast<double>(j + 1) / static_cast<double>(intervals);
      leg.cumulative[j + 1] = leg.cumulative[j] + arcLength(leg.curve, u0, u1);
    }
    legs_.push_back(std::move(leg));
  }
}

double WaypointSpline::length() const {
  double total = 0.0;
  for (const Leg& leg : legs_) total += leg.cumulative.back();
  return total;
}

double WaypointSpline::parameterAt(const Leg& leg, double s) const {
  const auto& c = leg.cumulative;
  const std::size_t intervals = c.size() - 1;
  if (s <= 0.0) return 0.0;
  if (s >= c.back()) return 1.0;
  const auto it = std::upper_bound(c.begin(), c.end(), s);
  const std::size_t j = std::min(static_cast<std::size_t>(it - c.begin()) - 1, intervals - 1);
  const double du = 1.0 / static_cast<double>(intervals);
  const double u0 = static_cast<double>(j) * du;
  const double span = c[j + 1] - c[j];
  double u = u0 + (span > 0.0 ? (s - c[j]) / span : 0.0) * du;
  // Newton on S(u) = s within the interval (a few steps reach round-off).
  for (int k = 0; k < 6; ++k) {
    const double speed = leg.curve.speed(u);
    if (!(speed > 0.0)) break;
    const double f = c[j] + arcLength(leg.curve, u0, u) - s;
    const double next = std::clamp(u - f / speed, u0, u0 + du);
    if (std::abs(next - u) < 1e-15) break;
    u = next;
  }
  return u;
}

core::Path WaypointSpline::sample(double ds) const {
  if (!(ds > 0.0)) throw std::invalid_argument("generateFromWaypoints: ds_m must be > 0");
  core::Path path;
  double s_start = 0.0;
  for (std::size_t i = 0; i < legs_.size(); ++i) {
    const Leg& leg = legs_[i];
    const double length = leg.cumulative.back();
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(length / ds - 1e-9)));
    const bool last_leg = i + 1 == legs_.size();
    for (std::size_t j = 0; j < n + (last_leg ? 1 : 0); ++j) {
      const double s = length * static_cast<double>(j) / static_cast<double>(n);
      const double u = j == 0 ? 0.0 : j == n ? 1.0 : parameterAt(leg, s);
      const Vec2 r = leg.curve.position(u);
      const Vec2 d = leg.curve.firstDerivative(u);
      core::PathPoint p;
      p.x = r.x;
      p.y = r.y;
      p.yaw = core::wrapAngle(std::atan2(d.y, d.x));
      p.s = s_start + s;
      p.kappa = leg.curve.curvature(u);
      if (!std::isfinite(p.kappa)) {
        throw std::invalid_argument(fmt::format(
            "generateFromWaypoints: the curve from waypoints[{}] to waypoints[{}] has a cusp; move or re-orient them", i,
            i + 1));
      }
      path.points.push_back(p);
    }
    s_start += length;
  }
  return path;
}

}  // namespace carbench::planning
