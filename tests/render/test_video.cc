// Off-screen rendering end to end (OSMesa, no display, no GPU): a short run rendered to an MP4
// that libavformat reads back with the expected frame count, size, rate and codec; frames that
// are not blank and change as the car moves; the car moving right in a top-camera video when it
// drives +x; identical metrics with and without rendering; and clear errors that leave no file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <variant>

#include "core/error.h"
#include "render/render_run.h"
#include "render/scan_pose.h"
#include "render/video_recorder.h"
#include "scenario/runner.h"
#include "scenario/scenario.h"
#include "sim/simulator.h"
#include "support/config_error.h"

namespace carbench::render {
namespace {

namespace fs = std::filesystem;
using test_support::errorOf;

std::string dataPath(const std::string& rel) { return (fs::path(CARBENCH_TEST_DATA_DIR) / rel).string(); }

// A fresh folder per test.
fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("carbench_test_render_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// 3 s of the standard track: 1 s standing, then about 0.8 m straight ahead (+x).
scenario::Scenario shortRun(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets{"duration_s=3", R"(path.segments=[{"type": "line", "length_m": 1.0}])"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return scenario::loadScenario(dataPath("scenarios/standard_track.json"), sets);
}

RenderOptions small(int w = 160, int h = 120, int fps = 10) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  o.fps = fps;
  return o;
}

double stddev(const std::vector<unsigned char>& px) {
  double sum = 0, sq = 0;
  for (unsigned char v : px) {
    sum += v;
    sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(px.size());
  return std::sqrt(std::max(0.0, sq / n - (sum / n) * (sum / n)));
}

double meanAbsDiff(const std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
  return s / static_cast<double>(a.size());
}

TEST(Video, Mp4ReadsBackWithFramesSizeRateAndCodec) {
  const auto dir = tempDir("mp4");
  const std::string out = (dir / "run.mp4").string();
  const auto sc = shortRun();
  const auto r = renderScenario(sc, 1, out, small());
  ASSERT_TRUE(r.result.ok()) << r.result.reason;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp"));
  EXPECT_EQ(r.stats.frames, 30u);  // 3 s at 10 fps: frames at 0.0, 0.1, ..., 2.9 s
  const VideoInfo info = probeVideo(out);
  EXPECT_EQ(info.codec, "h264");
  EXPECT_EQ(info.pix_fmt, "yuv420p");
  EXPECT_EQ(info.width, 160);
  EXPECT_EQ(info.height, 120);
  EXPECT_NEAR(info.fps, 10.0, 1e-6);
  EXPECT_EQ(info.frames, 30);

  const auto frames = decodeVideoRgb(out);
  ASSERT_EQ(frames.size(), 30u);
  for (const auto& f : frames) EXPECT_GT(stddev(f), 10.0) << "a blank frame";
  // Standing still for the first second, then moving: the last frame differs from the first,
  // consecutive frames while driving differ too.
  EXPECT_LT(meanAbsDiff(frames[2], frames[3]), meanAbsDiff(frames[0], frames[29]));
  EXPECT_GT(meanAbsDiff(frames[0], frames[29]), 2.0);
  EXPECT_GT(meanAbsDiff(frames[24], frames[25]), 0.1);
}

// Centre of the car's blue chassis pixels (and how many there are) in an RGB frame.
struct Blob {
  double x = 0, y = 0;
  int n = 0;
};
Blob blueBlob(const std::vector<unsigned char>& rgb, int w, int h) {
  Blob b;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      if (p[2] > p[0] + 50) {  // blue dominates red: the chassis (the floor and walls are grey)
        b.x += x;
        b.y += y;
        ++b.n;
      }
    }
  }
  if (b.n > 0) {
    b.x /= b.n;
    b.y /= b.n;
  }
  return b;
}

TEST(Video, TopCameraShowsTheCarMovingTheWayItDrives) {
  const auto dir = tempDir("top");
  const std::string out = (dir / "top.mp4").string();
  // The small box room: the whole world fits at a scale where the car is about 10 px long.
  const auto sc = shortRun({"world.file=box_room", "duration_s=4", R"(path.segments=[{"type": "line", "length_m": 1.2}])"});
  RenderOptions o = small(320, 240, 5);
  o.camera = parseCamera("top");
  o.overlays = OverlayOptions{false, false, false, false, false, false};
  o.crf = 12;
  const auto r = renderScenario(sc, 1, out, o);
  ASSERT_TRUE(r.result.ok()) << r.result.reason;
  const auto frames = decodeVideoRgb(out);
  ASSERT_EQ(frames.size(), 20u);
  const Blob start = blueBlob(frames[2], 320, 240);   // t = 0.4 s, standing
  const Blob end = blueBlob(frames[19], 320, 240);    // t = 3.8 s, about 1 m further +x
  ASSERT_GT(start.n, 10) << "car not found";
  ASSERT_GT(end.n, 10) << "car not found";
  const double dx = end.x - start.x, dy = end.y - start.y;
  // World +x is picture right; the hall is 4 m high in 240 px at most: 1 m is >= 40 px.
  EXPECT_GT(dx, 30.0);
  EXPECT_LT(std::abs(dy), 0.2 * dx);
  const double true_dx = r.result.trajectory.back().truth.x - r.result.trajectory.front().truth.x;
  EXPECT_GT(true_dx, 0.7);
}

TEST(Video, RenderingDoesNotChangeTheRun) {
  const auto dir = tempDir("same");
  const auto sc = shortRun();
  const auto plain = scenario::runScenario(sc, 7);
  RenderOptions o = small();
  o.camera = parseCamera("top");
  const auto rendered = renderScenario(sc, 7, (dir / "v.mp4").string(), o);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(rendered.result.metrics, plain.metrics);  // bit-identical, not just close
  ASSERT_EQ(rendered.result.trajectory.size(), plain.trajectory.size());
  for (std::size_t i = 0; i < plain.trajectory.size(); ++i) {
    EXPECT_EQ(rendered.result.trajectory[i].truth.x, plain.trajectory[i].truth.x);
    EXPECT_EQ(rendered.result.trajectory[i].estimate.yaw, plain.trajectory[i].estimate.yaw);
    EXPECT_EQ(rendered.result.trajectory[i].cmd_omega, plain.trajectory[i].cmd_omega);
  }
  // The same with encoding on the rendering thread.
  o.async_encode = false;
  EXPECT_EQ(renderScenario(sc, 7, (dir / "w.mp4").string(), o).result.metrics, plain.metrics);
}

TEST(Video, PngSnapshotAndSequence) {
  const auto dir = tempDir("png");
  const auto sc = shortRun();
  RenderOptions o = small();
  o.format = OutputFormat::kPngFrame;
  o.frame_time_s = 2.0;
  const std::string png = (dir / "frame.png").string();
  EXPECT_EQ(renderScenario(sc, 1, png, o).stats.frames, 1u);
  EXPECT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 1000u);

