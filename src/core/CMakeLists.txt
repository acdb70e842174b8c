find_package(PkgConfig REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
carbench_add_library(core
  SOURCES random.cc params.cc path_geometry.cc files.cc map_io.cc tum.cc process.cc
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE_DEPS yaml-cpp PNG::PNG)
