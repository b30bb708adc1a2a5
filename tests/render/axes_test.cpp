// Tangent-frame axes over a picture, faint where hidden (axes.cpp).
#include <gtest/gtest.h>

#include <limits>

#include <pointanim/render.hpp>

#include "front_view.hpp"

namespace pa::render {
namespace {

using test::front_view;

glm::uvec2 pixel_at(const View& view, Vec3 p) {
  const glm::dvec2 q = project(view, DVec3(p))->pixel;
  return {static_cast<uint32_t>(q.x), static_cast<uint32_t>(q.y)};
}

TEST(RenderAxes, EachAxisInItsColourAlongItsDirection) {
  const View view = front_view(200, 200);
  const Rgb paper{128, 128, 128};
  Image image(view.width, view.height, paper);
  const std::vector<float> depth(200 * 200, std::numeric_limits<float>::infinity());
  AxesMarker m;
  m.vertex = 12;
  m.origin = {0.0f, 0.0f, 0.0f};
  m.frame = glm::mat3(1.0f);  // x, y, z of the world
  draw_axes(image, view, depth, std::span(&m, 1), 1.0f, 0.01f);
  const glm::uvec2 x = pixel_at(view, {0.6f, 0.0f, 0.0f});
  const glm::uvec2 y = pixel_at(view, {0.0f, 0.6f, 0.0f});
  EXPECT_EQ(image.at(x.x, x.y), (Rgb{218, 36, 36}));
  EXPECT_EQ(image.at(y.x, y.y), (Rgb{30, 160, 56}));
  // z points at the camera: it projects onto the origin's dot, which is drawn last.
  const glm::uvec2 o = pixel_at(view, {0.0f, 0.0f, 0.0f});
  EXPECT_EQ(image.at(o.x, o.y), (Rgb{30, 30, 34}));
  // Nothing to the left of the origin or below it (the label goes right and down, small).
  const glm::uvec2 left = pixel_at(view, {-0.5f, 0.0f, 0.0f});
  EXPECT_EQ(image.at(left.x, left.y), paper);
}

TEST(RenderAxes, HiddenPartsAreFaint) {
  const View view = front_view(200, 200);
  const Rgb paper{128, 128, 128};
  Image open(view.width, view.height, paper), covered(view.width, view.height, paper);
  const std::vector<float> far(200 * 200, std::numeric_limits<float>::infinity());
  // A surface 3 in front of the eye everywhere: the axes at distance 4 are behind it.
  const std::vector<float> near(200 * 200, 3.0f);
  AxesMarker m;
  m.frame = glm::mat3(1.0f);
  draw_axes(open, view, far, std::span(&m, 1), 1.0f, 0.01f);
  draw_axes(covered, view, near, std::span(&m, 1), 1.0f, 0.01f);
  const glm::uvec2 x = pixel_at(view, {0.6f, 0.0f, 0.0f});
  const Rgb a = open.at(x.x, x.y), b = covered.at(x.x, x.y);
  EXPECT_EQ(a, (Rgb{218, 36, 36}));
  EXPECT_NE(b, a);
  // Faint: much closer to the paper than the full colour is.
  EXPECT_LT(std::abs(b.r - 128) + std::abs(b.g - 128) + std::abs(b.b - 128),
            (std::abs(a.r - 128) + std::abs(a.g - 128) + std::abs(a.b - 128)) / 2);
  EXPECT_THROW(draw_axes(open, view, std::vector<float>(3), std::span(&m, 1), 1.0f, 0.01f),
               std::invalid_argument);
}

}  // namespace
}  // namespace pa::render
