// SPDX-License-Identifier: BSD-3-Clause
#include "render/image.h"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <unordered_set>

#include "physics/errors.h"
#include "physics/output_file.h"

namespace phd::render {

void write_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) throw InputError(path + ": cannot write PNG: empty image");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  const std::string partial = partial_path(path);
  FILE* f = std::fopen(partial.c_str(), "wb");
  if (f == nullptr) throw InputError(path + ": cannot write PNG: " + std::strerror(errno));
  const int ok = png_image_write_to_stdio(&png, f, 0, image.rgba.data(), 0, nullptr);
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(partial.c_str());
    throw InputError(path + ": cannot write PNG: " + (ok ? std::string("write failed (disk full?)") : std::string(png.message)));
  }
  commit_partial(partial, path, "PNG");
}

Image read_png(const std::string& path) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    throw InputError(path + ": cannot read PNG: " + std::string(png.message));
  }
  png.format = PNG_FORMAT_RGBA;
  Image img(static_cast<int>(png.width), static_cast<int>(png.height));
  if (!png_image_finish_read(&png, nullptr, img.rgba.data(), 0, nullptr)) {
    png_image_free(&png);
    throw InputError(path + ": cannot read PNG: " + std::string(png.message));
  }
  return img;
}

ImageDiff compare_images(const Image& a, const Image& b, int threshold) {
  ImageDiff d;
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) return d;
  d.same_size = true;
  const size_t n = static_cast<size_t>(a.width) * a.height;
  size_t bad = 0;
  double se = 0.0;
  int max_diff = 0;
  for (size_t i = 0; i < n; ++i) {
    int m = 0;
    for (int c = 0; c < 3; ++c) {
      const int diff = std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c]));
      m = std::max(m, diff);
      se += double(diff) * diff;
    }
    max_diff = std::max(max_diff, m);
    if (m > threshold) ++bad;
  }
  d.bad_fraction = n ? double(bad) / n : 0.0;
  d.max_diff = max_diff;
  const double mse = n ? se / (3.0 * n) : 0.0;
  d.psnr_db = mse > 0.0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  return d;
}

ImageStats image_stats(const Image& image) {
  ImageStats s;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  if (n == 0) return s;
  double sum = 0.0, sum2 = 0.0;
  std::unordered_set<std::uint32_t> colors;
  for (size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = &image.rgba[i * 4];
    const double y = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
    sum += y;
    sum2 += y * y;
    if (colors.size() < 65536) colors.insert(std::uint32_t(p[0]) << 16 | std::uint32_t(p[1]) << 8 | p[2]);
  }
  s.mean_luma = sum / n;
  s.luma_stddev = std::sqrt(std::max(0.0, sum2 / n - s.mean_luma * s.mean_luma));
  s.distinct_colors = static_cast<int>(colors.size());
  return s;
}

double color_fraction(const Image& image, std::uint8_t r, std::uint8_t g, std::uint8_t b, int tolerance) {
  const size_t n = static_cast<size_t>(image.width) * image.height;
  if (n == 0) return 0.0;
  size_t hits = 0;
  for (size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = &image.rgba[i * 4];
    if (std::abs(p[0] - r) <= tolerance && std::abs(p[1] - g) <= tolerance && std::abs(p[2] - b) <= tolerance) ++hits;
  }
  return double(hits) / n;
}

}  // namespace phd::render
