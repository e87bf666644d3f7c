#include "render/video_writer.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "physics/errors.h"

namespace phd::render {
namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

}  // namespace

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
}

struct VideoWriter::Impl {
  std::string path, partial;
  VideoSettings s;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  SwsContext* sws = nullptr;
  std::string codec;
  bool h264 = false, header = false, finished = false, opened_file = false;
  long n = 0;

  ~Impl() {
    if (sws) sws_freeContext(sws);
    if (frame) av_frame_free(&frame);
    if (pkt) av_packet_free(&pkt);
    if (enc) avcodec_free_context(&enc);
    if (fmt) {
      if (opened_file) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
    }
    if (!finished) std::remove(partial.c_str());
  }

  void drain(bool flush) {
    if (flush) avcodec_send_frame(enc, nullptr);
    for (;;) {
      const int r = avcodec_receive_packet(enc, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      if (r < 0) throw std::runtime_error("video: encoding failed: " + av_error(r));
      av_packet_rescale_ts(pkt, enc->time_base, stream->time_base);
      pkt->stream_index = stream->index;
      const int w = av_interleaved_write_frame(fmt, pkt);
      if (w < 0) throw InputError(path + ": cannot write video: " + av_error(w));
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, const VideoSettings& settings) : impl_(std::make_unique<Impl>()) {
  settings.validate();
  av_log_set_level(AV_LOG_ERROR);  // no encoder statistics on stderr
  Impl& m = *impl_;
  m.path = path;
  m.partial = path + ".partial";
  m.s = settings;
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_H264);
  m.h264 = codec != nullptr;
  if (!codec) codec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  if (!codec) throw std::runtime_error("video: this FFmpeg has neither an H.264 nor an MPEG-4 encoder");
  m.codec = codec->name;
  if (avformat_alloc_output_context2(&m.fmt, nullptr, "mp4", m.partial.c_str()) < 0 || !m.fmt) {
    throw std::runtime_error("video: FFmpeg has no mp4 muxer");
  }
  m.stream = avformat_new_stream(m.fmt, nullptr);
  m.enc = avcodec_alloc_context3(codec);
  m.enc->width = settings.width;
  m.enc->height = settings.height;
  m.enc->time_base = AVRational{1, settings.fps};
  m.enc->framerate = AVRational{settings.fps, 1};
  m.enc->pix_fmt = AV_PIX_FMT_YUV420P;
  m.enc->gop_size = settings.fps * 2;
  m.enc->thread_count = 0;  // FFmpeg picks
  if (m.fmt->oformat->flags & AVFMT_GLOBALHEADER) m.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (m.h264) {
    av_opt_set(m.enc->priv_data, "preset", settings.preset.c_str(), 0);
    av_opt_set(m.enc->priv_data, "crf", std::to_string(settings.crf).c_str(), 0);
  } else {
    m.enc->bit_rate = static_cast<int64_t>(settings.width) * settings.height * settings.fps / 6;  // ~0.17 bit/px
    m.enc->max_b_frames = 0;
  }
  if (int r = avcodec_open2(m.enc, codec, nullptr); r < 0) {
    throw std::runtime_error("video: cannot open encoder " + m.codec + ": " + av_error(r));
  }
  avcodec_parameters_from_context(m.stream->codecpar, m.enc);
  m.stream->time_base = m.enc->time_base;
  if (int r = avio_open(&m.fmt->pb, m.partial.c_str(), AVIO_FLAG_WRITE); r < 0) {
    throw InputError(path + ": cannot write video: " + av_error(r));
  }
  m.opened_file = true;
  if (int r = avformat_write_header(m.fmt, nullptr); r < 0) {
    throw InputError(path + ": cannot write video header: " + av_error(r));
  }
  m.header = true;
  m.frame = av_frame_alloc();
  m.frame->format = AV_PIX_FMT_YUV420P;
  m.frame->width = settings.width;
  m.frame->height = settings.height;
  if (av_frame_get_buffer(m.frame, 0) < 0) throw std::runtime_error("video: cannot allocate a frame");
  m.pkt = av_packet_alloc();
  m.sws = sws_getContext(settings.width, settings.height, AV_PIX_FMT_RGBA, settings.width, settings.height,
                         AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (!m.sws) throw std::runtime_error("video: cannot create the colour converter");
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::add_frame(const Image& image) {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("VideoWriter: add_frame after finish");
  if (image.width != m.s.width || image.height != m.s.height) {
    throw std::invalid_argument("VideoWriter: frame size differs from the video size");
  }
  if (av_frame_make_writable(m.frame) < 0) throw std::runtime_error("video: frame not writable");
  const uint8_t* src[1] = {image.rgba.data()};
  const int stride[1] = {image.width * 4};
  sws_scale(m.sws, src, stride, 0, image.height, m.frame->data, m.frame->linesize);
  m.frame->pts = m.n++;
  if (int r = avcodec_send_frame(m.enc, m.frame); r < 0) throw std::runtime_error("video: encoding failed: " + av_error(r));
  m.drain(false);
}

void VideoWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  m.drain(true);
  if (int r = av_write_trailer(m.fmt); r < 0) throw InputError(m.path + ": cannot write video trailer: " + av_error(r));
  avio_closep(&m.fmt->pb);
  m.opened_file = false;
  std::error_code ec;
  std::filesystem::rename(m.partial, m.path, ec);
  if (ec) throw InputError(m.path + ": cannot write video: " + ec.message());
  m.finished = true;
}

const std::string& VideoWriter::codec_name() const { return impl_->codec; }
bool VideoWriter::is_h264() const { return impl_->h264; }
long VideoWriter::frames() const { return impl_->n; }

}  // namespace phd::render
