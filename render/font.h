// SPDX-License-Identifier: BSD-3-Clause
// A TrueType font rasterised through FreeType: glyph bitmaps and metrics for figure text.
// The default is DejaVu Sans from Debian's fonts-dejavu-core.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace phd::render {

inline constexpr const char* kDefaultFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct Glyph {
  int width = 0, height = 0;        // bitmap size [px]
  int left = 0, top = 0;            // bitmap origin relative to the pen: x right, y up from the baseline
  double advance_px = 0.0;
  std::vector<std::uint8_t> bitmap; // [height][width] coverage 0..255, top row first
};

class Font {
 public:
  // Throws phd::InputError("<path>: cannot load font (...); install fonts-dejavu-core") when missing.
  explicit Font(const std::string& path = kDefaultFontPath);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  const std::string& path() const { return path_; }
  // The glyph of a code point at a pixel size (cached).
  const Glyph& glyph(char32_t code, int size_px);
  // Advance width of a UTF-8 string [px] (with kerning-free advances).
  double text_width(const std::string& utf8, int size_px);
  double ascender_px(int size_px) const;   // typographic ascender
  double descender_px(int size_px) const;  // positive, below the baseline

 private:
  struct Face;
  std::unique_ptr<Face> face_;
  std::string path_;
  std::map<std::pair<int, char32_t>, Glyph> cache_;
};

// Decodes UTF-8 (invalid bytes become U+FFFD).
std::u32string decode_utf8(const std::string& s);

}  // namespace phd::render
