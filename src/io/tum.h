// Trajectory export in the TUM RGB-D format that the evo tool reads (written by core/tum.h):
// every number with 9 decimals. One convention for every file carbench writes here: planar
// poses, z = 0 and a yaw-only quaternion (qx = qy = 0), the truth as well as the estimates (the
// truth's axle height and its roll / pitch on rough ground are dropped), so evo's APE without
// alignment between any two files is the planar position error the run scores.
#pragma once

#include <string>
#include <vector>

#include "core/tum.h"
#include "scenario/runner.h"

namespace carbench::io {

using TumPose = core::TumPose;

// The TUM lines of `poses`, each projected onto the plane (z = 0, the yaw of its orientation).
std::string tumText(const std::vector<TumPose>& poses);
// Writes through a temporary file renamed into place.
void writeTum(const std::string& file, const std::vector<TumPose>& poses);
// Every pose of a nav_msgs/Odometry or geometry_msgs/PoseWithCovarianceStamped topic, stamped
// with the message header stamp.
std::vector<TumPose> tumFromBag(const std::string& bag, const std::string& topic);
// The truth (estimate = false) or the estimate of a scored run's trajectory rows.
std::vector<TumPose> tumFromTrajectory(const std::vector<scenario::TrajectoryRow>& rows, bool estimate);

}  // namespace carbench::io
