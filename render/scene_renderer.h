// Draws a Scene with OpenGL 3.3 core into any GL context (OSMesa headless, or a window).
//
// Passes per frame:
//   1. shadow map: depth of every item from the light (directional, orthographic, fitted to the scene
//      bounds and the ground under them), shadow_map_size^2, polygon offset against acne;
//   2. colour pass into a multisampled framebuffer (msaa_samples): Blinn-Phong with a hemispherical
//      ambient term; shadows looked up with 2x2 hardware PCF (sampler2DShadow, linear filtering), lit faces only;
//      the ground z = 0 is a quad with an anti-aliased grid (fwidth) that fades with distance;
//   3. resolve (blit) into the caller's framebuffer (0 = window) or into a readable one (render()).
// GPU copies of meshes are cached by MeshData address (the cache holds a reference to each mesh).
#pragma once

#include <memory>

#include "render/gl_context.h"
#include "render/image.h"
#include "render/scene.h"

namespace phd::render {

struct RenderSettings {
  int msaa_samples = 4;           // 1: no anti-aliasing
  bool shadows = true;
  int shadow_map_size = 1024;     // texels per side
  void validate() const;          // throws std::invalid_argument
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
