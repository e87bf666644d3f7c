// SPDX-License-Identifier: BSD-3-Clause
// Pixel checks of the CPU figure rasteriser on small hand-made drawings.
#include "render/figure_raster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace phd::render {
namespace {

Drawing blank(int w, int h, const Eigen::Vector4d& bg = {1, 1, 1, 1}) {
  Drawing d;
  d.width_px = w;
  d.height_px = h;
  d.background = bg;
  return d;
}

DrawLine line(std::vector<Eigen::Vector2d> pts, double width_px, Series::Style style = Series::Style::Solid,
              const Eigen::Vector4d& rgba = {0, 0, 0, 1}) {
  DrawLine l;
  l.points = std::move(pts);
  l.width_px = width_px;
  l.style = style;
  l.rgba = rgba;
  return l;
}

int red(const Image& img, int x, int y) { return img.pixel(x, y)[0]; }
// Ink of black on white: 0 (white) .. 1 (black), from the red channel.
double ink(const Image& img, int x, int y) { return (255 - red(img, x, y)) / 255.0; }

TEST(FigureRaster, FilledRectInteriorIsExactAndEdgesArePartial) {
  Font font;
  Drawing d = blank(40, 30, {0.2, 0.3, 0.4, 1.0});
  d.items.emplace_back(DrawRect{Eigen::AlignedBox2d(Eigen::Vector2d(5.3, 6.75), Eigen::Vector2d(30.2, 20.5)),
                                Eigen::Vector4d(1, 0, 0, 1), Eigen::Vector4d(0, 0, 0, 0), 1.0});
  const Image img = rasterize_drawing(d, font);
  ASSERT_EQ(img.width, 40);
  ASSERT_EQ(img.height, 30);
  const std::uint8_t* in = img.pixel(10, 10);
  EXPECT_EQ((std::array<int, 4>{in[0], in[1], in[2], in[3]}), (std::array<int, 4>{255, 0, 0, 255}));
  const std::uint8_t* out = img.pixel(2, 2);
  EXPECT_EQ((std::array<int, 4>{out[0], out[1], out[2], out[3]}), (std::array<int, 4>{51, 77, 102, 255}));
  // Row 6 is covered from y = 6.75: 4 of the 16 sample rows.
  EXPECT_EQ(red(img, 10, 6), static_cast<int>(51 + (255 - 51) * 0.25 + 0.5));
  EXPECT_EQ(red(img, 10, 21), 51);  // below the box (it ends at 20.5: row 20 is half covered)
  EXPECT_NEAR(red(img, 10, 20), 51 + (255 - 51) * 0.5, 1.0);
}

TEST(FigureRaster, TranslucentFillsBlendInDrawingOrder) {
  Font font;
  Drawing d = blank(20, 10);
  const Eigen::AlignedBox2d left(Eigen::Vector2d(0, 0), Eigen::Vector2d(12, 10)), right(Eigen::Vector2d(8, 0), Eigen::Vector2d(20, 10));
  d.items.emplace_back(DrawRect{left, Eigen::Vector4d(1, 0, 0, 1), Eigen::Vector4d::Zero(), 1.0});
  d.items.emplace_back(DrawRect{right, Eigen::Vector4d(0, 0, 1, 1), Eigen::Vector4d::Zero(), 1.0});
  d.items.emplace_back(DrawRect{Eigen::AlignedBox2d(Eigen::Vector2d(0, 5), Eigen::Vector2d(20, 10)),
                                Eigen::Vector4d(0, 1, 0, 0.5), Eigen::Vector4d::Zero(), 1.0});
  const Image img = rasterize_drawing(d, font);
  auto rgb = [&](int x, int y) {
    const std::uint8_t* p = img.pixel(x, y);
    return std::array<int, 3>{p[0], p[1], p[2]};
  };
  EXPECT_EQ(rgb(10, 2), (std::array<int, 3>{0, 0, 255}));    // the later rect on top
  EXPECT_EQ(rgb(4, 2), (std::array<int, 3>{255, 0, 0}));
  EXPECT_EQ(rgb(4, 7), (std::array<int, 3>{128, 128, 0}));   // half green over red
  EXPECT_EQ(rgb(10, 7), (std::array<int, 3>{0, 128, 128}));  // half green over blue
  std::swap(d.items[0], d.items[1]);
  EXPECT_EQ(rasterize_drawing(d, font).pixel(10, 2)[0], 255);  // now red is on top
}

TEST(FigureRaster, ThinLineCoverageSumsToItsArea) {
  Font font;
  Drawing d = blank(100, 60);
  d.items.emplace_back(line({{10, 10}, {90, 50}}, 1.0));
  const Image img = rasterize_drawing(d, font);
  double sum = 0.0;
  double far_ink = 0.0;
  const Eigen::Vector2d a(10, 10), b(90, 50), t = (b - a).normalized();
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 100; ++x) {
      sum += ink(img, x, y);
      const Eigen::Vector2d c(x + 0.5, y + 0.5);
      const double across = std::abs(t.x() * (c - a).y() - t.y() * (c - a).x());
      if (across > 1.5) far_ink += ink(img, x, y);
    }
  }
  const double area = ((b - a).norm() + 1.0) * 1.0;  // square caps add half the width at each end
  EXPECT_NEAR(sum, area, 0.02 * area);
  EXPECT_EQ(far_ink, 0.0);
  // The same line twice in one item (there and back) covers its pixels once: a half-transparent line
  // stays half-transparent where it overlaps itself.
  Drawing twice = blank(40, 20);
  twice.items.emplace_back(line({{5, 10.5}, {35, 10.5}, {5, 10.5}}, 1.0, Series::Style::Solid, {0, 0, 0, 0.5}));
  EXPECT_EQ(red(rasterize_drawing(twice, font), 20, 10), 128);
}

