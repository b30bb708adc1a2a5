// Labels in stb_easy_font's bitmap font: the font gives axis-aligned quads in font pixels,
// which are filled scaled up by an integer factor (crisp, deterministic).
#include <algorithm>
#include <string>
#include <vector>

#include <stb_easy_font.h>

#include <pointanim/render.hpp>

namespace pa::render {

namespace {

// stb_easy_font wants a mutable C string of printable ASCII.
std::string printable(const std::string& text) {
  std::string out = text;
  for (char& c : out) {
    if (c < 32 || c > 126)
      c = '?';
  }
  return out;
}

// The font's glyph box is 7 pixels above the baseline plus descenders; one row of text.
constexpr uint32_t font_line_height = 12;

}  // namespace

uint32_t text_width(const std::string& text, uint32_t scale) {
  std::string s = printable(text);
  return static_cast<uint32_t>(stb_easy_font_width(s.data())) * scale;
}

uint32_t text_height(uint32_t scale) {
  return font_line_height * scale;
}

uint32_t text_scale_for(uint32_t panel_height) {
  return std::clamp<uint32_t>((panel_height + 135) / 270, 1, 8);
}

void draw_text(Image& image, int64_t x, int64_t y, const std::string& text, Rgb c, uint32_t scale) {
  if (text.empty() || scale == 0)
    return;
  std::string s = printable(text);
  // 64 bytes per quad and at most a dozen quads per glyph (the font's "about 270 bytes per
  // character" is an average: a lone "0" needs more).
  std::vector<char> buffer(1024 * (s.size() + 1));
  const int quads = stb_easy_font_print(0.0f, 0.0f, s.data(), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  struct Vertex {
    float x, y, z;
    unsigned char colour[4];
  };
  static_assert(sizeof(Vertex) == 16, "stb_easy_font writes 16-byte vertices");
  const auto* vertices = reinterpret_cast<const Vertex*>(buffer.data());
  const auto s64 = static_cast<int64_t>(scale);
  for (int q = 0; q < quads; ++q) {
    const Vertex* quad = vertices + 4 * q;
    float x0 = quad[0].x, y0 = quad[0].y, x1 = quad[0].x, y1 = quad[0].y;
    for (int k = 1; k < 4; ++k) {
      x0 = std::min(x0, quad[k].x);
      y0 = std::min(y0, quad[k].y);
      x1 = std::max(x1, quad[k].x);
      y1 = std::max(y1, quad[k].y);
    }
    // Font coordinates are whole pixels (the font is built from unit segments).
    fill_rect(image, x + static_cast<int64_t>(x0) * s64, y + static_cast<int64_t>(y0) * s64,
              x + static_cast<int64_t>(x1) * s64, y + static_cast<int64_t>(y1) * s64, c);
  }
}

}  // namespace pa::render
