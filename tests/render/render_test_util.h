// SPDX-License-Identifier: BSD-3-Clause
// Shared helpers of the render tests: the reference rod scene and golden-image comparison.
//
// Golden images live in tests/render/golden/*.png (320x240, small on purpose). Metric (compare_images):
// a pixel is "bad" when its largest R, G or B difference exceeds 8 counts; a render matches its golden
// when bad pixels are under 0.5 % of the image AND PSNR >= 35 dB. Regenerate after an intended visual
// change with
//   PHDLAB_UPDATE_GOLDEN=1 build/bin/render_tests      (or ctest -R render with the variable set)
// then look at the new PNGs before committing them.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "physics/kinematics.h"
#include "physics/robot_model.h"
#include "render/image.h"
#include "render/scene.h"

namespace phd::render::rtest {

inline constexpr double kBadPixelThreshold = 8;     // counts per channel
inline constexpr double kMaxBadFraction = 0.005;    // 0.5 % of pixels
inline constexpr double kMinPsnrDb = 35.0;

inline std::string source_dir() { return PHDLAB_SOURCE_DATA_DIR; }
inline std::string test_dir() { return PHDLAB_TEST_DATA_DIR; }
inline std::string golden_path(const std::string& name) { return test_dir() + "/render/golden/" + name + ".png"; }
inline bool update_golden() {
  const char* v = std::getenv("PHDLAB_UPDATE_GOLDEN");
  return v != nullptr && std::string(v) == "1";
}

inline bool matches(const Image& a, const Image& b, ImageDiff* out = nullptr) {
  const ImageDiff d = compare_images(a, b, static_cast<int>(kBadPixelThreshold));
  if (out) *out = d;
  return d.same_size && d.bad_fraction < kMaxBadFraction && d.psnr_db >= kMinPsnrDb;
}

// Compares with the golden (or rewrites it when PHDLAB_UPDATE_GOLDEN=1).
inline void expect_matches_golden(const Image& img, const std::string& name) {
  const std::string path = golden_path(name);
  if (update_golden()) {
    write_png(path, img);
    GTEST_SKIP() << "golden rewritten: " << path;
  }
  const Image golden = read_png(path);
  ImageDiff d;
  const bool ok = matches(img, golden, &d);
  if (!ok) write_png(::testing::TempDir() + name + "_actual.png", img);
  EXPECT_TRUE(ok) << name << ": bad pixels " << d.bad_fraction * 100 << " % (limit " << kMaxBadFraction * 100
                  << " %), PSNR " << d.psnr_db << " dB (min " << kMinPsnrDb << "), max diff " << d.max_diff
                  << "; actual written to " << ::testing::TempDir() + name + "_actual.png";
}

// The rod rig at q = 0.3 rad (tip lowered), COM marker and a disturbance arrow at the tip, fixed camera.
struct RodScene {
  physics::RobotModel model;
  std::vector<Eigen::Isometry3d> poses;
  Scene scene;
};

inline RodScene make_rod_scene(double q_rad = 0.3) {
  RodScene r;
  r.model = physics::load_urdf(source_dir() + "/assets/rod/rod.urdf");
  Eigen::VectorXd q(1);
  q[0] = q_rad;
  physics::forward_kinematics(r.model, stand_on_ground(r.model), q, r.poses);
  add_robot(r.scene, r.model, r.poses);
  const Eigen::Vector3d tip = r.poses[r.model.link_index("tip")].translation();
  r.scene.markers.push_back({r.poses[1] * Eigen::Vector3d(0.45, 0, 0), 0.03, {0.15, 0.8, 0.25, 1.0}});
  r.scene.arrows.push_back({tip + Eigen::Vector3d(0, 0, 0.06), Eigen::Vector3d(0, 0, 0.2), 0.008, {0.9, 0.1, 0.1, 1.0}});
  r.scene.camera.eye_m = {0.62, -0.85, 0.6};
  r.scene.camera.target_m = {0.24, 0.05, 0.2};
  r.scene.camera.fov_y_deg = 40.0;
  return r;
}

}  // namespace phd::render::rtest
