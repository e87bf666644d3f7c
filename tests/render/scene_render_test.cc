// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "physics/errors.h"
#include "render/gl_context.h"
#include "render/gl_util.h"
#include "render/scene_renderer.h"
#include "render_test_util.h"

namespace phd::render {
namespace {

using rtest::make_rod_scene;

class SceneRenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ctx_ = create_osmesa_context().release();
    RenderSettings msaa4;  // the golden rod_scene.png: 4x MSAA and shadows
    msaa4.msaa_samples = 4;
    msaa4.fxaa = false;
    renderer_ = new SceneRenderer(*ctx_, msaa4);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete ctx_;
  }
  static GlContext* ctx_;
  static SceneRenderer* renderer_;
};
GlContext* SceneRenderTest::ctx_ = nullptr;
SceneRenderer* SceneRenderTest::renderer_ = nullptr;

TEST_F(SceneRenderTest, ContextIsCoreProfile33OrNewer) {
  const std::string d = ctx_->description();
  EXPECT_NE(d.find("OSMesa"), std::string::npos) << d;
  GLint major = 0, minor = 0;
  ctx_->gl().GetIntegerv(GL_MAJOR_VERSION, &major);
  ctx_->gl().GetIntegerv(GL_MINOR_VERSION, &minor);
  EXPECT_GE(major * 10 + minor, 33) << d;
}

TEST_F(SceneRenderTest, RodSceneMatchesGolden) {
  const auto r = make_rod_scene();
  const Image img = renderer_->render(r.scene, 320, 240);
  rtest::expect_matches_golden(img, "rod_scene");
}

// The default settings (FXAA on a 1-sample frame, shadows): golden rod_scene_fxaa.png.
TEST_F(SceneRenderTest, RodSceneWithDefaultSettingsMatchesGolden) {
  const auto r = make_rod_scene();
  SceneRenderer fxaa(*ctx_);
  ASSERT_TRUE(fxaa.settings().fxaa);
  const Image img = fxaa.render(r.scene, 320, 240);
  rtest::expect_matches_golden(img, "rod_scene_fxaa");
  EXPECT_TRUE(fxaa.render(r.scene, 320, 240).rgba == img.rgba) << "FXAA frames are not deterministic";
}

TEST_F(SceneRenderTest, SameRenderTwiceGivesIdenticalPixels) {
  const auto r = make_rod_scene();
  const Image a = renderer_->render(r.scene, 320, 240);
  const Image b = renderer_->render(r.scene, 320, 240);
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  EXPECT_TRUE(a.rgba == b.rgba);
}

TEST_F(SceneRenderTest, FrameIsNeitherBlackNorEmpty) {
  const auto r = make_rod_scene();
  const Image img = renderer_->render(r.scene, 320, 240);
  const ImageStats s = image_stats(img);
  EXPECT_GT(s.mean_luma, 60.0);      // not black
  EXPECT_GT(s.luma_stddev, 10.0);    // not a flat clear colour
  EXPECT_GT(s.distinct_colors, 500);
  // An empty scene (no items, no ground) is flat: this is what the check above rejects.
  Scene empty;
  empty.ground = false;
  const ImageStats e = image_stats(renderer_->render(empty, 320, 240));
  EXPECT_LT(e.luma_stddev, 0.5);
  EXPECT_LE(e.distinct_colors, 2);
}

// The tip weight is an STL mesh drawn in its URDF material colour (orange); the pedestal is an OBJ.
TEST_F(SceneRenderTest, MissingMeshIsCaught) {
  auto r = make_rod_scene();
  const Image full = renderer_->render(r.scene, 320, 240);
  const double orange = color_fraction(full, 0xd9, 0x73, 0x1a, 60);
  EXPECT_GT(orange, 0.002) << "tip weight (STL) not visible";
  Scene without = r.scene;
  std::erase_if(without.items, [](const DrawItem& it) { return it.kind == physics::Geometry::Kind::Mesh; });
  ASSERT_LT(without.items.size(), r.scene.items.size());
  const Image missing = renderer_->render(without, 320, 240);
  EXPECT_LT(color_fraction(missing, 0xd9, 0x73, 0x1a, 60), orange * 0.2);
  EXPECT_FALSE(rtest::matches(missing, full)) << "the golden metric must reject a frame without its meshes";
}

