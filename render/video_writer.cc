// SPDX-License-Identifier: BSD-3-Clause
#include "render/video_writer.h"

// Declarations only: the functions come from dlopen (ffmpeg() below), not from linking FFmpeg.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/macros.h>
#include <libavutil/opt.h>
}

#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <vector>

#include "physics/errors.h"
#include "physics/output_file.h"
#include "render/lazy_libraries.h"

namespace phd::render {
namespace {

// The FFmpeg functions VideoWriter calls, with the library each comes from. X(library, name).
#define PHD_FFMPEG_FUNCTIONS(X)                                                                               \
  X(avutil, av_strerror) X(avutil, av_frame_alloc) X(avutil, av_frame_free)                                   \
  X(avutil, av_frame_get_buffer) X(avutil, av_frame_make_writable) X(avutil, av_log_set_level)                \
  X(avutil, av_opt_set) X(avcodec, av_packet_alloc) X(avcodec, av_packet_free)                                \
  X(avcodec, av_packet_rescale_ts) X(avcodec, avcodec_alloc_context3) X(avcodec, avcodec_find_encoder)        \
  X(avcodec, avcodec_free_context) X(avcodec, avcodec_open2)                                                  \
  X(avcodec, avcodec_parameters_from_context) X(avcodec, avcodec_receive_packet)                              \
  X(avcodec, avcodec_send_frame) X(avformat, av_interleaved_write_frame) X(avformat, av_write_trailer)        \
  X(avformat, avformat_alloc_output_context2) X(avformat, avformat_free_context)                              \
  X(avformat, avformat_new_stream) X(avformat, avformat_write_header) X(avformat, avio_closep)                \
  X(avformat, avio_open)

// The sonames of the headers compiled against: libavcodec.so.<LIBAVCODEC_VERSION_MAJOR> etc. They must be
// those of the libraries pkg-config found (PHD_<LIB>_SONAME from render/CMakeLists.txt), whose Debian
// packages (PHD_<LIB>_PACKAGE) the .deb depends on.
#define PHD_SONAME(lib, major) "lib" #lib ".so." AV_STRINGIFY(major)
constexpr const char* kAvutilSoname = PHD_SONAME(avutil, LIBAVUTIL_VERSION_MAJOR);
constexpr const char* kAvcodecSoname = PHD_SONAME(avcodec, LIBAVCODEC_VERSION_MAJOR);
constexpr const char* kAvformatSoname = PHD_SONAME(avformat, LIBAVFORMAT_VERSION_MAJOR);
#undef PHD_SONAME
static_assert(std::string_view(kAvutilSoname) == PHD_AVUTIL_SONAME, "libavutil headers and library differ");
static_assert(std::string_view(kAvcodecSoname) == PHD_AVCODEC_SONAME, "libavcodec headers and library differ");
static_assert(std::string_view(kAvformatSoname) == PHD_AVFORMAT_SONAME, "libavformat headers and library differ");
constexpr const char* kVideoPurpose = "to write videos";

struct FfmpegApi {
  // avutil first: the others depend on it (dlopen loads them as dependencies anyway).
  DynamicLibrary avutil, avcodec, avformat;
#define PHD_FFMPEG_MEMBER(lib, name) decltype(&::name) name;
  PHD_FFMPEG_FUNCTIONS(PHD_FFMPEG_MEMBER)
#undef PHD_FFMPEG_MEMBER
  FfmpegApi(const LibraryName& util, const LibraryName& codec, const LibraryName& format)
      : avutil(util), avcodec(codec), avformat(format)
#define PHD_FFMPEG_INIT(lib, name) , name(lib.function<decltype(&::name)>(#name))
        PHD_FFMPEG_FUNCTIONS(PHD_FFMPEG_INIT)
#undef PHD_FFMPEG_INIT
  {
  }
};

// Loaded by the first VideoWriter of the process and kept to its end. A failed load throws and is
// retried by the next call.
const FfmpegApi& ffmpeg() {
  static const FfmpegApi* api = new FfmpegApi(avutil_library(), avcodec_library(), avformat_library());
  return *api;
}

}  // namespace

LibraryName avutil_library() { return {kAvutilSoname, PHD_AVUTIL_PACKAGE, kVideoPurpose}; }
LibraryName avcodec_library() { return {kAvcodecSoname, PHD_AVCODEC_PACKAGE, kVideoPurpose}; }
LibraryName avformat_library() { return {kAvformatSoname, PHD_AVFORMAT_PACKAGE, kVideoPurpose}; }

void probe_ffmpeg(const LibraryName& avutil, const LibraryName& avcodec, const LibraryName& avformat) {
  FfmpegApi api(avutil, avcodec, avformat);
}

namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  ffmpeg().av_strerror(code, buf, sizeof buf);
  return buf;
}

}  // namespace

