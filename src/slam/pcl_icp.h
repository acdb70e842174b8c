// The compared baseline: stock pcl::IterativeClosestPoint with TransformationEstimation2D
// (the target KD-tree rebuilt on every call, as a one-off call to PCL does). Kept in one .cc
// file so that PCL's heavy headers compile once.
#pragma once

#include "slam/icp.h"

namespace carbench::slam {

struct PclIcpResult {
  core::Pose2 pose;
  bool converged = false;
  double fitness = 0.0;  // PCL's mean squared correspondence distance
};

PclIcpResult pclIcp(const Points2& source, const Points2& target, const core::Pose2& guess, int max_iterations = 20,
                    double max_correspondence_m = 0.5);

// PCL's VoxelGrid on a planar cloud (for comparison with voxelFilter()).
Points2 pclVoxelFilter(const Points2& points, double cell_m);

}  // namespace carbench::slam