TEST_F(SceneRenderTest, WrongCameraIsCaught) {
  auto r = make_rod_scene();
  const Image good = renderer_->render(r.scene, 320, 240);
  // The tip projects onto tip-coloured pixels with the right camera.
  const Eigen::Vector3d tip = r.poses[r.model.link_index("tip")].translation();
  const Eigen::Vector3d px = project_to_pixel(r.scene.camera, 320, 240, tip);
  ASSERT_TRUE(px.x() >= 0 && px.x() < 320 && px.y() >= 0 && px.y() < 240);
  const std::uint8_t* p = good.pixel(int(px.x()), int(px.y()));
  EXPECT_GT(p[0], p[2] + 40) << "tip pixel is not orange: " << int(p[0]) << "," << int(p[1]) << "," << int(p[2]);
  Scene moved = r.scene;
  moved.camera.eye_m += Eigen::Vector3d(0.15, 0.0, 0.1);
  EXPECT_FALSE(rtest::matches(renderer_->render(moved, 320, 240), good));
}

TEST_F(SceneRenderTest, ShadowDarkensGroundUnderTheRod) {
  auto r = make_rod_scene();
  r.scene.light_direction = Eigen::Vector3d(0, 0, -1);  // straight down: shadow right below the rod
  RenderSettings no_shadow = renderer_->settings();
  no_shadow.shadows = false;
  SceneRenderer flat(*ctx_, no_shadow);
  const Eigen::Vector3d below = r.poses[1] * Eigen::Vector3d(0.3, 0, 0);
  const Eigen::Vector3d ground(below.x(), below.y(), 0.0);
  const Eigen::Vector3d px = project_to_pixel(r.scene.camera, 320, 240, ground);
  const Image with = renderer_->render(r.scene, 320, 240), without = flat.render(r.scene, 320, 240);
  const int lw = with.pixel(int(px.x()), int(px.y()))[1], lo = without.pixel(int(px.x()), int(px.y()))[1];
  EXPECT_LT(lw, lo - 30) << "no shadow under the rod";
}

TEST_F(SceneRenderTest, AntiAliasingSmoothsEdges) {
  const auto r = make_rod_scene();
  RenderSettings aliased;
  aliased.msaa_samples = 1;
  aliased.fxaa = false;
  SceneRenderer plain(*ctx_, aliased);
  const int aa = image_stats(renderer_->render(r.scene, 320, 240)).distinct_colors;
  const int no_aa = image_stats(plain.render(r.scene, 320, 240)).distinct_colors;
  EXPECT_GT(aa, no_aa);  // edge pixels blend colours
}

// Post-process anti-aliasing: measured against the most-multisampled render of the same scene the context
// gives (16 asked for; llvmpipe gives 4), FXAA on a 1-sample frame must come clearly closer than the aliased frame, and it must
// leave flat regions as they are. 640x480: the edges are a few pixels long, as in the videos.
TEST_F(SceneRenderTest, FxaaSmoothsEdgesTowardsTheSupersampledImage) {
  const auto r = make_rod_scene();
  auto render_with = [&](int msaa, bool fxaa) {
    RenderSettings s;
    s.msaa_samples = msaa;
    s.fxaa = fxaa;
    SceneRenderer sr(*ctx_, s);
    return sr.render(r.scene, 640, 480);
  };
  const Image reference = render_with(16, false), aliased = render_with(1, false), fxaa = render_with(1, true);
  const Image msaa4 = render_with(4, false);
  write_png(::testing::TempDir() + "rod_fxaa.png", fxaa);
  write_png(::testing::TempDir() + "rod_aliased.png", aliased);
  write_png(::testing::TempDir() + "rod_msaa4.png", msaa4);
  const double psnr_aliased = compare_images(aliased, reference).psnr_db;
  const double psnr_fxaa = compare_images(fxaa, reference).psnr_db;
  const double psnr_msaa4 = compare_images(msaa4, reference).psnr_db;
  std::printf("PSNR vs the multisampled image: no AA %.2f dB, FXAA %.2f dB, 4x MSAA %.2f dB\n", psnr_aliased, psnr_fxaa, psnr_msaa4);
  EXPECT_GT(psnr_fxaa, psnr_aliased + 1.5) << "FXAA does not bring the edges closer to the supersampled image";
  EXPECT_GT(image_stats(fxaa).distinct_colors, image_stats(aliased).distinct_colors);
  // Same pixels as the aliased frame away from edges: most of the image is untouched.
  EXPECT_LT(compare_images(fxaa, aliased, 2).bad_fraction, 0.1);
  // A flat frame (no items, no ground) stays exactly flat.
  Scene empty;
  empty.ground = false;
  RenderSettings s;
  s.msaa_samples = 1;
  s.fxaa = true;
  SceneRenderer sr(*ctx_, s);
  const ImageStats e = image_stats(sr.render(empty, 64, 48));
  EXPECT_LE(e.distinct_colors, 1);
}

