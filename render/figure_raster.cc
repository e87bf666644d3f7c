// SPDX-License-Identifier: BSD-3-Clause
#include "render/figure_raster.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace phd::render {
namespace {

constexpr int kSamples = 16;
constexpr std::uint16_t kAllSamples = 0xFFFF;

// Sample k of a pixel at ((k + 0.5) / 16, ((5 k) mod 16 + 0.5) / 16) [px] from its top-left corner: a
// rank-1 lattice, one sample in every row and every column of the 16 x 16 sub-grid, so a near-horizontal
// or near-vertical edge gets 16 coverage levels, and samples at least 0.19 px apart.
struct SamplePattern {
  std::array<double, kSamples> x{}, y{};
  SamplePattern() {
    for (int k = 0; k < kSamples; ++k) {
      x[k] = (k + 0.5) / kSamples;
      y[k] = ((5 * k) % kSamples + 0.5) / kSamples;
    }
  }
};
const SamplePattern kPattern;

// Pixels [x0, x1) x [y0, y1).
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

PixelBox intersect(const PixelBox& a, const PixelBox& b) {
  return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
}

// Like the GL scissor of a clip box: whole pixels from the floor of its minimum to the ceiling of its maximum.
// Clamped to +-2^30 first (an empty box is +-DBL_MAX; a NaN becomes 0), so the casts are defined.
PixelBox pixel_box(const Eigen::AlignedBox2d& b) {
  auto to_int = [](double v) { return std::isnan(v) ? 0 : static_cast<int>(std::clamp(v, -1073741824.0, 1073741824.0)); };
  return {to_int(std::floor(b.min().x())), to_int(std::floor(b.min().y())), to_int(std::ceil(b.max().x())),
          to_int(std::ceil(b.max().y()))};
}

using Quad = std::array<Eigen::Vector2d, 4>;

// A convex quad ready for scanning: edge functions E_e(x, y) = a x + b y + c, >= 0 inside, scaled to
// pixels of distance; per edge its sample offsets (E at each sample minus E at the pixel's top-left
// corner) and the least of E over a pixel relative to that corner.
struct PreparedQuad {
  Quad q;
  std::array<double, 4> a{}, b{}, c{}, corner_min{}, inv_a{}, inv_dy{};
  std::array<std::array<float, kSamples>, 4> off{};
  double ymin = 0.0, ymax = 0.0;

  // False for a quad of no area or with a non-finite corner.
  bool prepare(const Quad& quad) {
    q = quad;
    for (const auto& p : q) {
      if (!p.allFinite()) return false;
    }
    double area2 = 0.0;
    for (int e = 0; e < 4; ++e) area2 += q[e].x() * q[(e + 1) % 4].y() - q[(e + 1) % 4].x() * q[e].y();
    if (!(std::abs(area2) > 1e-12)) return false;
    const double s = area2 > 0.0 ? 1.0 : -1.0;
    ymin = ymax = q[0].y();
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector2d& p = q[e];
      const Eigen::Vector2d& r = q[(e + 1) % 4];
      const double len = (r - p).norm();
      const double dy = r.y() - p.y();
      a[e] = len > 0.0 ? -dy * s / len : 0.0;
      b[e] = len > 0.0 ? (r.x() - p.x()) * s / len : 0.0;
      c[e] = -(a[e] * p.x() + b[e] * p.y());
      corner_min[e] = std::min(0.0, a[e]) + std::min(0.0, b[e]);
      inv_dy[e] = dy != 0.0 ? 1.0 / dy : 0.0;
      inv_a[e] = a[e] != 0.0 ? 1.0 / a[e] : 0.0;
      for (int k = 0; k < kSamples; ++k) off[e][k] = static_cast<float>(a[e] * kPattern.x[k] + b[e] * kPattern.y[k]);
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    }
    return true;
  }

