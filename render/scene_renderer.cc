// SPDX-License-Identifier: BSD-3-Clause
#include "render/scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "render/gl_util.h"

namespace phd::render {
namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat3 u_normal;
uniform mat4 u_viewproj;
uniform mat4 u_light_vp;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_light;  // shadow-map coordinates in [0, 1]^3 (u_light_vp is orthographic and biased: w = 1)
invariant gl_Position;  // the ground's shader variants must agree on its depth
void main() {
  vec4 w = u_model * vec4(a_pos, 1.0);
  v_world = w.xyz;
  v_normal = u_normal * a_normal;
  v_light = (u_light_vp * w).xyz;
  gl_Position = u_viewproj * w;
}
)";

// Compiled in variants (see lit_fragment_source): GROUND (the z = 0 plane with its grid and distance fade)
// or items; SHADOWS on or off. llvmpipe runs both sides of every branch, uniform ones included, so a
// runtime switch would pay for the grid on every item and for the shadow lookup with shadows off.
// LIT_UNIFORM (the ground where no shadow falls): lit comes from u_lit = 1 instead of the
// lookup, so the arithmetic after it is the shadowed variant's own (with a constant 1 the compiler may fold and
// fuse the products differently): both give the same pixels where nothing is shadowed (tested).
const char* kFragmentBody = R"(
in vec3 v_world;
in vec3 v_normal;
in vec3 v_light;
uniform vec4 u_color;
uniform vec3 u_to_light;
uniform vec3 u_eye;
uniform sampler2DShadow u_shadow;
uniform float u_inv_grid_spacing;  // 1/m
uniform float u_inv_fade_radius2;  // 1/m^2
uniform vec3 u_background;
uniform float u_lit;
out vec4 frag;
void main() {
  vec3 base = u_color.rgb;
#if GROUND
  vec3 n = vec3(0.0, 0.0, 1.0);
  vec2 c = v_world.xy * u_inv_grid_spacing;
  vec2 w = max(fwidth(c), vec2(1e-6));
  vec2 d = abs(fract(c - 0.5) - 0.5);  // distance to the nearest line, in cells
  // min(d.x / w.x, d.y / w.y) with one division (divisions dominate this shader on llvmpipe)
  bool x_nearer = d.x * w.y < d.y * w.x;
  float line = 1.0 - min((x_nearer ? d.x : d.y) / (x_nearer ? w.x : w.y), 1.0);
  base = mix(base, vec3(0.45, 0.47, 0.50), 0.55 * line);
  float specular_weight = 0.05;
#else
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  float specular_weight = 0.25;
#endif
  vec3 l = u_to_light;  // unit length (normalised once per frame)
  float diffuse = max(dot(n, l), 0.0);
  float lit = 1.0;
#if LIT_UNIFORM
  lit = u_lit;
#elif SHADOWS
  if (diffuse > 0.0) {
    vec3 p = v_light;
    if (p.x > 0.0 && p.x < 1.0 && p.y > 0.0 && p.y < 1.0 && p.z < 1.0) {
      lit = texture(u_shadow, p);  // linear filtering: 2x2 percentage-closer filtering in hardware
    }
  }
#endif
  vec3 h = normalize(l + normalize(u_eye - v_world));
  float s1 = max(dot(n, h), 0.0), s2 = s1 * s1, s4 = s2 * s2, s8 = s4 * s4, s16 = s8 * s8;
  float spec = specular_weight * (s16 * s16) * step(0.0, dot(n, l));  // s1^32 by squaring: pow() is slow here
  vec3 ambient = base * (0.30 + 0.12 * n.z);
  vec3 color = ambient + base * 0.70 * diffuse * lit + vec3(spec * lit);
#if GROUND
  // fade^2 with fade = clamp(|xy| / radius, 0, 1), without the square root
  float fade2 = min(dot(v_world.xy, v_world.xy) * u_inv_fade_radius2, 1.0);
  color = mix(color, u_background, fade2);
#endif
  frag = vec4(color, u_color.a);
}
)";

std::string lit_fragment_source(bool ground, bool shadows, bool lit_uniform) {
  return std::string("#version 330 core\n#define GROUND ") + (ground ? "1" : "0") + "\n#define SHADOWS " +
         (shadows ? "1" : "0") + "\n#define LIT_UNIFORM " + (lit_uniform ? "1" : "0") + "\n" + kFragmentBody;
}

const char* kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_mvp;
void main() { gl_Position = u_mvp * vec4(a_pos, 1.0); }
)";
const char* kShadowFragment = R"(#version 330 core
void main() {}
)";

// Full-screen triangle from gl_VertexID (no vertex buffer).
const char* kPostVertex = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

// FXAA after Lottes (FXAA 2 / "FXAA PC" low quality), restricted to the 3x3 neighbourhood so it needs 9
// texel fetches and no filtered texture reads (on llvmpipe a bilinear fetch costs about five texel fetches):
// the luma of the 4 diagonal neighbours gives the edge tangent; two blends along it are taken, at +-1/6 and
// +-1/2 of the tangent step (at most 2 px, so every sample stays inside the neighbourhood, bilinear weights
// computed here), the wider one unless it leaves the local luma range. Flat regions (local contrast below
// the threshold) keep their colour.
const char* kFxaaFragment = R"(#version 330 core
uniform sampler2D u_src;
out vec4 frag;
const vec3 kLuma = vec3(0.299, 0.587, 0.114);
vec3 c[9];  // c[3 * (y + 1) + (x + 1)], x, y in -1..1
// Sum of the bilinear samples at +o and -o (|o.x|, |o.y| <= 1 px) around the centre, from the fetched
// neighbourhood: texel (x, y) weighs wx[x] wy[y] + wx[-x] wy[-y].
vec3 pair(vec2 o) {
  vec3 wx = vec3(max(-o.x, 0.0), 1.0 - abs(o.x), max(o.x, 0.0));
  vec3 wy = vec3(max(-o.y, 0.0), 1.0 - abs(o.y), max(o.y, 0.0));
  float d0 = wx.x * wy.x + wx.z * wy.z, d1 = wx.z * wy.x + wx.x * wy.z;  // (-1,-1)&(1,1), (1,-1)&(-1,1)
  float ex = wx.x * wy.y + wx.z * wy.y, ey = wx.y * wy.x + wx.y * wy.z;  // (-+1, 0), (0, -+1)
  return d0 * (c[0] + c[8]) + d1 * (c[2] + c[6]) + ex * (c[3] + c[5]) + ey * (c[1] + c[7]) +
         (2.0 * wx.y * wy.y) * c[4];
}
void main() {
  ivec2 ip = ivec2(gl_FragCoord.xy);
  ivec2 lim = textureSize(u_src, 0) - 1;
  vec4 m = texelFetch(u_src, ip, 0);
  for (int y = -1; y <= 1; ++y) {
    for (int x = -1; x <= 1; ++x) {
      c[3 * (y + 1) + (x + 1)] = texelFetch(u_src, clamp(ip + ivec2(x, y), ivec2(0), lim), 0).rgb;
    }
  }
  float l_nw = dot(c[0], kLuma), l_ne = dot(c[2], kLuma), l_sw = dot(c[6], kLuma), l_se = dot(c[8], kLuma);
  float l_m = dot(m.rgb, kLuma);
  float l_min = min(l_m, min(min(l_nw, l_ne), min(l_sw, l_se)));
  float l_max = max(l_m, max(max(l_nw, l_ne), max(l_sw, l_se)));
  vec2 dir = vec2(-((l_nw + l_ne) - (l_sw + l_se)), (l_nw + l_sw) - (l_ne + l_se));
  float reduce = max((l_nw + l_ne + l_sw + l_se) * (0.25 / 8.0), 1.0 / 128.0);
  float rcp_min = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
  dir = clamp(dir * rcp_min, vec2(-2.0), vec2(2.0));
  vec3 a = 0.5 * pair(dir * (1.0 / 6.0));
  vec3 b = a * 0.5 + 0.25 * pair(dir * 0.5);
  float l_b = dot(b, kLuma);
  vec3 aa = (l_b < l_min || l_b > l_max) ? a : b;
  frag = vec4((l_max - l_min < max(0.0312, l_max * 0.125)) ? m.rgb : aa, m.a);
}
)";