// render() with FXAA reads the post-process output upside down on purpose (no CPU flip): the image must
// have the same orientation as without FXAA (the ground, darker than the sky, at the bottom).
TEST_F(SceneRenderTest, FxaaImageIsUpright) {
  const auto r = make_rod_scene();
  RenderSettings s;
  s.msaa_samples = 1;
  s.fxaa = true;
  SceneRenderer sr(*ctx_, s);
  RenderSettings plain_settings;
  plain_settings.msaa_samples = 1;
  plain_settings.fxaa = false;
  SceneRenderer plain(*ctx_, plain_settings);
  const Image a = sr.render(r.scene, 320, 240), b = plain.render(r.scene, 320, 240);
  EXPECT_GT(compare_images(a, b).psnr_db, 30.0);
  Image flipped = b;
  for (int y = 0; y < b.height; ++y) {
    std::memcpy(flipped.pixel(0, y), b.pixel(0, b.height - 1 - y), size_t(b.width) * 4);
  }
  EXPECT_LT(compare_images(a, flipped).psnr_db, 20.0);
}

// Read-back flips GL's bottom-up rows either in ReadPixels (GL_MESA_pack_invert) or by a copy: same image.
TEST_F(SceneRenderTest, ReadBackIsTopRowFirstWithAndWithoutPackInvert) {
  const GlApi& gl = ctx_->gl();
  RenderTarget t(gl, 8, 6, 1);
  t.bind();
  gl.ClearColor(0.0f, 0.0f, 1.0f, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  gl.Enable(GL_SCISSOR_TEST);
  gl.Scissor(0, 5, 8, 1);  // GL's top row (y = 5): red
  gl.ClearColor(1.0f, 0.0f, 0.0f, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  gl.Disable(GL_SCISSOR_TEST);
  Image inverted, copied;
  if (has_gl_extension(gl, "GL_MESA_pack_invert")) {
    read_framebuffer(gl, t.resolved_framebuffer(), 8, 6, true, inverted);
  }
  read_framebuffer(gl, t.resolved_framebuffer(), 8, 6, false, copied);
  EXPECT_EQ(copied.pixel(3, 0)[0], 255);
  EXPECT_EQ(copied.pixel(3, 0)[2], 0);
  EXPECT_EQ(copied.pixel(3, 1)[2], 255);
  if (inverted.width > 0) {
    EXPECT_TRUE(inverted.rgba == copied.rgba);
  }
}

// draw() into a caller's framebuffer (as a window would be) gives the pixels render() reads back, for the
// FXAA default and for 4x MSAA.
TEST_F(SceneRenderTest, DrawIntoCallersFramebufferMatchesRender) {
  const auto r = make_rod_scene();
  const GlApi& gl = ctx_->gl();
  for (SceneRenderer* sr : {static_cast<SceneRenderer*>(nullptr), renderer_}) {
    std::unique_ptr<SceneRenderer> fxaa;
    if (!sr) {
      fxaa = std::make_unique<SceneRenderer>(*ctx_);
      sr = fxaa.get();
    }
    const Image expected = sr->render(r.scene, 320, 240);
    RenderTarget window(gl, 320, 240, 1);
    sr->draw(r.scene, 320, 240, window.resolved_framebuffer());
    Image got;
    window.read(got);
    EXPECT_TRUE(got.rgba == expected.rgba) << sr->settings().describe() << ": PSNR "
                                           << compare_images(got, expected).psnr_db;
  }
}

// Background reuse is exact: a sequence of frames under a fixed camera (the rod swinging, so the items'
// rectangle moves and the previous frame's items must vanish; then the camera moves, then the light; a
// frame with nothing in it) gives the very pixels of renders that redraw everything, for each
// anti-aliasing and shadow setting, through render() and through draw() into a caller's framebuffer.
TEST_F(SceneRenderTest, ReusedBackgroundGivesTheSamePixelsAsAFullRedraw) {
  std::vector<Scene> frames;
  for (double q : {0.3, -0.4, 0.9, 0.9, 0.2}) frames.push_back(make_rod_scene(q).scene);
  frames.push_back(frames.back());
  frames.back().camera.eye_m.x() += 0.05;  // camera moved: redraws everything, then reuses again
  frames.push_back(make_rod_scene(-0.1).scene);
  frames.back().camera = frames[frames.size() - 2].camera;
  frames.push_back(frames.back());
  frames.back().light_direction = {0.3, 0.2, -1.0};
  frames.push_back(frames.back());
  frames.back().light_direction = {0.3, 0.2, -1.0};
  Scene nothing = frames.back();
  nothing.items.clear();
  nothing.markers.clear();
  nothing.arrows.clear();
  frames.push_back(nothing);
  frames.push_back(frames[frames.size() - 2]);
  std::vector<RenderSettings> variants(6);
  variants[1].shadows = false;
  variants[2].msaa_samples = 4;
  variants[2].fxaa = false;
  variants[3].fxaa = false;
  variants[4].msaa_samples = 4;  // MSAA + FXAA
  variants[5].fxaa = false;      // no anti-aliasing, no shadows
  variants[5].shadows = false;
  const GlApi& gl = ctx_->gl();
  for (RenderSettings reuse : variants) {
    RenderSettings full = reuse;
    full.reuse_background = false;
    ASSERT_TRUE(reuse.reuse_background);
    SceneRenderer a(*ctx_, reuse), b(*ctx_, full), c(*ctx_, reuse);
    RenderTarget window(gl, 320, 240, 1);
    for (size_t f = 0; f < frames.size(); ++f) {
      const Image expected = b.render(frames[f], 320, 240);
      const Image got = a.render(frames[f], 320, 240);
      const ImageDiff d = compare_images(got, expected);
      EXPECT_TRUE(got.rgba == expected.rgba) << reuse.describe() << ", frame " << f << ": max diff " << d.max_diff
                                             << ", bad " << d.bad_fraction;
      c.draw(frames[f], 320, 240, window.resolved_framebuffer());
      Image drawn;
      window.read(drawn);
      EXPECT_TRUE(drawn.rgba == expected.rgba) << reuse.describe() << ", draw(), frame " << f;
    }
    // Frames 1-4 repeat frame 0's key, the camera moves (5: redrawn), 6 reuses, the light changes (7:
    // redrawn), 8-10 reuse: 8 frames over a kept background; the full renderer never keeps one.
    EXPECT_EQ(frames.size(), 11u);
    EXPECT_EQ(a.frames_over_kept_background(), 8) << reuse.describe();
    EXPECT_EQ(c.frames_over_kept_background(), 8) << reuse.describe();
    EXPECT_EQ(b.frames_over_kept_background(), 0);
  }
}

// The ground variant without the shadow lookup (used outside the items' rectangle) gives the very pixels
// of the shadowed variant wherever no shadow falls: a far, small item stretches the rectangle over ground
// that was drawn unshadowed without it, and nothing but that item and its surroundings changes.
TEST_F(SceneRenderTest, UnshadowedGroundVariantMatchesTheShadowedOneWhereNoShadowFalls) {
  RenderSettings s;
  s.fxaa = false;
  s.reuse_background = false;
  SceneRenderer r(*ctx_, s);
  const Scene near = make_rod_scene().scene;
  Scene with_far = near;
  DrawItem ball;
  ball.kind = physics::Geometry::Kind::Sphere;
  ball.scale = Eigen::Vector3d::Constant(0.01);
  ball.world_from_shape.translation() = Eigen::Vector3d(-0.9, 1.6, 0.3);  // far left, behind the rod
  with_far.items.push_back(ball);
  Scene none = near;
  none.items.clear();
  none.markers.clear();
  none.arrows.clear();
  const Image a = r.render(near, 320, 240), b = r.render(with_far, 320, 240), e = r.render(none, 320, 240);
  // The rod and its shadow: where `near` differs from the empty scene (the far ball refits the light, so
  // the rod's shadow map changes there).
  auto px_of = [](const Image& im, int x, int y) { return &im.rgba[4 * (size_t(y) * 320 + x)]; };
  int rx0 = 320, ry0 = 240, rx1 = -1, ry1 = -1;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      if (std::memcmp(px_of(a, x, y), px_of(e, x, y), 4) == 0) continue;
      rx0 = std::min(rx0, x);
      ry0 = std::min(ry0, y);
      rx1 = std::max(rx1, x);
      ry1 = std::max(ry1, y);
    }
  }
  ASSERT_GE(rx1, rx0);
  const Eigen::Vector3d px = project_to_pixel(with_far.camera, 320, 240, ball.world_from_shape.translation());
  const double bx = px.x(), by = px.y();
  ASSERT_TRUE(bx > 0 && bx < 320 && by > 0 && by < 240) << "the far ball is out of view";
  long compared = 0, differing = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      if (std::abs(x - bx) < 40 && std::abs(y - by) < 40) continue;  // the ball and its shadow
      if (x >= rx0 - 4 && x <= rx1 + 4 && y >= ry0 - 4 && y <= ry1 + 4) continue;
      ++compared;
      if (std::memcmp(px_of(a, x, y), px_of(b, x, y), 4) != 0) ++differing;
    }
  }
  EXPECT_GT(compared, 20000);
  EXPECT_EQ(differing, 0) << "of " << compared << " pixels";
}

