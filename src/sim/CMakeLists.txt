carbench_add_library(sim
  SOURCES car_params.cc mujoco_util.cc world.cc world_map.cc map_world.cc world_gen.cc barn_files.cc car_presets.cc encoders.cc imu.cc
          jp61.cc lidar.cc ray_caster.cc world_geoms.cc driver.cc simulator.cc static_contact_culling.cc
  PUBLIC_DEPS carbench::core mujoco::mujoco
  PRIVATE_DEPS spdlog::spdlog fmt::fmt)
target_compile_definitions(carbench_sim PRIVATE CARBENCH_DEFAULT_DATA_DIR="${CARBENCH_SOURCE_DIR}")
# URDF cars: urdfdom parses, tinyxml2 reads the <gazebo> tags, assimp converts meshes.
find_package(assimp REQUIRED)
find_package(tinyxml2 REQUIRED)
find_path(URDFDOM_INCLUDE_DIR urdf_parser/urdf_parser.h)
find_library(URDFDOM_MODEL_LIBRARY urdfdom_model REQUIRED)
target_sources(carbench_sim PRIVATE urdf_import.cc)
target_include_directories(carbench_sim SYSTEM PRIVATE ${URDFDOM_INCLUDE_DIR})
target_link_libraries(carbench_sim PRIVATE ${URDFDOM_MODEL_LIBRARY} tinyxml2::tinyxml2 assimp::assimp)
