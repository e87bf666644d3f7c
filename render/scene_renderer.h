// Draws a Scene with OpenGL 3.3 core into any GL context (OSMesa headless, or a window).
//
// Passes per frame:
//   1. shadow map: depth of every item from the light (directional, orthographic, fitted to the scene
//      bounds and the ground under them), shadow_map_size^2, polygon offset against acne;
//   2. colour pass into a multisampled framebuffer (msaa_samples): Blinn-Phong with a hemispherical
//      ambient term; shadows looked up with 2x2 hardware PCF (sampler2DShadow, linear filtering), lit faces only;
//      the ground z = 0 is a quad with an anti-aliased grid (fwidth) that fades with distance;
//   3. resolve (blit) into the caller's framebuffer (0 = window) or into a readable one (render());
//   4. with fxaa: a post-process pass (FXAA, after Lottes' FXAA 2) over the resolved colour, written into
//      the caller's framebuffer, or, for render(), upside down into a readable one so the read-back rows
//      are already top-first (no CPU flip).
// Anti-aliasing on llvmpipe: 4x MSAA runs depth test and colour writes per sample and costs about twice a
// 1-sample frame; FXAA smooths geometric edges in one full-screen pass over a 1-sample frame.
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

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RenderSettings settings_;
};

}  // namespace phd::render
