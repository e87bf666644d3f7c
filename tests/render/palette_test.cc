// SPDX-License-Identifier: BSD-3-Clause
// Case colours (render/palette.h): a hue per controller by its law, the same wherever a case is drawn.
#include "render/palette.h"

#include <gtest/gtest.h>

namespace phd {
namespace {

using render::LawHue;

TEST(Palette, HuesFollowTheLawAndStayDistinct) {
  EXPECT_EQ(render::controller_hues({LawHue::kPhd, LawHue::kPd}), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(render::controller_hues({LawHue::kPd, LawHue::kPhd}), (std::vector<std::size_t>{1, 0})) << "not the file's order";
  EXPECT_EQ(render::controller_hues({LawHue::kPd, LawHue::kMassDependent, LawHue::kPhd}), (std::vector<std::size_t>{1, 2, 0}));
  // A second PD (e.g. two dampings) takes the first free hue from kOther on, as does any other law.
  EXPECT_EQ(render::controller_hues({LawHue::kPd, LawHue::kPd, LawHue::kOther, LawHue::kPhd}),
            (std::vector<std::size_t>{1, 3, 4, 0}));
  const std::vector<std::size_t> many = render::controller_hues(std::vector<LawHue>(8, LawHue::kOther));
  EXPECT_EQ(std::vector<std::size_t>(many.begin(), many.begin() + 6), (std::vector<std::size_t>{3, 4, 5, 0, 1, 2}));
  EXPECT_EQ(many[6], 0u) << "beyond six controllers the hues repeat";
}

TEST(Palette, ShadesGoFromDarkToLight) {
  const Eigen::Vector4d dark = render::case_rgba(0, 0.0), light = render::case_rgba(0, 1.0);
  EXPECT_LT(dark.head<3>().sum(), light.head<3>().sum());
  EXPECT_EQ(render::case_rgba(0, 2.0), light) << "clamped";
  EXPECT_EQ(render::case_rgba(6), render::case_rgba(0));
  EXPECT_EQ(render::shade_of(0, 1), 0.0);
  EXPECT_EQ(render::shade_of(2, 3), 1.0);
}

}  // namespace
}  // namespace phd
