// Hand-made 2D worlds (line segments) and ray-cast scans for the SLAM tests.
#pragma once

#include <vector>

#include "core/angles.h"
#include "core/messages.h"

namespace carbench::slam::test {

struct Segment {
  double x0, y0, x1, y1;
};

// A rectangular room with a few inner walls: rich geometry in every direction.
std::vector<Segment> roomWorld();
// Two long parallel walls: translation along x is unconstrained.
std::vector<Segment> corridorWorld();
// A square loop corridor (outer square 10 m, inner block 6 m), closed-loop driving.
std::vector<Segment> loopWorld();

// A 360-beam scan (or `beams` over `fov`) from `pose`; misses are +inf.
core::LaserScan castScan(const std::vector<Segment>& world, const core::Pose2& pose, int beams = 360,
                         double fov = 2.0 * core::kPi, double max_range = 12.0);

}  // namespace carbench::slam::test
