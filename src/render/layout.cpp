// Putting pictures together: side by side, captions, contact sheets.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <pointanim/render.hpp>

namespace pa::render {

namespace {

constexpr Rgb caption_ink{34, 36, 42};
constexpr Rgb caption_paper{250, 250, 248};
constexpr Rgb sheet_paper{214, 214, 210};
constexpr Rgb key_border{236, 112, 20};

}  // namespace

Image side_by_side(const Image& left, const Image& right) {
  if (left.height() != right.height())
    throw std::invalid_argument("side by side: the pictures have different heights");
  Image out(left.width() + right.width(), left.height());
  paste(out, left, 0, 0);
  paste(out, right, left.width(), 0);
  return out;
}

void draw_caption(Image& image, const std::string& text) {
  const uint32_t s = text_scale_for(image.height());
  const int64_t margin = 6 * s;
  const int64_t w = text_width(text, s), h = 7 * s;
  fill_rect(image, margin - 3 * s, margin - 3 * s, margin + w + 3 * s, margin + h + 3 * s,
            caption_paper, 0.8f);
  draw_text(image, margin, margin, text, caption_ink, s);
}

uint32_t sheet_columns(size_t cell_count) {
  uint32_t columns = 1;
  while (uint64_t{columns} * columns < cell_count)
    ++columns;
  return columns;
}

Image contact_sheet(const std::vector<SheetCell>& cells, uint32_t columns) {
  if (cells.empty())
    throw std::invalid_argument("contact sheet: no cells");
  if (columns == 0)
    throw std::invalid_argument("contact sheet: no columns");
  const uint32_t w = cells.front().picture.width(), h = cells.front().picture.height();
  for (const SheetCell& cell : cells) {
    if (cell.picture.width() != w || cell.picture.height() != h)
      throw std::invalid_argument("contact sheet: the cells have different sizes");
  }
  columns = std::min<uint32_t>(columns, static_cast<uint32_t>(cells.size()));
  const auto rows = static_cast<uint32_t>((cells.size() + columns - 1) / columns);
  const uint32_t gap = std::max<uint32_t>(4, text_scale_for(h) * 3);
  Image sheet(columns * (w + gap) + gap, rows * (h + gap) + gap, sheet_paper);
  for (size_t i = 0; i < cells.size(); ++i) {
    const int64_t x = gap + static_cast<int64_t>(i % columns) * (w + gap);
    const int64_t y = gap + static_cast<int64_t>(i / columns) * (h + gap);
    Image picture = cells[i].picture;
    draw_caption(picture, cells[i].marked ? cells[i].label + "  key" : cells[i].label);
    paste(sheet, picture, x, y);
    if (cells[i].marked) {
      const int64_t g = gap;
      outline_rect(sheet, x - g, y - g, x + w + g, y + h + g, key_border, gap);
    }
  }
  return sheet;
}

}  // namespace pa::render