struct Vertex {
  float p[3], n[3];
};

void push(std::vector<Vertex>& v, const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  v.push_back({{p.x(), p.y(), p.z()}, {n.x(), n.y(), n.z()}});
}

// Unit primitives as triangle lists: cube [-0.5, 0.5]^3, cylinder r 1 length 1 along z (centred),
// sphere r 1, cone r 1 from z = 0 to z = 1.
void make_cube(std::vector<Vertex>& v) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = float(sign);
      const Eigen::Vector3f a = Eigen::Vector3f::Unit((axis + 1) % 3) * 0.5f;
      const Eigen::Vector3f b = Eigen::Vector3f::Unit((axis + 2) % 3) * 0.5f * float(sign);
      const Eigen::Vector3f c = n * 0.5f;
      const Eigen::Vector3f q[4] = {c - a - b, c + a - b, c + a + b, c - a + b};
      for (int i : {0, 1, 2, 0, 2, 3}) push(v, q[i], n);
    }
  }
}

void make_cylinder(std::vector<Vertex>& v, int segments) {
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2.0f * float(M_PI) * i / segments, a1 = 2.0f * float(M_PI) * (i + 1) / segments;
    const Eigen::Vector3f r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3f lo(0, 0, -0.5f), hi(0, 0, 0.5f);
    push(v, r0 + lo, r0); push(v, r1 + lo, r1); push(v, r1 + hi, r1);
    push(v, r0 + lo, r0); push(v, r1 + hi, r1); push(v, r0 + hi, r0);
    push(v, hi, Eigen::Vector3f::UnitZ()); push(v, r0 + hi, Eigen::Vector3f::UnitZ()); push(v, r1 + hi, Eigen::Vector3f::UnitZ());
    push(v, lo, -Eigen::Vector3f::UnitZ()); push(v, r1 + lo, -Eigen::Vector3f::UnitZ()); push(v, r0 + lo, -Eigen::Vector3f::UnitZ());
  }
}

void make_sphere(std::vector<Vertex>& v, int slices, int stacks) {
  auto at = [&](int i, int j) {
    const float th = float(M_PI) * j / stacks, ph = 2.0f * float(M_PI) * i / slices;
    return Eigen::Vector3f(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
  };
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const Eigen::Vector3f a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      push(v, a, a); push(v, d, d); push(v, c, c);
      push(v, a, a); push(v, c, c); push(v, b, b);
    }
  }
}

void make_cone(std::vector<Vertex>& v, int segments) {
  const float k = 1.0f / std::sqrt(2.0f);
  for (int i = 0; i < segments; ++i) {
    const float a0 = 2.0f * float(M_PI) * i / segments, a1 = 2.0f * float(M_PI) * (i + 1) / segments;
    const Eigen::Vector3f r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3f tip(0, 0, 1);
    const Eigen::Vector3f n0 = (r0 + Eigen::Vector3f::UnitZ()) * k, n1 = (r1 + Eigen::Vector3f::UnitZ()) * k;
    push(v, r0, n0); push(v, r1, n1); push(v, tip, ((n0 + n1) * 0.5f).normalized());
    push(v, Eigen::Vector3f::Zero(), -Eigen::Vector3f::UnitZ()); push(v, r1, -Eigen::Vector3f::UnitZ());
    push(v, r0, -Eigen::Vector3f::UnitZ());
  }
}

struct Range {
  GLint first = 0;      // of its indices in prim_ibo
  GLsizei count = 0;
  Eigen::AlignedBox3f bounds;  // of the vertices, model frame
};

struct GpuMeshPart {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  Eigen::Vector4f rgba;
  bool has_color = false;
  Eigen::AlignedBox3f bounds;  // of the whole mesh, model frame
};

struct GpuMesh {
  std::shared_ptr<const physics::MeshData> source;
  std::vector<GpuMeshPart> parts;
};

// Rotation taking +z onto the unit vector d.
Eigen::Matrix3d rotation_from_z(const Eigen::Vector3d& d) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
}

// Pixel rectangle (GL convention: origin bottom-left, half-open) that holds every item of the scene and
// the shadows they cast on the ground z = 0, the items' bounds grown by margin_m (the reach of the shadow
// filter) and the rectangle padded by `pad` px; the whole image when that cannot be told (a point behind
// the camera). Empty (x1 <= x0) when there is nothing to draw.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
// The pixels of the screen box [x_min, x_max] x [y_min, y_max] (px, GL convention) padded by `pad`,
// clipped to the image; empty when it misses the image.
PixelRect clip_rect(double x_min, double x_max, double y_min, double y_max, int width, int height, int pad) {
  PixelRect r;
  r.x0 = std::max(0, static_cast<int>(std::floor(std::clamp(x_min, -1e6, 1e6))) - pad);
  r.y0 = std::max(0, static_cast<int>(std::floor(std::clamp(y_min, -1e6, 1e6))) - pad);
  r.x1 = std::min(width, static_cast<int>(std::ceil(std::clamp(x_max, -1e6, 1e6))) + pad);
  r.y1 = std::min(height, static_cast<int>(std::ceil(std::clamp(y_max, -1e6, 1e6))) + pad);
  if (r.x1 <= r.x0 || r.y1 <= r.y0) return {};
  return r;
}

