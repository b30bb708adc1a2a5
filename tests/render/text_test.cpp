// Labels in stb_easy_font (src/render/text.cpp).
#include <gtest/gtest.h>

#include <pointanim/render.hpp>

namespace pa::render {
namespace {

constexpr Rgb white{255, 255, 255};
constexpr Rgb ink{0, 0, 0};

struct Box {
  uint32_t x0 = ~0u, y0 = ~0u, x1 = 0, y1 = 0;
  size_t count = 0;
};

Box inked(const Image& image) {
  Box b;
  for (uint32_t y = 0; y < image.height(); ++y) {
    for (uint32_t x = 0; x < image.width(); ++x) {
      if (image.at(x, y) == white)
        continue;
      EXPECT_EQ(image.at(x, y), ink) << "text is drawn without blending";
      b.x0 = std::min(b.x0, x);
      b.y0 = std::min(b.y0, y);
      b.x1 = std::max(b.x1, x + 1);
      b.y1 = std::max(b.y1, y + 1);
      ++b.count;
    }
  }
  return b;
}

TEST(RenderText, ScaleMultipliesEveryFontPixel) {
  Image one(60, 20, white), three(180, 60, white);
  draw_text(one, 0, 0, "0.05", ink, 1);
  draw_text(three, 0, 0, "0.05", ink, 3);
  const Box a = inked(one), b = inked(three);
  ASSERT_GT(a.count, 0u);
  EXPECT_EQ(b.count, 9 * a.count);
  EXPECT_EQ(b.x1 - b.x0, 3 * (a.x1 - a.x0));
  EXPECT_EQ(b.y1 - b.y0, 3 * (a.y1 - a.y0));
}

TEST(RenderText, StaysInsideItsMeasuredBox) {
  for (uint32_t scale : {1u, 2u, 4u}) {
    const std::string text = "frame 30  key, jpq|";
    Image image(text_width(text, scale) + 40, text_height(scale) + 40, white);
    draw_text(image, 20, 20, text, ink, scale);
    const Box b = inked(image);
    EXPECT_GE(b.x0, 20u);
    EXPECT_GE(b.y0, 20u);
    EXPECT_LE(b.x1, 20 + text_width(text, scale)) << scale;
    EXPECT_LE(b.y1, 20 + text_height(scale)) << scale;
  }
}

TEST(RenderText, LoneGlyphsAreComplete) {
  // A single "0" needs more quads than the font's average per character.
  Image lone(20, 20, white), within(60, 20, white);
  draw_text(lone, 0, 0, "0", ink, 1);
  draw_text(within, 0, 0, "000", ink, 1);
  EXPECT_EQ(3 * inked(lone).count, inked(within).count);
}

TEST(RenderText, WidthGrowsPerCharacterAndNonAsciiIsReplaced) {
  EXPECT_EQ(text_width("00", 1), 2 * text_width("0", 1));
  EXPECT_EQ(text_width("00", 2), 2 * text_width("00", 1));
  EXPECT_EQ(text_width("a\xff", 1), text_width("a?", 1));
  Image a(40, 20, white), b(40, 20, white);
  draw_text(a, 0, 0, "x\x01", ink, 1);
  draw_text(b, 0, 0, "x?", ink, 1);
  EXPECT_EQ(a, b);
}

TEST(RenderText, ScaleForPanelHeights) {
  EXPECT_EQ(text_scale_for(16), 1u);
  EXPECT_EQ(text_scale_for(270), 1u);
  EXPECT_EQ(text_scale_for(540), 2u);
  EXPECT_EQ(text_scale_for(1080), 4u);
  EXPECT_EQ(text_scale_for(100000), 8u);
}

TEST(RenderText, ClipsAtTheImageEdge) {
  Image image(10, 10, white);
  draw_text(image, -3, -3, "WWW", ink, 2);
  draw_text(image, 8, 8, "WWW", ink, 2);
  EXPECT_GT(inked(image).count, 0u);  // drew, did not crash
}

}  // namespace
}  // namespace pa::render
