// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/view_camera.h"

#include <gtest/gtest.h>

namespace phd::gui {
namespace {

TEST(ViewCamera, StartsAtTheExperimentsCameraAndMovesAsTheMouseSays) {
  render::Camera c;
  c.eye_m = {1.2, -1.6, 1.0};
  c.target_m = {0.2, 0.0, 0.45};
  ViewCamera v;
  v.reset(c);
  EXPECT_LT((v.camera().eye_m - c.eye_m).norm(), 1e-12);
  EXPECT_LT((v.camera().target_m - c.target_m).norm(), 1e-12);
  const double d = v.distance_m();
  v.zoom(2.0);  // closer
  EXPECT_NEAR(v.distance_m(), d * 0.81, 1e-12);
  v.orbit(100.0, 0.0);  // about the target: distance kept
  EXPECT_NEAR((v.camera().eye_m - v.camera().target_m).norm(), v.distance_m(), 1e-12);
  for (int i = 0; i < 100; ++i) v.orbit(0.0, 100.0);  // pitch stops short of the pole
  EXPECT_LT(v.pitch_rad(), 1.56);
  const Eigen::Vector3d before = v.camera().target_m;
  v.pan(50.0, 0.0, 400.0);
  EXPECT_GT((v.camera().target_m - before).norm(), 0.0);
  EXPECT_NEAR((v.camera().eye_m - v.camera().target_m).norm(), v.distance_m(), 1e-12);  // pan keeps the offset
  v.follow({1.0, 2.0, 3.0});
  EXPECT_LT((v.camera().target_m - Eigen::Vector3d(1.0, 2.0, 3.0)).norm(), 1e-12);
}

}  // namespace
}  // namespace phd::gui