PixelRect intersect(const PixelRect& a, const PixelRect& b) {
  return {std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
}

// The screen bounds (px, GL convention) of world points; `unknown` once a point is behind the camera or
// does not project to a finite pixel.
struct ScreenBounds {
  Eigen::Matrix4d viewproj;
  int width = 0, height = 0;
  double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
  bool unknown = false;
  ScreenBounds(const Camera& camera, int w, int h)
      : viewproj(projection_matrix(camera, double(w) / h) * view_matrix(camera)), width(w), height(h) {}
  void add(const Eigen::Vector3d& p) {
    const Eigen::Vector4d clip = viewproj * p.homogeneous();
    const double x = (clip.x() / clip.w() * 0.5 + 0.5) * width, y = (clip.y() / clip.w() * 0.5 + 0.5) * height;
    if (!(clip.w() >= 1e-6) || !std::isfinite(x) || !std::isfinite(y)) {
      unknown = true;
      return;
    }
    x_min = std::min(x_min, x);
    x_max = std::max(x_max, x);
    y_min = std::min(y_min, y);
    y_max = std::max(y_max, y);
  }
  PixelRect rect(int pad) const { return clip_rect(x_min, x_max, y_min, y_max, width, height, pad); }
  void clear() {  // for the next set of points, same camera
    x_min = y_min = 1e300;
    x_max = y_max = -1e300;
    unknown = false;
  }
};

// Appends sb's rectangle padded by `pad` and clipped to `within` (when not empty) to `out`; when sb could
// not be told, replaces `out` by `within` alone and returns false.
bool append_rect(const ScreenBounds& sb, int pad, const PixelRect& within, std::vector<PixelRect>& out) {
  if (sb.unknown) {
    out.assign(1, within);
    return false;
  }
  const PixelRect r = intersect(sb.rect(pad), within);
  if (r.x1 > r.x0 && r.y1 > r.y0) out.push_back(r);
  return true;
}

PixelRect items_rect(const Scene& scene, const Eigen::Vector3d& light_dir, int width, int height, int pad,
                     double margin_m) {
  Eigen::AlignedBox3d box = scene_bounds(scene);
  for (const Arrow& a : scene.arrows) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(a.shaft_radius_m * 2.2);
    box.extend(a.tail_m + r);
    box.extend(a.tail_m - r);
    box.extend(a.tail_m + a.vector_m + r);
    box.extend(a.tail_m + a.vector_m - r);
  }
  if (box.isEmpty()) return {};
  box.min().array() -= margin_m;
  box.max().array() += margin_m;
  ScreenBounds sb(scene.camera, width, height);
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d p = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    sb.add(p);
    if (light_dir.z() < -1e-6 && p.z() > 0.0) sb.add(p + light_dir * (-p.z() / light_dir.z()));
  }
  return sb.unknown ? PixelRect{0, 0, width, height} : sb.rect(pad);
}

}  // namespace

void RenderSettings::validate() const {
  if (msaa_samples < 1 || msaa_samples > 16) throw std::invalid_argument("RenderSettings: msaa_samples in [1, 16]");
  if (shadow_map_size < 64 || shadow_map_size > 8192) {
    throw std::invalid_argument("RenderSettings: shadow_map_size in [64, 8192]");
  }
}

std::string RenderSettings::describe() const {
  std::string aa;
  if (msaa_samples > 1) aa = std::to_string(msaa_samples) + "x MSAA";
  if (fxaa) aa += aa.empty() ? "FXAA" : " + FXAA";
  if (aa.empty()) aa = "no AA";
  return aa + ", shadows " + (shadows ? "on" : "off");
}

struct SceneRenderer::Impl {
  GlContext& ctx;
  const GlApi& gl;
  RenderSettings settings;
  // The lit colour pass: one program for items, one for the ground (same vertex shader and uniforms).
  struct LitProgram {
    GLuint id = 0;
    GLint u_model, u_normal, u_viewproj, u_light_vp, u_color, u_to_light, u_eye, u_shadow, u_inv_grid_spacing,
        u_inv_fade_radius2, u_background, u_lit;
  };
  // ground_unshadowed_prog: the ground outside the items' rectangle and the kept background (only with
  // shadows), where the shadowed program would find no shadow anyway: same pixels without the lookup.
  LitProgram items_prog, ground_prog, ground_unshadowed_prog;
  // The ground square as one quad (two triangles), rebuilt only when its size changes. Every pass draws
  // these same triangles, restricted by scissor rectangles, so a ground pixel's interpolated position,
  // hence its colour, never depends on how the frame was split (llvmpipe pays per draw and per triangle,
  // so this is also the cheapest split).
  GLuint ground_vao = 0, ground_vbo = 0;
  double ground_half_size_m = -1.0;        // of the quad in ground_vbo

