// The RGB picture and its drawing primitives: rectangles, pasted pictures and antialiased
// lines, discs and rings (coverage from the distance of each pixel centre to the shape).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>

#include <pointanim/render.hpp>

namespace pa::render {

namespace {

uint8_t mix(uint8_t from, uint8_t to, float alpha) {
  const float value = static_cast<float>(from) + (static_cast<float>(to) - from) * alpha;
  return static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

// Pixel coverage of a shape edge at signed distance d (negative inside), one pixel wide ramp.
float coverage(double d) {
  return static_cast<float>(std::clamp(0.5 - d, 0.0, 1.0));
}

struct PixelBox {
  int64_t x0, y0, x1, y1;  // [x0, x1) x [y0, y1), clipped to the image
};

PixelBox box_around(const Image& image, double min_x, double min_y, double max_x, double max_y) {
  const auto clip = [](double value, uint32_t size) {
    if (!(value > 0.0))
      return int64_t{0};
    return std::min(static_cast<int64_t>(size), static_cast<int64_t>(value));
  };
  return {clip(std::floor(min_x), image.width()), clip(std::floor(min_y), image.height()),
          clip(std::ceil(max_x) + 1.0, image.width()),
          clip(std::ceil(max_y) + 1.0, image.height())};
}

bool finite(glm::dvec2 p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}

}  // namespace

Image::Image(uint32_t width, uint32_t height, Rgb fill) : width_(width), height_(height) {
  if (width == 0 || height == 0) {
    throw std::invalid_argument("image: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is empty");
  }
  if (uint64_t{width} * height > max_image_pixels) {
    throw std::invalid_argument("image: " + std::to_string(width) + "x" + std::to_string(height) +
                                " is larger than " + std::to_string(max_image_pixels) + " pixels");
  }
  pixels_.resize(3 * size_t{width} * height);
  for (size_t i = 0; i < pixels_.size(); i += 3) {
    pixels_[i] = fill.r;
    pixels_[i + 1] = fill.g;
    pixels_[i + 2] = fill.b;
  }
}

void Image::blend(int64_t x, int64_t y, Rgb c, float alpha) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || !(alpha > 0.0f))
    return;
  alpha = std::min(alpha, 1.0f);
  uint8_t* p = &pixels_[3 * (static_cast<size_t>(y) * width_ + static_cast<size_t>(x))];
  p[0] = mix(p[0], c.r, alpha);
  p[1] = mix(p[1], c.g, alpha);
  p[2] = mix(p[2], c.b, alpha);
}

void paste(Image& target, const Image& source, int64_t x, int64_t y) {
  for (uint32_t sy = 0; sy < source.height(); ++sy) {
    const int64_t ty = y + sy;
    if (ty < 0 || ty >= target.height())
      continue;
    for (uint32_t sx = 0; sx < source.width(); ++sx) {
      const int64_t tx = x + sx;
      if (tx >= 0 && tx < target.width())
        target.set(static_cast<uint32_t>(tx), static_cast<uint32_t>(ty), source.at(sx, sy));
    }
  }
}

void fill_rect(Image& image, int64_t x0, int64_t y0, int64_t x1, int64_t y1, Rgb c, float alpha) {
  x0 = std::max<int64_t>(x0, 0);
  y0 = std::max<int64_t>(y0, 0);
  x1 = std::min<int64_t>(x1, image.width());
  y1 = std::min<int64_t>(y1, image.height());
  for (int64_t y = y0; y < y1; ++y) {
    for (int64_t x = x0; x < x1; ++x)
      image.blend(x, y, c, alpha);
  }
}

void outline_rect(Image& image, int64_t x0, int64_t y0, int64_t x1, int64_t y1, Rgb c,
                  uint32_t thickness) {
  const int64_t t = thickness;
  fill_rect(image, x0, y0, x1, y0 + t, c);
  fill_rect(image, x0, y1 - t, x1, y1, c);
  fill_rect(image, x0, y0 + t, x0 + t, y1 - t, c);
  fill_rect(image, x1 - t, y0 + t, x1, y1 - t, c);
}

void draw_line(Image& image, glm::dvec2 a, glm::dvec2 b, Rgb c, double thickness, float alpha) {
  if (!finite(a) || !finite(b) || !(thickness > 0.0))
    return;
  const double half = thickness / 2.0;
  const PixelBox box =
      box_around(image, std::min(a.x, b.x) - half - 1.0, std::min(a.y, b.y) - half - 1.0,
                 std::max(a.x, b.x) + half, std::max(a.y, b.y) + half);
  const glm::dvec2 ab = b - a;
  const double length2 = glm::dot(ab, ab);
  for (int64_t y = box.y0; y < box.y1; ++y) {
    for (int64_t x = box.x0; x < box.x1; ++x) {
      const glm::dvec2 p(static_cast<double>(x) + 0.5, static_cast<double>(y) + 0.5);
      const double s = length2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / length2, 0.0, 1.0) : 0.0;
      const double d = glm::length(p - (a + s * ab)) - half;
      image.blend(x, y, c, alpha * coverage(d));
    }
  }
}

void draw_disc(Image& image, glm::dvec2 centre, double radius, Rgb c, float alpha) {
  if (!finite(centre) || !(radius > 0.0))
    return;
  const PixelBox box = box_around(image, centre.x - radius - 1.0, centre.y - radius - 1.0,
                                  centre.x + radius, centre.y + radius);
  for (int64_t y = box.y0; y < box.y1; ++y) {
    for (int64_t x = box.x0; x < box.x1; ++x) {
      const glm::dvec2 p(static_cast<double>(x) + 0.5, static_cast<double>(y) + 0.5);
      image.blend(x, y, c, alpha * coverage(glm::length(p - centre) - radius));
    }
  }
}

void draw_ring(Image& image, glm::dvec2 centre, double radius, double thickness, Rgb c,
               float alpha) {
  if (!finite(centre) || !(radius > 0.0) || !(thickness > 0.0))
    return;
  const double outer = radius + thickness / 2.0;
  const PixelBox box = box_around(image, centre.x - outer - 1.0, centre.y - outer - 1.0,
                                  centre.x + outer, centre.y + outer);
  for (int64_t y = box.y0; y < box.y1; ++y) {
    for (int64_t x = box.x0; x < box.x1; ++x) {
      const glm::dvec2 p(static_cast<double>(x) + 0.5, static_cast<double>(y) + 0.5);
      const double d = std::fabs(glm::length(p - centre) - radius) - thickness / 2.0;
      image.blend(x, y, c, alpha * coverage(d));
    }
  }
}

}  // namespace pa::render
