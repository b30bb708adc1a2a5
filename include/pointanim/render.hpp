// Pictures of a layer for the reference host (`pointanim render`): camera framing, Embree
// ray-cast shading of a triangle mesh, offset heat colouring with a legend, side-by-side
// comparisons, contact sheets, vertex trails (PNG and SVG) and tangent-frame axes overlays.
// Pure functions on arrays to RGB images; only write_png touches the disk. Conventions and
// choices are in docs/render.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <pointanim/camera.hpp>

namespace pa::render {

using Vec3 = glm::vec3;
using DVec3 = glm::dvec3;

// ---------------------------------------------------------------- images

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

// An 8-bit RGB picture, rows from top to bottom, three bytes per pixel.
class Image {
 public:
  Image() = default;
  // A width x height picture filled with `fill`; throws std::invalid_argument when either size
  // is zero or the picture would exceed max_image_pixels.
  Image(uint32_t width, uint32_t height, Rgb fill = {});

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  bool empty() const { return width_ == 0 || height_ == 0; }
  Rgb at(uint32_t x, uint32_t y) const {
    const uint8_t* p = &pixels_[3 * (size_t{y} * width_ + x)];
    return {p[0], p[1], p[2]};
  }
  void set(uint32_t x, uint32_t y, Rgb c) {
    uint8_t* p = &pixels_[3 * (size_t{y} * width_ + x)];
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  // Mixes `c` into pixel (x, y) with opacity alpha in [0, 1]; pixels outside are ignored.
  void blend(int64_t x, int64_t y, Rgb c, float alpha);
  std::span<const uint8_t> bytes() const { return pixels_; }
  bool operator==(const Image&) const = default;

 private:
  uint32_t width_ = 0, height_ = 0;
  std::vector<uint8_t> pixels_;
};

// The largest picture we make (a 16384 x 16384 sheet): bounds memory for absurd options.
inline constexpr uint64_t max_image_pixels = uint64_t{1} << 28;

// Copies `source` into `target` with its top-left corner at (x, y), clipped to `target`.
void paste(Image& target, const Image& source, int64_t x, int64_t y);
// Fills the rectangle [x0, x1) x [y0, y1), clipped.
void fill_rect(Image& image, int64_t x0, int64_t y0, int64_t x1, int64_t y1, Rgb c,
               float alpha = 1.0f);
// A `thickness` pixels wide outline just inside the rectangle [x0, x1) x [y0, y1).
void outline_rect(Image& image, int64_t x0, int64_t y0, int64_t x1, int64_t y1, Rgb c,
                  uint32_t thickness);
// An antialiased segment of width `thickness` pixels (pixel centres at +0.5), round ends.
void draw_line(Image& image, glm::dvec2 a, glm::dvec2 b, Rgb c, double thickness,
               float alpha = 1.0f);
// An antialiased filled disc.
void draw_disc(Image& image, glm::dvec2 centre, double radius, Rgb c, float alpha = 1.0f);
// An antialiased ring (circle outline of width `thickness`).
void draw_ring(Image& image, glm::dvec2 centre, double radius, double thickness, Rgb c,
               float alpha = 1.0f);

// Text in stb_easy_font's ASCII bitmap font, each font pixel `scale` image pixels; (x, y) is
// the top-left corner. Characters outside printable ASCII are drawn as '?'.
void draw_text(Image& image, int64_t x, int64_t y, const std::string& text, Rgb c, uint32_t scale);
// The size draw_text covers.
uint32_t text_width(const std::string& text, uint32_t scale);
uint32_t text_height(uint32_t scale);
// The text scale that suits a panel this many pixels high: height / 270 rounded, 1..8.
uint32_t text_scale_for(uint32_t panel_height);

// ---------------------------------------------------------------- PNG

// PNG bytes of `image` (stb_image_write, 8-bit RGB); deterministic.
std::vector<char> encode_png(const Image& image);
// Decodes an 8-bit PNG (stb_image) into RGB; throws std::runtime_error naming `source` when
// the bytes are not a PNG stb can read.
Image decode_png(std::span<const char> bytes, const std::string& source);
// Writes the PNG of `image` atomically (pa::io::write_file_atomic); throws std::runtime_error
// naming the path when it cannot.
void write_png(const std::filesystem::path& path, const Image& image);

// ---------------------------------------------------------------- cameras

// The camera, its rays and their inverse are pa::camera's: the picker's and the pictures' agree.
using camera::Camera;
using camera::project;
using camera::Projected;
using camera::Ray;
using camera::validate_view;
using camera::View;
using camera::view_ray;

struct Sphere {
  DVec3 centre{0.0};
  double radius = 0.0;
};

// A sphere around every finite point of every added pose: the centre of their bounding box,
// radius half its diagonal. Order-independent (min/max only).
class BoundsAccumulator {
 public:
  void add(std::span<const Vec3> positions);
  bool empty() const { return !any_; }
  // The sphere of everything added so far; centre 0 and radius 0 when nothing finite was added.
  Sphere sphere() const;