  // Background reuse (settings.reuse_background): the frame of the scene without its items (ground and
  // clear colour), kept while the camera, size, ground and light stay as they were. A frame whose key
  // repeats the previous frame's starts from it and redraws only the rectangle of the items and their
  // shadows (items_rect): outside it the full frame would draw the same ground, unshadowed.
  struct BackgroundKey {
    int width = 0, height = 0;
    Eigen::Vector3d eye, target, up, light;
    double fov_y_deg = 0, near_m = 0, far_m = 0, ground_half_size_m = 0, grid_spacing_m = 0;
    Eigen::Vector4d background;
    bool ground = false;
    bool operator==(const BackgroundKey& o) const {
      return width == o.width && height == o.height && eye == o.eye && target == o.target && up == o.up &&
             light == o.light && fov_y_deg == o.fov_y_deg && near_m == o.near_m && far_m == o.far_m &&
             ground_half_size_m == o.ground_half_size_m && grid_spacing_m == o.grid_spacing_m &&
             background == o.background && ground == o.ground;
    }
  };
  static BackgroundKey background_key(const Scene& scene, int width, int height) {
    const Camera& c = scene.camera;
    return {width, height, c.eye_m, c.target_m, c.up, scene.light_direction, c.fov_y_deg, c.near_m, c.far_m,
            scene.ground_half_size_m, scene.grid_spacing_m, scene.background_rgba, scene.ground};
  }
  bool have_last_key = false, background_valid = false;
  long reused_frames = 0;
  BackgroundKey last_key, background_key_drawn;   // previous frame's; the one bg_tex holds
  GLuint bg_fbo = 0, bg_tex = 0, bg_depth = 0;  // bg_depth: single-sample only (a depth blit cannot resolve)
  int bg_w = 0, bg_h = 0;
  std::vector<PixelRect> shadow_rects;  // where items' shadows can fall on the ground, reused every frame
  GLuint shadow_program = 0;
  GLuint prim_vao = 0, prim_vbo = 0, prim_ibo = 0;  // unit primitives: vertices, triangles (Range: indices)
  // Round primitives in five levels of detail, kLodSegments around (spheres: half as many rings): each draw
  // takes the coarsest level whose silhouette stays within kLodTolerancePx of the true circle on screen.
  // llvmpipe shades whole 4x4 blocks per triangle, so a 1000-triangle ball 15 px wide costs far more than
  // its pixels (4 COM balls and 4 rods: about half the items' time in a 1280x720 video frame).
  static constexpr int kLods = 5;
  static constexpr int kLodSegments[kLods] = {12, 20, 40, 80, 160};
  static constexpr double kLodTolerancePx = 0.25;
  Range cube;
  Range cylinder[kLods], sphere[kLods], cone[kLods];
  // Camera of the frame being collected, for the level of detail.
  Eigen::Vector3d lod_eye = Eigen::Vector3d::Zero(), lod_forward = Eigen::Vector3d::UnitX();
  double lod_focal_px = 1.0, lod_near_m = 0.01;
  // radius_m: of the round cross-section; extent_m: of a sphere around the whole primitive (its nearest
  // point sets the size on screen, an over-estimate that also covers a sphere's wider tangent cone);
  // tolerance_px: a sphere's quads are split along a diagonal and sink about twice a ring's chord, so
  // spheres ask for half.
  int lod(const Eigen::Vector3d& center_m, double radius_m, double extent_m, double tolerance_px) const {
    const double depth_m = (center_m - lod_eye).dot(lod_forward) - extent_m;
    if (!(radius_m > 0.0)) return kLods - 1;
    if (!(depth_m > lod_near_m)) return kLods - 1;
    const double r_px = radius_m * lod_focal_px / depth_m;
    if (r_px <= tolerance_px) return 0;
    const double segments = M_PI / std::acos(1.0 - tolerance_px / r_px);  // chord sagitta = tolerance
    for (int k = 0; k < kLods; ++k) {
      if (kLodSegments[k] >= segments) return k;
    }
    return kLods - 1;
  }
  int lod_cylinder(const Eigen::Vector3d& c, double r, double length) const {
    return lod(c, r, std::hypot(r, 0.5 * length), kLodTolerancePx);
  }
  int lod_sphere(const Eigen::Vector3d& c, double r) const { return lod(c, r, r, 0.5 * kLodTolerancePx); }
  int lod_cone(const Eigen::Vector3d& c, double r, double length) const {  // apex at c + length along z
    return lod(c, r, std::hypot(r, length), kLodTolerancePx);
  }
  GLuint shadow_fbo = 0, shadow_tex = 0;
  GLuint fxaa_program = 0, post_vao = 0;
  GLuint post_fbo = 0, post_rb = 0;  // FXAA output for read-back
  int post_w = 0, post_h = 0;
  GLint u_fxaa_src = -1;
  bool pack_invert = false;  // GL_MESA_pack_invert: ReadPixels flips the rows
  std::unordered_map<const physics::MeshData*, GpuMesh> meshes;
  std::unique_ptr<RenderTarget> target;
  // uniform locations
  GLint u_mvp;

  struct Draw {
    Eigen::Matrix4f model;
    Eigen::Vector4f rgba;
    const Range* range = nullptr;     // primitive
    const GpuMeshPart* part = nullptr;  // or mesh part
  };
  std::vector<Draw> draws;  // reused every frame
  std::vector<PixelRect> aa_rects;  // FXAA's rectangles, reused every frame

