# The command line: one file per group of subcommands, registered in commands.cc.
file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(carbench ${app_sources})
target_link_libraries(carbench PRIVATE carbench::batch carbench::scenario carbench::sim carbench::report carbench::render
                                       carbench::io carbench::slam CLI11::CLI11 spdlog::spdlog fmt::fmt)
target_include_directories(carbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
carbench_target_options(carbench)
