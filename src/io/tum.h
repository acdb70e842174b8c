// Trajectory export in the TUM RGB-D format that the evo tool reads (written by core/tum.h):
// every number with 9 decimals, unit quaternions.
#pragma once

#include <string>
#include <vector>

#include "core/tum.h"
#include "scenario/runner.h"

namespace carbench::io {

using TumPose = core::TumPose;

// The TUM lines of `poses`, each orientation normalized.
std::string tumText(const std::vector<TumPose>& poses);
// Writes through a temporary file renamed into place.
void writeTum(const std::string& file, const std::vector<TumPose>& poses);
// Every pose of a nav_msgs/Odometry topic, stamped with the message header stamp.
std::vector<TumPose> tumFromBag(const std::string& bag, const std::string& topic);
// The truth (estimate = false) or the estimate of a scored run's trajectory rows.
std::vector<TumPose> tumFromTrajectory(const std::vector<scenario::TrajectoryRow>& rows, bool estimate);

}  // namespace carbench::io
