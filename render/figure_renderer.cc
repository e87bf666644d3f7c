// SPDX-License-Identifier: BSD-3-Clause
#include "render/figure_renderer.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

#include "render/gl_util.h"

namespace phd::render {
namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec2 a_pos;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;
uniform vec2 u_size;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = vec4(a_pos.x / u_size.x * 2.0 - 1.0, 1.0 - a_pos.y / u_size.y * 2.0, 0.0, 1.0);
}
)";
const char* kFragment = R"(#version 330 core
in vec2 v_uv;
in vec4 v_color;
uniform sampler2D u_atlas;
uniform int u_text;
out vec4 frag;
void main() {
  float a = u_text == 1 ? texture(u_atlas, v_uv).r : 1.0;
  frag = vec4(v_color.rgb, v_color.a * a);
}
)";

struct V {
  float x, y, u, v, r, g, b, a;
};

constexpr int kAtlas = 1024;

}  // namespace

struct FigureRenderer::Impl {
  GlContext& ctx;
  const GlApi& gl;
  Font& font;
  int samples;
  GLuint program = 0, vao = 0, vbo = 0, atlas = 0;
  GLint u_size, u_atlas, u_text;
  std::unique_ptr<RenderTarget> target;
  struct Slot {
    float u0, v0, u1, v1;
  };
  std::map<std::pair<int, char32_t>, Slot> slots;
  int shelf_x = 0, shelf_y = 0, shelf_h = 0;
  std::vector<V> verts;

  Impl(GlContext& c, Font& f, int s) : ctx(c), gl(c.gl()), font(f), samples(s) {
    program = make_program(gl, kVertex, kFragment);
    u_size = gl.GetUniformLocation(program, "u_size");
    u_atlas = gl.GetUniformLocation(program, "u_atlas");
    u_text = gl.GetUniformLocation(program, "u_text");
    gl.GenVertexArrays(1, &vao);
    gl.BindVertexArray(vao);
    gl.GenBuffers(1, &vbo);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<void*>(0));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<void*>(2 * sizeof(float)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(V), reinterpret_cast<void*>(4 * sizeof(float)));
    gl.BindVertexArray(0);
    gl.GenTextures(1, &atlas);
    gl.BindTexture(GL_TEXTURE_2D, atlas);
    std::vector<std::uint8_t> zero(kAtlas * kAtlas, 0);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlas, kAtlas, 0, GL_RED, GL_UNSIGNED_BYTE, zero.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  ~Impl() {
    target.reset();
    gl.DeleteTextures(1, &atlas);
    gl.DeleteBuffers(1, &vbo);
    gl.DeleteVertexArrays(1, &vao);
    gl.DeleteProgram(program);
  }

  const Slot& slot(char32_t c, int size) {
    const auto key = std::make_pair(size, c);
    auto it = slots.find(key);
    if (it != slots.end()) return it->second;
    const Glyph& g = font.glyph(c, size);
    if (shelf_x + g.width + 1 > kAtlas) {
      shelf_x = 0;
      shelf_y += shelf_h + 1;
      shelf_h = 0;
    }
    if (shelf_y + g.height + 1 > kAtlas) throw std::runtime_error("FigureRenderer: glyph atlas full");
    if (g.width > 0 && g.height > 0) {
      gl.BindTexture(GL_TEXTURE_2D, atlas);
      gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
      gl.TexSubImage2D(GL_TEXTURE_2D, 0, shelf_x, shelf_y, g.width, g.height, GL_RED, GL_UNSIGNED_BYTE, g.bitmap.data());
    }
    Slot s{float(shelf_x) / kAtlas, float(shelf_y) / kAtlas, float(shelf_x + g.width) / kAtlas,
           float(shelf_y + g.height) / kAtlas};
    shelf_x += g.width + 1;
    shelf_h = std::max(shelf_h, g.height);
    return slots.emplace(key, s).first->second;
  }

  void quad(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, const Eigen::Vector2d& d,
            const Eigen::Vector4d& rgba, float u0 = 0, float v0 = 0, float u1 = 0, float v1 = 0) {
    const float r = float(rgba[0]), g = float(rgba[1]), bl = float(rgba[2]), al = float(rgba[3]);
    const V va{float(a.x()), float(a.y()), u0, v0, r, g, bl, al}, vb{float(b.x()), float(b.y()), u1, v0, r, g, bl, al},
        vc{float(c.x()), float(c.y()), u1, v1, r, g, bl, al}, vd{float(d.x()), float(d.y()), u0, v1, r, g, bl, al};
    verts.insert(verts.end(), {va, vb, vc, va, vc, vd});
  }

  void segment(Eigen::Vector2d p, Eigen::Vector2d q, double w, const Eigen::Vector4d& rgba, bool caps) {
    Eigen::Vector2d t = q - p;
    const double len = t.norm();
    if (len < 1e-9) return;
    t /= len;
    if (caps) {  // square caps of half the width hide the gaps at joints
      p -= t * (0.5 * w);
      q += t * (0.5 * w);
    }
    const Eigen::Vector2d n(-t.y() * 0.5 * w, t.x() * 0.5 * w);
    quad(p + n, q + n, q - n, p - n, rgba);
  }

