#include "render/scene_renderer.h"

#include <cmath>
#include <stdexcept>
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
out vec4 v_light;
void main() {
  vec4 w = u_model * vec4(a_pos, 1.0);
  v_world = w.xyz;
  v_normal = u_normal * a_normal;
  v_light = u_light_vp * w;
  gl_Position = u_viewproj * w;
}
)";

const char* kFragment = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec4 v_light;
uniform vec4 u_color;
uniform vec3 u_to_light;
uniform vec3 u_eye;
uniform sampler2DShadow u_shadow;
uniform int u_shadows;
uniform int u_grid;
uniform float u_grid_spacing;
uniform float u_texel;
uniform float u_fade_radius;
uniform vec3 u_background;
out vec4 frag;
void main() {
  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;
  vec3 base = u_color.rgb;
  float specular_weight = 0.25;
  if (u_grid == 1) {
    n = vec3(0.0, 0.0, 1.0);
    vec2 c = v_world.xy / u_grid_spacing;
    vec2 w = fwidth(c);
    vec2 g = abs(fract(c - 0.5) - 0.5) / max(w, vec2(1e-6));
    float line = 1.0 - min(min(g.x, g.y), 1.0);
    base = mix(base, vec3(0.45, 0.47, 0.50), 0.55 * line);
    specular_weight = 0.05;
  }
  vec3 l = normalize(u_to_light);
  float diffuse = max(dot(n, l), 0.0);
  float lit = 1.0;
  if (u_shadows == 1 && diffuse > 0.0) {
    vec3 p = v_light.xyz / v_light.w * 0.5 + 0.5;
    if (p.x > 0.0 && p.x < 1.0 && p.y > 0.0 && p.y < 1.0 && p.z < 1.0) {
      lit = texture(u_shadow, p);  // linear filtering: 2x2 percentage-closer filtering in hardware
    }
  }
  vec3 h = normalize(l + normalize(u_eye - v_world));
  float spec = specular_weight * pow(max(dot(n, h), 0.0), 32.0) * step(0.0, dot(n, l));
  vec3 ambient = base * (0.30 + 0.12 * n.z);
  vec3 color = ambient + base * 0.70 * diffuse * lit + vec3(spec * lit);
  if (u_grid == 1) {
    float fade = clamp(length(v_world.xy) / u_fade_radius, 0.0, 1.0);
    color = mix(color, u_background, fade * fade);
  }
  frag = vec4(color, u_color.a);
}
)";

const char* kShadowVertex = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_mvp;
void main() { gl_Position = u_mvp * vec4(a_pos, 1.0); }
)";
const char* kShadowFragment = R"(#version 330 core
void main() {}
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
  GLint first = 0;
  GLsizei count = 0;
};

struct GpuMeshPart {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  Eigen::Vector4f rgba;
  bool has_color = false;
};

struct GpuMesh {
  std::shared_ptr<const physics::MeshData> source;
  std::vector<GpuMeshPart> parts;
};

// Rotation taking +z onto the unit vector d.
Eigen::Matrix3d rotation_from_z(const Eigen::Vector3d& d) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
}

}  // namespace

void RenderSettings::validate() const {
  if (msaa_samples < 1 || msaa_samples > 16) throw std::invalid_argument("RenderSettings: msaa_samples in [1, 16]");
  if (shadow_map_size < 64 || shadow_map_size > 8192) {
    throw std::invalid_argument("RenderSettings: shadow_map_size in [64, 8192]");
  }
}

struct SceneRenderer::Impl {
  GlContext& ctx;
  const GlApi& gl;
  RenderSettings settings;
  GLuint program = 0, shadow_program = 0;
  GLuint prim_vao = 0, prim_vbo = 0;
  Range cube, cylinder, sphere, cone, ground;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  std::unordered_map<const physics::MeshData*, GpuMesh> meshes;
  std::unique_ptr<RenderTarget> target;
  // uniform locations
  GLint u_model, u_normal, u_viewproj, u_light_vp, u_color, u_to_light, u_eye, u_shadow, u_shadows, u_grid,
      u_grid_spacing, u_texel, u_fade_radius, u_background, u_mvp;

  struct Draw {
    Eigen::Matrix4f model;
    Eigen::Vector4f rgba;
    const Range* range = nullptr;     // primitive
    const GpuMeshPart* part = nullptr;  // or mesh part
    bool grid = false;
  };
  std::vector<Draw> draws;  // reused every frame