TEST_F(SceneRenderTest, SettingsDescribeTheirAntiAliasing) {
  RenderSettings s;
  EXPECT_EQ(s.describe(), "FXAA, shadows on");
  s.shadows = false;
  s.fxaa = false;
  EXPECT_EQ(s.describe(), "no AA, shadows off");
  s.msaa_samples = 4;
  EXPECT_EQ(s.describe(), "4x MSAA, shadows off");
  s.fxaa = true;
  EXPECT_EQ(s.describe(), "4x MSAA + FXAA, shadows off");
}

TEST_F(SceneRenderTest, ColladaMeshDrawsWithItsMaterialColour) {
  const auto mesh = physics::load_mesh(rtest::test_dir() + "/render/assets/marker.dae");
  ASSERT_FALSE(mesh->parts.empty());
  EXPECT_TRUE(mesh->parts[0].has_material_color);
  Scene s;
  DrawItem it;
  it.kind = physics::Geometry::Kind::Mesh;
  it.mesh = mesh;
  it.use_mesh_colors = true;
  it.scale = Eigen::Vector3d::Constant(0.5);
  it.world_from_shape.translation() = Eigen::Vector3d(0, 0, 0.3);
  s.items.push_back(it);
  s.camera.eye_m = {1.2, -1.2, 1.0};
  s.camera.target_m = {0, 0, 0.3};
  const Image img = renderer_->render(s, 320, 240);
  // The file's material is pure green (0, 0.8, 0): shaded green pixels, and no default grey.
  size_t green = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.pixel(x, y);
      if (p[1] > 80 && p[1] > p[0] + 50 && p[1] > p[2] + 50) ++green;
    }
  }
  EXPECT_GT(green, 2000u);
}

