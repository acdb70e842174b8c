// Projection of a point onto a path by its *segments* (not its vertices), with a search window
// that follows progress so that a self-crossing path (a figure eight) never jumps branches.
#pragma once

#include <cstddef>

#include "core/path.h"

namespace carbench::core {

struct PathProjection {
  std::size_t segment = 0;  // index i of the segment points[i] -> points[i+1]
  double fraction = 0.0;    // 0..1 along that segment
  double s = 0.0;           // m, arc length at the projection
  double x = 0.0, y = 0.0;  // the projected point
  double yaw = 0.0;         // rad, path heading there (interpolated)
  double kappa = 0.0;       // 1/m, curvature there (interpolated)
  double lateral = 0.0;     // m, signed: positive when the point is left of the path
  double distance = 0.0;    // m, unsigned distance to the path
};

// Projects (x, y) onto the segments whose start index lies in [hint - back, hint + ahead]
// (clamped to the path). Pass the previous result's segment as the hint to follow progress;
// pass back = 0, ahead = points.size() to search everything. Requires >= 2 points, or returns
// the single point's projection.
PathProjection projectOntoPath(const Path& path, double x, double y, std::size_t hint, std::size_t back,
                               std::size_t ahead);

// The point at arc length s (clamped to the path), linearly interpolated.
PathPoint interpolateAtS(const Path& path, double s, std::size_t hint = 0);

}  // namespace carbench::core
