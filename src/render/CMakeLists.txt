# Off-screen rendering (OSMesa) and video encoding (libavcodec/libavformat/libswscale). Required:
# Debian's libosmesa6-dev and libav*-dev (scripts/install-deps.sh); pkg-config names what is missing.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)
find_package(Threads REQUIRED)
carbench_add_library(render
  SOURCES render_options.cc gl_context.cc scene_renderer.cc overlays.cc follow_camera.cc frame_sink.cc scan_pose.cc video_recorder.cc
          render_run.cc
  PUBLIC_DEPS carbench::scenario mujoco::mujoco
  PRIVATE_DEPS PkgConfig::OSMESA PkgConfig::FFMPEG Threads::Threads fmt::fmt)
