// The static geometry of a world seen from above, for plan-view plots.
#pragma once

#include <string>
#include <vector>

#include "report/svg_plot.h"

namespace carbench::report {

// The plan-view footprint of one static geom (welded to the world body): a circle for a
// sphere or an upright cylinder / capsule, otherwise the convex hull of its projection onto
// the floor. Coordinates in the world frame, m.
struct Footprint {
  std::string name;   // the geom's name, or "geom <id>"
  std::string type;   // "box" | "cylinder" | "sphere" | "capsule" | "ellipsoid"
  std::vector<Point> polygon;  // empty for a circle
  Point centre;
  double radius = 0.0;  // > 0 for a circle
  double top_z = 0.0;   // highest point, m (for the tooltip)
  std::string fill;     // the geom's colour as "#rrggbb"
};

// Loads a world MJCF file on its own (sim::loadModelFile), runs mj_forward, and returns the
// footprint of every geom welded to the world body that is a box, cylinder, sphere, capsule
// or ellipsoid and rises above the floor. Planes, height fields and meshes are skipped, and so
// is geom group 1 (reserved for the car). Throws core::ConfigError if the file does not load.
std::vector<Footprint> worldFootprints(const std::string& world_file);

// The footprints as plot shapes (filled with the geom's colour, a darker outline, name and
// height as the tooltip).
std::vector<Shape> footprintShapes(const std::vector<Footprint>& footprints);

}  // namespace carbench::report
