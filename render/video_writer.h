// SPDX-License-Identifier: BSD-3-Clause
// MP4 video through FFmpeg's libraries: H.264 when this FFmpeg has an encoder for it (libx264 on
// Debian), else MPEG-4 part 2 (the choice is reported by codec_name()). Frames are RGBA Images,
// converted to YUV 4:2:0 (BT.601 limited range, as swscale would, in a plain vectorised loop). The
// file is written to a partial file beside it (physics/output_file.h) and renamed onto
// <path> by finish(); a writer destroyed before finish() (error, interrupt) removes the partial file,
// so an interrupted video never leaves a truncated file behind.
//
// Pipelining (VideoSettings::queue_frames > 0): add_frame() copies the frame into one of queue_frames + 1
// preallocated buffers and returns; a worker thread converts and encodes the frames in the order they
// were added while the caller renders the next one. add_frame() blocks while the queue is full. The file
// is byte-for-byte the one the serial writer (queue_frames = 0) makes. An error on the worker is thrown
// by the next add_frame() or by finish().
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "render/image.h"

namespace phd::render {

// RGBA -> YUV 4:2:0 planes (Y: width x height, U and V: half size each way), ITU-R BT.601 limited range
// (swscale's default, and what players assume for untagged H.264); chroma from the mean of each 2x2 block.
// Width and height even.
void rgba_to_yuv420p(const Image& rgba, std::uint8_t* const planes[3], const int linesize[3]);

struct VideoSettings {
  int width = 1280, height = 720;   // px, even (YUV 4:2:0)
  int fps = 30;
  int crf = 20;                     // H.264 quality (lower is better); MPEG-4 uses a bit rate instead
  std::string preset = "veryfast";  // H.264 encoder speed preset (x264: ultrafast .. placebo)
  int queue_frames = 2;             // frames buffered for the encoder thread; 0: encode in add_frame()
  void validate() const;            // throws phd::InputError naming the field
};

class VideoWriter {
 public:
  // Throws phd::InputError if the file cannot be created, std::runtime_error if FFmpeg fails,
  // MissingLibraryError (render/dynamic_library.h) if FFmpeg's libraries cannot be loaded (the first
  // VideoWriter of a process loads them).
  VideoWriter(const std::string& path, const VideoSettings& settings);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends a frame (frame index n is shown at n / fps seconds). The image must have the video's size.
  // The image may be reused by the caller as soon as this returns.
  void add_frame(const Image& frame);
  // The same, without copying the pixels: with the encoder thread `frame` is swapped with a free buffer
  // and afterwards holds other pixels (of the video's size, so a renderer can draw into it again).
  void add_frame_swap(Image& frame);
  // Flushes the encoder, writes the trailer and renames the partial file onto the path.
  void finish();

  const std::string& codec_name() const;   // "libx264" or "mpeg4"
  bool is_h264() const;
  long frames() const;    // frames added so far

  // The x264 speed presets, fastest first.
  static const char* const kH264Presets[10];

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace phd::render
