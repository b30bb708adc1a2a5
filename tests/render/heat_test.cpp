// Offset heat: the ramp, offset lengths, the legend, and the property the heat map exists for:
// a pixel is off clay exactly where it shows a triangle with a displaced corner (heat.cpp).
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <set>

#include <pointanim/render.hpp>

#include "test_meshes.hpp"

namespace pa::render {
namespace {

TEST(RenderHeat, RampNeverReturnsClayAboveZero) {
  EXPECT_EQ(heat_colour(0.0f), clay_colour);
  EXPECT_EQ(heat_colour(-1.0f), clay_colour);
  EXPECT_EQ(heat_colour(std::nanf("")), clay_colour);
  EXPECT_EQ(heat_colour(FLT_MIN), (Rgb{255, 236, 150}));  // the ramp's first stop
  EXPECT_EQ(heat_colour(0.5f), (Rgb{244, 120, 40}));
  EXPECT_EQ(heat_colour(1.0f), (Rgb{120, 25, 100}));
  EXPECT_EQ(heat_colour(9.0f), heat_colour(1.0f));
  for (int i = 1; i <= 4096; ++i) {
    const Rgb c = heat_colour(static_cast<float>(i) / 4096.0f);
    EXPECT_NE(c, clay_colour) << i;
    // Warm colours: red always dominates blue, so heat never reads as the blue-grey clay.
    EXPECT_GT(c.r, c.b) << i;
  }
}

TEST(RenderHeat, OffsetLengthsAreEuclidean) {
  const std::vector<Vec3> skinned = {{0, 0, 0}, {1, 1, 1}, {5, 5, 5}};
  const std::vector<Vec3> displayed = {{3, 4, 0}, {1, 1, 1}, {5, 5, 5.5f}};
  const auto lengths = offset_lengths(skinned, displayed);
  ASSERT_EQ(lengths.size(), 3u);
  EXPECT_FLOAT_EQ(lengths[0], 5.0f);
  EXPECT_EQ(lengths[1], 0.0f);
  EXPECT_FLOAT_EQ(lengths[2], 0.5f);
  EXPECT_THROW(offset_lengths(skinned, std::span(displayed).first(2)), std::invalid_argument);
}

TEST(RenderHeat, NumbersHaveThreeSignificantDigits) {
  EXPECT_EQ(format_number(0.0), "0");
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(0.052349), "0.0523");
  EXPECT_EQ(format_number(12.5), "12.5");
  EXPECT_EQ(format_number(123456.0), "123456");
}

// A grid seen from above, with heat on a few vertices: rendered with one sample per pixel, a
// pixel of the heat picture differs from the plain picture exactly where its ray hit a triangle
// with a corner of non-zero heat and non-zero barycentric weight.
TEST(RenderHeat, NonZeroExactlyWhereAKeyedVertexShows) {
  const test::TestMesh grid = test::make_grid(12, 12, 1.0f / 12.0f, test::Faces::triangles);
  const Surface surface{grid.positions, grid.topology.triangles};
  View view;
  view.camera.eye = {0.45, 0.55, 2.2};
  view.camera.target = {0.5, 0.5, 0.0};
  view.camera.fov_y_deg = 35.0;
  view.width = 180;
  view.height = 140;
  std::vector<float> heat(grid.positions.size(), 0.0f);
  // A keyed region: a 3 x 2 patch of vertices with different offsets, one tiny.
  const std::set<uint32_t> keyed = {13 * 5 + 5, 13 * 5 + 6, 13 * 5 + 7,
                                    13 * 6 + 5, 13 * 6 + 6, 13 * 6 + 7};
  float value = 0.02f;
  for (uint32_t v : keyed) {
    heat[v] = value;
    value *= 3.0f;
  }
  heat[13 * 6 + 7] = 1e-7f;  // far below the maximum, still heat
  const float heat_max = *std::max_element(heat.begin(), heat.end());

  const Raycaster raycaster;
  const Hits hits = raycaster.cast(surface, view, 1);
  SurfaceStyle plain_style;
  plain_style.samples = 1;
  SurfaceStyle heat_style = plain_style;
  heat_style.heat = heat;
  heat_style.heat_max = heat_max;
  const Image plain = shade(surface, view, hits, plain_style).image;
  const Image hot = shade(surface, view, hits, heat_style).image;

  size_t heated = 0, cool = 0;
  for (uint32_t y = 0; y < view.height; ++y) {
    for (uint32_t x = 0; x < view.width; ++x) {
      const size_t k = size_t{y} * view.width + x;
      bool shows_key = false;
      if (hits.triangle[k] != no_hit) {
        const glm::uvec3 t = grid.topology.triangles[hits.triangle[k]];
        // The weights as the shader computes them (in double).
        const double w[3] = {1.0 - double{hits.u[k]} - double{hits.v[k]}, hits.u[k], hits.v[k]};
        for (int c = 0; c < 3; ++c)
          shows_key = shows_key || (heat[t[c]] > 0.0f && w[c] > 0.0f);
      }
      if (shows_key) {
        EXPECT_NE(hot.at(x, y), plain.at(x, y)) << x << "," << y;
        ++heated;
      } else {
        EXPECT_EQ(hot.at(x, y), plain.at(x, y)) << x << "," << y;
        ++cool;
      }
    }
  }
  // The patch and its 1-ring triangles cover a good part of the picture, not all of it.
  EXPECT_GT(heated, 500u);
  EXPECT_GT(cool, 5000u);
}

TEST(RenderHeat, LegendStripBelowThePicture) {
  Image picture(400, 200, {1, 2, 3});
  const Image with = with_heat_legend(picture, 0.25f, 1e-9f, "offset length at frame 7");
  EXPECT_EQ(with.width(), 400u);
  EXPECT_GT(with.height(), 200u);
  for (uint32_t y = 0; y < 200; y += 7) {
    for (uint32_t x = 0; x < 400; x += 5)
      ASSERT_EQ(with.at(x, y), (Rgb{1, 2, 3}));
  }
  // The strip holds the clay swatch and the ramp's ends.
  std::set<std::tuple<uint8_t, uint8_t, uint8_t>> colours;
  for (uint32_t y = 200; y < with.height(); ++y) {
    for (uint32_t x = 0; x < with.width(); ++x) {
      const Rgb c = with.at(x, y);
      colours.insert({c.r, c.g, c.b});
    }
  }
  const auto has = [&](Rgb c) { return colours.count({c.r, c.g, c.b}) == 1; };
  EXPECT_TRUE(has(clay_colour));
  EXPECT_TRUE(has(heat_colour(1.0f)));
  size_t warm = 0;  // the ramp's many shades
  for (const auto& [r, g, b] : colours)
    warm += r > b + 30 ? 1 : 0;
  EXPECT_GT(warm, 100u);
  // Without any offset: the swatch only, no ramp.
  const Image none = with_heat_legend(picture, 0.0f, 0.0f, "offset length at frame 7");
  EXPECT_EQ(none.height(), with.height());
  // A title too long for the smallest value beside it: one more row.
  const Image narrow = with_heat_legend(Image(200, 200), 0.25f, 1e-9f, "offset length at frame 7");
  EXPECT_GT(narrow.height(), with.height());
  for (uint32_t y = 200; y < none.height(); ++y) {
    for (uint32_t x = 0; x < none.width(); ++x)
      ASSERT_NE(none.at(x, y), heat_colour(1.0f));
  }
}

}  // namespace
}  // namespace pa::render
