# Sweeps, shards, merge, gating. Sources are globbed so the pieces can grow independently.
file(GLOB batch_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
find_package(Threads REQUIRED)
carbench_add_library(batch
  SOURCES ${batch_sources}
  PUBLIC_DEPS carbench::scenario carbench::core
  PRIVATE_DEPS fmt::fmt Threads::Threads)
