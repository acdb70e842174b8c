// Quintic Hermite splines through waypoints, resampled by arc length (see the top of
// trajectory.h). Internal to the planning module; the public entry point is
// generateFromWaypoints().
#pragma once

#include <vector>

#include "core/path.h"
#include "core/se2.h"
#include "planning/quintic.h"

namespace carbench::planning {

class WaypointSpline {
 public:
  // Throws std::invalid_argument for fewer than 2 waypoints, non-finite values or two
  // consecutive waypoints at the same position.
  explicit WaypointSpline(const std::vector<core::Pose2>& waypoints);

  std::size_t legCount() const { return legs_.size(); }
  const QuinticCurve& leg(std::size_t i) const { return legs_[i].curve; }
  double legLength(std::size_t i) const { return legs_[i].cumulative.back(); }
  double length() const;

  // The curvature (1/m) imposed at waypoint i.
  double waypointCurvature(std::size_t i) const { return waypoint_kappa_[i]; }

  // Samples x, y, yaw, s and kappa with a uniform spacing of at most ds on every leg, every
  // waypoint being a sample (v and t are 0). Throws std::invalid_argument if a leg has a cusp.
  core::Path sample(double ds) const;

 private:
  struct Leg {
    QuinticCurve curve;
    std::vector<double> cumulative;  // m, arc length at u = j / (size - 1)
  };
  // The parameter u of the point at arc length s (m) from the leg's start.
  double parameterAt(const Leg& leg, double s) const;

  std::vector<Leg> legs_;
  std::vector<double> waypoint_kappa_;
};

}  // namespace carbench::planning
