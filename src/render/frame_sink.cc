#include "render/frame_sink.h"

#include <cstring>
#include <filesystem>
#include <system_error>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"
#include "core/map_io.h"

namespace carbench::render {
namespace {

namespace fs = std::filesystem;

std::string avError(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof(buf));
  return buf;
}

std::string h264Encoders() {
  std::string names;
  void* it = nullptr;
  while (const AVCodec* c = av_codec_iterate(&it)) {
    if (av_codec_is_encoder(c) && c->id == AV_CODEC_ID_H264) names += fmt::format("{}{}", names.empty() ? "" : ", ", c->name);
  }
  return names.empty() ? "none" : names;
}

// RGBA bottom-up -> RGB top-down.
void flipToRgb(const unsigned char* rgba, int w, int h, unsigned char* rgb) {
  for (int y = 0; y < h; ++y) {
    const unsigned char* src = rgba + static_cast<std::size_t>(h - 1 - y) * w * 4;
    unsigned char* dst = rgb + static_cast<std::size_t>(y) * w * 3;
    for (int x = 0; x < w; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
}

class Mp4Writer final : public FrameWriter {
 public:
  Mp4Writer(const std::string& path, const RenderOptions& o) : path_(path), tmp_(path + ".tmp"), w_(o.width), h_(o.height) {
    av_log_set_level(AV_LOG_ERROR);  // x264's statistics are noise on our stderr
    const AVCodec* codec = avcodec_find_encoder_by_name(o.codec.c_str());
    if (codec == nullptr) {
      throw core::ConfigError(fmt::format("--codec {}: no such encoder in this libavcodec (H.264 encoders here: {})",
                                          o.codec, h264Encoders()));
    }
    if (codec->id != AV_CODEC_ID_H264) {
      throw core::ConfigError(fmt::format("--codec {}: not an H.264 encoder (H.264 encoders here: {})", o.codec, h264Encoders()));
    }
    int rc = avformat_alloc_output_context2(&fmt_, nullptr, "mp4", tmp_.c_str());
    if (rc < 0 || fmt_ == nullptr) throw core::ConfigError(fmt::format("{}: cannot set up an MP4 file: {}", path_, avError(rc)));
    stream_ = avformat_new_stream(fmt_, nullptr);
    enc_ = avcodec_alloc_context3(codec);
    frame_ = av_frame_alloc();
    packet_ = av_packet_alloc();
    if (stream_ == nullptr || enc_ == nullptr || frame_ == nullptr || packet_ == nullptr) {
      cleanup();
      throw core::ConfigError(fmt::format("{}: out of memory setting up the encoder", path_));
    }
    enc_->width = w_;
    enc_->height = h_;
    enc_->time_base = AVRational{1, o.fps};
    enc_->framerate = AVRational{o.fps, 1};
    enc_->pix_fmt = AV_PIX_FMT_YUV420P;
    enc_->gop_size = 2 * o.fps;  // a key frame every 2 s: seeking in a browser stays quick
    enc_->thread_count = o.encoder_threads;
    if (fmt_->oformat->flags & AVFMT_GLOBALHEADER) enc_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary* opts = nullptr;
    if (std::strcmp(codec->name, "libx264") == 0) {
      av_dict_set(&opts, "preset", o.preset.c_str(), 0);
      av_dict_set(&opts, "crf", std::to_string(o.crf).c_str(), 0);
    }
    rc = avcodec_open2(enc_, codec, &opts);
    av_dict_free(&opts);
    if (rc < 0) fail(fmt::format("--codec {}: cannot open the encoder at {}x{}: {}", o.codec, w_, h_, avError(rc)));
    rc = avcodec_parameters_from_context(stream_->codecpar, enc_);
    if (rc < 0) fail(fmt::format("{}: {}", path_, avError(rc)));
    stream_->time_base = enc_->time_base;
    stream_->avg_frame_rate = enc_->framerate;
    rc = avio_open(&fmt_->pb, tmp_.c_str(), AVIO_FLAG_WRITE);
    if (rc < 0) fail(fmt::format("{}: cannot write the video file: {}", path_, avError(rc)));
    opened_file_ = true;
    AVDictionary* mux = nullptr;
    av_dict_set(&mux, "movflags", "+faststart", 0);  // index first: plays while downloading
    rc = avformat_write_header(fmt_, &mux);
    av_dict_free(&mux);
    if (rc < 0) fail(fmt::format("{}: cannot write the MP4 header: {}", path_, avError(rc)));
    frame_->format = AV_PIX_FMT_YUV420P;
    frame_->width = w_;
    frame_->height = h_;
    rc = av_frame_get_buffer(frame_, 0);
    if (rc < 0) fail(fmt::format("{}: {}", path_, avError(rc)));
    sws_ = sws_getContext(w_, h_, AV_PIX_FMT_RGBA, w_, h_, AV_PIX_FMT_YUV420P, SWS_POINT, nullptr, nullptr, nullptr);
    if (sws_ == nullptr) fail(fmt::format("{}: cannot set up the colour conversion", path_));
  }

  ~Mp4Writer() override {
    cleanup();
    if (!finished_) {
      std::error_code ec;
      fs::remove(tmp_, ec);
    }
  }

  void write(const unsigned char* rgba) override {
    int rc = av_frame_make_writable(frame_);
    if (rc < 0) fail(fmt::format("{}: {}", path_, avError(rc)));
    // Bottom row first in memory: start at the last row with a negative stride to flip.
    const int stride = 4 * w_;
    const uint8_t* src[1] = {rgba + static_cast<std::size_t>(h_ - 1) * stride};
    const int src_stride[1] = {-stride};
    sws_scale(sws_, src, src_stride, 0, h_, frame_->data, frame_->linesize);
    frame_->pts = frames_++;
    rc = avcodec_send_frame(enc_, frame_);
    if (rc < 0) fail(fmt::format("{}: encoding failed: {}", path_, avError(rc)));
    drain();
  }

  void finish() override {
    int rc = avcodec_send_frame(enc_, nullptr);
    if (rc < 0) fail(fmt::format("{}: encoding failed: {}", path_, avError(rc)));
    drain();
    rc = av_write_trailer(fmt_);
    if (rc < 0) fail(fmt::format("{}: cannot finish the MP4 file: {}", path_, avError(rc)));
    rc = avio_closep(&fmt_->pb);
    opened_file_ = false;
    if (rc < 0) fail(fmt::format("{}: cannot close the video file: {}", path_, avError(rc)));
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) fail(fmt::format("{}: cannot rename {} into place: {}", path_, tmp_, ec.message()));
    finished_ = true;
    cleanup();
  }

  std::size_t frames() const override { return static_cast<std::size_t>(frames_); }

 private:
  void drain() {
    while (true) {
      int rc = avcodec_receive_packet(enc_, packet_);
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) fail(fmt::format("{}: encoding failed: {}", path_, avError(rc)));
      av_packet_rescale_ts(packet_, enc_->time_base, stream_->time_base);
      packet_->stream_index = stream_->index;
      rc = av_interleaved_write_frame(fmt_, packet_);
      if (rc < 0) fail(fmt::format("{}: cannot write the video file: {}", path_, avError(rc)));
    }
  }

  [[noreturn]] void fail(const std::string& what) {
    cleanup();
    std::error_code ec;
    fs::remove(tmp_, ec);
    throw core::ConfigError(what);
  }

  void cleanup() {
    if (sws_ != nullptr) sws_freeContext(sws_);
    sws_ = nullptr;
    if (fmt_ != nullptr && opened_file_) avio_closep(&fmt_->pb);
    opened_file_ = false;
    if (enc_ != nullptr) avcodec_free_context(&enc_);
    if (frame_ != nullptr) av_frame_free(&frame_);
    if (packet_ != nullptr) av_packet_free(&packet_);
    if (fmt_ != nullptr) avformat_free_context(fmt_);
    fmt_ = nullptr;
  }

  std::string path_, tmp_;
  int w_, h_;
  AVFormatContext* fmt_ = nullptr;
  AVStream* stream_ = nullptr;
  AVCodecContext* enc_ = nullptr;
  AVFrame* frame_ = nullptr;
  AVPacket* packet_ = nullptr;
  SwsContext* sws_ = nullptr;
  std::int64_t frames_ = 0;
  bool opened_file_ = false;
  bool finished_ = false;
};

class PngSequenceWriter final : public FrameWriter {
 public:
  PngSequenceWriter(const std::string& dir, const RenderOptions& o)
      : dir_(fs::path(dir).lexically_normal().string()), w_(o.width), h_(o.height) {
    while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
    tmp_ = dir_ + ".tmp";
    std::error_code ec;
    if (core::pathExists(dir_) && !(core::isFolder(dir_) && fs::is_empty(dir_))) {
      throw core::ConfigError(fmt::format("--png-dir {}: exists and is not an empty folder", dir_));
    }
    fs::remove_all(tmp_, ec);
    if (!fs::create_directories(tmp_, ec) || ec) {
      throw core::ConfigError(fmt::format("--png-dir {}: cannot create {}: {}", dir_, tmp_, ec ? ec.message() : "exists"));
    }
    rgb_.resize(static_cast<std::size_t>(w_) * h_ * 3);
  }
  ~PngSequenceWriter() override {
    if (!finished_) {
      std::error_code ec;
      fs::remove_all(tmp_, ec);
    }
  }
  void write(const unsigned char* rgba) override {
    flipToRgb(rgba, w_, h_, rgb_.data());
    core::writePng((fs::path(tmp_) / fmt::format("frame_{:06d}.png", frames_)).string(), w_, h_, 3, rgb_.data());
    ++frames_;
  }
  void finish() override {
    std::error_code ec;
    if (core::isFolder(dir_)) fs::remove(dir_, ec);  // empty (checked when created)
    fs::rename(tmp_, dir_, ec);
    if (ec) throw core::ConfigError(fmt::format("--png-dir {}: cannot rename {} into place: {}", dir_, tmp_, ec.message()));
    finished_ = true;
  }
  std::size_t frames() const override { return frames_; }