  o.format = OutputFormat::kPngSequence;
  o.fps = 2;
  const fs::path seq = dir / "frames";
  renderScenario(sc, 1, seq.string(), o);
  EXPECT_TRUE(fs::exists(seq / "frame_000000.png"));
  EXPECT_TRUE(fs::exists(seq / "frame_000005.png"));
  EXPECT_FALSE(fs::exists(seq / "frame_000006.png"));
  EXPECT_FALSE(fs::exists(dir / "frames.tmp"));
}

void expectNothingWritten(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(Video, BadOutputsFailClearlyAndLeaveNoFile) {
  const auto dir = tempDir("errors");
  const auto sc = shortRun();
  const std::string out = (dir / "v.mp4").string();
  RenderOptions o = small();

  o.codec = "no_such_codec";
  std::string e = errorOf([&] { renderScenario(sc, 1, out, o); });
  EXPECT_NE(e.find("--codec no_such_codec: no such encoder"), std::string::npos) << e;
  EXPECT_NE(e.find("libx264"), std::string::npos) << e;  // lists what is there
  o.codec = "mpeg4";
  e = errorOf([&] { renderScenario(sc, 1, out, o); });
  EXPECT_NE(e.find("not an H.264 encoder"), std::string::npos) << e;
  o.codec = "libx264";

  e = errorOf([&] { renderScenario(sc, 1, (dir / "no" / "such" / "v.mp4").string(), o); });
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  e = errorOf([&] { renderScenario(sc, 1, dir.string(), o); });
  EXPECT_NE(e.find("is a folder"), std::string::npos) << e;

  RenderOptions huge = o;
  huge.width = huge.height = 100000;
  e = errorOf([&] { renderScenario(sc, 1, out, huge); });
  EXPECT_NE(e.find("--size 100000x100000"), std::string::npos) << e;

  RenderOptions fixed = o;
  fixed.camera = parseCamera("fixed:nowhere");
  e = errorOf([&] { renderScenario(sc, 1, out, fixed); });
  EXPECT_NE(e.find("--camera fixed:nowhere: no camera of that name"), std::string::npos) << e;

  RenderOptions late = o;
  late.format = OutputFormat::kPngFrame;
  late.frame_time_s = 50.0;  // after the 3 s run
  e = errorOf([&] { renderScenario(sc, 1, (dir / "late.png").string(), late); });
  EXPECT_NE(e.find("--frame"), std::string::npos) << e;
  expectNothingWritten(dir);
}

TEST(Video, AnAbandonedRecordingRemovesItsTemporaryFile) {
  const auto dir = tempDir("abandon");
  const std::string out = (dir / "v.mp4").string();
  const auto sc = shortRun();
  {
    VideoRecorder rec(out, small());
    EXPECT_TRUE(fs::exists(out + ".tmp"));  // opened before the run: errors come early
    sim::Simulator sim(sc.sim, 1, sc.source);
    rec.onStart(sc, sim, core::Path{});
    scenario::StackView view;
    for (int i = 0; i < 300; ++i) {
      sim.step();
      rec.onStep(sim, view);
    }
    EXPECT_GE(rec.stats().frames, 3u);
  }  // destroyed without onFinish, as when the run throws
  expectNothingWritten(dir);
}

// A run that ends before its duration (the path is done) renders fewer frames than the duration
// promised; the last progress report must still reach the real total.
TEST(Video, ProgressReachesTheRealTotalWhenTheRunEndsEarly) {
  const auto dir = tempDir("progress");
  const auto sc = shortRun({"duration_s=20"});  // the 1 m line is done after about 4 s
  std::vector<std::pair<std::size_t, std::size_t>> calls;
  const auto r = renderScenario(sc, 1, (dir / "v.mp4").string(), small(), {},
                                [&](std::size_t f, std::size_t total) { calls.emplace_back(f, total); });
  ASSERT_TRUE(r.result.ok()) << r.result.reason;
  ASSERT_LT(r.stats.frames, 150u) << "the run did not end early; the test proves nothing";
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.back().first, r.stats.frames);
  EXPECT_EQ(calls.back().second, r.stats.frames) << "the last report says " << calls.back().first << " / "
                                                 << calls.back().second;
}

// Distance from a point to the nearest inner wall face of worlds/box_room.xml (x in [-2, 3],
// y in [-1.5, 2.5]).
double boxRoomWallDistance(const Point3& p) {
  return std::min({std::abs(p.x + 2.0), std::abs(p.x - 3.0), std::abs(p.y + 1.5), std::abs(p.y - 2.5)});
}

// Checks every scan the recorder places, as it is placed (the recorder is the observer before).
struct ScanChecker : scenario::RunObserver {
  const VideoRecorder& rec;
  double worst_m = 0.0;
  std::size_t scans = 0, hits = 0;
  explicit ScanChecker(const VideoRecorder& r) : rec(r) {}
  void onMessage(double /*t*/, const core::SensorMessage& m) override {
    if (!std::holds_alternative<core::LaserScan>(m) || !rec.lastScan()) return;
    ++scans;
    for (const auto& h : rec.lastScan()->hits) {
      worst_m = std::max(worst_m, boxRoomWallDistance(h));
      ++hits;
    }
  }
};

// In a tight turn at 0.8 m/s (1.6 rad/s) the car turns 0.3 rad between a scan's first beam and
// its delivery: drawn from the pose at render or delivery time, hits land decimetres off the
// walls. Drawn from the true lidar pose at each beam's time they lie on the walls.
TEST(Video, LidarHitsAreDrawnOnTheWallsInATurn) {
  const auto dir = tempDir("scan");
  const auto sc = shortRun({"world.file=box_room", "duration_s=5", "sensors.lidar.noise_std_m=0",
                            "path.target_speed_mps=0.8",
                            R"(path.segments=[{"type": "line", "length_m": 0.3}, {"type": "arc", "radius_m": 0.5, "angle_rad": 4.0}])"});
  RenderOptions o = small(64, 48, 2);
  VideoRecorder rec((dir / "v.mp4").string(), o);
  ScanChecker check(rec);
  scenario::RunOptions run;
  run.observers = {&rec, &check};
  const auto r = scenario::runScenario(sc, 1, run);
  ASSERT_TRUE(r.ok()) << r.reason;
  ASSERT_GT(check.scans, 30u);
  ASSERT_GT(check.hits, 30u * 300u);
  EXPECT_LT(check.worst_m, 0.01) << "a lidar hit drawn " << check.worst_m << " m off the walls";
}

// The pose lookup itself: the last step at or before a time, nothing before the track.
TEST(Video, LidarTrackGivesThePoseOfTheLastStepAtOrBefore) {
  LidarTrack track(core::kNanosPerSecond);
  Pose3 mount;
  mount.p = {0.1, 0.0, 0.2};
  track.setMount(mount);
  for (int k = 0; k <= 2000; ++k) {
    core::GroundTruth gt;
    gt.position = {0.001 * k, 0.0, 0.0};
    track.add(core::Nanos{k} * 1'000'000, gt);  // 1 ms steps, 1 mm per step
  }
  EXPECT_FALSE(track.at(500'000'000).has_value());  // older than the last second
  const auto p = track.at(1'500'400'000);           // between the steps at 1.500 s and 1.501 s
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->p.x, 1.5 + 0.1, 1e-12);
  EXPECT_NEAR(p->p.z, 0.2, 1e-12);
}

// Pixels within `tol` of a colour in an RGB frame (top row first), in a region.
int countColour(const std::vector<unsigned char>& rgb, int w, int x0, int y0, int x1, int y1, const Rgba& c, int tol) {
  const int want[3] = {static_cast<int>(std::lround(c.r * 255)), static_cast<int>(std::lround(c.g * 255)),
                       static_cast<int>(std::lround(c.b * 255))};
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const unsigned char* p = &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      bool near = true;
      for (int k = 0; k < 3; ++k) near = near && std::abs(p[k] - want[k]) <= tol;
      n += near ? 1 : 0;
    }
  }
  return n;
}

