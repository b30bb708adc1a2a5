// The picture type and its drawing primitives (src/render/image.cpp).
#include <gtest/gtest.h>

#include <pointanim/render.hpp>

namespace pa::render {
namespace {

constexpr Rgb white{255, 255, 255};
constexpr Rgb black{0, 0, 0};

size_t count_not(const Image& image, Rgb colour) {
  size_t n = 0;
  for (uint32_t y = 0; y < image.height(); ++y) {
    for (uint32_t x = 0; x < image.width(); ++x)
      n += image.at(x, y) == colour ? 0 : 1;
  }
  return n;
}

TEST(RenderImage, IsFilledAndAddressedRowMajor) {
  Image image(3, 2, {10, 20, 30});
  EXPECT_EQ(image.bytes().size(), 18u);
  EXPECT_EQ(image.at(2, 1), (Rgb{10, 20, 30}));
  image.set(1, 1, {1, 2, 3});
  // Row 1, column 1 is pixel 4: bytes 12..14.
  EXPECT_EQ(image.bytes()[12], 1);
  EXPECT_EQ(image.bytes()[13], 2);
  EXPECT_EQ(image.bytes()[14], 3);
}

TEST(RenderImage, RefusesEmptyAndHugeSizes) {
  EXPECT_THROW(Image(0, 4), std::invalid_argument);
  EXPECT_THROW(Image(4, 0), std::invalid_argument);
  EXPECT_THROW(Image(1u << 15, 1u << 15), std::invalid_argument);  // 2^30 > max_image_pixels
  EXPECT_TRUE(Image().empty());
}

TEST(RenderImage, BlendMixesByAlphaAndIgnoresOutside) {
  Image image(2, 1, {100, 0, 200});
  image.blend(0, 0, {200, 100, 0}, 0.5f);
  EXPECT_EQ(image.at(0, 0), (Rgb{150, 50, 100}));
  image.blend(1, 0, white, 0.0f);
  EXPECT_EQ(image.at(1, 0), (Rgb{100, 0, 200}));
  image.blend(1, 0, white, 7.0f);  // clamped to 1
  EXPECT_EQ(image.at(1, 0), white);
  image.blend(-1, 0, black, 1.0f);
  image.blend(2, 0, black, 1.0f);
  image.blend(0, 5, black, 1.0f);
  EXPECT_EQ(image.at(0, 0), (Rgb{150, 50, 100}));
}

TEST(RenderImage, RectanglesAreClippedAndExact) {
  Image image(10, 10, white);
  fill_rect(image, -5, 8, 3, 20, black);  // columns 0..2, rows 8..9
  EXPECT_EQ(count_not(image, white), 6u);
  EXPECT_EQ(image.at(2, 9), black);
  EXPECT_EQ(image.at(3, 9), white);
  Image frame(10, 10, white);
  outline_rect(frame, 0, 0, 10, 10, black, 2);
  EXPECT_EQ(count_not(frame, white), 100u - 36u);  // a 6x6 inside stays white
  EXPECT_EQ(frame.at(4, 4), white);
  EXPECT_EQ(frame.at(1, 5), black);
}

TEST(RenderImage, PasteCopiesAndClips) {
  Image target(4, 4, white);
  Image source(3, 3, {9, 9, 9});
  source.set(0, 0, black);
  paste(target, source, 2, -1);  // only source rows 1..2, columns 0..1 land
  EXPECT_EQ(count_not(target, white), 4u);
  EXPECT_EQ(target.at(2, 0), (Rgb{9, 9, 9}));
  paste(target, source, -2, -2);
  EXPECT_EQ(target.at(0, 0), (Rgb{9, 9, 9}));
}

TEST(RenderImage, LineCoversItsWidthAndNothingFar) {
  Image image(40, 20, white);
  draw_line(image, {5.0, 10.0}, {35.0, 10.0}, black, 2.0);
  // Pixel centres at y = 9.5 and 10.5 are 0.5 from the line: inside its half-width of 1.
  EXPECT_EQ(image.at(20, 9), black);
  EXPECT_EQ(image.at(20, 10), black);
  // Centres 1.5 away get the antialiasing ramp's zero (0.5 - (1.5 - 1) = 0).
  EXPECT_EQ(image.at(20, 8), white);
  EXPECT_EQ(image.at(20, 11), white);
  for (uint32_t y = 0; y < 20; ++y) {
    EXPECT_EQ(image.at(2, y), white);  // round ends reach 1 pixel past x = 5 at most
    EXPECT_EQ(image.at(38, y), white);
  }
}

TEST(RenderImage, DiscAndRingCoverage) {
  Image image(21, 21, white);
  draw_disc(image, {10.5, 10.5}, 4.0, black);
  EXPECT_EQ(image.at(10, 10), black);
  EXPECT_EQ(image.at(13, 10), black);  // centre 3 away
  EXPECT_EQ(image.at(16, 10), white);  // centre 6 away
  Image ring(21, 21, white);
  draw_ring(ring, {10.5, 10.5}, 6.0, 2.0, black);
  EXPECT_EQ(ring.at(10, 10), white);  // the hole
  EXPECT_EQ(ring.at(16, 10), black);  // centre exactly 6 away
  EXPECT_EQ(ring.at(20, 10), white);
}

TEST(RenderImage, NonFiniteShapesDrawNothing) {
  Image image(8, 8, white);
  draw_line(image, {0.0, 0.0}, {std::nan(""), 3.0}, black, 2.0);
  draw_disc(image, {std::numeric_limits<double>::infinity(), 1.0}, 3.0, black);
  draw_ring(image, {4.0, 4.0}, -1.0, 1.0, black);
  EXPECT_EQ(count_not(image, white), 0u);
}

}  // namespace
}  // namespace pa::render
