// SPDX-License-Identifier: BSD-3-Clause
// Draws a Scene with OpenGL 3.3 core into any GL context (OSMesa headless, or a window).
//
// Passes per frame:
//   1. shadow map: depth of every item from the light (directional, orthographic, fitted to the scene
//      bounds and the ground under them), shadow_map_size^2, polygon offset against acne;
//   2. colour pass into a framebuffer with msaa_samples (1: the readable colour texture itself):
//      Blinn-Phong with a hemispherical ambient term; shadows looked up with 2x2 hardware PCF
//      (sampler2DShadow, linear filtering), lit faces only; the ground z = 0 with an anti-aliased grid
//      (fwidth) that fades with distance, drawn unshadowed, then redrawn with the shadow lookup only in
//      the screen rectangles where an item's shadow can fall (the same two ground triangles under
//      scissors). Items and ground, shadows on and off, are separately compiled shader variants:
//      llvmpipe executes both sides of every branch, uniform ones included. Spheres, cylinders and
//      cones come in levels of detail chosen by their size on screen. With reuse_background, a frame
//      whose camera, size, ground and light equal the previous frame's (a fixed camera in a video, a GUI
//      view at rest) starts from the kept frame of the scene without items (colour, and depth at one
//      sample) and draws only the items and the ground under their shadows, inside the rectangle that
//      holds them (exact: a full redraw gives the same pixels, tested);
//   3. resolve (blit) into the caller's framebuffer (0 = window) or into a readable one (render());
//   4. with fxaa: the resolved colour is copied to the caller's (or the readable) framebuffer and a
//      post-process pass (FXAA after Lottes' FXAA 2, on the 3x3 neighbourhood) redraws each item's
//      screen rectangle (overlapping ones merged); the ground's grid is already anti-aliased
//      analytically and the shadows' edges are filtered.
// Anti-aliasing cost on llvmpipe (640x480, one rod rig, full redraw, CPU per frame): 4x MSAA about
// +16 ms, FXAA about +3.5 ms over a 1-sample frame of about 15.5 ms; the default is FXAA.
// Read-back flips the rows in ReadPixels (GL_MESA_pack_invert) when the context can, else on the CPU.
// GPU copies of meshes are cached by MeshData address (the cache holds a reference to each mesh).
#pragma once

#include <memory>
#include <string>

#include "render/gl_context.h"
#include "render/image.h"
#include "render/scene.h"

namespace phd::render {

struct RenderSettings {
  int msaa_samples = 1;           // multisampling; 1: none
  bool fxaa = true;               // post-process anti-aliasing of the (resolved) frame
  bool shadows = true;
  int shadow_map_size = 1024;     // texels per side
  bool reuse_background = true;   // a frame with the previous frame's camera, size, ground and light
                                  // redraws only the items' rectangle over the kept background (same pixels)
  bool bound_ground_shadows = true;  // the ground's shadow lookup only where an item's shadow can fall;
                                     // false: everywhere (slower; the reference it is tested against)
  void validate() const;          // throws std::invalid_argument
  // "4x MSAA, shadows on" / "FXAA, shadows off" / "no AA, shadows on": for logs and benchmark labels.
  std::string describe() const;
};

class SceneRenderer {
 public:
  // ctx must stay alive and current while the renderer is used.
  explicit SceneRenderer(GlContext& ctx, RenderSettings settings = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Draws into target_fbo (width x height), e.g. 0 for a window's default framebuffer.
  void draw(const Scene& scene, int width, int height, unsigned target_fbo);
  // Draws offscreen and reads back; `out` is reused when it already has the size (no allocation).
  void render(const Scene& scene, int width, int height, Image& out);
  Image render(const Scene& scene, int width, int height);

  const RenderSettings& settings() const { return settings_; }
  // Frames drawn so far over a kept background (reuse_background), for tests and a GUI's statistics.
  long frames_over_kept_background() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RenderSettings settings_;
};

}  // namespace phd::render
