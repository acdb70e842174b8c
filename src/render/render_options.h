// What a video looks like and how it is encoded: size, frame rate, camera, quality, render
// effects and which overlays are drawn. Plain struct with defaults; validateRenderOptions()
// checks every field and throws core::ConfigError naming the command-line option and its
// allowed range. None of these options changes the run: they only change the pictures.
#pragma once

#include <string>

namespace carbench::render {

enum class CameraMode { kFollow, kTop, kFixed };

struct CameraChoice {
  CameraMode mode = CameraMode::kFollow;
  std::string name;  // kFixed: a camera in the world/model file
};

struct OverlayOptions {
  bool path = true;       // the reference path (green line on the floor)
  bool truth = true;      // the true trajectory so far (blue)
  bool estimate = true;   // the estimated trajectory so far (orange), mapped map -> odom
  bool lidar = true;      // the last delivered scan: beams from the lidar to each hit, and the hits
  bool lookahead = true;  // the controller's lookahead point (magenta ball)
  bool text = true;       // time, speed, lateral error, scenario name (top left)
};

// How textures (the checkered floor) are sampled. MuJoCo's own choice is trilinear; nearest
// keeps a checker sharp and costs about a quarter less CPU per 720p frame in llvmpipe.
enum class TextureFilter { kNearest, kBilinear, kTrilinear };
TextureFilter parseTextureFilter(const std::string& text);  // nearest | bilinear | trilinear

enum class OutputFormat { kMp4, kPngSequence, kPngFrame };

struct RenderOptions {
  int width = 1280;   // px, even, 16..4096 (H.264 yuv420p needs even sizes)
  int height = 720;   // px, even, 16..4096
  int fps = 30;       // frames per second of simulated time, 1..120
  CameraChoice camera;
  OutputFormat format = OutputFormat::kMp4;
  double frame_time_s = 0.0;  // kPngFrame: simulated time of the snapshot, s, >= 0
  // Encoder (kMp4).
  std::string codec = "libx264";  // an H.264 encoder of the linked libavcodec
  int crf = 23;                   // x264 constant rate factor, 0 (lossless) .. 51 (worst); lower is better
  // x264 preset, ultrafast .. veryslow. superfast keeps 720p at 30 fps faster than real time in
  // CPU time; veryfast makes files about 2.4x smaller for about 25% more CPU (bench_render).
  std::string preset = "superfast";
  int encoder_threads = 0;          // x264 threads; 0: libx264 decides
  bool async_encode = true;         // encode on a second thread, overlapping the next frame's render
  // Render effects: each costs time in a software renderer (see bench/bench_render.cc).
  bool shadows = false;      // shadow map of the world's lights
  bool reflections = false;  // reflective floor (draws the scene twice)
  int samples = 0;           // multisampling of the off-screen buffer, 0..16 (0: none)
  int shadow_size = 1024;    // px, shadow map size when shadows are on, 128..8192
  TextureFilter texture_filter = TextureFilter::kNearest;
  OverlayOptions overlays;
  double follow_distance_m = 2.5;   // follow camera: distance to the car, m, 0.2..50
  double follow_elevation_deg = -35;  // follow camera: pitch, degrees, -89..-1 (negative looks down)
  double follow_smoothing_s = 0.5;  // follow camera: time constant of the heading/position smoothing, s, 0..10
};

// Throws core::ConfigError naming the option ("--size", "--fps", ...) and its allowed range.
void validateRenderOptions(const RenderOptions& o);

// "WxH" -> width, height (validated by validateRenderOptions). Throws core::ConfigError.
void parseSize(const std::string& text, int& width, int& height);
// "follow" | "top" | "fixed:NAME". Throws core::ConfigError.
CameraChoice parseCamera(const std::string& text);
std::string cameraText(const CameraChoice& c);

}  // namespace carbench::render
