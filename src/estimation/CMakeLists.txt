# The state estimators. MuJoCo-free: links carbench::core only.
carbench_add_library(estimation
  SOURCES kinematics.cc wheel_odometry.cc complementary_filter.cc sensor_config.cc jp61_fusion.cc planar_ekf.cc
          ekf.cc truth.cc registry.cc
  PUBLIC_DEPS carbench::core)
# Odometry calibration (Ceres least squares): MuJoCo-free as well.
find_package(Ceres 2.1 REQUIRED)
target_sources(carbench_estimation PRIVATE odometry_calibration.cc)
target_link_libraries(carbench_estimation PRIVATE Ceres::ceres)
