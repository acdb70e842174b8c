add_executable(carbench main.cc commands.cc sim_commands.cc scenario_commands.cc)
target_link_libraries(carbench PRIVATE carbench::scenario carbench::sim CLI11::CLI11 spdlog::spdlog fmt::fmt)
target_include_directories(carbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
carbench_target_options(carbench)