  // The x extent [lo, hi] of the quad's part within the row band y in [y0, y0 + 1]: the extremes are
  // reached where its edges, clipped to the band, end.
  void band_extent(double y0, double& lo, double& hi) const {
    const double y1 = y0 + 1.0;
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector2d& p = q[e];
      const Eigen::Vector2d& r = q[(e + 1) % 4];
      double t0 = 0.0, t1 = 1.0;
      if (inv_dy[e] == 0.0) {
        if (p.y() < y0 || p.y() > y1) continue;
      } else {
        const double ta = (y0 - p.y()) * inv_dy[e], tb = (y1 - p.y()) * inv_dy[e];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
        if (t0 > t1) continue;
      }
      const double xa = p.x() + (r.x() - p.x()) * t0, xb = p.x() + (r.x() - p.x()) * t1;
      lo = std::min({lo, xa, xb});
      hi = std::max({hi, xa, xb});
    }
  }

  // Pixels [x0, x1) of row y that lie wholly inside (every edge's least value over the pixel >= 0),
  // clamped to [lo, hi); empty when x1 <= x0.
  void full_span(int y, int lo, int hi, int& x0, int& x1) const {
    double l = lo, h = hi - 1;  // inclusive pixel indices
    for (int e = 0; e < 4; ++e) {
      const double r = -(b[e] * y + c[e] + corner_min[e]);  // need a x >= r
      if (a[e] > 0.0) {
        l = std::max(l, std::ceil(r * inv_a[e]));
      } else if (a[e] < 0.0) {
        h = std::min(h, std::floor(r * inv_a[e]));
      } else if (r > 0.0) {
        h = l - 1;
      }
    }
    if (h >= l) {
      x0 = static_cast<int>(l);
      x1 = static_cast<int>(h) + 1;
    } else {
      x0 = x1 = lo;
    }
  }

  // The samples of pixel (x, y) inside the quad. The SSE2 path (every x86-64) and the portable one
  // make the same single-precision additions and comparisons, so give the same bits.
  std::uint16_t samples(int x, int y) const {
    std::array<float, 4> base{};
    for (int e = 0; e < 4; ++e) base[e] = static_cast<float>(a[e] * x + b[e] * y + c[e]);
#if defined(__SSE2__)
    const __m128 zero = _mm_setzero_ps();
    unsigned mask = 0;
    for (int g = 0; g < kSamples / 4; ++g) {
      __m128 in = _mm_cmpge_ps(_mm_add_ps(_mm_set1_ps(base[0]), _mm_loadu_ps(&off[0][4 * g])), zero);
      for (int e = 1; e < 4; ++e) {
        in = _mm_and_ps(in, _mm_cmpge_ps(_mm_add_ps(_mm_set1_ps(base[e]), _mm_loadu_ps(&off[e][4 * g])), zero));
      }
      mask |= static_cast<unsigned>(_mm_movemask_ps(in)) << (4 * g);
    }
    return static_cast<std::uint16_t>(mask);
#else
    std::uint32_t mask = 0;
    for (int k = 0; k < kSamples; ++k) {
      const bool in = (base[0] + off[0][k] >= 0.0f) & (base[1] + off[1][k] >= 0.0f) & (base[2] + off[2][k] >= 0.0f) &
                      (base[3] + off[3][k] >= 0.0f);
      mask |= static_cast<std::uint32_t>(in) << k;
    }
    return static_cast<std::uint16_t>(mask);
#endif
  }
};

// Covers the pixels of `clip` that the convex quad touches: out.full(x0, x1, y) for runs of pixels
// wholly inside, out.partial(x, y, mask) for the others with their covered samples (never 0). Rows from
// the quad's top to its bottom, per row only the span the quad crosses, so the cost follows the covered
// area, not the bounding box.
template <class Out>
void raster_quad(const Quad& quad, const PixelBox& clip, Out& out) {
  PreparedQuad pq;
  if (!pq.prepare(quad)) return;
  // Limits clamped in double before they become ints: a quad may reach far beyond the image.
  const double ry0 = std::max<double>(clip.y0, std::floor(pq.ymin)), ry1 = std::min<double>(clip.y1, std::ceil(pq.ymax));
  if (!(ry0 < ry1)) return;
  for (int y = static_cast<int>(ry0); y < static_cast<int>(ry1); ++y) {
    double xlo, xhi;
    pq.band_extent(y, xlo, xhi);
    const double cx0 = std::max<double>(clip.x0, std::floor(xlo)), cx1 = std::min<double>(clip.x1, std::ceil(xhi));
    if (!(cx0 < cx1)) continue;
    const int c0 = static_cast<int>(cx0), c1 = static_cast<int>(cx1);
    int f0, f1;
    pq.full_span(y, c0, c1, f0, f1);
    if (f1 <= f0) f0 = f1 = c1;  // no whole pixel: all of [c0, c1) is tested sample by sample
    for (int x = c0; x < f0; ++x) {
      if (const std::uint16_t m = pq.samples(x, y)) out.partial(x, y, m);
    }
    if (f1 > f0) out.full(f0, f1, y);
    for (int x = f1; x < c1; ++x) {
      if (const std::uint16_t m = pq.samples(x, y)) out.partial(x, y, m);
    }
  }
}

