// Side-by-side pictures, captions and contact sheets (layout.cpp).
#include <gtest/gtest.h>

#include <pointanim/render.hpp>

namespace pa::render {
namespace {

TEST(RenderLayout, SideBySideKeepsBothHalvesExactly) {
  Image left(30, 20, {10, 10, 10}), right(25, 20, {200, 0, 0});
  left.set(3, 4, {1, 2, 3});
  const Image both = side_by_side(left, right);
  EXPECT_EQ(both.width(), 55u);
  EXPECT_EQ(both.height(), 20u);
  EXPECT_EQ(both.at(3, 4), (Rgb{1, 2, 3}));
  EXPECT_EQ(both.at(29, 19), (Rgb{10, 10, 10}));
  EXPECT_EQ(both.at(30, 0), (Rgb{200, 0, 0}));
  EXPECT_THROW(side_by_side(left, Image(25, 21)), std::invalid_argument);
  // Equal inputs: identical halves (no separator).
  const Image twins = side_by_side(left, left);
  for (uint32_t y = 0; y < 20; ++y) {
    for (uint32_t x = 0; x < 30; ++x)
      ASSERT_EQ(twins.at(x, y), twins.at(x + 30, y));
  }
}

TEST(RenderLayout, CaptionSitsTopLeft) {
  Image image(200, 100, {0, 0, 0});
  draw_caption(image, "frame 3");
  bool touched_top_left = false;
  for (uint32_t y = 0; y < 100; ++y) {
    for (uint32_t x = 0; x < 200; ++x) {
      if (image.at(x, y) == Rgb{0, 0, 0})
        continue;
      EXPECT_LT(x, 100u);
      EXPECT_LT(y, 30u);
      touched_top_left = true;
    }
  }
  EXPECT_TRUE(touched_top_left);
}

TEST(RenderLayout, SheetColumns) {
  EXPECT_EQ(sheet_columns(1), 1u);
  EXPECT_EQ(sheet_columns(4), 2u);
  EXPECT_EQ(sheet_columns(5), 3u);
  EXPECT_EQ(sheet_columns(9), 3u);
  EXPECT_EQ(sheet_columns(10), 4u);
}

TEST(RenderLayout, ContactSheetGridAndKeyBorders) {
  std::vector<SheetCell> cells;
  for (int i = 0; i < 5; ++i) {
    cells.push_back({Image(40, 30, {static_cast<uint8_t>(50 * i), 0, 0}),
                     "frame " + std::to_string(i), i == 3});
  }
  const Image sheet = contact_sheet(cells, 3);
  const uint32_t gap = 4;  // text scale 1 for 30-pixel cells
  EXPECT_EQ(sheet.width(), 3 * (40 + gap) + gap);
  EXPECT_EQ(sheet.height(), 2 * (30 + gap) + gap);
  // Cell i's bottom-right pixel (away from its caption) keeps the cell's colour.
  for (int i = 0; i < 5; ++i) {
    const uint32_t x = gap + (i % 3) * (40 + gap) + 39, y = gap + (i / 3) * (30 + gap) + 29;
    EXPECT_EQ(sheet.at(x, y), (Rgb{static_cast<uint8_t>(50 * i), 0, 0})) << i;
  }
  // Cell 3 (row 1, column 0) is keyed: its gap is orange, cell 4's own gap on the right is not.
  const Rgb key{236, 112, 20};
  EXPECT_EQ(sheet.at(1, gap + 30 + gap + 10), key);
  EXPECT_NE(sheet.at(sheet.width() - 2, gap + 30 + gap + 10), key);
  // The sixth place of the grid stays paper.
  EXPECT_EQ(sheet.at(gap + 2 * (40 + gap) + 20, gap + 30 + gap + 15), (Rgb{214, 214, 210}));
  EXPECT_THROW(contact_sheet({}, 3), std::invalid_argument);
  cells.push_back({Image(41, 30), "odd", false});
  EXPECT_THROW(contact_sheet(cells, 3), std::invalid_argument);
}

}  // namespace
}  // namespace pa::render
