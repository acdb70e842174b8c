# carbench_target_options(TARGET): the one place that sets the language standard,
# warnings and sanitizers for every carbench target.
function(carbench_target_options target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  if(CARBENCH_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# carbench_add_library(NAME SOURCES src... PUBLIC_DEPS target... PRIVATE_DEPS target...): the module
# library carbench_NAME (static, headers beside the sources under src/) with the alias carbench::NAME,
# built with carbench_target_options(). The robot-stack modules (estimation, slam, planning,
# control) list only carbench::core and header-only or math libraries as PUBLIC_DEPS: they never
# link MuJoCo.
function(carbench_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(carbench_${name} ${ARG_SOURCES})
  add_library(carbench::${name} ALIAS carbench_${name})
  target_include_directories(carbench_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(carbench_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  carbench_target_options(carbench_${name})
endfunction()
