// The follow camera: behind and above the car, looking along its heading, with the position
// and heading smoothed by a first-order filter so that the picture does not shake with every
// small correction of the car. A pure function of its state and the car pose.
#pragma once

#include "core/se2.h"
#include "render/render_options.h"
#include "render/scene_renderer.h"

namespace carbench::render {

struct FollowState {
  bool initialised = false;
  double x = 0, y = 0, yaw = 0;  // smoothed car pose, m and rad
};

// Advances the filter by `dt_s` towards `car` and returns the camera. The camera looks at a
// point 0.3 m ahead of the smoothed car, from follow_distance_m away at follow_elevation_deg.
FreeCamera followCamera(FollowState& state, const core::Pose2& car, double dt_s, const RenderOptions& options);

}  // namespace carbench::render