// A colour as 0..255 channels and its alpha 0..1.
struct Paint {
  std::array<float, 3> rgb255{};
  std::array<std::uint8_t, 3> rgb8{};
  float alpha = 1.0f;
  explicit Paint(const Eigen::Vector4d& rgba) {
    for (int k = 0; k < 3; ++k) {
      rgb255[k] = static_cast<float>(std::clamp(rgba[k], 0.0, 1.0) * 255.0);
      rgb8[k] = static_cast<std::uint8_t>(rgb255[k] + 0.5f);
    }
    alpha = static_cast<float>(std::clamp(rgba[3], 0.0, 1.0));
  }
};

// Source-over of `paint` at weight w (alpha times coverage, 0..1) onto an opaque pixel.
inline void blend(std::uint8_t* px, const Paint& paint, float w) {
  if (w >= 1.0f) {
    px[0] = paint.rgb8[0];
    px[1] = paint.rgb8[1];
    px[2] = paint.rgb8[2];
    return;
  }
  for (int k = 0; k < 3; ++k) {
    const float d = px[k];
    px[k] = static_cast<std::uint8_t>(d + (paint.rgb255[k] - d) * w + 0.5f);
  }
}

class Rasterizer {
 public:
  Rasterizer(const Drawing& d, Font& font)
      : d_(d), font_(font), width_(static_cast<std::uint32_t>(d.width_px)), image_(d.width_px, d.height_px),
        bounds_{0, 0, d.width_px, d.height_px},
        cover_(static_cast<size_t>(d.width_px) * d.height_px, 0),
        block_(static_cast<size_t>(d.width_px) * d.height_px, 0) {
    touched_.reserve(static_cast<size_t>(d.width_px) * 8);
    // Room for a block per 8 pixels (address space only: pages are touched as blocks are made), so
    // that the pool is seldom moved as it grows.
    pool_.reserve(static_cast<size_t>(d.width_px) * d.height_px / 8 * 3 * kSamples);
    owner_.reserve(static_cast<size_t>(d.width_px) * d.height_px / 8);
  }

  Image run() {
    clear();
    for (const DrawItem2d& item : d_.items) {
      if (const auto* r = std::get_if<DrawRect>(&item)) {
        draw_rect(*r);
      } else if (const auto* l = std::get_if<DrawLine>(&item)) {
        draw_line(*l);
      } else if (const auto* t = std::get_if<DrawText>(&item)) {
        draw_text(*t);
      }
    }
    resolve_blocks();
    return std::move(image_);
  }

 private:
  void clear() {
    const Paint bg(Eigen::Vector4d(d_.background[0], d_.background[1], d_.background[2], 1.0));
    for (size_t i = 0; i < image_.rgba.size(); i += 4) {
      image_.rgba[i] = bg.rgb8[0];
      image_.rgba[i + 1] = bg.rgb8[1];
      image_.rgba[i + 2] = bg.rgb8[2];
      image_.rgba[i + 3] = 255;
    }
  }

  // Colour per sample where a pixel needs it. A pixel is one colour (image_) until an item covers part
  // of it; from then on it has a block of 16 sample colours (pool_, block_ its index + 1), each blended
  // on its own as the samples of a multisampled target are, until an opaque item covers it whole; the
  // blocks are averaged into the image at the end. So a line drawn over another one of the same place
  // hides it, edges included, rather than both showing through each other's partial coverage.
  std::uint8_t* samples_of(std::uint32_t i) {
    if (block_[i] == 0) {
      const std::uint8_t* px = &image_.rgba[static_cast<size_t>(i) * 4];
      const size_t at = pool_.size();
      pool_.resize(at + 3 * kSamples);
      for (int k = 0; k < kSamples; ++k) std::memcpy(&pool_[at + 3 * k], px, 3);
      owner_.push_back(i);
      block_[i] = static_cast<std::uint32_t>(owner_.size());
    }
    return &pool_[static_cast<size_t>(block_[i] - 1) * 3 * kSamples];
  }

