carbench_add_test(test_render
  SOURCES test_render_options.cc test_overlays.cc test_video.cc
  DEPS carbench::render)

carbench_add_cli_test(render_cli render/render_cli.cmake)
