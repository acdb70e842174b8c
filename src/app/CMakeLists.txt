# The command line: one file per group of subcommands, registered in commands.cc.
file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(carbench ${app_sources})
target_link_libraries(carbench PRIVATE carbench::batch carbench::scenario carbench::sim CLI11::CLI11 spdlog::spdlog fmt::fmt)
# Optional modules: linked and announced to the sources (CARBENCH_WITH_<MODULE>) when built.
foreach(optional_module report render io slam)
  if(TARGET carbench_${optional_module})
    string(TOUPPER ${optional_module} module_upper)
    target_link_libraries(carbench PRIVATE carbench::${optional_module})
    target_compile_definitions(carbench PRIVATE CARBENCH_WITH_${module_upper}=1)
  endif()
endforeach()
target_include_directories(carbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
carbench_target_options(carbench)