TEST_F(SceneRenderTest, UnknownMeshFormatIsAOneLineInputError) {
  try {
    physics::load_mesh(rtest::test_dir() + "/render/assets/not_a_mesh.xyz");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("not_a_mesh.xyz"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

// The ground takes the shadow lookup only where an item's shadow can fall (per item: its bounds projected
// along the light, grown by the filter's reach): the same pixels as a lookup everywhere, for a swinging
// rod under a steep and a low light from several sides, and a ball dipping into the ground.
TEST_F(SceneRenderTest, BoundedGroundShadowsMatchALookupEverywhere) {
  RenderSettings bounded;
  bounded.fxaa = false;
  bounded.reuse_background = false;
  RenderSettings everywhere = bounded;
  everywhere.bound_ground_shadows = false;
  SceneRenderer a(*ctx_, bounded), b(*ctx_, everywhere);
  // A coarse shadow map (the filter's reach, not the pixel padding, sets the margin) and a side-on view
  // under a low light across the screen, the ball sunk 8 mm: the contact line's penumbra is covered.
  {
    RenderSettings coarse = bounded;
    coarse.shadow_map_size = 64;
    RenderSettings coarse_everywhere = coarse;
    coarse_everywhere.bound_ground_shadows = false;
    SceneRenderer c(*ctx_, coarse), d(*ctx_, coarse_everywhere);
    Scene side = make_rod_scene(0.3).scene;
    side.camera.eye_m = {0.25, -1.2, 0.12};
    side.camera.target_m = {0.25, 0.0, 0.05};
    side.light_direction = {1.0, 0.05, -0.25};
    DrawItem sunk;
    sunk.kind = physics::Geometry::Kind::Sphere;
    sunk.scale = Eigen::Vector3d::Constant(0.04);
    sunk.world_from_shape.translation() = Eigen::Vector3d(0.1, -0.3, 0.032);
    side.items.push_back(sunk);
    for (SceneRenderer* r : {&a, &c}) {
      const Image got = r->render(side, 320, 240);
      const Image expected = (r == &a ? b : d).render(side, 320, 240);
      EXPECT_TRUE(got.rgba == expected.rgba) << "side view, shadow map " << r->settings().shadow_map_size
                                             << ": max diff " << compare_images(got, expected).max_diff;
    }
    // Over a kept background too (the reference redraws everything, looking up everywhere).
    RenderSettings kept = coarse;
    kept.reuse_background = true;
    SceneRenderer k(*ctx_, kept);
    Scene moved = side;
    moved.items.back().world_from_shape.translation().x() += 0.05;
    k.render(side, 320, 240);
    const Image got = k.render(moved, 320, 240);
    EXPECT_EQ(k.frames_over_kept_background(), 1);
    EXPECT_TRUE(got.rgba == d.render(moved, 320, 240).rgba) << "kept background, side view";
  }
  int shadowed_scenes = 0;
  for (const Eigen::Vector3d& light : {Eigen::Vector3d(-0.4, 0.3, -1.0), Eigen::Vector3d(1.0, 0.6, -0.35),
                                       Eigen::Vector3d(-0.2, -1.0, -0.3), Eigen::Vector3d(0.0, 0.0, -1.0)}) {
    for (double q : {0.3, -0.8, 1.2}) {
      Scene scene = make_rod_scene(q).scene;
      scene.light_direction = light;
      DrawItem ball;
      ball.kind = physics::Geometry::Kind::Sphere;
      ball.scale = Eigen::Vector3d::Constant(0.05);
      ball.world_from_shape.translation() = Eigen::Vector3d(0.35, -0.1, 0.02);  // half sunk into the ground
      scene.items.push_back(ball);
      const Image got = a.render(scene, 320, 240), expected = b.render(scene, 320, 240);
      const ImageDiff d = compare_images(got, expected);
      EXPECT_TRUE(got.rgba == expected.rgba) << "light (" << light.transpose() << "), q " << q << ": max diff "
                                             << d.max_diff << ", bad " << d.bad_fraction;
      Scene unlit = scene;
      unlit.items.clear();
      unlit.markers.clear();
      unlit.arrows.clear();
      if (compare_images(expected, b.render(unlit, 320, 240)).max_diff > 0) ++shadowed_scenes;
    }
  }
  EXPECT_EQ(shadowed_scenes, 12);
}

// Round primitives take their level of detail from their size on screen: a ball's silhouette stays
// within a pixel and a half of the true circle (1 px for rasterisation, 0.25 px for the polygon) both
// when it fills most of the image, at 50 px and when it is a few pixels across.
TEST_F(SceneRenderTest, BallSilhouetteFollowsTheCircleAtEverySize) {
  RenderSettings s;
  s.fxaa = false;
  s.shadows = false;
  s.reuse_background = false;
  SceneRenderer r(*ctx_, s);
  for (double distance_m : {1.3, 5.0, 40.0}) {
    Scene scene;
    scene.ground = false;
    scene.background_rgba = {0, 0, 0, 1};
    DrawItem ball;
    ball.kind = physics::Geometry::Kind::Sphere;  // radius 1 m at the origin
    ball.rgba = {1, 1, 1, 1};
    // Tilted so that the silhouette runs across the quads' diagonals, not along a meridian.
    ball.world_from_shape.linear() = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 1, 0.3).normalized()).toRotationMatrix();
    scene.items.push_back(ball);
    scene.camera.eye_m = {distance_m, 0, 0};
    scene.camera.target_m = {0, 0, 0};
    scene.camera.fov_y_deg = 90.0;
    scene.camera.far_m = 100.0;
    const int n = 480;
    const Image img = r.render(scene, n, n);
    const double f_px = 0.5 * n;  // tan(45 deg) = 1
    const double r_px = f_px / std::sqrt(distance_m * distance_m - 1.0);  // tangent cone of the ball
    int wrong = 0;
    for (int k = 0; k < 720; ++k) {
      const double a = 2.0 * M_PI * k / 720.0;
      for (double dr : {-1.5, 1.5}) {
        const int x = static_cast<int>(std::floor(0.5 * n + (r_px + dr) * std::cos(a)));
        const int y = static_cast<int>(std::floor(0.5 * n + (r_px + dr) * std::sin(a)));
        if (x < 0 || y < 0 || x >= n || y >= n) continue;
        const bool lit = img.rgba[4 * (size_t(y) * n + x)] + img.rgba[4 * (size_t(y) * n + x) + 1] > 20;
        if (lit != (dr < 0)) ++wrong;
      }
    }
    EXPECT_EQ(wrong, 0) << "ball of " << r_px << " px radius";
  }
}

TEST(CameraRig, OrbitAndTrack) {
  CameraRig rig;
  rig.base.eye_m = {1, 0, 0.5};
  rig.base.target_m = {0, 0, 0.5};
  rig.mode = CameraRig::Mode::Orbit;
  rig.orbit_period_s = 4.0;
  const Camera c = rig.at(1.0, {});
  EXPECT_NEAR(c.eye_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(c.eye_m.y(), 1.0, 1e-12);
  EXPECT_NEAR(c.eye_m.z(), 0.5, 1e-12);
  rig.mode = CameraRig::Mode::Track;
  rig.track_link = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(2, 3, 4);
  const Camera t = rig.at(0.0, {pose});
  EXPECT_TRUE(t.target_m.isApprox(Eigen::Vector3d(2, 3, 4.5)));
  EXPECT_TRUE(t.eye_m.isApprox(Eigen::Vector3d(3, 3, 4.5)));
  rig.track_link = 5;
  EXPECT_THROW(rig.at(0.0, {pose}), std::invalid_argument);
}

TEST(Projection, CentreOfViewMapsToImageCentre) {
  Camera c;
  const Eigen::Vector3d p = project_to_pixel(c, 640, 480, c.target_m);
  EXPECT_NEAR(p.x(), 320.0, 1e-9);
  EXPECT_NEAR(p.y(), 240.0, 1e-9);
  EXPECT_GT(p.z(), -1.0);
  EXPECT_LT(p.z(), 1.0);
}

}  // namespace
}  // namespace phd::render