TEST(FigureRaster, ALineOverAnotherInTheSamePlaceHidesItEdgesIncluded) {
  Font font;
  Drawing d = blank(40, 20);
  d.items.emplace_back(line({{5, 10.5}, {35, 10.5}}, 1.4, Series::Style::Solid, {0, 0, 1, 1}));  // blue
  d.items.emplace_back(line({{5, 10.5}, {35, 10.5}}, 1.4, Series::Style::Solid, {1, 0, 0, 1}));  // red on top
  const Image img = rasterize_drawing(d, font);
  int edge_pixels = 0;
  for (int y = 8; y <= 12; ++y) {
    const std::uint8_t* p = img.pixel(20, y);
    EXPECT_EQ(p[1], p[2]) << "row " << y << ": blue shows through";  // red over white only: G == B
    edge_pixels += p[1] != 0 && p[1] != 255;
  }
  EXPECT_EQ(edge_pixels, 2);  // y in [9.8, 11.2]: rows 9 and 11 partly covered
  EXPECT_EQ(img.pixel(20, 10)[0], 255);
}

TEST(FigureRaster, SolidLinesHaveSquareCapsDashesNone) {
  Font font;
  Drawing d = blank(120, 40);
  d.items.emplace_back(line({{10, 10.5}, {30, 10.5}}, 1.0));
  d.items.emplace_back(line({{10, 20}, {110, 20}}, 2.0, Series::Style::Dashed));  // 8 px on, 5 px off
  d.items.emplace_back(line({{10, 30}, {110, 30}}, 2.0, Series::Style::Dotted));  // 2 px on, 4 px off
  const Image img = rasterize_drawing(d, font);
  EXPECT_EQ(red(img, 9, 10), 128);  // the cap covers x in [9.5, 10]: half the pixel
  EXPECT_EQ(red(img, 10, 10), 0);
  EXPECT_EQ(red(img, 29, 10), 0);
  EXPECT_EQ(red(img, 30, 10), 128);
  EXPECT_EQ(red(img, 10, 9), 255);
  EXPECT_EQ(red(img, 10, 11), 255);
  // Dashes [10, 18], [23, 31], [36, 44] ...: no caps.
  for (int x : {10, 14, 17, 23, 30, 36}) EXPECT_EQ(red(img, x, 19), 0) << x;
  for (int x : {9, 18, 20, 22, 31, 35}) EXPECT_EQ(red(img, x, 19), 255) << x;
  // Dots [10, 12], [16, 18], [22, 24] ...
  for (int x : {10, 11, 16, 17, 22}) EXPECT_EQ(red(img, x, 29), 0) << x;
  for (int x : {9, 12, 15, 18, 21}) EXPECT_EQ(red(img, x, 29), 255) << x;
}

