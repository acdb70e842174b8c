# SLAM and localization. MuJoCo-free: links carbench::core plus Ceres, PCL and nanoflann only.
find_package(Ceres 2.1 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree registration filters)
carbench_add_library(slam
  SOURCES correlative_matcher.cc pose_graph.cc trajectory_metrics.cc reference_relations.cc kdtree.cc icp.cc carmen.cc scan_context.cc grid_mapper.cc lidar_slam.cc amcl.cc localization.cc pcl_icp.cc
  PUBLIC_DEPS carbench::core
  PRIVATE_DEPS Ceres::ceres nanoflann::nanoflann fmt::fmt ${PCL_LIBRARIES})
# PCL's include folders only for the one file that uses PCL (as system headers: their warnings
# are not ours).
list(REMOVE_ITEM PCL_INCLUDE_DIRS /usr/include)
set(pcl_isystem "")
foreach(dir ${PCL_INCLUDE_DIRS})
  list(APPEND pcl_isystem -isystem ${dir})
endforeach()
# GCC 12 flags Eigen SSE loads inside PCL's 2D estimator templates (-Warray-bounds, a known false
# positive in system headers instantiated from here).
set_source_files_properties(pcl_icp.cc PROPERTIES COMPILE_OPTIONS "${pcl_isystem};-Wno-array-bounds")
