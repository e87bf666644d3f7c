// SPDX-License-Identifier: BSD-3-Clause
#include "render/font.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <cmath>

#include "physics/errors.h"

namespace phd::render {

struct Font::Face {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  int size_px = 0;
  ~Face() {
    if (face) FT_Done_Face(face);
    if (lib) FT_Done_FreeType(lib);
  }
  void set_size(int px) {
    if (px != size_px) {
      FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px));
      size_px = px;
    }
  }
};

Font::Font(const std::string& path) : face_(std::make_unique<Face>()), path_(path) {
  if (FT_Init_FreeType(&face_->lib) != 0) throw InputError(path + ": cannot load font: FreeType failed to start");
  if (FT_New_Face(face_->lib, path.c_str(), 0, &face_->face) != 0) {
    throw InputError(path + ": cannot load font (missing or not a font file); install fonts-dejavu-core or set render.font");
  }
}

Font::~Font() = default;

const Glyph& Font::glyph(char32_t code, int size_px) {
  const auto key = std::make_pair(size_px, code);
  auto it = cache_.find(key);
  if (it != cache_.end()) return it->second;
  face_->set_size(size_px);
  Glyph g;
  // Outlines rendered to 8-bit coverage; a font's embedded bitmaps (1-bit, or colour) are not read as such.
  if (FT_Load_Char(face_->face, code, FT_LOAD_RENDER | FT_LOAD_NO_BITMAP) == 0) {
    const FT_GlyphSlot s = face_->face->glyph;
    const bool gray = s->bitmap.pixel_mode == FT_PIXEL_MODE_GRAY && s->bitmap.pitch >= static_cast<int>(s->bitmap.width);
    g.width = gray ? static_cast<int>(s->bitmap.width) : 0;  // otherwise an advance without ink
    g.height = gray ? static_cast<int>(s->bitmap.rows) : 0;
    g.left = s->bitmap_left;
    g.top = s->bitmap_top;
    g.advance_px = s->advance.x / 64.0;
    g.bitmap.resize(static_cast<size_t>(g.width) * g.height);
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) g.bitmap[y * g.width + x] = s->bitmap.buffer[y * s->bitmap.pitch + x];
    }
  }
  return cache_.emplace(key, std::move(g)).first->second;
}

double Font::text_width(const std::string& utf8, int size_px) {
  double w = 0.0;
  for (char32_t c : decode_utf8(utf8)) w += glyph(c, size_px).advance_px;
  return w;
}

double Font::ascender_px(int size_px) const {
  return double(face_->face->ascender) / face_->face->units_per_EM * size_px;
}

double Font::descender_px(int size_px) const {
  return -double(face_->face->descender) / face_->face->units_per_EM * size_px;
}

std::u32string decode_utf8(const std::string& s) {
  std::u32string out;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (n == 0 || i + n > s.size()) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    char32_t cp = n == 1 ? c : n == 2 ? c & 0x1F : n == 3 ? c & 0x0F : c & 0x07;
    bool ok = true;
    for (int k = 1; k < n; ++k) {
      const unsigned char cc = static_cast<unsigned char>(s[i + k]);
      if ((cc >> 6) != 2) ok = false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    out.push_back(ok ? cp : 0xFFFD);
    i += ok ? n : 1;
  }
  return out;
}

}  // namespace phd::render
