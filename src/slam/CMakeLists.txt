# SLAM and localization. MuJoCo-free: links carbench::core plus Ceres, PCL and nanoflann only.
find_package(Ceres 2.1 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree registration filters)
carbench_add_library(slam
  SOURCES pose_graph.cc trajectory_metrics.cc kdtree.cc icp.cc carmen.cc scan_context.cc grid_mapper.cc lidar_slam.cc amcl.cc localization.cc
  PUBLIC_DEPS carbench::core
  PRIVATE_DEPS Ceres::ceres nanoflann::nanoflann fmt::fmt)