std::vector<unsigned char> snapshot(const scenario::Scenario& sc, const fs::path& png, RenderOptions o) {
  o.format = OutputFormat::kPngFrame;
  renderScenario(sc, 1, png.string(), o);
  auto frames = decodeVideoRgb(png.string());
  return frames.empty() ? std::vector<unsigned char>{} : frames.front();
}

// Where truth and estimate overlap (a straight drive), the truth still shows beside the estimate.
TEST(Video, TheTruthTrailShowsWhereTheEstimateOverlapsIt) {
  const auto dir = tempDir("truth");
  const auto sc = shortRun({"world.file=box_room", "duration_s=4", R"(path.segments=[{"type": "line", "length_m": 1.2}])"});
  RenderOptions o = small(320, 240, 5);
  o.camera = parseCamera("top");
  o.frame_time_s = 3.8;
  o.overlays = OverlayOptions{false, true, true, false, false, false};  // truth and estimate only
  const auto both = snapshot(sc, dir / "both.png", o);
  o.overlays.estimate = false;
  const auto alone = snapshot(sc, dir / "alone.png", o);
  ASSERT_EQ(both.size(), 320u * 240u * 3u);
  ASSERT_EQ(alone.size(), both.size());
  // The first 0.6 m of the trail (the top camera's scale: 54 px/m, world (0.5, 0.5) at the
  // centre), away from the car (blue too) at the end of it.
  auto blue = [](const std::vector<unsigned char>& rgb) {
    int n = 0;
    for (int y = 137; y < 157; ++y) {
      for (int x = 136; x < 165; ++x) {
        const unsigned char* p = &rgb[(static_cast<std::size_t>(y) * 320 + x) * 3];
        n += p[2] > p[0] + 80 && p[2] > p[1] + 40 ? 1 : 0;
      }
    }
    return n;
  };
  const int n_alone = blue(alone), n_both = blue(both);
  ASSERT_GT(n_alone, 40) << "the truth trail was not found at all";
  EXPECT_GT(n_both, n_alone / 3) << n_both << " truth pixels with the estimate drawn, " << n_alone << " without";
}

