// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "physics/errors.h"
#include "render/image.h"
#include "render/video_writer.h"

namespace phd::render {
namespace {

namespace fs = std::filesystem;

// True when a partial file of `path` ("<name>.partial-<pid>-<n>", physics/output_file.h) is left beside it.
bool has_partial_beside(const std::string& path) {
  const fs::path p(path);
  for (const auto& e : fs::directory_iterator(p.parent_path())) {
    if (e.path().filename().string().rfind(p.filename().string() + ".partial", 0) == 0) return true;
  }
  return false;
}

Image gradient(int w, int h, int shift = 0) {
  Image img(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.pixel(x, y);
      p[0] = static_cast<std::uint8_t>((x * 4 + shift) & 255);
      p[1] = static_cast<std::uint8_t>(y * 4);
      p[2] = 128;
      p[3] = 255;
    }
  }
  return img;
}

TEST(Png, RoundTrip) {
  const std::string path = ::testing::TempDir() + "phd_png_test.png";
  const Image a = gradient(64, 48);
  write_png(path, a);
  const Image b = read_png(path);
  EXPECT_EQ(b.width, 64);
  EXPECT_EQ(b.height, 48);
  EXPECT_TRUE(a.rgba == b.rgba);
  EXPECT_FALSE(has_partial_beside(path));
  // An opaque image is stored as RGB (colour type 2, byte 25 of the file), one with any alpha < 255 as
  // RGBA (6); both read back as they were, unfiltered too.
  auto colour_type = [&] {
    std::ifstream f(path, std::ios::binary);
    const std::string head((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    return head.size() > 25 ? int(static_cast<unsigned char>(head[25])) : -1;
  };
  EXPECT_EQ(colour_type(), 2);
  Image c = gradient(64, 48, 7);
  c.pixel(5, 6)[3] = 200;
  write_png(path, c, PngFilter::None);
  EXPECT_EQ(colour_type(), 6);
  EXPECT_TRUE(read_png(path).rgba == c.rgba);
}

TEST(Png, UnwritablePathIsAnInputError) {
  try {
    write_png("/nonexistent_dir/x.png", gradient(8, 8));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/x.png"), std::string::npos);
  }
  EXPECT_THROW(read_png("/nonexistent_dir/x.png"), InputError);
}

TEST(ImageDiff, MetricCountsPixelsOverThreshold) {
  const Image a = gradient(100, 100);
  Image b = a;
  const ImageDiff same = compare_images(a, b);
  EXPECT_EQ(same.bad_fraction, 0.0);
  EXPECT_TRUE(std::isinf(same.psnr_db));
  for (int x = 0; x < 10; ++x) b.pixel(x, 0)[0] ^= 0x40;  // 10 of 10000 pixels off by 64
  b.pixel(50, 50)[1] += 8;                                  // at the threshold: not counted
  const ImageDiff d = compare_images(a, b, 8);
  EXPECT_NEAR(d.bad_fraction, 0.001, 1e-12);
  EXPECT_EQ(d.max_diff, 64);
  EXPECT_GT(d.psnr_db, 30.0);
  EXPECT_FALSE(compare_images(a, gradient(100, 99)).same_size);
}

TEST(Video, WritesMp4WithH264OrMpeg4) {
  const std::string path = ::testing::TempDir() + "phd_video_test.mp4";
  fs::remove(path);
  VideoSettings s;
  s.width = 64;
  s.height = 48;
  s.fps = 30;
  std::string codec;
  {
    VideoWriter w(path, s);
    codec = w.codec_name();
    for (int i = 0; i < 15; ++i) w.add_frame(gradient(64, 48, i * 8));
    EXPECT_FALSE(fs::exists(path)) << "the video appears only when finished";
    w.finish();
    EXPECT_EQ(w.frames(), 15);
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(has_partial_beside(path));
  std::ifstream f(path, std::ios::binary);
  char head[12] = {};
  f.read(head, 12);
  EXPECT_EQ(std::string(head + 4, 4), "ftyp");  // ISO base media (MP4)
  EXPECT_TRUE(codec == "libx264" || codec == "h264" || codec == "mpeg4" || codec.find("264") != std::string::npos) << codec;
  fs::remove(path);
}

TEST(Video, InterruptedVideoLeavesNoFile) {
  const std::string path = ::testing::TempDir() + "phd_video_interrupted.mp4";
  fs::remove(path);
  VideoSettings s;
  s.width = 64;
  s.height = 48;
  {
    VideoWriter w(path, s);
    for (int i = 0; i < 5; ++i) w.add_frame(gradient(64, 48, i));
    // destroyed without finish(): what an exception (interrupt) does
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(has_partial_beside(path));
}

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// The encoder thread writes exactly the file the serial writer writes (same frames, same order), with any
// queue length, and the caller may reuse its image right after add_frame().
TEST(Video, EncoderThreadWritesTheSameFileAsSerial) {
  auto write = [](const std::string& path, int queue_frames) {
    fs::remove(path);
    VideoSettings s;
    s.width = 96;
    s.height = 64;
    s.queue_frames = queue_frames;
    VideoWriter w(path, s);
    Image frame(96, 64);
    for (int i = 0; i < 40; ++i) {
      frame = gradient(96, 64, i * 5);  // the same Image object, overwritten every frame
      for (int x = 0; x < 8; ++x) frame.pixel((i * 2 + x) % 96, 32)[1] = 255;  // a moving mark
      w.add_frame(frame);
    }
    EXPECT_EQ(w.frames(), 40);
    w.finish();
    return file_bytes(path);
  };
  const std::string dir = ::testing::TempDir();
  const std::string serial = write(dir + "phd_video_serial.mp4", 0);
  ASSERT_GT(serial.size(), 1000u);
  EXPECT_EQ(write(dir + "phd_video_serial2.mp4", 0), serial) << "the serial writer itself is not deterministic";
  EXPECT_EQ(write(dir + "phd_video_q1.mp4", 1), serial);
  EXPECT_EQ(write(dir + "phd_video_q2.mp4", 2), serial);
  EXPECT_EQ(write(dir + "phd_video_q8.mp4", 8), serial);
  // add_frame_swap: the writer takes the pixels and hands back a buffer of the same size.
  {
    const std::string path = dir + "phd_video_swap.mp4";
    VideoSettings s;
    s.width = 96;
    s.height = 64;
    VideoWriter w(path, s);
    Image frame(96, 64);
    for (int i = 0; i < 40; ++i) {
      ASSERT_EQ(frame.width, 96);
      ASSERT_EQ(frame.rgba.size(), 96u * 64u * 4u);
      const Image g = gradient(96, 64, i * 5);
      std::memcpy(frame.rgba.data(), g.rgba.data(), g.rgba.size());  // drawn into the buffer it holds now
      for (int x = 0; x < 8; ++x) frame.pixel((i * 2 + x) % 96, 32)[1] = 255;
      w.add_frame_swap(frame);
    }
    w.finish();
    EXPECT_EQ(file_bytes(path), serial);
    fs::remove(path);
  }
  for (const char* f : {"phd_video_serial.mp4", "phd_video_serial2.mp4", "phd_video_q1.mp4", "phd_video_q2.mp4",
                        "phd_video_q8.mp4"}) {
    fs::remove(dir + f);
  }
}

// Destroyed before finish() with frames still queued for the encoder thread: no file, no partial file.
TEST(Video, InterruptedPipelinedVideoLeavesNoFile) {
  for (int queue : {0, 2, 8}) {
    const std::string path = ::testing::TempDir() + "phd_video_interrupted_q.mp4";
    fs::remove(path);
    VideoSettings s;
    s.width = 320;
    s.height = 240;
    s.queue_frames = queue;
    {
      VideoWriter w(path, s);
      for (int i = 0; i < 12; ++i) w.add_frame(gradient(320, 240, i));
    }
    EXPECT_FALSE(fs::exists(path)) << queue;
    EXPECT_FALSE(has_partial_beside(path)) << queue;
  }
}

// A write that fails on the encoder thread mid-stream (here the file system refuses to grow the file:
// RLIMIT_FSIZE, with SIGXFSZ ignored so write() returns EFBIG) surfaces as a one-line InputError naming the
// file, from a later add_frame() or from finish(), and leaves neither the file nor the partial file.
TEST(Video, WriteErrorMidStreamIsThrownAndLeavesNoFile) {
  for (int queue : {0, 2}) {
    const std::string path = ::testing::TempDir() + "phd_video_write_error.mp4";
    fs::remove(path);
    VideoSettings s;
    s.width = 320;
    s.height = 240;
    s.queue_frames = queue;
    // Restores the file-size limit and SIGXFSZ's handler however the block is left.
    struct Restore {
      rlimit limit{};
      void (*handler)(int) = SIG_DFL;
      ~Restore() {
        setrlimit(RLIMIT_FSIZE, &limit);
        std::signal(SIGXFSZ, handler);
      }
    };
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    std::string message;
    long frames_added = 0;
    {
      Restore restore{old, std::signal(SIGXFSZ, SIG_IGN)};
      VideoWriter w(path, s);
      rlimit small = old;
      small.rlim_cur = 64 * 1024;  // bytes
      ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
      std::uint32_t x = 12345u;  // noise frames: ~50 kB each, so the limit is reached within a few
      Image noise(320, 240);
      try {
        for (int i = 0; i < 300; ++i) {
          for (auto& b : noise.rgba) {
            x = x * 1664525u + 1013904223u;
            b = static_cast<std::uint8_t>(x >> 24);
          }
          w.add_frame(noise);
          ++frames_added;
        }
        w.finish();
      } catch (const InputError& e) {
        message = e.what();
      }
    }
    EXPECT_NE(message.find(path), std::string::npos) << queue << ": " << message;
    EXPECT_NE(message.find("cannot write video"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_LT(frames_added, 300) << "the error surfaced only at finish()";
    EXPECT_FALSE(fs::exists(path)) << queue;
    EXPECT_FALSE(has_partial_beside(path)) << queue;
  }
}

// BT.601 limited range: black 16, white 235; red (Y, Cb, Cr) = (82, 90, 240), blue Y 41; chroma is the
// mean over each 2x2 block.
TEST(Video, RgbaToYuv420pIsBt601LimitedRange) {
  Image img(4, 2);
  auto set = [&](int x, int y, int r, int g, int b) {
    std::uint8_t* p = img.pixel(x, y);
    p[0] = std::uint8_t(r), p[1] = std::uint8_t(g), p[2] = std::uint8_t(b), p[3] = 255;
  };
  for (int y = 0; y < 2; ++y) {
    set(0, y, 255, 0, 0);
    set(1, y, 255, 0, 0);
    set(2, y, y ? 255 : 0, y ? 255 : 0, y ? 255 : 0);  // black over white
    set(3, y, 0, 0, 255);
  }
  std::uint8_t Y[8], U[2], V[2];
  std::uint8_t* planes[3] = {Y, U, V};
  const int linesize[3] = {4, 2, 2};
  rgba_to_yuv420p(img, planes, linesize);
  EXPECT_EQ(Y[0], 82);
  EXPECT_EQ(Y[2], 16);
  EXPECT_EQ(Y[6], 235);
  EXPECT_EQ(Y[3], 41);
  EXPECT_EQ(U[0], 90);
  EXPECT_EQ(V[0], 240);
  // right block: mean of black, white and two blues = (64, 64, 191)
  EXPECT_EQ(U[1], ((-38 * 64 - 74 * 64 + 112 * 191 + 128) >> 8) + 128);
  EXPECT_EQ(V[1], ((112 * 64 - 94 * 64 - 18 * 191 + 128) >> 8) + 128);
}

TEST(Video, BadPresetAndQueueAreInputErrors) {
  VideoSettings s;
  s.preset = "turbo";
  try {
    s.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("turbo"), std::string::npos) << e.what();
  }
  s.preset = "ultrafast";
  EXPECT_NO_THROW(s.validate());
  s.queue_frames = -1;
  EXPECT_THROW(s.validate(), InputError);
  s.queue_frames = 17;
  EXPECT_THROW(s.validate(), InputError);
}

TEST(Video, BadSizeAndPathAreInputErrors) {
  VideoSettings s;
  s.width = 0;
  EXPECT_THROW(s.validate(), InputError);
  s.width = 641;
  EXPECT_THROW(s.validate(), InputError);
  s.width = 640;
  s.fps = 0;
  EXPECT_THROW(s.validate(), InputError);
  s.fps = 30;
  s.width = 64;
  s.height = 48;
  EXPECT_THROW(VideoWriter("/nonexistent_dir/v.mp4", s), InputError);
  s.height = 0;
  EXPECT_THROW(VideoWriter(::testing::TempDir() + "v.mp4", s), InputError);
}

}  // namespace
}  // namespace phd::render