TEST(FigureRaster, GeometryFarOutsideOrNotFiniteIsCutOrSkipped) {
  Font font;
  Drawing d = blank(50, 40);
  d.items.emplace_back(line({{-1e12, 20.5}, {1e12, 20.5}}, 1.0));
  d.items.emplace_back(line({{10, 5}, {std::nan(""), 30}}, 1.0));
  d.items.emplace_back(DrawRect{Eigen::AlignedBox2d(Eigen::Vector2d(-1e15, 30), Eigen::Vector2d(1e15, 1e15)),
                                Eigen::Vector4d(1, 0, 0, 1), Eigen::Vector4d::Zero(), 1.0});
  const Image img = rasterize_drawing(d, font);
  EXPECT_EQ(red(img, 0, 20), 0);
  EXPECT_EQ(red(img, 49, 20), 0);
  EXPECT_EQ(red(img, 10, 10), 255);  // the segment to NaN is not drawn
  EXPECT_EQ((std::array<int, 3>{img.pixel(25, 35)[0], img.pixel(25, 35)[1], img.pixel(25, 35)[2]}),
            (std::array<int, 3>{255, 0, 0}));
}

// A dashed line of no width draws nothing and ends (its dash period would be 0); a clip box that is
// empty or not finite clips everything away.
TEST(FigureRaster, ZeroWidthDashesAndDegenerateClipBoxesDrawNothing) {
  Font font;
  Drawing d = blank(40, 30);
  d.items.emplace_back(line({{2, 10}, {38, 10}}, 0.0, Series::Style::Dashed));
  d.items.emplace_back(line({{2, 12}, {38, 12}}, 0.0, Series::Style::Dotted));
  d.clips.emplace_back();  // empty: min = +DBL_MAX, max = -DBL_MAX
  d.clips.emplace_back(Eigen::Vector2d(std::nan(""), 0.0), Eigen::Vector2d(40.0, std::nan("")));
  for (int c : {0, 1}) {
    DrawLine l = line({{2, 20}, {38, 20}}, 2.0);
    l.clip = c;
    d.items.emplace_back(l);
  }
  const Image img = rasterize_drawing(d, font);
  for (int y = 0; y < 30; ++y) {
    for (int x = 0; x < 40; ++x) ASSERT_EQ(red(img, x, y), 255) << x << ", " << y;
  }
}

TEST(FigureRaster, ClipBoxCutsLinesAtWholePixels) {
  Font font;
  Drawing d = blank(100, 50);
  d.clips.push_back(Eigen::AlignedBox2d(Eigen::Vector2d(20.3, 0.0), Eigen::Vector2d(60.6, 30.0)));
  DrawLine l = line({{0, 25}, {100, 25}}, 3.0);
  l.clip = 0;
  d.items.emplace_back(l);
  DrawLine v = line({{40, 0}, {40, 50}}, 2.0);
  v.clip = 0;
  d.items.emplace_back(v);
  const Image img = rasterize_drawing(d, font);
  EXPECT_EQ(red(img, 19, 25), 255);
  EXPECT_EQ(red(img, 20, 25), 0);  // the clip box widened to pixels [20, 61)
  EXPECT_EQ(red(img, 60, 25), 0);
  EXPECT_EQ(red(img, 61, 25), 255);
  EXPECT_EQ(red(img, 40, 29), 0);
  EXPECT_EQ(red(img, 40, 30), 255);  // and rows [0, 30)
}

// The ink box of all non-white pixels.
struct InkBox {
  int x0 = 1 << 20, y0 = 1 << 20, x1 = -1, y1 = -1;  // inclusive
  double sum = 0.0;
};
InkBox ink_box(const Image& img) {
  InkBox b;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (red(img, x, y) == 255) continue;
      b.x0 = std::min(b.x0, x);
      b.x1 = std::max(b.x1, x);
      b.y0 = std::min(b.y0, y);
      b.y1 = std::max(b.y1, y);
      b.sum += ink(img, x, y);
    }
  }
  return b;
}

// Fraction of a row's (or column's) pixels within the ink box that are mostly ink.
double dark_fraction(const Image& img, const InkBox& b, int fixed, bool row) {
  int dark = 0;
  const int n = row ? b.x1 - b.x0 + 1 : b.y1 - b.y0 + 1;
  for (int i = 0; i < n; ++i) dark += row ? ink(img, b.x0 + i, fixed) > 0.5 : ink(img, fixed, b.y0 + i) > 0.5;
  return double(dark) / n;
}