 private:
  bool any_ = false;
  DVec3 lower_{0.0}, upper_{0.0};
};

// The framing default: a 3/4 view (45 degrees round from +Z towards +X, 20 degrees above,
// glTF's +Y up) from far enough that the sphere fills the picture with a small margin.
// A degenerate sphere (radius 0) is framed as one of radius 1.
Camera framing_camera(const Sphere& sphere, double aspect, double fov_y_deg = 35.0);

// ---------------------------------------------------------------- ray casting

// Fan triangulation of polygons (corner 0 with every later edge), in polygon order: the
// triangle list the picker and tangent space use. Throws std::invalid_argument on a polygon
// with fewer than 3 corners, sizes that do not add up, or an index >= vertex_count.
std::vector<glm::uvec3> fan_triangles(uint32_t vertex_count, std::span<const uint32_t> sizes,
                                      std::span<const uint32_t> indices);

// A triangle mesh to draw.
struct Surface {
  std::span<const Vec3> positions;
  std::span<const glm::uvec3> triangles;
};

inline constexpr uint32_t no_hit = 0xFFFFFFFFu;

// What every sample ray of a picture hit: `samples` x `samples` rays per pixel on a regular
// grid, stored at sample resolution (width * samples by height * samples, rows top down).
struct Hits {
  uint32_t width = 0, height = 0;  // in samples
  uint32_t samples = 1;            // per pixel and axis
  std::vector<uint32_t> triangle;  // no_hit for background
  std::vector<float> u, v;         // Embree barycentrics: p = (1-u-v) A + u B + v C
  std::vector<float> distance;     // along the unit ray; +inf for background
};

// ---------------------------------------------------------------- shading

// The colours of the pictures (documented in docs/render.md).
inline constexpr Rgb clay_colour{152, 166, 186};     // the mesh; also heat value 0
inline constexpr Rgb background_top{238, 237, 233};  // vertical gradient behind the mesh
inline constexpr Rgb background_bottom{198, 199, 196};

// How a surface is coloured.
struct SurfaceStyle {
  uint32_t samples = 2;   // antialiasing: samples^2 rays per pixel (1..4)
  bool wireframe = true;  // faint triangle edges where triangles are large enough on screen
  // Per-vertex heat values (>= 0; empty: plain clay). A sample's value is the barycentric
  // interpolation of its triangle's three values: exactly 0 gives clay_colour, anything above
  // 0 a heat_colour (never clay), so the colour is non-clay exactly where some corner with a
  // non-zero weight carries heat.
  std::span<const float> heat;
  float heat_max = 0.0f;  // the value at the top of the ramp (> 0 when heat is given)
};

// A shaded picture and, per pixel, the distance of the nearest surface any of its samples hit
// (+inf where all missed): overlays use it to dim what is hidden.
struct ShadedView {
  Image image;
  std::vector<float> depth;
};

// Area-weighted vertex normals (serial sum of triangle crosses, then normalised; zero when
// they cancel).
std::vector<Vec3> vertex_normals(const Surface& surface);

// Shades the hits: two-sided smooth Lambert lighting from two lights fixed to the camera, a
// little Blinn specular, clay or heat albedo, the wireframe, and the background gradient;
// the samples of a pixel are averaged (in that fixed order). Throws std::invalid_argument when
// the heat values do not match the vertex count or hits do not match the view.
ShadedView shade(const Surface& surface, const View& view, const Hits& hits,
                 const SurfaceStyle& style);

// The background gradient colour of picture row y of `height`.
Rgb background_colour(uint32_t y, uint32_t height);

// An Embree device. Scenes are built single-threaded (so the BVH, and which of two triangles
// sharing an edge a ray reports, never depends on the thread count); rays are cast in
// parallel over rows, each sample written once.
class Raycaster {
 public:
  Raycaster();
  ~Raycaster();
  Raycaster(const Raycaster&) = delete;
  Raycaster& operator=(const Raycaster&) = delete;