  Impl(GlContext& c, RenderSettings s) : ctx(c), gl(c.gl()), settings(s) {
    program = make_program(gl, kVertex, kFragment);
    shadow_program = make_program(gl, kShadowVertex, kShadowFragment);
    auto loc = [&](GLuint p, const char* n) { return gl.GetUniformLocation(p, n); };
    u_model = loc(program, "u_model");
    u_normal = loc(program, "u_normal");
    u_viewproj = loc(program, "u_viewproj");
    u_light_vp = loc(program, "u_light_vp");
    u_color = loc(program, "u_color");
    u_to_light = loc(program, "u_to_light");
    u_eye = loc(program, "u_eye");
    u_shadow = loc(program, "u_shadow");
    u_shadows = loc(program, "u_shadows");
    u_grid = loc(program, "u_grid");
    u_grid_spacing = loc(program, "u_grid_spacing");
    u_texel = loc(program, "u_texel");
    u_fade_radius = loc(program, "u_fade_radius");
    u_background = loc(program, "u_background");
    u_mvp = loc(shadow_program, "u_mvp");

    std::vector<Vertex> v;
    auto add = [&](Range& r, auto&& make) {
      r.first = static_cast<GLint>(v.size());
      make();
      r.count = static_cast<GLsizei>(v.size()) - r.first;
    };
    add(cube, [&] { make_cube(v); });
    add(cylinder, [&] { make_cylinder(v, 40); });
    add(sphere, [&] { make_sphere(v, 32, 16); });
    add(cone, [&] { make_cone(v, 32); });
    add(ground, [&] {
      const Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
      const Eigen::Vector3f q[4] = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
      for (int i : {0, 1, 2, 0, 2, 3}) push(v, q[i], n);
    });
    gl.GenVertexArrays(1, &prim_vao);
    gl.BindVertexArray(prim_vao);
    gl.GenBuffers(1, &prim_vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, prim_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(Vertex)), v.data(), GL_STATIC_DRAW);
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
    gl.DeleteVertexArrays(1, &prim_vao);
    gl.DeleteBuffers(1, &prim_vbo);
    if (shadow_fbo) gl.DeleteFramebuffers(1, &shadow_fbo);
    if (shadow_tex) gl.DeleteTextures(1, &shadow_tex);
    gl.DeleteProgram(program);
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