TEST(FigureRaster, GlyphsLandWhereTheTextIsAndVerticalTextReadsUpwards) {
  Font font;
  const Glyph& g = font.glyph(U'L', 24);
  ASSERT_GT(g.width, 0);
  Drawing h = blank(60, 60);
  DrawText t;
  t.text = "L";
  t.size_px = 24;
  t.origin = {20.2, 40.4};  // rounded to (20, 40)
  h.items.emplace_back(t);
  const Image hi = rasterize_drawing(h, font);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      EXPECT_NEAR(red(hi, 20 + g.left + i, 40 - g.top + j), 255 - g.bitmap[j * g.width + i], 1) << i << "," << j;
    }
  }
  const InkBox hb = ink_box(hi);
  EXPECT_GE(hb.x0, 20 + g.left);
  EXPECT_LE(hb.x1, 20 + g.left + g.width - 1);
  EXPECT_GE(hb.y0, 40 - g.top);
  EXPECT_LE(hb.y1, 40 - g.top + g.height - 1);
  EXPECT_GT(dark_fraction(hi, hb, hb.x0, false), 0.8);  // the stem on the left
  EXPECT_GT(dark_fraction(hi, hb, hb.y1, true), 0.8);   // the foot at the bottom
  EXPECT_LT(dark_fraction(hi, hb, hb.y0, true), 0.5);

  // Rotated by -90 degrees about the origin: the stem lies along the bottom, the foot up the right side,
  // all of it above the baseline origin and right of x = origin - top.
  Drawing v = blank(60, 60);
  t.vertical = true;
  v.items.emplace_back(t);
  const Image vi = rasterize_drawing(v, font);
  const InkBox vb = ink_box(vi);
  EXPECT_NEAR(vb.sum, hb.sum, 1e-9);
  EXPECT_EQ(vb.x1 - vb.x0, hb.y1 - hb.y0);
  EXPECT_EQ(vb.y1 - vb.y0, hb.x1 - hb.x0);
  EXPECT_GE(vb.x0, 20 - g.top);
  EXPECT_LE(vb.y1, 40 - 1);
  EXPECT_GT(dark_fraction(vi, vb, vb.y1, true), 0.8);   // stem along the bottom
  EXPECT_GT(dark_fraction(vi, vb, vb.x1, false), 0.8);  // foot up the right side
  EXPECT_LT(dark_fraction(vi, vb, vb.x0, false), 0.5);
}

TEST(FigureRaster, SameBytesEveryTimeAndOpaque) {
  Font font;
  Drawing d = blank(80, 60);
  d.clips.push_back(Eigen::AlignedBox2d(Eigen::Vector2d(5.5, 5.5), Eigen::Vector2d(70.2, 50.7)));
  std::vector<Eigen::Vector2d> wave;
  for (int i = 0; i <= 200; ++i) wave.emplace_back(i * 0.4, 30 + 20 * std::sin(i * 0.11));
  for (auto style : {Series::Style::Solid, Series::Style::Dashed, Series::Style::Dotted}) {
    DrawLine l = line(wave, 1.3, style, {0.2, 0.4, 0.9, 0.8});
    l.clip = 0;
    d.items.emplace_back(l);
  }
  d.items.emplace_back(DrawRect{Eigen::AlignedBox2d(Eigen::Vector2d(40.3, 3.1), Eigen::Vector2d(75.9, 20.6)),
                                Eigen::Vector4d(1, 1, 1, 0.92), Eigen::Vector4d(0.7, 0.7, 0.72, 1.0), 1.0});
  DrawText t;
  t.text = "q [rad]";
  t.size_px = 12;
  t.origin = {12.0, 55.0};
  t.vertical = true;
  d.items.emplace_back(t);
  const Image a = rasterize_drawing(d, font), b = rasterize_drawing(d, font);
  EXPECT_TRUE(a.rgba == b.rgba);
  for (size_t i = 3; i < a.rgba.size(); i += 4) ASSERT_EQ(a.rgba[i], 255);
}

}  // namespace
}  // namespace phd::render
