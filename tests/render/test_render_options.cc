// Render options: every bad value is a ConfigError naming the option and its range.
#include <gtest/gtest.h>

#include "render/render_options.h"
#include "support/config_error.h"

namespace carbench::render {
namespace {

using test_support::errorOf;

TEST(RenderOptions, DefaultsAreValid) { EXPECT_EQ(errorOf([] { validateRenderOptions(RenderOptions{}); }), "(no error)"); }

TEST(RenderOptions, ParsesSizeAndCamera) {
  int w = 0, h = 0;
  parseSize("640x480", w, h);
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_EQ(parseCamera("follow").mode, CameraMode::kFollow);
  EXPECT_EQ(parseCamera("top").mode, CameraMode::kTop);
  const auto fixed = parseCamera("fixed:overhead");
  EXPECT_EQ(fixed.mode, CameraMode::kFixed);
  EXPECT_EQ(fixed.name, "overhead");
  EXPECT_EQ(cameraText(fixed), "fixed:overhead");
  EXPECT_EQ(parseTextureFilter("trilinear"), TextureFilter::kTrilinear);
  EXPECT_NE(errorOf([] { parseTextureFilter("aniso"); }).find("--texture-filter aniso: expected nearest"), std::string::npos);
}

TEST(RenderOptions, BadValuesNameTheOptionAndRange) {
  int w = 0, h = 0;
  EXPECT_NE(errorOf([&] { parseSize("640", w, h); }).find("--size 640: expected WIDTHxHEIGHT"), std::string::npos);
  EXPECT_NE(errorOf([&] { parseSize("ax480", w, h); }).find("--size"), std::string::npos);
  EXPECT_NE(errorOf([] { parseCamera("side"); }).find("--camera side: expected follow, top or fixed:NAME"), std::string::npos);
  auto check = [](auto mutate, const std::string& expected) {
    RenderOptions o;
    mutate(o);
    const std::string e = errorOf([&] { validateRenderOptions(o); });
    EXPECT_NE(e.find(expected), std::string::npos) << e;
  };
  check([](RenderOptions& o) { o.width = 100000; o.height = 100000; }, "--size 100000x100000: width and height must be even numbers of pixels in 16..4096");
  check([](RenderOptions& o) { o.width = 161; }, "--size 161x720");
  check([](RenderOptions& o) { o.height = 0; }, "--size 1280x0");
  check([](RenderOptions& o) { o.fps = 0; }, "--fps 0: must be in 1..120");
  check([](RenderOptions& o) { o.fps = 1000; }, "--fps 1000");
  check([](RenderOptions& o) { o.crf = 52; }, "--crf 52: must be in 0..51");
  check([](RenderOptions& o) { o.preset = "warp"; }, "--preset warp: must be one of ultrafast");
  check([](RenderOptions& o) { o.samples = 32; }, "--samples 32: must be in 0..16");
  check([](RenderOptions& o) { o.shadow_size = 10; }, "--shadow-size 10");
  check([](RenderOptions& o) { o.encoder_threads = -1; }, "--encoder-threads -1");
  check([](RenderOptions& o) { o.follow_distance_m = 0; }, "--follow-distance 0: must be in 0.2..50 m");
  check([](RenderOptions& o) { o.follow_elevation_deg = 10; }, "--follow-elevation 10");
  check([](RenderOptions& o) { o.follow_smoothing_s = -1; }, "--follow-smoothing -1");
  check([](RenderOptions& o) { o.frame_time_s = -1; }, "--frame -1");
}

}  // namespace
}  // namespace carbench::render