 private:
  std::string dir_, tmp_;
  int w_, h_;
  std::vector<unsigned char> rgb_;
  std::size_t frames_ = 0;
  bool finished_ = false;
};

class PngFrameWriter final : public FrameWriter {
 public:
  PngFrameWriter(const std::string& path, const RenderOptions& o) : path_(path), w_(o.width), h_(o.height) {}
  void write(const unsigned char* rgba) override {
    if (frames_++ > 0) return;
    rgb_.resize(static_cast<std::size_t>(w_) * h_ * 3);
    flipToRgb(rgba, w_, h_, rgb_.data());
  }
  void finish() override {
    if (frames_ == 0) {
      throw core::ConfigError(fmt::format("--frame: the run ended before the requested time; {} not written", path_));
    }
    core::writePng(path_, w_, h_, 3, rgb_.data());
  }
  std::size_t frames() const override { return frames_ > 0 ? 1 : 0; }

 private:
  std::string path_;
  int w_, h_;
  std::vector<unsigned char> rgb_;
  std::size_t frames_ = 0;
};

}  // namespace

std::unique_ptr<FrameWriter> makeMp4Writer(const std::string& path, const RenderOptions& options) {
  return std::make_unique<Mp4Writer>(path, options);
}
std::unique_ptr<FrameWriter> makePngSequenceWriter(const std::string& dir, const RenderOptions& options) {
  return std::make_unique<PngSequenceWriter>(dir, options);
}
std::unique_ptr<FrameWriter> makePngFrameWriter(const std::string& path, const RenderOptions& options) {
  return std::make_unique<PngFrameWriter>(path, options);
}

