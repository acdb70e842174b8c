// Where rendered frames go: an H.264 MP4 file (libavcodec + libavformat, yuv420p, plays in
// browsers), a folder of PNG images, or a single PNG. Every writer writes under a temporary
// name and renames at finish(), so an error or an interrupted run never leaves a partial file
// under the final name; destroying a writer without finish() removes what it wrote.
// FramePipe optionally runs the writer on a second thread, so encoding one frame overlaps
// rendering the next (the writer sees only pixels: the run cannot depend on it).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "render/render_options.h"

namespace carbench::render {

// Frames are RGBA, 4 bytes per pixel, bottom row first (as OpenGL reads them).
class FrameWriter {
 public:
  virtual ~FrameWriter() = default;
  virtual void write(const unsigned char* rgba) = 0;
  // Flushes, closes and renames into place. Throws core::ConfigError naming the file.
  virtual void finish() = 0;
  virtual std::size_t frames() const = 0;
};

// H.264 in MP4. Throws core::ConfigError naming the option when the codec is missing or is not
// an H.264 encoder, or naming the file when it cannot be created.
std::unique_ptr<FrameWriter> makeMp4Writer(const std::string& path, const RenderOptions& options);
// DIR/frame_000000.png ... written into DIR.tmp/ and renamed to DIR at the end. DIR must not
// exist or be an empty folder.
std::unique_ptr<FrameWriter> makePngSequenceWriter(const std::string& dir, const RenderOptions& options);
// One PNG (the first frame written; later frames are ignored).
std::unique_ptr<FrameWriter> makePngFrameWriter(const std::string& path, const RenderOptions& options);

// Hands frames to a writer, on a second thread when `async`. The renderer fills buffer() and
// calls submit(); with a second thread a few buffers rotate so rendering never waits for the
// encoder unless it is more than `depth` frames behind.
class FramePipe {
 public:
  FramePipe(std::unique_ptr<FrameWriter> writer, int width, int height, bool async, int depth = 3);
  ~FramePipe();
  FramePipe(const FramePipe&) = delete;
  FramePipe& operator=(const FramePipe&) = delete;

  unsigned char* buffer();  // the buffer to render the next frame into
  void submit();            // that buffer holds a frame; rethrows a writer error
  void finish();            // waits for the writer, finishes it; rethrows a writer error
  std::size_t frames() const { return writer_->frames(); }

 private:
  void work();
  void rethrow();

  std::unique_ptr<FrameWriter> writer_;
  std::size_t frame_bytes_;
  bool async_;
  std::vector<std::vector<unsigned char>> buffers_;
  std::size_t current_ = 0;
  bool have_current_ = false;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::size_t> queue_, free_;
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

// What a video file holds, read back with libavformat (for tests and the command's summary).
struct VideoInfo {
  std::string codec;     // e.g. "h264"
  std::string pix_fmt;   // e.g. "yuv420p"
  int width = 0, height = 0;
  double fps = 0.0;      // average frame rate
  long frames = 0;       // counted by demuxing every packet
};
VideoInfo probeVideo(const std::string& path);
// Decodes every frame (up to `max_frames`) to RGB24, top row first.
std::vector<std::vector<unsigned char>> decodeVideoRgb(const std::string& path, int max_frames = 100000);

}  // namespace carbench::render
