#include "slam/pcl_icp.h"

#include <cmath>

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation_2D.h>

namespace carbench::slam {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toCloud(const Points2& pts) {
  auto c = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  c->reserve(pts.size());
  for (const auto& p : pts) c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.0f));
  return c;
}

}  // namespace

PclIcpResult pclIcp(const Points2& source, const Points2& target, const core::Pose2& guess, int max_iterations,
                    double max_correspondence_m) {
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  icp.setTransformationEstimation(
      pcl::make_shared<pcl::registration::TransformationEstimation2D<pcl::PointXYZ, pcl::PointXYZ>>());
  icp.setInputSource(toCloud(source));
  icp.setInputTarget(toCloud(target));
  icp.setMaximumIterations(max_iterations);
  icp.setMaxCorrespondenceDistance(max_correspondence_m);
  icp.setTransformationEpsilon(1e-8);
  Eigen::Matrix4f init = Eigen::Matrix4f::Identity();
  init(0, 0) = static_cast<float>(std::cos(guess.yaw));
  init(0, 1) = static_cast<float>(-std::sin(guess.yaw));
  init(1, 0) = static_cast<float>(std::sin(guess.yaw));
  init(1, 1) = static_cast<float>(std::cos(guess.yaw));
  init(0, 3) = static_cast<float>(guess.x);
  init(1, 3) = static_cast<float>(guess.y);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned, init);
  const Eigen::Matrix4f T = icp.getFinalTransformation();
  PclIcpResult r;
  r.pose = {T(0, 3), T(1, 3), std::atan2(T(1, 0), T(0, 0))};
  r.converged = icp.hasConverged();
  r.fitness = icp.getFitnessScore();
  return r;
}

Points2 pclVoxelFilter(const Points2& points, double cell_m) {
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(toCloud(points));
  const float c = static_cast<float>(cell_m);
  vg.setLeafSize(c, c, 1.0f);
  pcl::PointCloud<pcl::PointXYZ> out;
  vg.filter(out);
  Points2 r;
  r.reserve(out.size());
  for (const auto& p : out) r.emplace_back(p.x, p.y);
  return r;
}

}  // namespace carbench::slam