FramePipe::FramePipe(std::unique_ptr<FrameWriter> writer, int width, int height, bool async, int depth)
    : writer_(std::move(writer)), frame_bytes_(static_cast<std::size_t>(width) * height * 4), async_(async) {
  const int n = async_ ? std::max(depth, 2) : 1;
  buffers_.assign(static_cast<std::size_t>(n), std::vector<unsigned char>(frame_bytes_));
  for (int i = 0; i < n; ++i) free_.push_back(static_cast<std::size_t>(i));
  if (async_) thread_ = std::thread([this] { work(); });
}

FramePipe::~FramePipe() {
  if (thread_.joinable()) {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
      queue_.clear();
    }
    cv_.notify_all();
    thread_.join();
  }
}

void FramePipe::rethrow() {
  if (error_) std::rethrow_exception(error_);
}

unsigned char* FramePipe::buffer() {
  if (!have_current_) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return !free_.empty() || error_; });
    rethrow();
    current_ = free_.front();
    free_.pop_front();
    have_current_ = true;
  }
  return buffers_[current_].data();
}

void FramePipe::submit() {
  if (!have_current_) buffer();
  have_current_ = false;
  if (!async_) {
    free_.push_back(current_);
    writer_->write(buffers_[current_].data());
    return;
  }
  {
    std::lock_guard lock(mutex_);
    rethrow();
    queue_.push_back(current_);
  }
  cv_.notify_all();
}