  // Casts samples^2 rays per pixel (samples in 1..4) through the view. Non-finite positions
  // make their triangles invisible. Throws std::invalid_argument on a bad view or sample
  // count or a triangle index past the positions, std::runtime_error when Embree fails.
  Hits cast(const Surface& surface, const View& view, uint32_t samples) const;

  // Casts and shades row by row without storing the hits: the same bytes as
  // shade(surface, view, cast(surface, view, style.samples), style).
  ShadedView render(const Surface& surface, const View& view, const SurfaceStyle& style) const;

 private:
  struct Device;
  std::unique_ptr<Device> device_;
};

// ---------------------------------------------------------------- heat

// The heat ramp at t in (0, 1] (clamped): pale yellow through orange and red to purple; t <= 0
// (and NaN) give clay_colour. No t > 0 gives clay.
Rgb heat_colour(float t);

// |displayed - skinned| per vertex (the world-space length of M(f) * offset, M orthonormal).
// Throws std::invalid_argument on mismatched sizes.
std::vector<float> offset_lengths(std::span<const Vec3> skinned, std::span<const Vec3> displayed);

// The picture with a legend strip added below it: the ramp from 0 to `max_value`, its ticks,
// the clay swatch for "no offset", `title`, and (when > 0) the smallest non-zero value shown,
// since any value above 0, however small (rounding residue), gets the ramp's first colour.
// max_value <= 0 draws "no offset" only.
Image with_heat_legend(const Image& picture, float max_value, float min_positive,
                       const std::string& title);

// A number with three significant digits, for labels ("0.1", "0.0523", "12.5").
std::string format_number(double value);

// ---------------------------------------------------------------- layouts

// `left` and `right` side by side (same height required); nothing between them, so two equal
// inputs give two identical halves.
Image side_by_side(const Image& left, const Image& right);

// A caption in the picture's top-left corner (what every panel gets: "frame 30").
void draw_caption(Image& image, const std::string& text);

// One cell of a contact sheet.
struct SheetCell {
  Image picture;
  std::string label;    // "frame 12"
  bool marked = false;  // keyed frame: drawn with a border and " key" after the label
};

// The cells in a grid of `columns`, row by row, with a gap around each; marked cells get an
// orange border. Cells must all have the same size. Throws std::invalid_argument when empty.
Image contact_sheet(const std::vector<SheetCell>& cells, uint32_t columns);

// Columns for n cells: ceil(sqrt(n)).
uint32_t sheet_columns(size_t cell_count);

// ---------------------------------------------------------------- trails

// A vertex's path over a frame range, with and without the layer.
struct Trail {
  uint32_t vertex = 0;
  std::vector<int32_t> frames;      // ascending
  std::vector<Vec3> skinned;        // one per frame
  std::vector<Vec3> displayed;      // one per frame
  std::vector<int32_t> key_frames;  // the layer's keys (marked where they are inside `frames`)
  std::optional<int32_t> current;   // the picture's frame, marked on both paths
};

// The two paths projected into the view, drawn over `image` (one panel rendered with `view`):
// skinned in slate blue, with the layer in orange, a dot per frame, rings at keyed frames,
// the current frame as a larger dot, first and last frames labelled, and a small key.
// Throws std::invalid_argument when the arrays disagree.
void draw_trail(Image& image, const View& view, const Trail& trail);

// The same plot as SVG text: `background` (a panel rendered with `view`) embedded as a PNG
// data URI, the paths as polylines in pixel coordinates.
std::string trail_svg(const View& view, const Trail& trail, const Image& background);

// ---------------------------------------------------------------- tangent-frame axes

// The tangent frame of one vertex, drawn at `origin`.
struct AxesMarker {
  uint32_t vertex = 0;
  Vec3 origin{0.0f};
  glm::mat3 frame{1.0f};  // columns x, y, z (z the normal)
};

// Draws each marker's axes as segments of `length` world units: x red, y green, z blue, the
// vertex index beside the origin. Parts behind the surface (per-pixel `depth` of a ShadedView
// of the same view, compared with a tolerance of depth_tolerance) are drawn faint.
void draw_axes(Image& image, const View& view, std::span<const float> depth,
               std::span<const AxesMarker> markers, float length, float depth_tolerance);

}  // namespace pa::render
