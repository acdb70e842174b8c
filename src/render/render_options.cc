#include "render/render_options.h"

#include <charconv>

#include <fmt/format.h>

#include "core/error.h"

namespace carbench::render {
namespace {

constexpr int kMinSize = 16;
constexpr int kMaxSize = 4096;

bool parseInt(std::string_view s, int& out) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

void parseSize(const std::string& text, int& width, int& height) {
  const auto x = text.find_first_of("xX");
  int w = 0, h = 0;
  if (x == std::string::npos || !parseInt(std::string_view(text).substr(0, x), w) ||
      !parseInt(std::string_view(text).substr(x + 1), h)) {
    throw core::ConfigError(fmt::format("--size {}: expected WIDTHxHEIGHT in pixels, e.g. 1280x720", text));
  }
  width = w;
  height = h;
}

CameraChoice parseCamera(const std::string& text) {
  if (text == "follow") return {CameraMode::kFollow, {}};
  if (text == "top") return {CameraMode::kTop, {}};
  if (text.rfind("fixed:", 0) == 0 && text.size() > 6) return {CameraMode::kFixed, text.substr(6)};
  throw core::ConfigError(fmt::format("--camera {}: expected follow, top or fixed:NAME (a camera in the world file)", text));
}

TextureFilter parseTextureFilter(const std::string& text) {
  if (text == "nearest") return TextureFilter::kNearest;
  if (text == "bilinear") return TextureFilter::kBilinear;
  if (text == "trilinear") return TextureFilter::kTrilinear;
  throw core::ConfigError(fmt::format("--texture-filter {}: expected nearest, bilinear or trilinear", text));
}

std::string cameraText(const CameraChoice& c) {
  switch (c.mode) {
    case CameraMode::kFollow: return "follow";
    case CameraMode::kTop: return "top";
    case CameraMode::kFixed: return "fixed:" + c.name;
  }
  return "?";
}

void validateRenderOptions(const RenderOptions& o) {
  if (o.width < kMinSize || o.width > kMaxSize || o.height < kMinSize || o.height > kMaxSize || o.width % 2 != 0 ||
      o.height % 2 != 0) {
    throw core::ConfigError(fmt::format("--size {}x{}: width and height must be even numbers of pixels in {}..{}",
                                        o.width, o.height, kMinSize, kMaxSize));
  }
  if (o.fps < 1 || o.fps > 120) throw core::ConfigError(fmt::format("--fps {}: must be in 1..120 frames per second", o.fps));
  if (o.frame_time_s < 0) throw core::ConfigError(fmt::format("--frame {}: must be >= 0 s", o.frame_time_s));
  if (o.crf < 0 || o.crf > 51) throw core::ConfigError(fmt::format("--crf {}: must be in 0..51 (lower is better)", o.crf));
  static const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                         "medium",    "slow",      "slower",   "veryslow"};
  bool preset_ok = false;
  for (const char* p : kPresets) preset_ok = preset_ok || o.preset == p;
  if (!preset_ok) {
    throw core::ConfigError(fmt::format(
        "--preset {}: must be one of ultrafast, superfast, veryfast, faster, fast, medium, slow, slower, veryslow",
        o.preset));
  }
  if (o.encoder_threads < 0 || o.encoder_threads > 64) {
    throw core::ConfigError(fmt::format("--encoder-threads {}: must be in 0..64 (0: automatic)", o.encoder_threads));
  }
  if (o.samples < 0 || o.samples > 16) throw core::ConfigError(fmt::format("--samples {}: must be in 0..16", o.samples));
  if (o.shadow_size < 128 || o.shadow_size > 8192) {
    throw core::ConfigError(fmt::format("--shadow-size {}: must be in 128..8192 px", o.shadow_size));
  }
  if (o.camera.mode == CameraMode::kFixed && o.camera.name.empty()) {
    throw core::ConfigError("--camera fixed:NAME: the camera name is empty");
  }
  if (!(o.follow_distance_m >= 0.2 && o.follow_distance_m <= 50)) {
    throw core::ConfigError(fmt::format("--follow-distance {}: must be in 0.2..50 m", o.follow_distance_m));
  }
  if (!(o.follow_elevation_deg >= -89 && o.follow_elevation_deg <= -1)) {
    throw core::ConfigError(fmt::format("--follow-elevation {}: must be in -89..-1 degrees", o.follow_elevation_deg));
  }
  if (!(o.follow_smoothing_s >= 0 && o.follow_smoothing_s <= 10)) {
    throw core::ConfigError(fmt::format("--follow-smoothing {}: must be in 0..10 s", o.follow_smoothing_s));
  }
}

}  // namespace carbench::render