// Integer arithmetic in simple loops the compiler vectorises (swscale took about 4.5 ms per 720p frame).
void rgba_to_yuv420p(const Image& img, std::uint8_t* const planes[3], const int linesize[3]) {
  const int w = img.width, h = img.height;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = img.rgba.data() + static_cast<size_t>(y) * w * 4;
    std::uint8_t* dst = planes[0] + static_cast<size_t>(y) * linesize[0];
    for (int x = 0; x < w; ++x) {
      const int r = src[4 * x], g = src[4 * x + 1], b = src[4 * x + 2];
      dst[x] = static_cast<std::uint8_t>(((66 * r + 129 * g + 25 * b + 128) >> 8) + 16);
    }
  }
  for (int y = 0; y < h / 2; ++y) {
    const std::uint8_t* a = img.rgba.data() + static_cast<size_t>(2 * y) * w * 4;
    const std::uint8_t* c = a + static_cast<size_t>(w) * 4;
    std::uint8_t* u = planes[1] + static_cast<size_t>(y) * linesize[1];
    std::uint8_t* v = planes[2] + static_cast<size_t>(y) * linesize[2];
    for (int x = 0; x < w / 2; ++x) {
      const int r = (a[8 * x] + a[8 * x + 4] + c[8 * x] + c[8 * x + 4] + 2) >> 2;
      const int g = (a[8 * x + 1] + a[8 * x + 5] + c[8 * x + 1] + c[8 * x + 5] + 2) >> 2;
      const int b = (a[8 * x + 2] + a[8 * x + 6] + c[8 * x + 2] + c[8 * x + 6] + 2) >> 2;
      u[x] = static_cast<std::uint8_t>(((-38 * r - 74 * g + 112 * b + 128) >> 8) + 128);
      v[x] = static_cast<std::uint8_t>(((112 * r - 94 * g - 18 * b + 128) >> 8) + 128);
    }
  }
}

const char* const VideoWriter::kH264Presets[10] = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                                   "medium",    "slow",      "slower",   "veryslow", "placebo"};

void VideoSettings::validate() const {
  if (width <= 0 || height <= 0) {
    throw InputError("video size " + std::to_string(width) + "x" + std::to_string(height) + ": expected a positive size");
  }
  if (width % 2 || height % 2 || width > 7680 || height > 4320) {
    throw InputError("video size " + std::to_string(width) + "x" + std::to_string(height) +
                     ": expected even width and height up to 7680x4320");
  }
  if (fps < 1 || fps > 240) throw InputError("video fps " + std::to_string(fps) + ": expected 1..240");
  if (crf < 0 || crf > 51) throw InputError("video crf " + std::to_string(crf) + ": expected 0..51");
  bool known = false;
  for (const char* p : VideoWriter::kH264Presets) known = known || preset == p;
  if (!known) throw InputError("video preset '" + preset + "': expected ultrafast, superfast, veryfast, faster, fast, medium, slow, slower, veryslow or placebo");
  if (queue_frames < 0 || queue_frames > 16) {
    throw InputError("video queue_frames " + std::to_string(queue_frames) + ": expected 0..16");
  }
}

struct VideoWriter::Impl {
  std::string path, partial;
  VideoSettings s;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  std::string codec;
  bool h264 = false, header = false, finished = false, opened_file = false;
  long n = 0;

  // Encoder thread (queue_frames > 0): `queued` frames wait in order; `free_slots` are reusable buffers.
  std::thread worker;
  std::mutex mu;
  std::condition_variable cv;
  std::deque<Image*> queued;
  std::vector<Image*> free_slots;
  std::vector<std::unique_ptr<Image>> slots;
  bool closing = false;        // no more frames: the worker drains the queue and exits
  bool abandon = false;        // destroyed before finish(): the worker drops what is queued
  std::exception_ptr error;    // first failure on the worker

