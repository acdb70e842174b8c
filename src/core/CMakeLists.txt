carbench_add_library(core
  SOURCES random.cc params.cc path_geometry.cc
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt)
