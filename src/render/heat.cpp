// Offset heat: lengths per vertex, the colour ramp and the legend strip.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <glm/geometric.hpp>

#include <pointanim/render.hpp>

namespace pa::render {

namespace {

struct Stop {
  float t;
  Rgb colour;
};
// Pale yellow at the smallest offsets (clearly not clay), through orange and red to purple.
constexpr std::array<Stop, 5> ramp{{{0.00f, {255, 236, 150}},
                                    {0.25f, {253, 190, 80}},
                                    {0.50f, {244, 120, 40}},
                                    {0.75f, {210, 50, 55}},
                                    {1.00f, {120, 25, 100}}}};

uint8_t lerp(uint8_t a, uint8_t b, float t) {
  return static_cast<uint8_t>(std::lround(a + (static_cast<float>(b) - a) * t));
}

constexpr Rgb legend_paper{250, 250, 248};
constexpr Rgb legend_ink{40, 42, 48};

}  // namespace

Rgb heat_colour(float t) {
  if (!(t > 0.0f))
    return clay_colour;
  t = std::min(t, 1.0f);
  for (size_t i = 1; i < ramp.size(); ++i) {
    if (t <= ramp[i].t) {
      const float f = (t - ramp[i - 1].t) / (ramp[i].t - ramp[i - 1].t);
      const Rgb a = ramp[i - 1].colour, b = ramp[i].colour;
      return {lerp(a.r, b.r, f), lerp(a.g, b.g, f), lerp(a.b, b.b, f)};
    }
  }
  return ramp.back().colour;
}

std::vector<float> offset_lengths(std::span<const Vec3> skinned, std::span<const Vec3> displayed) {
  if (skinned.size() != displayed.size())
    throw std::invalid_argument("offset lengths: skinned and displayed sizes differ");
  std::vector<float> lengths(skinned.size());
  for (size_t i = 0; i < skinned.size(); ++i) {
    const float length = glm::length(displayed[i] - skinned[i]);
    lengths[i] = std::isfinite(length) ? length : 0.0f;
  }
  return lengths;
}

std::string format_number(double value) {
  char text[32];
  if (std::fabs(value) >= 1000.0)
    std::snprintf(text, sizeof text, "%.0f", value);
  else
    std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

Image with_heat_legend(const Image& picture, float max_value, float min_positive,
                       const std::string& title) {
  const uint32_t s = text_scale_for(std::min<uint32_t>(picture.height(), 1080));
  const uint32_t line = text_height(s);
  const uint32_t pad = 8 * s;
  const uint32_t bar_height = 10 * s;
  const int64_t width = picture.width();
  const int64_t x0 = pad;
  // The smallest non-zero value goes at the right of the title's row, or on a row of its own
  // when both do not fit.
  const std::string smallest = max_value > 0.0f && min_positive > 0.0f
                                   ? "smallest non-zero: " + format_number(min_positive)
                                   : std::string();
  const bool own_row = !smallest.empty() &&
                       x0 + text_width(title, s) + 24 * s + text_width(smallest, s) + pad > width;
  const uint32_t title_rows = own_row ? line + 2 * s + line : line;
  const uint32_t strip = pad + title_rows + 4 * s + bar_height + 4 * s + line + pad / 2;
  Image out(picture.width(), picture.height() + strip, legend_paper);
  paste(out, picture, 0, 0);
  const int64_t top = picture.height();
  fill_rect(out, 0, top, out.width(), top + 1, {180, 180, 176});

  draw_text(out, x0, top + pad, title, legend_ink, s);
  if (!smallest.empty()) {
    if (own_row)
      draw_text(out, x0, top + pad + line + 2 * s, smallest, legend_ink, s);
    else
      draw_text(out, width - pad - text_width(smallest, s), top + pad, smallest, legend_ink, s);
  }
  const int64_t bar_top = top + pad + title_rows + 4 * s;
  // The clay swatch: what "no offset" looks like.
  const int64_t swatch = bar_height;
  fill_rect(out, x0, bar_top, x0 + swatch, bar_top + bar_height, clay_colour);
  outline_rect(out, x0, bar_top, x0 + swatch, bar_top + bar_height, legend_ink, 1);
  const std::string none = "no offset";
  draw_text(out, x0 + swatch + 4 * s, bar_top + (bar_height - 7 * s) / 2, none, legend_ink, s);
  if (!(max_value > 0.0f))
    return out;

  const int64_t bar_x0 = x0 + swatch + 4 * s + text_width(none, s) + 16 * s;
  const int64_t bar_width = std::min<int64_t>(width - bar_x0 - pad, 360 * s);
  if (bar_width < 16)
    return out;
  for (int64_t x = 0; x < bar_width; ++x) {
    // The bar's first column is the smallest non-zero offset, its last the maximum.
    const float t = static_cast<float>(x + 1) / static_cast<float>(bar_width);
    fill_rect(out, bar_x0 + x, bar_top, bar_x0 + x + 1, bar_top + bar_height, heat_colour(t));
  }
  // The outline goes around the bar, so its first and last columns stay visible.
  outline_rect(out, bar_x0 - 1, bar_top - 1, bar_x0 + bar_width + 1, bar_top + bar_height + 1,
               legend_ink, 1);
  const int64_t label_top = bar_top + bar_height + 4 * s;
  for (int k = 0; k <= 2; ++k) {
    const int64_t x = bar_x0 + (bar_width - 1) * k / 2;
    fill_rect(out, x, bar_top + bar_height + 1, x + 1, label_top, legend_ink);
    const std::string label = format_number(max_value * static_cast<float>(k) / 2.0f);
    const int64_t w = text_width(label, s);
    const int64_t left = std::clamp<int64_t>(x - w / 2, bar_x0, bar_x0 + bar_width - w);
    draw_text(out, left, label_top, label, legend_ink, s);
  }
  return out;
}

}  // namespace pa::render