  Impl(GlContext& c, RenderSettings s) : ctx(c), gl(c.gl()), settings(s) {
    pack_invert = has_gl_extension(gl, "GL_MESA_pack_invert");
    auto loc = [&](GLuint p, const char* n) { return gl.GetUniformLocation(p, n); };
    for (int k = 0; k < 3; ++k) {
      const bool ground = k > 0, shadows = settings.shadows && k < 2;
      if (k == 2 && !settings.shadows) break;
      LitProgram& lp = k == 0 ? items_prog : k == 1 ? ground_prog : ground_unshadowed_prog;
      lp.id = make_program(gl, kVertex, lit_fragment_source(ground, shadows, k == 2).c_str());
      lp.u_model = loc(lp.id, "u_model");
      lp.u_normal = loc(lp.id, "u_normal");
      lp.u_viewproj = loc(lp.id, "u_viewproj");
      lp.u_light_vp = loc(lp.id, "u_light_vp");
      lp.u_color = loc(lp.id, "u_color");
      lp.u_to_light = loc(lp.id, "u_to_light");
      lp.u_eye = loc(lp.id, "u_eye");
      lp.u_shadow = loc(lp.id, "u_shadow");
      lp.u_inv_grid_spacing = loc(lp.id, "u_inv_grid_spacing");
      lp.u_inv_fade_radius2 = loc(lp.id, "u_inv_fade_radius2");
      lp.u_background = loc(lp.id, "u_background");
      lp.u_lit = loc(lp.id, "u_lit");
    }
    shadow_program = make_program(gl, kShadowVertex, kShadowFragment);
    u_mvp = loc(shadow_program, "u_mvp");
    if (settings.fxaa) {
      fxaa_program = make_program(gl, kPostVertex, kFxaaFragment);
      u_fxaa_src = loc(fxaa_program, "u_src");
      gl.GenVertexArrays(1, &post_vao);
    }

    std::vector<Vertex> v;
    auto add = [&](Range& r, auto&& make) {
      r.first = static_cast<GLint>(v.size());
      make();
      r.count = static_cast<GLsizei>(v.size()) - r.first;
      for (GLsizei i = r.first; i < r.first + r.count; ++i) r.bounds.extend(Eigen::Vector3f(v[i].p[0], v[i].p[1], v[i].p[2]));
    };
    add(cube, [&] { make_cube(v); });
    for (int k = 0; k < kLods; ++k) {
      add(cylinder[k], [&] { make_cylinder(v, kLodSegments[k]); });
      add(sphere[k], [&] { make_sphere(v, kLodSegments[k], kLodSegments[k] / 2); });
      add(cone[k], [&] { make_cone(v, kLodSegments[k]); });
    }
    // Indexed: the triangle lists above repeat each vertex up to six times, and llvmpipe shades each
    // vertex of an unindexed draw once per use (on the drawing thread, twice per frame with shadows).
    std::vector<Vertex> unique;
    std::vector<GLuint> index(v.size());
    {
      std::unordered_map<std::string, GLuint> seen;
      for (size_t i = 0; i < v.size(); ++i) {
        const std::string key(reinterpret_cast<const char*>(&v[i]), sizeof(Vertex));
        auto [it, inserted] = seen.emplace(key, static_cast<GLuint>(unique.size()));
        if (inserted) unique.push_back(v[i]);
        index[i] = it->second;
      }
    }
    gl.GenVertexArrays(1, &prim_vao);
    gl.BindVertexArray(prim_vao);
    gl.GenBuffers(1, &prim_vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, prim_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(unique.size() * sizeof(Vertex)), unique.data(), GL_STATIC_DRAW);
    gl.GenBuffers(1, &prim_ibo);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, prim_ibo);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(index.size() * sizeof(GLuint)), index.data(),
                  GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(0));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(3 * sizeof(float)));
    gl.BindVertexArray(0);
    gl.GenVertexArrays(1, &ground_vao);
    gl.BindVertexArray(ground_vao);
    gl.GenBuffers(1, &ground_vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, ground_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(6 * sizeof(Vertex)), nullptr, GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(0));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(3 * sizeof(float)));
    gl.BindVertexArray(0);

    if (settings.shadows) {
      gl.GenTextures(1, &shadow_tex);
      gl.BindTexture(GL_TEXTURE_2D, shadow_tex);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, settings.shadow_map_size, settings.shadow_map_size, 0,
                    GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, nullptr);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
      gl.GenFramebuffers(1, &shadow_fbo);
      gl.BindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
      gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex, 0);
      gl.DrawBuffer(GL_NONE);
      gl.ReadBuffer(GL_NONE);
      if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("GL: shadow framebuffer incomplete");
      }
      gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    }
  }

  ~Impl() {
    for (auto& [k, m] : meshes) {
      for (auto& p : m.parts) {
        gl.DeleteVertexArrays(1, &p.vao);
        gl.DeleteBuffers(1, &p.vbo);
        gl.DeleteBuffers(1, &p.ibo);
      }
    }
    target.reset();
    if (bg_fbo) gl.DeleteFramebuffers(1, &bg_fbo);
    if (bg_tex) gl.DeleteTextures(1, &bg_tex);
    if (bg_depth) gl.DeleteRenderbuffers(1, &bg_depth);
    if (post_fbo) gl.DeleteFramebuffers(1, &post_fbo);
    if (post_rb) gl.DeleteRenderbuffers(1, &post_rb);
    if (post_vao) gl.DeleteVertexArrays(1, &post_vao);
    if (fxaa_program) gl.DeleteProgram(fxaa_program);
    gl.DeleteVertexArrays(1, &prim_vao);
    gl.DeleteBuffers(1, &prim_vbo);
    gl.DeleteBuffers(1, &prim_ibo);
    if (shadow_fbo) gl.DeleteFramebuffers(1, &shadow_fbo);
    if (shadow_tex) gl.DeleteTextures(1, &shadow_tex);
    gl.DeleteProgram(items_prog.id);
    gl.DeleteProgram(ground_prog.id);
    if (ground_unshadowed_prog.id) gl.DeleteProgram(ground_unshadowed_prog.id);
    gl.DeleteVertexArrays(1, &ground_vao);
    gl.DeleteBuffers(1, &ground_vbo);
    gl.DeleteProgram(shadow_program);
  }

  const GpuMesh& upload(const std::shared_ptr<const physics::MeshData>& mesh) {
    auto it = meshes.find(mesh.get());
    if (it != meshes.end()) return it->second;
    GpuMesh g;
    g.source = mesh;
    for (const physics::MeshData::Part& part : mesh->parts) {
      std::vector<Vertex> v(part.positions.size());
      for (size_t i = 0; i < v.size(); ++i) {
        v[i] = {{part.positions[i].x(), part.positions[i].y(), part.positions[i].z()},
                {part.normals[i].x(), part.normals[i].y(), part.normals[i].z()}};
      }
      GpuMeshPart p;
      p.count = static_cast<GLsizei>(part.indices.size());
      p.rgba = part.diffuse_rgba;
      p.has_color = part.has_material_color;
      p.bounds = mesh->bounds;
      gl.GenVertexArrays(1, &p.vao);
      gl.BindVertexArray(p.vao);
      gl.GenBuffers(1, &p.vbo);
      gl.BindBuffer(GL_ARRAY_BUFFER, p.vbo);
      gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(), GL_STATIC_DRAW);
      gl.GenBuffers(1, &p.ibo);
      gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, p.ibo);
      gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(part.indices.size() * sizeof(unsigned)),
                    part.indices.data(), GL_STATIC_DRAW);
      gl.EnableVertexAttribArray(0);
      gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(0));
      gl.EnableVertexAttribArray(1);
      gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(3 * sizeof(float)));
      gl.BindVertexArray(0);
      g.parts.push_back(p);
    }
    return meshes.emplace(mesh.get(), std::move(g)).first->second;
  }

  void collect(const Scene& scene, int height) {
    draws.clear();
    lod_eye = scene.camera.eye_m;
    lod_forward = (scene.camera.target_m - scene.camera.eye_m).normalized();
    lod_focal_px = 0.5 * height / std::tan(0.5 * scene.camera.fov_y_deg * M_PI / 180.0);
    lod_near_m = scene.camera.near_m;
    auto affine = [](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale) {
      Eigen::Affine3d a = pose * Eigen::Scaling(scale);
      return Eigen::Matrix4f(a.matrix().cast<float>());
    };
    for (const DrawItem& it : scene.items) {
      const Eigen::Matrix4f model = affine(it.world_from_shape, it.scale);
      const Eigen::Vector4f rgba = it.rgba.cast<float>();
      const Eigen::Vector3d at = it.world_from_shape.translation();
      const double r_xy = std::max(std::abs(it.scale.x()), std::abs(it.scale.y()));
      switch (it.kind) {
        case physics::Geometry::Kind::Box: draws.push_back({model, rgba, &cube, nullptr}); break;
        case physics::Geometry::Kind::Cylinder:
          draws.push_back({model, rgba, &cylinder[lod_cylinder(at, r_xy, std::abs(it.scale.z()))], nullptr});
          break;
        case physics::Geometry::Kind::Sphere:
          draws.push_back({model, rgba, &sphere[lod_sphere(at, std::max(r_xy, std::abs(it.scale.z())))], nullptr});
          break;
        case physics::Geometry::Kind::Mesh: {
          if (!it.mesh) throw std::invalid_argument("SceneRenderer: mesh item without mesh data");
          const GpuMesh& g = upload(it.mesh);
          for (const GpuMeshPart& p : g.parts) {
            draws.push_back({model, it.use_mesh_colors && p.has_color ? p.rgba : rgba, nullptr, &p});
          }
          break;
        }
      }
    }
    for (const Marker& m : scene.markers) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = m.position_m;
      draws.push_back({affine(pose, Eigen::Vector3d::Constant(m.radius_m)), m.rgba.cast<float>(),
                       &sphere[lod_sphere(m.position_m, m.radius_m)], nullptr});
    }
    for (const Arrow& a : scene.arrows) {
      const double len = a.vector_m.norm();
      if (len < 1e-9) continue;
      const Eigen::Vector3d d = a.vector_m / len;
      const double head_len = std::min(len * 0.35, a.shaft_radius_m * 6.0);
      const double shaft_len = len - head_len;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = rotation_from_z(d);
      const Eigen::Vector4f rgba = a.rgba.cast<float>();
      if (shaft_len > 0.0) {
        pose.translation() = a.tail_m + d * (shaft_len * 0.5);
        draws.push_back({affine(pose, Eigen::Vector3d(a.shaft_radius_m, a.shaft_radius_m, shaft_len)), rgba,
                         &cylinder[lod_cylinder(pose.translation(), a.shaft_radius_m, shaft_len)], nullptr});
      }
      pose.translation() = a.tail_m + d * shaft_len;
      const double head_r = a.shaft_radius_m * 2.2;
      draws.push_back({affine(pose, Eigen::Vector3d(head_r, head_r, head_len)), rgba,
                       &cone[lod_cone(pose.translation(), head_r, head_len)], nullptr});
    }
  }

  // Merges overlapping rectangles into their bounding rectangles until none overlap (a few dozen at most).
  static void merge_rects(std::vector<PixelRect>& rects) {
    for (bool merged = true; merged;) {
      merged = false;
      for (size_t i = 0; i < rects.size() && !merged; ++i) {
        for (size_t j = i + 1; j < rects.size(); ++j) {
          PixelRect& a = rects[i];
          const PixelRect& b = rects[j];
          if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) {
            a = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
            rects.erase(rects.begin() + static_cast<long>(j));
            merged = true;
            break;
          }
        }
      }
    }
  }

  // The screen rectangles FXAA runs over: each draw's projected bounds padded by 2 px, overlapping ones
  // merged (the shadows need none: their edges are already filtered), all clipped to `within` (the
  // redrawn rectangle: outside it a kept background's frame holds no fresh pixels). `within` for a draw
  // that reaches behind the camera.
  void fxaa_rects(const Scene& scene, int width, int height, const PixelRect& within, std::vector<PixelRect>& out) const {
    out.clear();
    ScreenBounds sb(scene.camera, width, height);
    for (const Draw& d : draws) {
      const Eigen::AlignedBox3f& b = d.range ? d.range->bounds : d.part->bounds;
      if (b.isEmpty()) continue;
      sb.clear();
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector4f w = d.model * b.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c)).homogeneous();
        sb.add(w.head<3>().cast<double>());
      }
      if (!append_rect(sb, 2, within, out)) return;
    }
    merge_rects(out);
  }

  void draw_one(const Draw& d) {
    if (d.range) {
      gl.BindVertexArray(prim_vao);
      gl.DrawElements(GL_TRIANGLES, d.range->count, GL_UNSIGNED_INT,
                      reinterpret_cast<void*>(static_cast<std::uintptr_t>(d.range->first) * sizeof(GLuint)));
    } else {
      gl.BindVertexArray(d.part->vao);
      gl.DrawElements(GL_TRIANGLES, d.part->count, GL_UNSIGNED_INT, nullptr);
    }
  }

  // The light: orthographic along the light direction, fitted to the items and the ground below them.
  struct Light {
    Eigen::Vector3d dir;           // direction the light travels, unit
    Camera cam;
    double radius_m = 0;           // half width of the light's view
    Eigen::Matrix4f viewproj;      // world -> light clip space (orthographic: w = 1)
    Eigen::Matrix4f lookup;        // world -> shadow-map texture coordinates and depth, [0, 1]^3
  };
  static Light fit_light(const Scene& scene) {
    Light L;
    Eigen::AlignedBox3d box = scene_bounds(scene);
    if (box.isEmpty()) box = Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 0.5));
    box.extend(Eigen::Vector3d(box.min().x(), box.min().y(), 0.0));
    const Eigen::Vector3d center = box.center();
    L.radius_m = std::max(0.5 * box.diagonal().norm(), 0.05) * 1.3;
    L.dir = scene.light_direction.normalized();
    L.cam.target_m = center;
    L.cam.eye_m = center - L.dir * (L.radius_m * 3.0);
    L.cam.up = std::abs(L.dir.z()) > 0.95 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    Eigen::Matrix4d proj = Eigen::Matrix4d::Identity();
    const double l_near = L.radius_m * 3.0 - L.radius_m * 2.0, l_far = L.radius_m * 3.0 + L.radius_m * 2.5;
    proj(0, 0) = 1.0 / L.radius_m;
    proj(1, 1) = 1.0 / L.radius_m;
    proj(2, 2) = -2.0 / (l_far - l_near);
    proj(2, 3) = -(l_far + l_near) / (l_far - l_near);
    L.viewproj = (proj * view_matrix(L.cam)).cast<float>();
    Eigen::Matrix4d bias = Eigen::Matrix4d::Identity() * 0.5;
    bias.col(3) = Eigen::Vector4d(0.5, 0.5, 0.5, 1.0);
    L.lookup = (bias * proj * view_matrix(L.cam)).cast<float>();
    return L;
  }

  // The screen rectangles where an item's shadow can fall on the ground: per draw, its bounds grown by
  // margin_m (the shadow filter's reach) and clipped to z >= 0, projected along the light onto z = 0;
  // padded by 3 px, merged, clipped to `within` (the items' rectangle, which holds every shadow).
  // `within` when that cannot be told (a light too flat, a point behind the camera).
  void find_shadow_rects(const Scene& scene, const Light& L, int width, int height, double margin_m,
                         const PixelRect& within, std::vector<PixelRect>& out) const {
    out.clear();
    if (!settings.shadows || within.x1 <= within.x0 || within.y1 <= within.y0) return;
    if (!(L.dir.z() < -1e-6)) {
      out.push_back(within);
      return;
    }
    ScreenBounds sb(scene.camera, width, height);
    for (const Draw& d : draws) {
      const Eigen::AlignedBox3f& local = d.range ? d.range->bounds : d.part->bounds;
      if (local.isEmpty()) continue;
      Eigen::AlignedBox3d box;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector4f w = d.model * local.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c)).homogeneous();
        box.extend(w.head<3>().cast<double>());
      }
      box.min().array() -= margin_m;
      box.max().array() += margin_m;
      // A ground point is shadowed only through the box's part above the ground: the box clipped to
      // z >= 0 (corners raised to z = 0 where they dip below it) projected along the light.
      sb.clear();
      for (int c = 0; c < 8; ++c) {
        Eigen::Vector3d p = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
        p.z() = std::max(p.z(), 0.0);
        sb.add(p + L.dir * (-p.z() / L.dir.z()));
      }
      if (!append_rect(sb, 3, within, out)) return;
    }
    merge_rects(out);
  }

  // Rebuilds the ground quad when its size changed.
  void ensure_ground(double half_size_m) {
    if (half_size_m == ground_half_size_m) return;
    std::vector<Vertex> quad;
    const float R = float(half_size_m);
    const Eigen::Vector3f q[4] = {{-R, -R, 0}, {R, -R, 0}, {R, R, 0}, {-R, R, 0}};
    for (int k : {0, 1, 2, 0, 2, 3}) push(quad, q[k], Eigen::Vector3f::UnitZ());
    gl.BindBuffer(GL_ARRAY_BUFFER, ground_vbo);
    gl.BufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(quad.size() * sizeof(Vertex)), quad.data());
    ground_half_size_m = half_size_m;
  }

  void scissor(const PixelRect& r) {
    gl.Enable(GL_SCISSOR_TEST);
    gl.Scissor(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
  }

  // Draws the colour pass into the bound framebuffer.
  //   background: the ground alone, unshadowed (nothing casts a shadow);
  //   only_rect: everything restricted to `rect`, over a kept background outside it; with kept_depth the
  //     background's colour and depth are already in `rect` as well, so only the shadows and the items
  //     are drawn there;
  //   else the whole frame.
  // The ground is drawn unshadowed, then its shadowed variant replaces it (depth test off: the ground is
  // all there is) in shadow_rects, the only places where an item's shadow can fall; both variants give
  // the same pixels where no shadow falls, so the split never shows.
  void colour_pass(const Scene& scene, int width, int height, const Light& L, bool background, const PixelRect& rect,
                   bool only_rect, bool kept_depth) {
    const Eigen::Vector4d& bg = scene.background_rgba;
    const bool over_kept = only_rect && kept_depth;
    if (only_rect) scissor(rect);
    if (!over_kept) {
      gl.ClearColor(float(bg[0]), float(bg[1]), float(bg[2]), float(bg[3]));
      gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    }
    const Eigen::Matrix4f viewproj =
        (projection_matrix(scene.camera, double(width) / height) * view_matrix(scene.camera)).cast<float>();
    const Eigen::Vector3f to_light = (-L.dir).cast<float>().normalized();
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, shadow_tex);
    auto use = [&](const LitProgram& lp) {
      gl.UseProgram(lp.id);
      gl.UniformMatrix4fv(lp.u_viewproj, 1, GL_FALSE, viewproj.data());
      gl.UniformMatrix4fv(lp.u_light_vp, 1, GL_FALSE, L.lookup.data());
      gl.Uniform3f(lp.u_to_light, to_light.x(), to_light.y(), to_light.z());
      gl.Uniform3f(lp.u_eye, float(scene.camera.eye_m.x()), float(scene.camera.eye_m.y()),
                   float(scene.camera.eye_m.z()));
      gl.Uniform3f(lp.u_background, float(bg[0]), float(bg[1]), float(bg[2]));
      gl.Uniform1f(lp.u_inv_grid_spacing, float(1.0 / scene.grid_spacing_m));
      gl.Uniform1f(lp.u_inv_fade_radius2, float(1.0 / (scene.ground_half_size_m * scene.ground_half_size_m)));
      gl.Uniform1i(lp.u_shadow, 0);
      gl.Uniform1f(lp.u_lit, 1.0f);
    };
    if (scene.ground) {
      const Eigen::Matrix4f identity = Eigen::Matrix4f::Identity();
      const Eigen::Matrix3f identity3 = Eigen::Matrix3f::Identity();
      auto draw_ground = [&](const LitProgram& lp) {
        use(lp);
        gl.UniformMatrix4fv(lp.u_model, 1, GL_FALSE, identity.data());
        gl.UniformMatrix3fv(lp.u_normal, 1, GL_FALSE, identity3.data());
        gl.Uniform4f(lp.u_color, 0.80f, 0.81f, 0.83f, 1.0f);
        gl.BindVertexArray(ground_vao);
        gl.DrawArrays(GL_TRIANGLES, 0, 6);
      };
      const LitProgram& plain = settings.shadows ? ground_unshadowed_prog : ground_prog;
      if (!over_kept) draw_ground(plain);
      if (settings.shadows && !background && !shadow_rects.empty()) {
        gl.DepthFunc(GL_ALWAYS);
        for (const PixelRect& r : shadow_rects) {
          scissor(r);
          draw_ground(ground_prog);
        }
        gl.DepthFunc(GL_LESS);
        if (only_rect) {
          scissor(rect);
        } else {
          gl.Disable(GL_SCISSOR_TEST);
        }
      }
      gl.BindVertexArray(0);
    }
    if (background) return;
    use(items_prog);
    for (const Draw& d : draws) {
      gl.UniformMatrix4fv(items_prog.u_model, 1, GL_FALSE, d.model.data());
      const Eigen::Matrix3f nm = d.model.topLeftCorner<3, 3>().inverse().transpose();
      gl.UniformMatrix3fv(items_prog.u_normal, 1, GL_FALSE, nm.data());
      gl.Uniform4f(items_prog.u_color, d.rgba[0], d.rgba[1], d.rgba[2], d.rgba[3]);
      // A mirroring scale (negative determinant, e.g. scale="1 -1 1") reverses the winding: the front
      // faces are then the clockwise ones, or the shader would light their back side.
      const bool mirrored = d.model.topLeftCorner<3, 3>().determinant() < 0.0f;
      if (mirrored) gl.FrontFace(GL_CW);
      draw_one(d);
      if (mirrored) gl.FrontFace(GL_CCW);
    }
    gl.BindVertexArray(0);
    gl.Disable(GL_SCISSOR_TEST);
  }

  // Draws the scene without its items and keeps the (resolved) frame in bg_tex.
  void draw_background(const Scene& scene, int width, int height, const Light& L) {
    if (bg_w != width || bg_h != height) {
      if (!bg_fbo) {
        gl.GenFramebuffers(1, &bg_fbo);
        gl.GenTextures(1, &bg_tex);
      }
      gl.BindTexture(GL_TEXTURE_2D, bg_tex);
      gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      gl.BindFramebuffer(GL_FRAMEBUFFER, bg_fbo);
      gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, bg_tex, 0);
      if (target->samples() == 1) {
        if (!bg_depth) gl.GenRenderbuffers(1, &bg_depth);
        gl.BindRenderbuffer(GL_RENDERBUFFER, bg_depth);
        gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);  // as RenderTarget's
        gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, bg_depth);
      }
      if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("GL: background framebuffer incomplete");
      }
      bg_w = width;
      bg_h = height;
    }
    target->bind();
    colour_pass(scene, width, height, L, true, {}, false, false);
    target->resolve();
    blit(target->resolved_framebuffer(), bg_fbo, {0, 0, width, height},
         GL_COLOR_BUFFER_BIT | (bg_depth ? GL_DEPTH_BUFFER_BIT : 0));
  }

  void blit(GLuint from, GLuint to, const PixelRect& r, GLbitfield what = GL_COLOR_BUFFER_BIT) {
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, from);
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, to);
    gl.BlitFramebuffer(r.x0, r.y0, r.x1, r.y1, r.x0, r.y0, r.x1, r.y1, what, GL_NEAREST);
  }

  void draw(const Scene& scene, int width, int height, GLuint target_fbo) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("SceneRenderer: image size must be positive");
    if (!target || target->width() != width || target->height() != height) {
      target.reset();
      target = std::make_unique<RenderTarget>(gl, width, height, settings.msaa_samples);
    }
    collect(scene, height);
    const Light L = fit_light(scene);
    ensure_ground(scene.ground_half_size_m);

    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.Disable(GL_CULL_FACE);  // URDF meshes are not reliably closed or consistently wound
    gl.Disable(GL_BLEND);
    gl.Disable(GL_SCISSOR_TEST);

    const BackgroundKey key = background_key(scene, width, height);
    const bool reuse = settings.reuse_background && have_last_key && key == last_key;
    if (reuse) ++reused_frames;
    last_key = key;
    have_last_key = true;
    const PixelRect whole{0, 0, width, height};
    // The shadow filter reads the 2x2 texels around a lookup: shadows reach 3 texels past the items
    // (the ground-plane stretch of an oblique light included).
    const double filter_reach_m = settings.shadows ? 3.0 * 2.0 * L.radius_m / settings.shadow_map_size : 0.0;
    const PixelRect rect =
        reuse || settings.fxaa || settings.shadows ? items_rect(scene, L.dir, width, height, 3, filter_reach_m) : whole;
    if (reuse && !(background_valid && background_key_drawn == key)) {
      draw_background(scene, width, height, L);
      background_key_drawn = key;
      background_valid = true;
    }
    find_shadow_rects(scene, L, width, height, filter_reach_m, rect, shadow_rects);
    if (settings.shadows && !settings.bound_ground_shadows) shadow_rects.assign(1, reuse ? rect : whole);
    const bool kept_depth = reuse && target->samples() == 1;

    // The kept background, copied before anything is queued (a copy waits for pending drawing): into
    // the target where the colour pass will not draw (with FXAA only the rectangle grown by the 1 px
    // ring that the filter reads; its inside is redrawn) and, with FXAA, into the output, which gets the
    // redrawn rectangle later.
    const bool empty = rect.x1 <= rect.x0 || rect.y1 <= rect.y0;
    const GLuint out_fbo = settings.fxaa ? output_framebuffer(width, height, target_fbo) : 0;
    if (reuse) {
      const PixelRect ring = settings.fxaa && !empty ? PixelRect{std::max(0, rect.x0 - 1), std::max(0, rect.y0 - 1),
                                                                 std::min(width, rect.x1 + 1), std::min(height, rect.y1 + 1)}
                                                     : whole;
      if (!(settings.fxaa && empty)) blit(bg_fbo, target->framebuffer(), ring);
      if (kept_depth && !empty) blit(bg_fbo, target->framebuffer(), rect, GL_DEPTH_BUFFER_BIT);
      if (settings.fxaa) blit(bg_fbo, out_fbo, whole);
    }

    if (settings.shadows) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
      gl.Viewport(0, 0, settings.shadow_map_size, settings.shadow_map_size);
      gl.Clear(GL_DEPTH_BUFFER_BIT);
      gl.Enable(GL_POLYGON_OFFSET_FILL);
      gl.PolygonOffset(2.0f, 4.0f);
      gl.UseProgram(shadow_program);
      for (const Draw& d : draws) {
        const Eigen::Matrix4f mvp = L.viewproj * d.model;
        gl.UniformMatrix4fv(u_mvp, 1, GL_FALSE, mvp.data());
        draw_one(d);
      }
      gl.Disable(GL_POLYGON_OFFSET_FILL);
    }

    target->bind();
    if (!(reuse && empty)) colour_pass(scene, width, height, L, false, rect, reuse, kept_depth);
    if (settings.fxaa) {
      fxaa_rects(scene, width, height, rect, aa_rects);
      fxaa_pass(width, height, out_fbo, rect, reuse);
    } else if (target_fbo != kNoResolve) {
      target->resolve_to(target_fbo);
    }
  }

  // FXAA's output: target_fbo, or (kNoResolve) post_fbo for read-back, (re)allocated to the size.
  GLuint output_framebuffer(int width, int height, GLuint target_fbo) {
    if (target_fbo != kNoResolve) return target_fbo;
    if (post_w != width || post_h != height) {
      if (!post_fbo) {
        gl.GenFramebuffers(1, &post_fbo);
        gl.GenRenderbuffers(1, &post_rb);
      }
      gl.BindRenderbuffer(GL_RENDERBUFFER, post_rb);
      gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
      gl.BindFramebuffer(GL_FRAMEBUFFER, post_fbo);
      gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, post_rb);
      if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("GL: post-process framebuffer incomplete");
      }
      post_w = width;
      post_h = height;
    }
    return post_fbo;
  }

  // Resolved colour -> FXAA -> out_fbo. The frame is copied as it is (with `kept_background`, out_fbo
  // already holds the background and only the redrawn `rect` is copied), then FXAA redraws the
  // rectangles of the items (fxaa_rects): elsewhere there are only the ground, whose grid the lit shader
  // already anti-aliases, soft shadows and the background. On llvmpipe this makes the pass several
  // times cheaper than over the whole frame.
  void fxaa_pass(int width, int height, GLuint out_fbo, const PixelRect& rect, bool kept_background) {
    const bool empty = rect.x1 <= rect.x0 || rect.y1 <= rect.y0;
    if (kept_background && empty) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
      return;
    }
    target->resolve();
    // A 1:1 blit is a plain copy on llvmpipe; a flipping one is a shader pass, so read-back flips in
    // ReadPixels instead.
    blit(target->resolved_framebuffer(), out_fbo, kept_background ? rect : PixelRect{0, 0, width, height});
    gl.BindFramebuffer(GL_FRAMEBUFFER, out_fbo);
    if (!empty && !aa_rects.empty()) {
      gl.Viewport(0, 0, width, height);
      gl.Disable(GL_DEPTH_TEST);
      gl.UseProgram(fxaa_program);
      gl.ActiveTexture(GL_TEXTURE0);
      gl.BindTexture(GL_TEXTURE_2D, target->color_texture());
      gl.Uniform1i(u_fxaa_src, 0);
      gl.BindVertexArray(post_vao);
      for (const PixelRect& r : aa_rects) {
        scissor(r);
        gl.DrawArrays(GL_TRIANGLES, 0, 3);
      }
      gl.BindVertexArray(0);
      gl.Disable(GL_SCISSOR_TEST);
      gl.Enable(GL_DEPTH_TEST);
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  static constexpr GLuint kNoResolve = 0xFFFFFFFFu;
};

SceneRenderer::SceneRenderer(GlContext& ctx, RenderSettings settings) : settings_(settings) {
  settings.validate();
  ctx.make_current();
  impl_ = std::make_unique<Impl>(ctx, settings);
}

SceneRenderer::~SceneRenderer() = default;

void SceneRenderer::draw(const Scene& scene, int width, int height, unsigned target_fbo) {
  impl_->draw(scene, width, height, target_fbo);
}

void SceneRenderer::render(const Scene& scene, int width, int height, Image& out) {
  impl_->draw(scene, width, height, Impl::kNoResolve);
  if (impl_->settings.fxaa) {
    read_framebuffer(impl_->gl, impl_->post_fbo, width, height, impl_->pack_invert, out);
  } else {
    impl_->target->read(out);
  }
}

long SceneRenderer::frames_over_kept_background() const { return impl_->reused_frames; }

Image SceneRenderer::render(const Scene& scene, int width, int height) {
  Image out;
  render(scene, width, height, out);
  return out;
}

}  // namespace phd::render
