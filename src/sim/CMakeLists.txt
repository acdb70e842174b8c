carbench_add_library(sim
  SOURCES car_params.cc mujoco_util.cc world.cc world_map.cc encoders.cc imu.cc jp61.cc lidar.cc driver.cc simulator.cc world_gen.cc car_presets.cc
  PUBLIC_DEPS carbench::core mujoco::mujoco
  PRIVATE_DEPS spdlog::spdlog fmt::fmt)
target_compile_definitions(carbench_sim PRIVATE CARBENCH_DEFAULT_DATA_DIR="${CARBENCH_SOURCE_DIR}")