  ~Impl() {
    stop_worker(/*drop=*/true);
    if (frame) ffmpeg().av_frame_free(&frame);
    if (pkt) ffmpeg().av_packet_free(&pkt);
    if (enc) ffmpeg().avcodec_free_context(&enc);
    if (fmt) {
      if (opened_file) ffmpeg().avio_closep(&fmt->pb);
      ffmpeg().avformat_free_context(fmt);
    }
    if (!finished) std::remove(partial.c_str());
  }

  // Converts one RGBA frame to YUV 4:2:0 and hands it to the encoder (pts = frame index).
  void encode(const Image& image, long pts) {
    if (ffmpeg().av_frame_make_writable(frame) < 0) throw std::runtime_error("video: frame not writable");
    rgba_to_yuv420p(image, frame->data, frame->linesize);
    frame->pts = pts;
    if (int r = ffmpeg().avcodec_send_frame(enc, frame); r < 0) throw std::runtime_error("video: encoding failed: " + av_error(r));
    drain(false);
  }

  void start_worker() {
    for (int i = 0; i <= s.queue_frames; ++i) {
      slots.push_back(std::make_unique<Image>(s.width, s.height));
      free_slots.push_back(slots.back().get());
    }
    worker = std::thread([this] { run_worker(); });
  }

