// Vertex trails as pixels and as SVG (trail.cpp).
#include <gtest/gtest.h>

#include <pointanim/render.hpp>

#include "front_view.hpp"

namespace pa::render {
namespace {

using test::front_view;

// A vertex moving right along y = 0 (skinned) and along y = 0.3 with the layer, 11 frames.
Trail sample_trail() {
  Trail t;
  t.vertex = 7;
  for (int f = 0; f <= 10; ++f) {
    t.frames.push_back(f);
    t.skinned.push_back({-0.8f + 0.16f * f, 0.0f, 0.0f});
    t.displayed.push_back({-0.8f + 0.16f * f, 0.3f, 0.0f});
  }
  t.key_frames = {5, 40};
  t.current = 2;
  return t;
}

glm::dvec2 pixel_of(const View& view, Vec3 p) {
  return project(view, DVec3(p))->pixel;
}

TEST(RenderTrail, PathsAreDrawnWhereTheyProject) {
  const View view = front_view(320, 180);
  const Trail trail = sample_trail();
  const Rgb paper{128, 128, 128};
  Image image(view.width, view.height, paper);
  draw_trail(image, view, trail);
  // Between frames 6 and 7 (away from dots, keys and labels) each path's centre has its ink.
  const glm::dvec2 s = (pixel_of(view, trail.skinned[6]) + pixel_of(view, trail.skinned[7])) / 2.0;
  const glm::dvec2 d =
      (pixel_of(view, trail.displayed[6]) + pixel_of(view, trail.displayed[7])) / 2.0;
  EXPECT_EQ(image.at(static_cast<uint32_t>(s.x), static_cast<uint32_t>(s.y)), (Rgb{62, 84, 132}));
  EXPECT_EQ(image.at(static_cast<uint32_t>(d.x), static_cast<uint32_t>(d.y)), (Rgb{232, 98, 8}));
  // Halfway between the two paths nothing is drawn.
  const glm::dvec2 m = (s + d) / 2.0;
  EXPECT_EQ(image.at(static_cast<uint32_t>(m.x), static_cast<uint32_t>(m.y)), paper);
  // The key at frame 5 is a ring around the layer's point: its centre keeps the path's colour,
  // a point on the ring is the key's.
  const glm::dvec2 k = pixel_of(view, trail.displayed[5]);
  EXPECT_EQ(image.at(static_cast<uint32_t>(k.x), static_cast<uint32_t>(k.y + 5.0)),
            (Rgb{160, 24, 40}));
}

TEST(RenderTrail, MismatchedArraysAreRefused) {
  Trail t = sample_trail();
  t.displayed.pop_back();
  Image image(10, 10);
  EXPECT_THROW(draw_trail(image, front_view(320, 180), t), std::invalid_argument);
  EXPECT_THROW(trail_svg(front_view(320, 180), t, Image()), std::invalid_argument);
  EXPECT_THROW(draw_trail(image, front_view(320, 180), Trail{}), std::invalid_argument);
}

std::vector<char> decode_base64(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<char> out;
  uint32_t bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=')
      break;
    bits = (bits << 6) | static_cast<uint32_t>(alphabet.find(c));
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<char>((bits >> count) & 0xFF));
    }
  }
  return out;
}

TEST(RenderTrail, SvgHasThePathsInPixelsAndTheBackgroundAsPng) {
  const View view = front_view(320, 180);
  const Trail trail = sample_trail();
  Image background(view.width, view.height, {9, 99, 199});
  const std::string svg = trail_svg(view, trail, background);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("width=\"320\" height=\"180\""), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // The first skinned point, in the polyline's two-decimal pixels.
  const glm::dvec2 p = pixel_of(view, trail.skinned[0]);
  char first[64];
  std::snprintf(first, sizeof first, "points=\"%.2f,%.2f ", p.x, p.y);
  EXPECT_NE(svg.find(first), std::string::npos) << first;
  EXPECT_NE(svg.find("key at frame 5"), std::string::npos);
  EXPECT_EQ(svg.find("key at frame 40"), std::string::npos);  // outside the frames
  EXPECT_NE(svg.find("class=\"current\""), std::string::npos);
  // The embedded picture decodes to the background.
  const std::string marker = "data:image/png;base64,";
  const size_t at = svg.find(marker);
  ASSERT_NE(at, std::string::npos);
  const size_t end = svg.find('"', at);
  const std::vector<char> png =
      decode_base64(svg.substr(at + marker.size(), end - at - marker.size()));
  EXPECT_EQ(decode_png(png, "svg background"), background);
  EXPECT_EQ(svg, trail_svg(view, trail, background));
}

TEST(RenderTrail, PointsBehindTheEyeBreakThePath) {
  const View view = front_view(320, 180);
  Trail t = sample_trail();
  t.skinned[4] = {0.0f, 0.0f, 9.0f};  // behind the eye at z = 4
  const std::string svg = trail_svg(view, t, Image());
  size_t skinned_lines = 0;
  for (size_t at = svg.find("class=\"skinned\""); at != std::string::npos;
       at = svg.find("class=\"skinned\"", at + 1))
    ++skinned_lines;
  EXPECT_EQ(skinned_lines, 4u);  // two pieces, each a halo and a line
}

}  // namespace
}  // namespace pa::render
