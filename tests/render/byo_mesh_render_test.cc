// SPDX-License-Identifier: BSD-3-Clause
// Published meshes drawn right (issue 15 §3), checked by pixels: a Z-up and a Y-up (centimetre) Collada
// file of one box draw the same upright box; an STL with all-zero facet normals is lit, not black; a
// mirrored mesh (scale "1 -1 1") is lit like the unmirrored one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "physics/robot_model.h"
#include "render/gl_context.h"
#include "render/scene_renderer.h"
#include "render_test_util.h"
#include "tests/physics/byo_models.h"

namespace phd::render {
namespace {

namespace fs = std::filesystem;

class ByoMeshRenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ctx_ = create_osmesa_context().release();
    renderer_ = new SceneRenderer(*ctx_, RenderSettings{});
    dir_ = fs::path(::testing::TempDir()) / ("phdlab_byo_render-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete ctx_;
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  static std::shared_ptr<const physics::MeshData> mesh(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return physics::load_mesh((dir_ / name).string());
  }
  // The mesh alone, red, seen from -y (z up in the image).
  static Image draw(const std::shared_ptr<const physics::MeshData>& m, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones()) {
    Scene s;
    DrawItem it;
    it.kind = physics::Geometry::Kind::Mesh;
    it.mesh = m;
    it.scale = scale;
    it.rgba = {0.9, 0.1, 0.1, 1.0};
    s.items.push_back(it);
    s.camera.eye_m = {0.6, -1.6, 0.5};
    s.camera.target_m = {0.0, 0.0, 0.2};
    s.camera.fov_y_deg = 30.0;
    return renderer_->render(s, 240, 240);
  }
  static GlContext* ctx_;
  static SceneRenderer* renderer_;
  static fs::path dir_;
};
GlContext* ByoMeshRenderTest::ctx_ = nullptr;
SceneRenderer* ByoMeshRenderTest::renderer_ = nullptr;
fs::path ByoMeshRenderTest::dir_;

// The red pixels of an image: how many, their bounding box and their mean red level.
struct Red {
  int count = 0, x0 = 1 << 20, x1 = -1, y0 = 1 << 20, y1 = -1;
  double mean_r = 0.0;
};
Red red_of(const Image& img) {
  Red r;
  double sum = 0.0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.pixel(x, y);
      if (!(p[0] > p[1] + 30 && p[0] > p[2] + 30)) continue;
      ++r.count;
      sum += p[0];
      r.x0 = std::min(r.x0, x), r.x1 = std::max(r.x1, x), r.y0 = std::min(r.y0, y), r.y1 = std::max(r.y1, y);
    }
  }
  r.mean_r = r.count ? sum / r.count : 0.0;
  return r;
}

TEST_F(ByoMeshRenderTest, ZUpAndYUpColladaOfOneBoxDrawTheSameUprightBox) {
  const Eigen::Vector3d lo(-0.05, -0.1, 0.0), hi(0.05, 0.1, 0.4);  // 0.4 m tall
  const Image z_up = draw(mesh("z.dae", test::byo::collada_box(lo, hi, "Z_UP", 1.0)));
  const Image y_up = draw(mesh("y_cm.dae", test::byo::collada_box(lo, hi, "Y_UP", 0.01)));
  ImageDiff d;
  EXPECT_TRUE(rtest::matches(z_up, y_up, &d)) << "bad pixels " << d.bad_fraction * 100 << " %, PSNR " << d.psnr_db;
  const Red r = red_of(z_up);
  ASSERT_GT(r.count, 500);
  // Upright: the 0.4 m side is vertical in the image (assimp's Y-up conversion would lay it along -y).
  EXPECT_GT(r.y1 - r.y0, 1.5 * (r.x1 - r.x0)) << "box " << r.x1 - r.x0 << " x " << r.y1 - r.y0 << " px";
}

TEST_F(ByoMeshRenderTest, StlWithZeroNormalsIsLit) {
  const Eigen::Vector3d lo(-0.1, -0.1, 0.0), hi(0.1, 0.1, 0.3);
  const Red good = red_of(draw(mesh("good.stl", test::byo::stl_box(lo, hi, false))));
  const Red zero = red_of(draw(mesh("zero.stl", test::byo::stl_box(lo, hi, true))));
  ASSERT_GT(good.count, 500);
  // Zero normals drew black (no red pixel at all); computed ones light the box about as much as true ones.
  EXPECT_GT(zero.count, 0.95 * good.count);
  EXPECT_GT(zero.mean_r, 0.7 * good.mean_r) << zero.mean_r << " vs " << good.mean_r;
}

TEST_F(ByoMeshRenderTest, MirroredMeshIsLitLikeTheOriginal) {
  // Symmetric about y = 0, so the mirror image is the same box: the same pixels, not its dark back faces.
  const auto box = mesh("box.stl", test::byo::stl_box({-0.1, -0.15, 0.0}, {0.1, 0.15, 0.3}, false));
  const Image plain = draw(box), mirrored = draw(box, {1.0, -1.0, 1.0});
  ImageDiff d;
  EXPECT_TRUE(rtest::matches(plain, mirrored, &d)) << "bad pixels " << d.bad_fraction * 100 << " %, PSNR " << d.psnr_db;
  EXPECT_GT(red_of(mirrored).mean_r, 0.9 * red_of(plain).mean_r);
}

}  // namespace
}  // namespace phd::render