  void run_worker() {
    long pts = 0;
    for (;;) {
      Image* img = nullptr;
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return !queued.empty() || closing || abandon; });
        if (abandon || queued.empty()) return;  // closing with nothing left
        img = queued.front();
      }
      try {
        encode(*img, pts++);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        error = std::current_exception();
        queued.clear();
        cv.notify_all();
        return;
      }
      std::lock_guard<std::mutex> lock(mu);
      queued.pop_front();
      free_slots.push_back(img);
      cv.notify_all();
    }
  }

  // Waits for the worker: after the queued frames are encoded, or (drop) at once, dropping them.
  void stop_worker(bool drop) {
    if (!worker.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mu);
      closing = true;
      abandon = abandon || drop;
    }
    cv.notify_all();
    worker.join();
  }

  // Waits for a free buffer (or the worker's error), fills it (fill(Image&)), queues it for the worker.
  template <class Fill>
  void queue(Fill&& fill) {
    Image* slot = nullptr;
    {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return !free_slots.empty() || error; });
      if (error) std::rethrow_exception(error);
      slot = free_slots.back();
      free_slots.pop_back();
    }
    fill(*slot);
    {
      std::lock_guard<std::mutex> lock(mu);
      queued.push_back(slot);
    }
    cv.notify_all();
    ++n;
  }

  void rethrow_worker_error() {
    std::lock_guard<std::mutex> lock(mu);
    if (error) std::rethrow_exception(error);
  }

  void drain(bool flush) {
    if (flush) ffmpeg().avcodec_send_frame(enc, nullptr);
    for (;;) {
      const int r = ffmpeg().avcodec_receive_packet(enc, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      if (r < 0) throw std::runtime_error("video: encoding failed: " + av_error(r));
      ffmpeg().av_packet_rescale_ts(pkt, enc->time_base, stream->time_base);
      pkt->stream_index = stream->index;
      const int w = ffmpeg().av_interleaved_write_frame(fmt, pkt);
      if (w < 0) throw InputError(path + ": cannot write video: " + av_error(w));
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, const VideoSettings& settings) : impl_(std::make_unique<Impl>()) {
  settings.validate();
  // The first FFmpeg call loads the libraries (MissingLibraryError when one is missing), before any file.
  ffmpeg().av_log_set_level(AV_LOG_ERROR);  // no encoder statistics on stderr
  Impl& m = *impl_;
  m.path = path;
  m.partial = partial_path(path);
  m.s = settings;
  const AVCodec* codec = ffmpeg().avcodec_find_encoder(AV_CODEC_ID_H264);
  m.h264 = codec != nullptr;
  if (!codec) codec = ffmpeg().avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  if (!codec) throw std::runtime_error("video: this FFmpeg has neither an H.264 nor an MPEG-4 encoder");
  m.codec = codec->name;
  if (ffmpeg().avformat_alloc_output_context2(&m.fmt, nullptr, "mp4", m.partial.c_str()) < 0 || !m.fmt) {
    throw std::runtime_error("video: FFmpeg has no mp4 muxer");
  }
  m.stream = ffmpeg().avformat_new_stream(m.fmt, nullptr);
  m.enc = ffmpeg().avcodec_alloc_context3(codec);
  m.enc->width = settings.width;
  m.enc->height = settings.height;
  m.enc->time_base = AVRational{1, settings.fps};
  m.enc->framerate = AVRational{settings.fps, 1};
  m.enc->pix_fmt = AV_PIX_FMT_YUV420P;
  m.enc->gop_size = settings.fps * 2;
  // One encoder thread: with queue_frames > 0 it runs beside the renderer, and on 2 cores x264's own frame
  // threads (FFmpeg's default) only added CPU time (measured: 1.75 vs 1.5-1.65 CPU s per video s).
  m.enc->thread_count = 1;
  if (m.fmt->oformat->flags & AVFMT_GLOBALHEADER) m.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (m.h264) {
    ffmpeg().av_opt_set(m.enc->priv_data, "preset", settings.preset.c_str(), 0);
    ffmpeg().av_opt_set(m.enc->priv_data, "crf", std::to_string(settings.crf).c_str(), 0);
    // x264's AVX-512 routines make the bitstream differ from run to run on this kind of machine (same
    // frames, one thread; measured: file sizes vary), its AVX2 ones do not: stay at AVX2 there.
    if (__builtin_cpu_supports("avx512f")) ffmpeg().av_opt_set(m.enc->priv_data, "x264-params", "asm=AVX2", 0);
  } else {
    m.enc->bit_rate = static_cast<int64_t>(settings.width) * settings.height * settings.fps / 6;  // ~0.17 bit/px
    m.enc->max_b_frames = 0;
  }
  if (int r = ffmpeg().avcodec_open2(m.enc, codec, nullptr); r < 0) {
    throw std::runtime_error("video: cannot open encoder " + m.codec + ": " + av_error(r));
  }
  ffmpeg().avcodec_parameters_from_context(m.stream->codecpar, m.enc);
  m.stream->time_base = m.enc->time_base;
  if (int r = ffmpeg().avio_open(&m.fmt->pb, m.partial.c_str(), AVIO_FLAG_WRITE); r < 0) {
    throw InputError(path + ": cannot write video: " + av_error(r));
  }
  m.opened_file = true;
  if (int r = ffmpeg().avformat_write_header(m.fmt, nullptr); r < 0) {
    throw InputError(path + ": cannot write video header: " + av_error(r));
  }
  m.header = true;
  m.frame = ffmpeg().av_frame_alloc();
  m.frame->format = AV_PIX_FMT_YUV420P;
  m.frame->width = settings.width;
  m.frame->height = settings.height;
  if (ffmpeg().av_frame_get_buffer(m.frame, 0) < 0) throw std::runtime_error("video: cannot allocate a frame");
  m.pkt = ffmpeg().av_packet_alloc();
  if (settings.queue_frames > 0) m.start_worker();
}

VideoWriter::~VideoWriter() = default;

namespace {
void check_frame(bool finished, const Image& image, const VideoSettings& s) {
  if (finished) throw std::logic_error("VideoWriter: add_frame after finish");
  if (image.width != s.width || image.height != s.height) {
    throw std::invalid_argument("VideoWriter: frame size differs from the video size");
  }
}
}  // namespace

// Waits for a free buffer (or the worker's error), fills it with `fill`, queues it.
void VideoWriter::add_frame(const Image& image) {
  Impl& m = *impl_;
  check_frame(m.finished, image, m.s);
  if (!m.worker.joinable()) {
    m.encode(image, m.n++);
    return;
  }
  m.queue([&](Image& slot) { std::memcpy(slot.rgba.data(), image.rgba.data(), image.rgba.size()); });
}

void VideoWriter::add_frame_swap(Image& frame) {
  Impl& m = *impl_;
  check_frame(m.finished, frame, m.s);
  if (!m.worker.joinable()) {
    m.encode(frame, m.n++);
    return;
  }
  m.queue([&](Image& slot) { std::swap(slot, frame); });
}

void VideoWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  m.stop_worker(/*drop=*/false);
  m.rethrow_worker_error();
  m.drain(true);
  if (int r = ffmpeg().av_write_trailer(m.fmt); r < 0) throw InputError(m.path + ": cannot write video trailer: " + av_error(r));
  ffmpeg().avio_closep(&m.fmt->pb);
  m.opened_file = false;
  m.finished = true;  // the partial file is gone either way now
  commit_partial(m.partial, m.path, "video");
}

const std::string& VideoWriter::codec_name() const { return impl_->codec; }
bool VideoWriter::is_h264() const { return impl_->h264; }
long VideoWriter::frames() const { return impl_->n; }

}  // namespace phd::render
