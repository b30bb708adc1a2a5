// Tangent-frame axes over a rendered panel: x red, y green, z (the normal) blue. Each axis is
// drawn in short pieces, each tested against the panel's depth so hidden parts show faint.
#include <algorithm>
#include <cmath>
#include <string>

#include <pointanim/render.hpp>

namespace pa::render {

namespace {

constexpr Rgb axis_ink[3] = {{218, 36, 36}, {30, 160, 56}, {36, 84, 226}};
constexpr Rgb origin_ink{30, 30, 34};
constexpr Rgb paper{250, 250, 248};
constexpr int pieces = 24;
constexpr float hidden_alpha = 0.3f;

bool hidden(const View& view, std::span<const float> depth, const Projected& p, float tolerance) {
  const double x = std::floor(p.pixel.x), y = std::floor(p.pixel.y);
  if (x < 0.0 || y < 0.0 || x >= view.width || y >= view.height)
    return false;
  const float nearest = depth[static_cast<size_t>(y) * view.width + static_cast<size_t>(x)];
  return nearest < p.distance - tolerance;
}

}  // namespace

void draw_axes(Image& image, const View& view, std::span<const float> depth,
               std::span<const AxesMarker> markers, float length, float depth_tolerance) {
  if (depth.size() != size_t{view.width} * view.height)
    throw std::invalid_argument("axes: the depth buffer does not match the view");
  const uint32_t s = text_scale_for(view.height);
  for (const AxesMarker& marker : markers) {
    const DVec3 origin(marker.origin);
    const auto o = project(view, origin);
    if (!o)
      continue;
    for (int k = 0; k < 3; ++k) {
      const DVec3 axis(marker.frame[k]);
      if (!(std::isfinite(axis.x) && std::isfinite(axis.y) && std::isfinite(axis.z)))
        continue;
      for (int pass = 0; pass < 2; ++pass) {  // a dark outline first, then the colour
        for (int i = 0; i < pieces; ++i) {
          const auto a = project(view, origin + axis * (double{length} * i / pieces));
          const auto b = project(view, origin + axis * (double{length} * (i + 1) / pieces));
          const auto mid = project(view, origin + axis * (double{length} * (i + 0.5) / pieces));
          if (!a || !b || !mid)
            continue;
          const float alpha = hidden(view, depth, *mid, depth_tolerance) ? hidden_alpha : 1.0f;
          if (pass == 0)
            draw_line(image, a->pixel, b->pixel, origin_ink, 2.0 * s + 1.5, 0.5f * alpha);
          else
            draw_line(image, a->pixel, b->pixel, axis_ink[k], 2.0 * s, alpha);
        }
      }
      // An arrow head: a dot at the tip.
      const auto tip = project(view, origin + axis * double{length});
      if (tip) {
        const float alpha = hidden(view, depth, *tip, depth_tolerance) ? hidden_alpha : 1.0f;
        draw_disc(image, tip->pixel, 2.2 * s, axis_ink[k], alpha);
      }
    }
    draw_disc(image, o->pixel, 2.5 * s, origin_ink);
    const std::string label = std::to_string(marker.vertex);
    const int64_t x = static_cast<int64_t>(o->pixel.x) + 5 * s;
    const int64_t y = static_cast<int64_t>(o->pixel.y) + 4 * s;
    fill_rect(image, x - s, y - s, x + text_width(label, s) + s, y + 8 * s, paper, 0.75f);
    draw_text(image, x, y, label, origin_ink, s);
  }
}

}  // namespace pa::render