  // Blends `paint` at its alpha into the samples `mask` of pixel i.
  void paint_samples(std::uint32_t i, std::uint16_t mask, const Paint& paint) {
    if (mask == kAllSamples && (paint.alpha >= 1.0f || block_[i] == 0)) {
      if (paint.alpha >= 1.0f) block_[i] = 0;  // covered whole: one colour again
      blend(&image_.rgba[static_cast<size_t>(i) * 4], paint, paint.alpha);
      return;
    }
    std::uint8_t* s = samples_of(i);
    for (unsigned m = mask; m != 0; m &= m - 1) {
      std::uint8_t* sample = s + 3 * std::countr_zero(m);
      if (paint.alpha >= 1.0f) {
        std::memcpy(sample, paint.rgb8.data(), 3);
      } else {
        blend(sample, paint, paint.alpha);
      }
    }
  }

  // Blends `paint` at weight w into the whole of pixel i (glyph coverage).
  void paint_pixel(std::uint32_t i, const Paint& paint, float w) {
    if (block_[i] == 0) {
      blend(&image_.rgba[static_cast<size_t>(i) * 4], paint, w);
      return;
    }
    std::uint8_t* s = &pool_[static_cast<size_t>(block_[i] - 1) * 3 * kSamples];
    for (int k = 0; k < kSamples; ++k) blend(s + 3 * k, paint, w);
  }

  // Each pixel that still has a block becomes the rounded mean of its samples.
  void resolve_blocks() {
    for (std::uint32_t b = 1; b <= owner_.size(); ++b) {
      const std::uint32_t i = owner_[b - 1];
      if (block_[i] != b) continue;  // dropped when an opaque item covered the pixel whole
      const std::uint8_t* s = &pool_[static_cast<size_t>(b - 1) * 3 * kSamples];
      std::uint8_t* px = &image_.rgba[static_cast<size_t>(i) * 4];
      for (int c = 0; c < 3; ++c) {
        unsigned sum = 0;
        for (int k = 0; k < kSamples; ++k) sum += s[3 * k + c];
        px[c] = static_cast<std::uint8_t>((sum + kSamples / 2) / kSamples);
      }
    }
  }

  // One quad painted on its own (a fill: nothing of the same item overlaps it).
  struct FillOut {
    Rasterizer& r;
    const Paint& paint;
    void partial(int x, int y, std::uint16_t mask) { r.paint_samples(static_cast<std::uint32_t>(y) * r.width_ + x, mask, paint); }
    void full(int x0, int x1, int y) {
      const std::uint32_t row = static_cast<std::uint32_t>(y) * r.width_;
      for (int x = x0; x < x1; ++x) r.paint_samples(row + x, kAllSamples, paint);
    }
  };
  void fill_quad(const Quad& q, const Paint& paint) {
    FillOut out{*this, paint};
    raster_quad(q, bounds_, out);
  }

  // Quads of one item are merged sample by sample into cover_ and painted once by resolve().
  struct CoverOut {
    Rasterizer& r;
    void partial(int x, int y, std::uint16_t mask) { r.add_cover(static_cast<std::uint32_t>(y) * r.width_ + x, mask); }
    void full(int x0, int x1, int y) {
      const std::uint32_t row = static_cast<std::uint32_t>(y) * r.width_;
      for (int x = x0; x < x1; ++x) r.add_cover(row + x, kAllSamples);
    }
  };
  void add_cover(std::uint32_t i, std::uint16_t mask) {
    if (cover_[i] == 0) touched_.push_back(i);
    cover_[i] = static_cast<std::uint16_t>(cover_[i] | mask);
  }
  void cover_quad(const Quad& q, const PixelBox& clip) {
    CoverOut out{*this};
    raster_quad(q, clip, out);
  }

  void resolve(const Paint& paint) {
    for (std::uint32_t i : touched_) {
      paint_samples(i, cover_[i], paint);
      cover_[i] = 0;
    }
    touched_.clear();
  }

  // A segment as a quad of width w [px]; caps: extended by w / 2 at both ends.
  void cover_segment(Eigen::Vector2d p, Eigen::Vector2d q, double w, bool caps, const PixelBox& clip) {
    Eigen::Vector2d t = q - p;
    const double len = t.norm();
    if (len < 1e-9) return;
    t /= len;
    if (caps) {
      p -= t * (0.5 * w);
      q += t * (0.5 * w);
    }
    const Eigen::Vector2d n(-t.y() * 0.5 * w, t.x() * 0.5 * w);
    cover_quad({p + n, q + n, q - n, p - n}, clip);
  }

