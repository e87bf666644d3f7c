// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "physics/errors.h"
#include "render/figure.h"
#include "render/figure_raster.h"
#include "render/font.h"
#include "render_test_util.h"

namespace phd::render {
namespace {

TEST(Ticks, LinearTicksAreRoundNumbers) {
  EXPECT_EQ(linear_ticks(0.0, 1.0, 6), (std::vector<double>{0.0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_EQ(linear_ticks(-180.0, 0.0, 6), (std::vector<double>{-150.0, -100.0, -50.0, 0.0}));
  EXPECT_EQ(linear_ticks(0.0, 10.0, 4), (std::vector<double>{0.0, 2.5, 5.0, 7.5, 10.0}));
  const auto t = linear_ticks(0.013, 0.087, 6);
  ASSERT_GE(t.size(), 4u);
  for (double v : t) EXPECT_NEAR(v * 100.0, std::round(v * 100.0), 1e-9) << v;
}

TEST(Ticks, LogTicksAtDecades) {
  EXPECT_EQ(log_ticks(0.05, 5.0, false), (std::vector<double>{0.1, 1.0}));
  const auto minor = log_ticks(0.05, 5.0, true);
  EXPECT_NEAR(minor.front(), 0.05, 1e-12);
  EXPECT_NEAR(minor.back(), 5.0, 1e-12);
  EXPECT_EQ(minor.size(), 5u + 9u + 5u);  // 0.05..0.09, 0.1..0.9, 1..5
}

TEST(Ticks, Labels) {
  EXPECT_EQ(tick_label(0.5, 0.1), "0.5");
  EXPECT_EQ(tick_label(-180.0, 30.0), "-180");
  EXPECT_EQ(tick_label(0.25, 0.25), "0.25");
  EXPECT_EQ(tick_label(1e-5, 1e-5), "1e-05");
  EXPECT_EQ(tick_label(-0.0, 0.1), "0");
}

Figure sample_figure() {
  Figure f;
  f.width_px = 320;
  f.height_px = 240;
  f.font_px = 10;
  f.title = "sample";
  f.rows = 2;
  f.axes.resize(2);
  f.axes[0].x = {"f [Hz]", true, std::nullopt, std::nullopt};
  f.axes[0].y = {"|H| [rad/(N m)]", true, std::nullopt, std::nullopt};
  f.axes[1].x = {"t [s]", false, std::nullopt, std::nullopt};
  f.axes[1].y = {"q [rad]", false, std::nullopt, std::nullopt};
  Series a, b, c;
  a.label = "m1";
  b.label = "m2";
  b.rgba = {0.8, 0.2, 0.1, 1.0};
  b.style = Series::Style::Dashed;
  for (int i = 0; i < 200; ++i) {
    const double fr = 0.05 * std::pow(100.0, i / 199.0);
    a.x.push_back(fr);
    a.y.push_back(1.0 / std::abs(std::complex<double>(1.0 - fr * fr, 0.2 * fr)));
    b.x.push_back(fr);
    b.y.push_back(1.0 / std::abs(std::complex<double>(1.0 - 4 * fr * fr, 0.2)));
  }
  c.label = "q";
  for (int i = 0; i < 20000; ++i) {  // dense: reduced per pixel column
    c.x.push_back(i * 1e-3);
    c.y.push_back(0.1 * std::sin(i * 1e-2));
  }
  f.axes[0].series = {a, b};
  f.axes[1].series = {c};
  return f;
}

TEST(FigureLayout, DenseSeriesAreReducedAndLabelsMeasured) {
  Font font;
  const Drawing d = layout_figure(sample_figure(), font);
  size_t longest = 0;
  int texts = 0;
  for (const auto& it : d.items) {
    if (const auto* l = std::get_if<DrawLine>(&it)) longest = std::max(longest, l->points.size());
    if (const auto* t = std::get_if<DrawText>(&it)) {
      ++texts;
      EXPECT_GT(t->width_px, 0.0) << t->text;
    }
  }
  EXPECT_LT(longest, 4u * 320u);
  EXPECT_GT(texts, 10);
  const std::string svg = to_svg(d);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("|H| [rad/(N m)]"), std::string::npos);
  EXPECT_NE(svg.find("clip-path"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
}

TEST(FigureRaster, MatchesGoldenAndIsDeterministic) {
  Font font;
  const Drawing d = layout_figure(sample_figure(), font);
  const Image a = rasterize_drawing(d, font), b = rasterize_drawing(d, font);
  EXPECT_TRUE(a.rgba == b.rgba);
  const ImageStats s = image_stats(a);
  EXPECT_GT(s.mean_luma, 180.0);  // white paper with ink
  EXPECT_GT(s.distinct_colors, 50);
  rtest::expect_matches_golden(a, "figure");
}

TEST(FigureRaster, WritesPngAndSvg) {
  Font font;
  const std::string stem = ::testing::TempDir() + "phd_fig_test";
  write_figure(font, sample_figure(), stem);
  const Image png = read_png(stem + ".png");
  EXPECT_EQ(png.width, 320);
  for (size_t i = 3; i < png.rgba.size(); i += 4) ASSERT_EQ(png.rgba[i], 255) << "figures are opaque";
  std::ifstream svg(stem + ".svg");
  std::stringstream ss;
  ss << svg.rdbuf();
  EXPECT_NE(ss.str().find("</svg>"), std::string::npos);
  EXPECT_THROW(write_figure(font, sample_figure(), "/nonexistent_dir/fig"), InputError);
}

// Markers: a filled square in the series' colour at each point inside the plot, none for a point the
// axis limits leave out.
TEST(Figure, MarkersAreSquaresAtThePointsInsideThePlot) {
  Font font;
  Figure f;
  f.width_px = 320;
  f.height_px = 240;
  f.axes.resize(1);
  f.axes[0].x.max = 2.5;  // the point at x = 3 lies outside
  Series s;
  s.x = {0.0, 1.0, 2.0, 3.0};
  s.y = {0.0, 1.0, 0.5, 0.2};
  s.rgba = {0.9, 0.2, 0.1, 1.0};
  s.marker_px = 6.0;
  f.axes[0].series.push_back(s);
  const Drawing d = layout_figure(f, font);
  int markers = 0;
  for (const DrawItem2d& item : d.items) {
    const auto* r = std::get_if<DrawRect>(&item);
    if (r == nullptr || r->fill != s.rgba) continue;
    ++markers;
    EXPECT_NEAR(r->box.sizes().x(), 6.0, 1e-12);
    EXPECT_NEAR(r->box.sizes().y(), 6.0, 1e-12);
  }
  EXPECT_EQ(markers, 3);
}

TEST(Figure, ASeriesOfNoWidthIsRefused) {
  Figure f = sample_figure();
  f.axes[0].series[0].width_px = 0.0;
  EXPECT_THROW(f.validate(), std::invalid_argument);
  f.axes[0].series[0].width_px = std::nan("");
  EXPECT_THROW(f.validate(), std::invalid_argument);
}

TEST(Font, MissingFontIsAOneLineInputError) {
  try {
    Font f("/nonexistent/NoSuchFont.ttf");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/nonexistent/NoSuchFont.ttf"), std::string::npos);
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

TEST(Font, Utf8AndMetrics) {
  EXPECT_EQ(decode_utf8("aτ°"), (std::u32string{U'a', U'τ', U'°'}));
  Font font;
  EXPECT_GT(font.text_width("frequency [Hz]", 14), font.text_width("f", 14) * 5);
  EXPECT_GT(font.glyph(U'τ', 14).width, 0);  // DejaVu has Greek
}

}  // namespace
}  // namespace phd::render
