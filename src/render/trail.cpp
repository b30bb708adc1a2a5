// A vertex's path over a frame range, with and without the layer, projected into a view:
// drawn over a rendered panel (PNG) or written as SVG over the panel embedded as a data URI.
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <pointanim/render.hpp>

namespace pa::render {

namespace {

constexpr Rgb skinned_ink{62, 84, 132};
constexpr Rgb layer_ink{232, 98, 8};
constexpr Rgb key_ink{160, 24, 40};
constexpr Rgb halo{255, 255, 255};
constexpr Rgb label_ink{34, 36, 42};
constexpr Rgb paper{250, 250, 248};

void check_trail(const Trail& trail) {
  if (trail.frames.empty())
    throw std::invalid_argument("trail: no frames");
  if (trail.skinned.size() != trail.frames.size() || trail.displayed.size() != trail.frames.size())
    throw std::invalid_argument("trail: positions do not match the frames");
}

// The projected path: one point per frame, nullopt where it is behind the eye.
std::vector<std::optional<glm::dvec2>> projected(const View& view, std::span<const Vec3> path) {
  std::vector<std::optional<glm::dvec2>> out;
  out.reserve(path.size());
  for (const Vec3& p : path) {
    const auto q = project(view, DVec3(p));
    out.push_back(q ? std::optional<glm::dvec2>(q->pixel) : std::nullopt);
  }
  return out;
}

bool is_key(const Trail& trail, int32_t frame) {
  return std::find(trail.key_frames.begin(), trail.key_frames.end(), frame) !=
         trail.key_frames.end();
}

std::string hex(Rgb c) {
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", c.r, c.g, c.b);
  return text;
}

std::string num(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

std::string base64(std::span<const char> bytes) {
  static constexpr char alphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = static_cast<uint8_t>(bytes[i]);
    const uint32_t b1 = i + 1 < bytes.size() ? static_cast<uint8_t>(bytes[i + 1]) : 0u;
    const uint32_t b2 = i + 2 < bytes.size() ? static_cast<uint8_t>(bytes[i + 2]) : 0u;
    const uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
    out += alphabet[(triple >> 18) & 63];
    out += alphabet[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? alphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? alphabet[triple & 63] : '=';
  }
  return out;
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

std::string range_text(const Trail& trail) {
  return "vertex " + std::to_string(trail.vertex) + ", frames " +
         std::to_string(trail.frames.front()) + ".." + std::to_string(trail.frames.back());
}

void draw_path(Image& image, const std::vector<std::optional<glm::dvec2>>& path, Rgb ink,
               double width) {
  for (int pass = 0; pass < 2; ++pass) {
    const Rgb c = pass == 0 ? halo : ink;
    const double w = pass == 0 ? width + 2.5 : width;
    const float alpha = pass == 0 ? 0.75f : 1.0f;
    for (size_t i = 1; i < path.size(); ++i) {
      if (path[i - 1] && path[i])
        draw_line(image, *path[i - 1], *path[i], c, w, alpha);
    }
    for (const auto& p : path) {
      if (p)
        draw_disc(image, *p, pass == 0 ? 0.8 * width + 1.2 : 0.8 * width, c, alpha);
    }
  }
}

}  // namespace

void draw_trail(Image& image, const View& view, const Trail& trail) {
  check_trail(trail);
  const uint32_t s = text_scale_for(view.height);
  const auto skinned = projected(view, trail.skinned);
  const auto displayed = projected(view, trail.displayed);
  draw_path(image, skinned, skinned_ink, 2.0 * s + 0.5);
  draw_path(image, displayed, layer_ink, 2.0 * s + 0.5);

  for (size_t i = 0; i < trail.frames.size(); ++i) {
    if (displayed[i] && is_key(trail, trail.frames[i]))
      draw_ring(image, *displayed[i], 5.0 * s, 1.5 * s, key_ink);
    if (trail.current && trail.frames[i] == *trail.current) {
      for (const auto* path : {&skinned, &displayed}) {
        if ((*path)[i]) {
          draw_disc(image, *(*path)[i], 3.5 * s + 1.0, halo);
          draw_disc(image, *(*path)[i], 3.5 * s, path == &skinned ? skinned_ink : layer_ink);
        }
      }
    }
  }
  // First and last frame numbers beside the path with the layer.
  for (size_t i : {size_t{0}, trail.frames.size() - 1}) {
    if (!displayed[i])
      continue;
    const std::string label = std::to_string(trail.frames[i]);
    const glm::dvec2 at = *displayed[i] + glm::dvec2(6.0 * s, -10.0 * s);
    fill_rect(image, static_cast<int64_t>(at.x) - s, static_cast<int64_t>(at.y) - s,
              static_cast<int64_t>(at.x) + text_width(label, s) + s,
              static_cast<int64_t>(at.y) + 8 * s, paper, 0.7f);
    draw_text(image, static_cast<int64_t>(at.x), static_cast<int64_t>(at.y), label, label_ink, s);
  }

  // The key, top right.
  const std::string lines[] = {range_text(trail), "skinned", "with the layer", "key"};
  uint32_t w = 0;
  for (const std::string& line : lines)
    w = std::max(w, text_width(line, s));
  const int64_t row = 11 * s, margin = 6 * s, swatch = 14 * s;
  const int64_t box_w = w + swatch + 3 * margin;
  const int64_t x0 = static_cast<int64_t>(image.width()) - box_w - margin, y0 = margin;
  fill_rect(image, x0, y0, x0 + box_w, y0 + 4 * row + margin, paper, 0.85f);
  const int64_t tx = x0 + margin + swatch + margin / 2;
  draw_text(image, x0 + margin, y0 + margin, lines[0], label_ink, s);
  for (int k = 1; k < 4; ++k) {
    const int64_t y = y0 + margin + k * row;
    const glm::dvec2 mid(x0 + margin + swatch / 2.0, y + 3.5 * s);
    if (k == 3) {
      draw_ring(image, mid, 5.0 * s, 1.5 * s, key_ink);
    } else {
      draw_line(image, mid - glm::dvec2(swatch / 2.0, 0), mid + glm::dvec2(swatch / 2.0, 0),
                k == 1 ? skinned_ink : layer_ink, 1.5 * s);
    }
    draw_text(image, tx, y, lines[k], label_ink, s);
  }
}

std::string trail_svg(const View& view, const Trail& trail, const Image& background) {
  check_trail(trail);
  const auto skinned = projected(view, trail.skinned);
  const auto displayed = projected(view, trail.displayed);
  const std::string w = std::to_string(view.width), h = std::to_string(view.height);
  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h +
         "\" viewBox=\"0 0 " + w + " " + h + "\" font-family=\"sans-serif\">\n";
  svg += "<title>" + escape(range_text(trail)) + ": skinned and with the layer</title>\n";
  if (!background.empty()) {
    svg += "<image x=\"0\" y=\"0\" width=\"" + std::to_string(background.width()) + "\" height=\"" +
           std::to_string(background.height()) + "\" href=\"data:image/png;base64," +
           base64(encode_png(background)) + "\"/>\n";
  }
  const auto polylines = [&](const std::vector<std::optional<glm::dvec2>>& path, Rgb ink,
                             const char* name) {
    std::string points;
    std::string out;
    const auto flush = [&] {
      if (points.empty())
        return;
      out += "<polyline class=\"" + std::string(name) + "\" points=\"" + points +
             "\" fill=\"none\" stroke=\"#ffffff\" stroke-opacity=\"0.75\" stroke-width=\"5.5\" "
             "stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
      out += "<polyline class=\"" + std::string(name) + "\" points=\"" + points +
             "\" fill=\"none\" stroke=\"" + hex(ink) +
             "\" stroke-width=\"3\" stroke-linejoin=\"round\" stroke-linecap=\"round\"/>\n";
      points.clear();
    };
    for (const auto& p : path) {
      if (!p) {
        flush();
        continue;
      }
      if (!points.empty())
        points += ' ';
      points += num(p->x) + "," + num(p->y);
    }
    flush();
    for (size_t i = 0; i < path.size(); ++i) {
      if (path[i]) {
        out += "<circle cx=\"" + num(path[i]->x) + "\" cy=\"" + num(path[i]->y) +
               "\" r=\"2.5\" fill=\"" + hex(ink) + "\"><title>frame " +
               std::to_string(trail.frames[i]) + "</title></circle>\n";
      }
    }
    return out;
  };
  svg += polylines(skinned, skinned_ink, "skinned");
  svg += polylines(displayed, layer_ink, "layer");
  for (size_t i = 0; i < trail.frames.size(); ++i) {
    if (displayed[i] && is_key(trail, trail.frames[i])) {
      svg += "<circle class=\"key\" cx=\"" + num(displayed[i]->x) + "\" cy=\"" +
             num(displayed[i]->y) + "\" r=\"8\" fill=\"none\" stroke=\"" + hex(key_ink) +
             "\" stroke-width=\"2.5\"><title>key at frame " + std::to_string(trail.frames[i]) +
             "</title></circle>\n";
    }
    if (trail.current && trail.frames[i] == *trail.current) {
      for (const auto* path : {&skinned, &displayed}) {
        if ((*path)[i]) {
          svg += "<circle class=\"current\" cx=\"" + num((*path)[i]->x) + "\" cy=\"" +
                 num((*path)[i]->y) + "\" r=\"6\" fill=\"" +
                 hex(path == &skinned ? skinned_ink : layer_ink) +
                 "\" stroke=\"#ffffff\" stroke-width=\"2\"/>\n";
        }
      }
    }
  }
  for (size_t i : {size_t{0}, trail.frames.size() - 1}) {
    if (displayed[i]) {
      svg += "<text x=\"" + num(displayed[i]->x + 8) + "\" y=\"" + num(displayed[i]->y - 8) +
             "\" font-size=\"14\" fill=\"" + hex(label_ink) + "\">" +
             std::to_string(trail.frames[i]) + "</text>\n";
    }
  }
  // The key, top right.
  const double x0 = view.width - 250.0, y0 = 10.0;
  svg += "<g class=\"legend\"><rect x=\"" + num(x0) + "\" y=\"" + num(y0) +
         "\" width=\"240\" height=\"92\" rx=\"4\" fill=\"#fafaf8\" fill-opacity=\"0.85\"/>\n";
  svg += "<text x=\"" + num(x0 + 10) + "\" y=\"" + num(y0 + 20) + "\" font-size=\"14\" fill=\"" +
         hex(label_ink) + "\">" + escape(range_text(trail)) + "</text>\n";
  const struct {
    const char* label;
    Rgb ink;
  } rows[] = {{"skinned", skinned_ink}, {"with the layer", layer_ink}, {"key", key_ink}};
  for (int k = 0; k < 3; ++k) {
    const double y = y0 + 42 + 22 * k;
    if (k == 2) {
      svg += "<circle cx=\"" + num(x0 + 22) + "\" cy=\"" + num(y - 5) +
             "\" r=\"7\" fill=\"none\" stroke=\"" + hex(rows[k].ink) +
             "\" stroke-width=\"2.5\"/>\n";
    } else {
      svg += "<line x1=\"" + num(x0 + 10) + "\" y1=\"" + num(y - 5) + "\" x2=\"" + num(x0 + 34) +
             "\" y2=\"" + num(y - 5) + "\" stroke=\"" + hex(rows[k].ink) +
             "\" stroke-width=\"3\"/>\n";
    }
    svg += "<text x=\"" + num(x0 + 44) + "\" y=\"" + num(y) + "\" font-size=\"14\" fill=\"" +
           hex(label_ink) + "\">" + rows[k].label + "</text>\n";
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

}  // namespace pa::render