  void flush(bool text) {
    if (verts.empty()) return;
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(verts.size() * sizeof(V)), verts.data(), GL_STREAM_DRAW);
    gl.Uniform1i(u_text, text ? 1 : 0);
    gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(verts.size()));
    verts.clear();
  }

  void draw(const Drawing& d, GLuint target_fbo, bool resolve) {
    if (!target || target->width() != d.width_px || target->height() != d.height_px) {
      target.reset();
      target = std::make_unique<RenderTarget>(gl, d.width_px, d.height_px, samples);
    }
    target->bind();
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_CULL_FACE);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    gl.ClearColor(float(d.background[0]), float(d.background[1]), float(d.background[2]), 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.UseProgram(program);
    gl.Uniform2f(u_size, float(d.width_px), float(d.height_px));
    gl.Uniform1i(u_atlas, 0);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, atlas);
    gl.BindVertexArray(vao);
    int clip = -1;
    bool text_mode = false;
    auto set_clip = [&](int c) {
      if (c == clip) return;
      flush(text_mode);
      clip = c;
      if (c < 0) {
        gl.Disable(GL_SCISSOR_TEST);
      } else {
        const auto& b = d.clips[c];
        gl.Enable(GL_SCISSOR_TEST);
        const int x0 = int(std::floor(b.min().x())), x1 = int(std::ceil(b.max().x()));
        const int y0 = int(std::floor(b.min().y())), y1 = int(std::ceil(b.max().y()));
        gl.Scissor(x0, d.height_px - y1, x1 - x0, y1 - y0);
      }
    };
    auto set_text = [&](bool t) {
      if (t == text_mode) return;
      flush(text_mode);
      text_mode = t;
    };
    for (const DrawItem2d& item : d.items) {
      if (const auto* r = std::get_if<DrawRect>(&item)) {
        set_clip(-1);
        set_text(false);
        const Eigen::Vector2d a = r->box.min(), c = r->box.max(), b(c.x(), a.y()), dd(a.x(), c.y());
        if (r->fill[3] > 0) quad(a, b, c, dd, r->fill);
        if (r->stroke[3] > 0) {
          for (auto [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, dd}, std::pair{dd, a}}) {
            segment(p, q, r->stroke_px, r->stroke, true);
          }
        }
      } else if (const auto* l = std::get_if<DrawLine>(&item)) {
        set_clip(l->clip);
        set_text(false);
        const bool caps = l->style == Series::Style::Solid;
        if (l->style == Series::Style::Solid) {
          for (size_t i = 1; i < l->points.size(); ++i) segment(l->points[i - 1], l->points[i], l->width_px, l->rgba, caps);
        } else {
          const double on = l->style == Series::Style::Dashed ? 4 * l->width_px : l->width_px;
          const double off = l->style == Series::Style::Dashed ? 2.5 * l->width_px : 2 * l->width_px;
          bool on_state = true;  // dash state carried across segments
          double remaining = on;
          for (size_t i = 1; i < l->points.size(); ++i) {
            const Eigen::Vector2d p = l->points[i - 1], q = l->points[i];
            const double len = (q - p).norm();
            double s = 0.0;
            while (len - s > 1e-9) {
              const double step = std::min(remaining, len - s);
              if (on_state) segment(p + (q - p) * (s / len), p + (q - p) * ((s + step) / len), l->width_px, l->rgba, false);
              s += step;
              remaining -= step;
              if (remaining <= 1e-9) {
                on_state = !on_state;
                remaining = on_state ? on : off;
              }
            }
          }
        }
      } else if (const auto* t = std::get_if<DrawText>(&item)) {
        set_clip(-1);
        set_text(true);
        double pen = 0.0;
        const Eigen::Vector2d along = t->vertical ? Eigen::Vector2d(0, -1) : Eigen::Vector2d(1, 0);
        const Eigen::Vector2d down = t->vertical ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
        const Eigen::Vector2d o(std::round(t->origin.x()), std::round(t->origin.y()));
        for (char32_t c : decode_utf8(t->text)) {
          const Glyph& g = font.glyph(c, t->size_px);
          if (g.width > 0 && g.height > 0) {
            const Slot& s = slot(c, t->size_px);
            const double x0 = std::round(pen) + g.left, y0 = -g.top;
            const Eigen::Vector2d p0 = o + along * x0 + down * y0;
            const Eigen::Vector2d p1 = p0 + along * g.width, p3 = p0 + down * g.height, p2 = p1 + down * g.height;
            quad(p0, p1, p2, p3, t->rgba, s.u0, s.v0, s.u1, s.v1);
          }
          pen += g.advance_px;
        }
      }
    }
    flush(text_mode);
    gl.Disable(GL_SCISSOR_TEST);
    gl.Disable(GL_BLEND);
    gl.BindVertexArray(0);
    if (resolve) target->resolve_to(target_fbo);
  }
};

FigureRenderer::FigureRenderer(GlContext& ctx, Font& font, int msaa_samples) {
  ctx.make_current();
  impl_ = std::make_unique<Impl>(ctx, font, msaa_samples);
}
FigureRenderer::~FigureRenderer() = default;

void FigureRenderer::draw(const Drawing& drawing, unsigned target_fbo) { impl_->draw(drawing, target_fbo, true); }

Image FigureRenderer::render(const Drawing& drawing) {
  impl_->draw(drawing, 0, false);
  Image out;
  impl_->target->read(out);
  return out;
}

void write_figure(FigureRenderer& renderer, Font& font, const Figure& figure, const std::string& stem) {
  const Drawing d = layout_figure(figure, font);
  write_png(stem + ".png", renderer.render(d));
  write_svg(stem + ".svg", d);
}

}  // namespace phd::render