  void draw_rect(const DrawRect& r) {
    const Eigen::Vector2d a = r.box.min(), c = r.box.max(), b(c.x(), a.y()), dd(a.x(), c.y());
    if (r.fill[3] > 0) fill_quad({a, b, c, dd}, Paint(r.fill));
    if (r.stroke[3] > 0) {
      for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, dd}, std::pair{dd, a}}) {
        cover_segment(p, q, r.stroke_px, true, bounds_);
      }
      resolve(Paint(r.stroke));
    }
  }

  void draw_line(const DrawLine& l) {
    const PixelBox clip = l.clip < 0 ? bounds_ : intersect(bounds_, pixel_box(d_.clips.at(static_cast<size_t>(l.clip))));
    if (l.style == Series::Style::Solid) {
      for (size_t i = 1; i < l.points.size(); ++i) cover_segment(l.points[i - 1], l.points[i], l.width_px, true, clip);
    } else {
      cover_dashes(l, clip);
    }
    resolve(Paint(l.rgba));
  }

  // Dashes 4 w on, 2.5 w off; dots w on, 2 w off; the state carried across the polyline's points.
  void cover_dashes(const DrawLine& l, const PixelBox& clip) {
    if (!(l.width_px > 0.0)) return;  // no ink, and a dash period of 0 would never end
    const bool dashed = l.style == Series::Style::Dashed;
    const double on = dashed ? 4 * l.width_px : l.width_px, off = dashed ? 2.5 * l.width_px : 2 * l.width_px;
    bool on_state = true;
    double remaining = on;
    for (size_t i = 1; i < l.points.size(); ++i) {
      const Eigen::Vector2d p = l.points[i - 1], q = l.points[i];
      const double len = (q - p).norm();
      double s = 0.0;
      while (len - s > 1e-9) {
        const double step = std::min(remaining, len - s);
        if (on_state) cover_segment(p + (q - p) * (s / len), p + (q - p) * ((s + step) / len), l.width_px, false, clip);
        s += step;
        remaining -= step;
        if (remaining <= 1e-9) {
          on_state = !on_state;
          remaining = on_state ? on : off;
        }
      }
    }
  }

  // Glyph texel (column i, row j) lands on pixel p0 + along * i + down * j of the glyph's top-left
  // corner p0; vertical text (along up, down to the right) covers the pixel above that point.
  void draw_text(const DrawText& t) {
    const Paint paint(t.rgba);
    const int ox = static_cast<int>(std::lround(t.origin.x())), oy = static_cast<int>(std::lround(t.origin.y()));
    double pen = 0.0;
    for (char32_t ch : decode_utf8(t.text)) {
      const Glyph& g = font_.glyph(ch, t.size_px);
      const int along0 = static_cast<int>(std::lround(pen)) + g.left, down0 = -g.top;
      for (int j = 0; j < g.height; ++j) {
        for (int i = 0; i < g.width; ++i) {
          const std::uint8_t cov = g.bitmap[static_cast<size_t>(j) * g.width + i];
          if (cov == 0) continue;
          const int x = t.vertical ? ox + down0 + j : ox + along0 + i;
          const int y = t.vertical ? oy - along0 - i - 1 : oy + down0 + j;
          if (x < 0 || y < 0 || x >= d_.width_px || y >= d_.height_px) continue;
          paint_pixel(static_cast<std::uint32_t>(y) * width_ + x, paint, paint.alpha * cov / 255.0f);
        }
      }
      pen += g.advance_px;
    }
  }

  const Drawing& d_;
  Font& font_;
  std::uint32_t width_;
  Image image_;
  PixelBox bounds_;
  std::vector<std::uint16_t> cover_;    // [height][width] samples covered by the current item
  std::vector<std::uint32_t> touched_;  // pixels with cover_ != 0
  std::vector<std::uint32_t> block_;    // [height][width] 0, or 1 + the index of the pixel's sample block
  std::vector<std::uint8_t> pool_;      // sample blocks: [block][sample][R, G, B]
  std::vector<std::uint32_t> owner_;    // [block] the pixel it was made for
};

}  // namespace

Image rasterize_drawing(const Drawing& drawing, Font& font) {
  if (drawing.width_px <= 0 || drawing.height_px <= 0) return Image();
  return Rasterizer(drawing, font).run();
}

void write_figure(Font& font, const Figure& figure, const std::string& stem) {
  const Drawing d = layout_figure(figure, font);
  write_png(stem + ".png", rasterize_drawing(d, font), PngFilter::None);
  write_svg(stem + ".svg", d);
}

}  // namespace phd::render
