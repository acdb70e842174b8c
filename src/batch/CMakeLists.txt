# Sweeps, shards, merge, gating. Sources are globbed so the pieces can grow independently.
file(GLOB batch_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)  # tune.cc: NLopt's C API (Debian's libnlopt-dev; libnlopt-cxx-dev's config works too)
carbench_add_library(batch
  SOURCES ${batch_sources}
  PUBLIC_DEPS carbench::scenario carbench::core
  PRIVATE_DEPS fmt::fmt Threads::Threads
               $<IF:$<TARGET_EXISTS:NLopt::nlopt_cxx>,NLopt::nlopt_cxx,NLopt::nlopt>)
