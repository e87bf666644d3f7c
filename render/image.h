// SPDX-License-Identifier: BSD-3-Clause
// 8-bit RGBA images, rows top to bottom; PNG files through libpng; an image-difference metric for
// golden-image tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace phd::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // [height][width][4], row 0 at the top
  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(static_cast<size_t>(w) * h * 4, 0) {}
  std::uint8_t* pixel(int x, int y) { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
  const std::uint8_t* pixel(int x, int y) const { return &rgba[(static_cast<size_t>(y) * width + x) * 4]; }
};

// PNG row filters: Adaptive lets libpng choose one per row (photographic images such as rendered
// scenes); None suits flat-colour drawings (figures), whose files come out both smaller and about twice
// as quick to compress unfiltered (README, "Figures on the CPU").
enum class PngFilter { Adaptive, None };

// Writes through a partial file beside it and a rename (physics/output_file.h); never over a non-file. Throws phd::InputError("<path>: cannot write PNG: ...")
// when the file cannot be written (missing folder, no permission). An image opaque everywhere is
// written as RGB (read_png gives it back with alpha 255), any other as RGBA.
void write_png(const std::string& path, const Image& image, PngFilter filter = PngFilter::Adaptive);
// Throws phd::InputError when the file is missing or not a PNG.
Image read_png(const std::string& path);

// Difference of two images of the same size.
//   bad_fraction: fraction of pixels whose largest channel difference (R, G, B) exceeds `threshold`
//   max_diff: largest channel difference anywhere;  psnr_db: 10 log10(255^2 / MSE) over R, G, B
//   (infinite for identical images).
struct ImageDiff {
  bool same_size = false;
  double bad_fraction = 1.0;
  int max_diff = 255;
  double psnr_db = 0.0;
};
ImageDiff compare_images(const Image& a, const Image& b, int threshold = 8);

// Simple content statistics for sanity checks (black or empty frames, missing objects).
struct ImageStats {
  double mean_luma = 0.0;       // 0..255
  double luma_stddev = 0.0;
  int distinct_colors = 0;      // distinct RGB values (capped at 65536)
};
ImageStats image_stats(const Image& image);

// Fraction of pixels within `tolerance` (per channel) of an RGB colour.
double color_fraction(const Image& image, std::uint8_t r, std::uint8_t g, std::uint8_t b, int tolerance);

}  // namespace phd::render