  void collect(const Scene& scene) {
    draws.clear();
    auto affine = [](const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale) {
      Eigen::Affine3d a = pose * Eigen::Scaling(scale);
      return Eigen::Matrix4f(a.matrix().cast<float>());
    };
    for (const DrawItem& it : scene.items) {
      const Eigen::Matrix4f model = affine(it.world_from_shape, it.scale);
      const Eigen::Vector4f rgba = it.rgba.cast<float>();
      switch (it.kind) {
        case physics::Geometry::Kind::Box: draws.push_back({model, rgba, &cube, nullptr, false}); break;
        case physics::Geometry::Kind::Cylinder: draws.push_back({model, rgba, &cylinder, nullptr, false}); break;
        case physics::Geometry::Kind::Sphere: draws.push_back({model, rgba, &sphere, nullptr, false}); break;
        case physics::Geometry::Kind::Mesh: {
          if (!it.mesh) throw std::invalid_argument("SceneRenderer: mesh item without mesh data");
          const GpuMesh& g = upload(it.mesh);
          for (const GpuMeshPart& p : g.parts) {
            draws.push_back({model, it.use_mesh_colors && p.has_color ? p.rgba : rgba, nullptr, &p, false});
          }
          break;
        }
      }
    }
    for (const Marker& m : scene.markers) {
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.translation() = m.position_m;
      draws.push_back({affine(pose, Eigen::Vector3d::Constant(m.radius_m)), m.rgba.cast<float>(), &sphere, nullptr, false});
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
        draws.push_back({affine(pose, Eigen::Vector3d(a.shaft_radius_m, a.shaft_radius_m, shaft_len)), rgba, &cylinder,
                         nullptr, false});
      }
      pose.translation() = a.tail_m + d * shaft_len;
      const double head_r = a.shaft_radius_m * 2.2;
      draws.push_back({affine(pose, Eigen::Vector3d(head_r, head_r, head_len)), rgba, &cone, nullptr, false});
    }
  }

  void draw_one(const Draw& d) {
    if (d.range) {
      gl.BindVertexArray(prim_vao);
      gl.DrawArrays(GL_TRIANGLES, d.range->first, d.range->count);
    } else {
      gl.BindVertexArray(d.part->vao);
      gl.DrawElements(GL_TRIANGLES, d.part->count, GL_UNSIGNED_INT, nullptr);
    }
  }

  void draw(const Scene& scene, int width, int height, GLuint target_fbo) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("SceneRenderer: image size must be positive");
    if (!target || target->width() != width || target->height() != height) {
      target.reset();
      target = std::make_unique<RenderTarget>(gl, width, height, settings.msaa_samples);
    }
    collect(scene);

    // Light: orthographic along the light direction, fitted to the items and the ground below them.
    Eigen::AlignedBox3d box = scene_bounds(scene);
    if (box.isEmpty()) box = Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, -0.5, 0.0), Eigen::Vector3d(0.5, 0.5, 0.5));
    box.extend(Eigen::Vector3d(box.min().x(), box.min().y(), 0.0));
    const Eigen::Vector3d center = box.center();
    const double radius = std::max(0.5 * box.diagonal().norm(), 0.05) * 1.3;
    const Eigen::Vector3d light_dir = scene.light_direction.normalized();
    Camera light_cam;
    light_cam.target_m = center;
    light_cam.eye_m = center - light_dir * (radius * 3.0);
    light_cam.up = std::abs(light_dir.z()) > 0.95 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    Eigen::Matrix4d light_proj = Eigen::Matrix4d::Identity();
    const double l_near = radius * 3.0 - radius * 2.0, l_far = radius * 3.0 + radius * 2.5;
    light_proj(0, 0) = 1.0 / radius;
    light_proj(1, 1) = 1.0 / radius;
    light_proj(2, 2) = -2.0 / (l_far - l_near);
    light_proj(2, 3) = -(l_far + l_near) / (l_far - l_near);
    const Eigen::Matrix4f light_vp = (light_proj * view_matrix(light_cam)).cast<float>();

    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.Disable(GL_CULL_FACE);  // URDF meshes are not reliably closed or consistently wound
    gl.Disable(GL_BLEND);
    if (settings.shadows) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
      gl.Viewport(0, 0, settings.shadow_map_size, settings.shadow_map_size);
      gl.Clear(GL_DEPTH_BUFFER_BIT);
      gl.Enable(GL_POLYGON_OFFSET_FILL);
      gl.PolygonOffset(2.0f, 4.0f);
      gl.UseProgram(shadow_program);
      for (const Draw& d : draws) {
        const Eigen::Matrix4f mvp = light_vp * d.model;
        gl.UniformMatrix4fv(u_mvp, 1, GL_FALSE, mvp.data());
        draw_one(d);
      }
      gl.Disable(GL_POLYGON_OFFSET_FILL);
    }

    target->bind();
    const Eigen::Vector4d& bg = scene.background_rgba;
    gl.ClearColor(float(bg[0]), float(bg[1]), float(bg[2]), float(bg[3]));
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.UseProgram(program);
    const Eigen::Matrix4f viewproj =
        (projection_matrix(scene.camera, double(width) / height) * view_matrix(scene.camera)).cast<float>();
    gl.UniformMatrix4fv(u_viewproj, 1, GL_FALSE, viewproj.data());
    gl.UniformMatrix4fv(u_light_vp, 1, GL_FALSE, light_vp.data());
    const Eigen::Vector3f to_light = (-light_dir).cast<float>();
    gl.Uniform3f(u_to_light, to_light.x(), to_light.y(), to_light.z());
    gl.Uniform3f(u_eye, float(scene.camera.eye_m.x()), float(scene.camera.eye_m.y()), float(scene.camera.eye_m.z()));
    gl.Uniform3f(u_background, float(bg[0]), float(bg[1]), float(bg[2]));
    gl.Uniform1i(u_shadows, settings.shadows ? 1 : 0);
    gl.Uniform1f(u_texel, 1.0f / float(settings.shadow_map_size));
    gl.Uniform1f(u_grid_spacing, float(scene.grid_spacing_m));
    gl.Uniform1f(u_fade_radius, float(scene.ground_half_size_m));
    gl.Uniform1i(u_shadow, 0);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, shadow_tex);
    auto draw_lit = [&](const Draw& d) {
      gl.UniformMatrix4fv(u_model, 1, GL_FALSE, d.model.data());
      const Eigen::Matrix3f nm = d.model.topLeftCorner<3, 3>().inverse().transpose();
      gl.UniformMatrix3fv(u_normal, 1, GL_FALSE, nm.data());
      gl.Uniform4f(u_color, d.rgba[0], d.rgba[1], d.rgba[2], d.rgba[3]);
      gl.Uniform1i(u_grid, d.grid ? 1 : 0);
      draw_one(d);
    };
    if (scene.ground) {
      Draw g;
      g.model = Eigen::Matrix4f::Identity();
      g.model(0, 0) = g.model(1, 1) = float(scene.ground_half_size_m);
      g.rgba = Eigen::Vector4f(0.80f, 0.81f, 0.83f, 1.0f);
      g.range = &ground;
      g.grid = true;
      draw_lit(g);
    }
    for (const Draw& d : draws) draw_lit(d);
    gl.BindVertexArray(0);
    if (target_fbo != kNoResolve) target->resolve_to(target_fbo);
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
  impl_->target->read(out);
}

Image SceneRenderer::render(const Scene& scene, int width, int height) {
  Image out;
  render(scene, width, height, out);
  return out;
}

}  // namespace phd::render
