// SPDX-License-Identifier: BSD-3-Clause
#include "render/image.h"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <csetjmp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <unordered_set>
#include <vector>

#include "physics/errors.h"
#include "physics/output_file.h"

namespace phd::render {

namespace {

struct PngError {
  char message[200] = "libpng failed";
};

void png_fail(png_structp png, png_const_charp message) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->message, sizeof e->message, "%s", message);
  png_longjmp(png, 1);
}
void png_ignore_warning(png_structp, png_const_charp) {}

// Encodes rows of `channels` (3: RGB, 4: RGBA) bytes per pixel to f. libpng reports errors by a
// longjmp back to the setjmp here, so this function holds nothing a jump would leak but the png
// structs, destroyed on both paths.
bool encode_png(std::FILE* f, const std::uint8_t* pixels, int width, int height, int channels, int filters,
                PngError& error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, png_fail, png_ignore_warning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
  png_write_info(png, info);
  const size_t stride = static_cast<size_t>(width) * channels;
  for (int y = 0; y < height; ++y) png_write_row(png, pixels + stride * y);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void write_png(const std::string& path, const Image& image, PngFilter filter) {
  if (image.width <= 0 || image.height <= 0) throw InputError(path + ": cannot write PNG: empty image");
  const size_t n = static_cast<size_t>(image.width) * image.height;
  bool opaque = true;
  for (size_t i = 0; i < n && opaque; ++i) opaque = image.rgba[i * 4 + 3] == 255;
  std::vector<std::uint8_t> rgb;
  if (opaque) {  // the same pixels in 3/4 of the bytes: smaller and quicker to compress
    rgb.resize(n * 3);
    for (size_t i = 0; i < n; ++i) std::memcpy(&rgb[i * 3], &image.rgba[i * 4], 3);
  }
  const std::string partial = partial_path(path);
  FILE* f = std::fopen(partial.c_str(), "wb");
  if (f == nullptr) throw InputError(path + ": cannot write PNG: " + std::strerror(errno));
  PngError error;
  const int filters = filter == PngFilter::None ? PNG_FILTER_NONE : PNG_ALL_FILTERS;
  const bool ok = encode_png(f, opaque ? rgb.data() : image.rgba.data(), image.width, image.height, opaque ? 3 : 4,
                             filters, error);
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) {
    std::remove(partial.c_str());
    throw InputError(path + ": cannot write PNG: " + (ok ? std::string("write failed (disk full?)") : std::string(error.message)));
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