// A legend of the overlay colours at the bottom left, and light text on a dark panel.
TEST(Video, FramesHaveALegendAndReadableText) {
  const auto dir = tempDir("legend");
  const auto sc = shortRun();
  RenderOptions o = small(640, 480, 5);
  o.frame_time_s = 2.0;
  const auto px = snapshot(sc, dir / "f.png", o);
  ASSERT_EQ(px.size(), 640u * 480u * 3u);
  const int x1 = 640 / 3, y0 = 480 * 3 / 4;  // the bottom-left corner
  for (const Rgba& c : {Rgba{0.1f, 0.75f, 0.2f, 1}, Rgba{0.1f, 0.3f, 0.95f, 1}, Rgba{1.0f, 0.55f, 0.0f, 1},
                        Rgba{0.95f, 0.1f, 0.1f, 1}, Rgba{0.9f, 0.1f, 0.9f, 1}}) {
    EXPECT_GE(countColour(px, 640, 0, y0, x1, 480, c, 3), 16)
        << "no legend swatch of colour " << c.r << " " << c.g << " " << c.b << " at the bottom left";
  }
  // The text block at the top left: a near-black panel with near-white letters.
  int dark = 0, light = 0, total = 0;
  for (int y = 4; y < 60; ++y) {
    for (int x = 4; x < 140; ++x) {
      const unsigned char* p = &px[(static_cast<std::size_t>(y) * 640 + x) * 3];
      const int lum = (p[0] * 3 + p[1] * 6 + p[2]) / 10;
      dark += lum < 40 ? 1 : 0;
      light += lum > 225 ? 1 : 0;
      ++total;
    }
  }
  EXPECT_GT(dark, total / 2) << "the text panel is not dark";
  EXPECT_GT(light, 100) << "no near-white text on the panel";
}

}  // namespace
}  // namespace carbench::render
