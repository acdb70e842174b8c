// Off-screen rendering end to end (OSMesa, no display, no GPU): a short run rendered to an MP4
// that libavformat reads back with the expected frame count, size, rate and codec; frames that
// are not blank and change as the car moves; the car moving right in a top-camera video when it
// drives +x; identical metrics with and without rendering; and clear errors that leave no file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "render/render_run.h"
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

}  // namespace
}  // namespace carbench::render