void FramePipe::work() {
  while (true) {
    std::size_t index = 0;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stop_ and nothing left
      index = queue_.front();
      queue_.pop_front();
    }
    try {
      writer_->write(buffers_[index].data());
    } catch (...) {
      std::lock_guard lock(mutex_);
      error_ = std::current_exception();
      queue_.clear();
    }
    {
      std::lock_guard lock(mutex_);
      free_.push_back(index);
    }
    cv_.notify_all();
  }
}

void FramePipe::finish() {
  if (thread_.joinable()) {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  rethrow();
  writer_->finish();
}

VideoInfo probeVideo(const std::string& path) {
  AVFormatContext* fmt = nullptr;
  int rc = avformat_open_input(&fmt, path.c_str(), nullptr, nullptr);
  if (rc < 0) throw core::ConfigError(fmt::format("{}: cannot open video: {}", path, avError(rc)));
  VideoInfo info;
  rc = avformat_find_stream_info(fmt, nullptr);
  const int s = rc < 0 ? -1 : av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (s < 0) {
    avformat_close_input(&fmt);
    throw core::ConfigError(fmt::format("{}: no video stream", path));
  }
  const AVCodecParameters* par = fmt->streams[s]->codecpar;
  info.codec = avcodec_get_name(par->codec_id);
  const char* pf = av_get_pix_fmt_name(static_cast<AVPixelFormat>(par->format));
  info.pix_fmt = pf != nullptr ? pf : "";
  info.width = par->width;
  info.height = par->height;
  info.fps = av_q2d(fmt->streams[s]->avg_frame_rate);
  AVPacket* pkt = av_packet_alloc();
  while (av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == s) ++info.frames;
    av_packet_unref(pkt);
  }
  av_packet_free(&pkt);
  avformat_close_input(&fmt);
  return info;
}

std::vector<std::vector<unsigned char>> decodeVideoRgb(const std::string& path, int max_frames) {
  AVFormatContext* fmt = nullptr;
  int rc = avformat_open_input(&fmt, path.c_str(), nullptr, nullptr);
  if (rc < 0) throw core::ConfigError(fmt::format("{}: cannot open video: {}", path, avError(rc)));
  std::vector<std::vector<unsigned char>> out;
  avformat_find_stream_info(fmt, nullptr);
  const AVCodec* dec = nullptr;
  const int s = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &dec, 0);
  AVCodecContext* ctx = s >= 0 && dec != nullptr ? avcodec_alloc_context3(dec) : nullptr;
  if (ctx == nullptr || avcodec_parameters_to_context(ctx, fmt->streams[s]->codecpar) < 0 ||
      avcodec_open2(ctx, dec, nullptr) < 0) {
    if (ctx != nullptr) avcodec_free_context(&ctx);
    avformat_close_input(&fmt);
    throw core::ConfigError(fmt::format("{}: cannot decode the video stream", path));
  }
  AVPacket* pkt = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  SwsContext* sws = nullptr;
  auto take = [&] {
    while (avcodec_receive_frame(ctx, frame) == 0) {
      if (static_cast<int>(out.size()) >= max_frames) continue;
      sws = sws_getCachedContext(sws, frame->width, frame->height, static_cast<AVPixelFormat>(frame->format), frame->width,
                                 frame->height, AV_PIX_FMT_RGB24, SWS_POINT, nullptr, nullptr, nullptr);
      std::vector<unsigned char> rgb(static_cast<std::size_t>(frame->width) * frame->height * 3);
      uint8_t* dst[1] = {rgb.data()};
      const int dst_stride[1] = {frame->width * 3};
      sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst, dst_stride);
      out.push_back(std::move(rgb));
    }
  };
  while (av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == s && avcodec_send_packet(ctx, pkt) >= 0) take();
    av_packet_unref(pkt);
  }
  avcodec_send_packet(ctx, nullptr);
  take();
  sws_freeContext(sws);
  av_frame_free(&frame);
  av_packet_free(&pkt);
  avcodec_free_context(&ctx);
  avformat_close_input(&fmt);
  return out;
}

}  // namespace carbench::render
