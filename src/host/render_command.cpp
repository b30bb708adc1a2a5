// `pointanim render SCENE [SESSION|LAYER] ...` (docs/render.md): builds the layer (replaying a
// session or loading a layer file), evaluates the frames through the plugin's ABI, and draws
// them with pa::render: a panel, a before/after pair, a heat map, a contact sheet, a trail,
// tangent-frame axes. Every picture is made in memory and written only at the end.
#include "render_command.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <variant>

#include <nlohmann/json.hpp>
#include <pointanim/io.hpp>
#include <pointanim/render.hpp>

#include "animated_scene.hpp"
#include "host_error.hpp"
#include "plugin_handles.hpp"
#include "plugin_loader.hpp"
#include "replay.hpp"

namespace pa::host {

namespace fs = std::filesystem;

namespace {

constexpr uint32_t samples_per_axis = 2;  // 4 rays per pixel
constexpr int64_t max_side = 4096;        // --width / --height
constexpr int64_t min_side = 16;
constexpr size_t max_sheet_cells = 100;
constexpr uint32_t max_trail_frames = 100000;  // a plot needs no more points
constexpr uint32_t framing_frames = 25;        // poses sampled for the framing default
constexpr uint32_t default_width = 960, default_height = 540;
constexpr float axis_length_fraction = 0.08f;  // of the displayed mesh's bounding radius
constexpr float depth_tolerance_fraction = 0.01f;

[[noreturn]] void bad(const std::string& message) {
  throw HostError(exit_bad_input, message);
}

std::optional<int64_t> parse_integer(std::string_view text) {
  int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [where, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || where != end)
    return std::nullopt;
  return value;
}

std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t at = text.find(separator, start);
    parts.push_back(
        text.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start));
    if (at == std::string_view::npos)
      return parts;
    start = at + 1;
  }
}

bool is_frame(int64_t value) {
  return value >= std::numeric_limits<int32_t>::min() &&
         value <= std::numeric_limits<int32_t>::max();
}

struct SheetFrames {
  std::vector<int32_t> frames;
  int64_t step = 1;
};

// --frames-sheet A:B:STEP: A <= B, STEP >= 1, at most max_sheet_cells frames.
SheetFrames parse_sheet(const std::string& text) {
  const std::string option = "--frames-sheet '" + text + "': ";
  const auto parts = split(text, ':');
  if (parts.size() != 3)
    bad(option + "expected A:B:STEP (integer frames A <= B, a step >= 1)");
  const auto first = parse_integer(parts[0]), last = parse_integer(parts[1]),
             step = parse_integer(parts[2]);
  if (!first || !last || !step || !is_frame(*first) || !is_frame(*last))
    bad(option + "expected A:B:STEP (integer frames A <= B, a step >= 1)");
  if (*first > *last)
    bad(option + "the first frame is after the last");
  if (*step < 1)
    bad(option + "the step must be at least 1");
  if ((*last - *first) / *step + 1 > static_cast<int64_t>(max_sheet_cells))
    bad(option + "more than " + std::to_string(max_sheet_cells) + " frames; use a larger step");
  SheetFrames sheet;
  sheet.step = *step;
  for (int64_t f = *first; f <= *last; f += *step)
    sheet.frames.push_back(static_cast<int32_t>(f));
  return sheet;
}

std::string vertex_range(uint32_t vertex_count) {
  return "the scene has " + std::to_string(vertex_count) + " vertices (0.." +
         std::to_string(vertex_count == 0 ? 0 : vertex_count - 1) + ")";
}

// --frames-axes V1,V2,...: vertex indices of the scene.
std::vector<uint32_t> parse_vertices(const std::string& text, uint32_t vertex_count) {
  std::vector<uint32_t> vertices;
  for (const std::string_view part : split(text, ',')) {
    const auto value = parse_integer(part);
    if (!value)
      bad("--frames-axes '" + text + "': expected vertex indices separated by commas");
    if (*value < 0 || *value >= vertex_count)
      bad("--frames-axes: vertex " + std::to_string(*value) + ": " + vertex_range(vertex_count));
    vertices.push_back(static_cast<uint32_t>(*value));
  }
  return vertices;
}

std::string lower_extension(const fs::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

// A picture output must name a file in an existing folder (checked before any work).
void check_picture_output(const std::string& option, const fs::path& path) {
  std::error_code error;
  if (path.empty())
    bad(option + ": the path is empty");
  if (fs::is_directory(path, error))
    bad(option + " " + path.string() + ": is a folder");
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(parent, error))
    bad(option + " " + path.string() + ": folder " + parent.string() + " does not exist");
}

enum class InputKind { session, layer };

// Reads only as far as the top-level "format" member (nlohmann's SAX parser is iterative, so
// nesting cannot exhaust the stack); the real loaders validate the whole file afterwards.
class FormatSniffer : public nlohmann::json_sax<nlohmann::json> {
 public:
  std::optional<std::string> format;
  std::string error;
  bool top_is_object = false;
  bool format_not_string = false;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t& text) override {
    if (depth_ == 1 && at_format_) {
      format = text;
      return false;  // found: stop reading
    }
    return value();
  }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    if (depth_ == 0)
      top_is_object = true;
    if (!value())
      return false;
    ++depth_;
    return true;
  }
  bool key(string_t& name) override {
    at_format_ = depth_ == 1 && name == "format";
    return true;
  }
  bool end_object() override {
    --depth_;
    return true;
  }
  bool start_array(std::size_t) override {
    if (!value())
      return false;
    ++depth_;
    return true;
  }
  bool end_array() override {
    --depth_;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    error = e.what();
    return false;
  }

 private:
  // A value other than the format string; a non-string "format" is reported.
  bool value() {
    if (depth_ == 1 && at_format_) {
      format_not_string = true;
      return false;
    }
    at_format_ = false;
    return true;
  }
  int depth_ = 0;
  bool at_format_ = false;
};

InputKind detect_input(const fs::path& path) {
  const std::string text = io::read_file(path);
  FormatSniffer sniffer;
  nlohmann::json::sax_parse(text, &sniffer);
  const std::string name = path.string();
  const std::string expected =
      "expected a click session (\"format\": \"pointanim-session\") or a layer file "
      "(\"format\": \"pointanim-layer\")";
  if (sniffer.format) {
    if (*sniffer.format == "pointanim-session")
      return InputKind::session;
    if (*sniffer.format == "pointanim-layer")
      return InputKind::layer;
    throw io::InputError(name + ": format \"" + *sniffer.format + "\": " + expected);
  }
  if (sniffer.format_not_string)
    throw io::InputError(name + ": format: not a string; " + expected);
  if (!sniffer.error.empty())
    throw io::InputError(name + ": not JSON: " + sniffer.error);
  if (!sniffer.top_is_object)
    throw io::InputError(name + ": not a JSON object; " + expected);
  throw io::InputError(name + ": no \"format\" member; " + expected);
}

// The frames of the current layer's keys; none for a pose layer, whose keys are named by the
// frame they were made at (perhaps in another clip) and apply wherever their pose comes back.
std::vector<int32_t> key_frames(const PluginApi& api, const LayerHandle& layer) {
  uint32_t current = 0, drivers = 0;
  layer.check(api.pa_layer_stack_current(layer.get(), &current), "current layer");
  layer.check(api.pa_layer_stack_driver_count(layer.get(), current, &drivers), "layer drivers");
  if (drivers > 0)
    return {};
  uint32_t count = 0;
  layer.check(api.pa_layer_key_count(layer.get(), &count), "key count");
  std::vector<int32_t> frames(count);
  for (uint32_t i = 0; i < count; ++i) {
    uint32_t stored = 0;
    layer.check(api.pa_layer_key_info(layer.get(), i, &frames[i], &stored), "key info");
  }
  return frames;
}

// Up to `count` frames spread evenly over the range, both ends included.
std::vector<int32_t> sample_frames(FrameRange range, uint32_t count) {
  std::vector<int32_t> frames;
  const int64_t n = range.count();
  if (n <= count) {
    for (int64_t f = range.first; f <= range.last; ++f)
      frames.push_back(static_cast<int32_t>(f));
    return frames;
  }
  for (uint32_t i = 0; i < count; ++i)
    frames.push_back(static_cast<int32_t>(range.first + (n - 1) * i / (count - 1)));
  return frames;
}

std::string frame_label(int32_t frame, const std::vector<int32_t>& keys) {
  const bool keyed = std::find(keys.begin(), keys.end(), frame) != keys.end();
  return "frame " + std::to_string(frame) + (keyed ? "  key" : "");
}

// One evaluated frame: what the skeleton gives and what the animator sees.
struct Pose {
  int32_t frame = 0;
  std::vector<Vec3> skinned, displayed;
  std::vector<float> offsets;  // |displayed - skinned|
  std::vector<float> frames9;  // tangent frames (only when axes are drawn)
};

// The run's state once the layer is built.
class Pictures {
 public:
  Pictures(const RenderOptions& options, const PluginApi& api, const LayerHandle& layer,
           const AnimatedScene& scene)
      : options_(options),
        api_(api),
        layer_(layer),
        scene_(scene),
        triangles_(render::fan_triangles(scene.vertex_count(), scene.scene().polygon_sizes,
                                         scene.scene().polygon_indices)) {}

  Pose pose(int32_t frame, bool with_frames) const {
    Pose p;
    p.frame = frame;
    p.skinned.resize(scene_.vertex_count());
    p.displayed.resize(scene_.vertex_count());
    scene_.skin_into(frame, p.skinned);
    scene_.evaluate_layer(layer_, frame, p.skinned, p.displayed, "frame " + std::to_string(frame));
    if (heat_layer_) {
      std::vector<Vec3> alone(scene_.vertex_count());
      evaluate_alone(*heat_layer_, frame, p.skinned, alone);
      p.offsets = render::offset_lengths(p.skinned, alone);
    } else {
      p.offsets = render::offset_lengths(p.skinned, p.displayed);
    }
    if (with_frames) {
      p.frames9.resize(9 * size_t{scene_.vertex_count()});
      layer_.check(api_.pa_layer_frames(layer_.get(), floats(std::span<const Vec3>(p.skinned)),
                                        p.frames9.data()),
                   "frame " + std::to_string(frame) + ": tangent frames");
    }
    return p;
  }

  // --layer: the heat map shows layer `index`'s offset alone (weight and mask applied).
  void set_heat_layer(uint32_t index) { heat_layer_ = index; }

  // The displayed mesh's bounds over `frames`.
  render::Sphere bounds(const std::vector<int32_t>& frames) const {
    render::BoundsAccumulator acc;
    for (int32_t f : frames)
      acc.add(pose(f, false).displayed);
    return acc.sphere();
  }

  // The skinned mesh with layer `index` alone: the stack's flags are set to solo it for the one
  // evaluation, then put back as they were.
  void evaluate_alone(uint32_t index, int32_t frame, std::span<const Vec3> skinned,
                      std::span<Vec3> out) const {
    const std::string context = "frame " + std::to_string(frame) + ": --layer";
    uint32_t count = 0;
    layer_.check(api_.pa_layer_stack_count(layer_.get(), &count), context);
    std::vector<int> mute(count), solo(count);
    for (uint32_t l = 0; l < count; ++l) {
      layer_.check(api_.pa_layer_stack_flags(layer_.get(), l, &mute[l], &solo[l], nullptr),
                   context);
      layer_.check(api_.pa_layer_stack_set_solo(layer_.get(), l, l == index ? 1 : 0), context);
    }
    layer_.check(api_.pa_layer_stack_set_mute(layer_.get(), index, 0), context);
    scene_.evaluate_layer(layer_, frame, skinned, out, context);
    for (uint32_t l = 0; l < count; ++l) {
      layer_.check(api_.pa_layer_stack_set_solo(layer_.get(), l, solo[l]), context);
      layer_.check(api_.pa_layer_stack_set_mute(layer_.get(), l, mute[l]), context);
    }
  }

  struct Overlays {
    std::vector<uint32_t> axes;
    float axis_length = 0.0f, depth_tolerance = 0.0f;
    const render::Trail* trail = nullptr;  // drawn over every panel when set
  };

  // One panel: the skinned (`layer_side` false) or displayed mesh of `pose`.
  render::Image panel(const render::Raycaster& raycaster, const render::View& view,
                      const Pose& pose, bool layer_side, float heat_max,
                      const Overlays& overlays) const {
    const std::vector<Vec3>& positions = layer_side ? pose.displayed : pose.skinned;
    render::SurfaceStyle style;
    style.samples = samples_per_axis;
    if (layer_side && options_.heat && heat_max > 0.0f) {
      style.heat = pose.offsets;
      style.heat_max = heat_max;
    }
    const render::Surface surface{positions, triangles_};
    render::ShadedView shaded = raycaster.render(surface, view, style);
    if (!overlays.axes.empty()) {
      std::vector<render::AxesMarker> markers;
      for (uint32_t v : overlays.axes) {
        render::AxesMarker m;
        m.vertex = v;
        m.origin = positions[v];
        for (int k = 0; k < 3; ++k) {
          const float* axis = &pose.frames9[9 * size_t{v} + 3 * k];
          m.frame[k] = Vec3(axis[0], axis[1], axis[2]);
        }
        markers.push_back(m);
      }
      render::draw_axes(shaded.image, view, shaded.depth, markers, overlays.axis_length,
                        overlays.depth_tolerance);
    }
    if (overlays.trail != nullptr) {
      render::Trail trail = *overlays.trail;
      trail.current = pose.frame;
      render::draw_trail(shaded.image, view, trail);
    }
    return std::move(shaded.image);
  }

  // The picture of one frame: one panel, or skinned | skinned + layer with --compare.
  render::Image frame_picture(const render::Raycaster& raycaster, const render::View& view,
                              const Pose& pose, float heat_max, const Overlays& overlays,
                              const std::string& caption) const {
    render::Image right = panel(raycaster, view, pose, true, heat_max, overlays);
    if (!caption.empty())
      render::draw_caption(right, caption);
    if (!options_.compare)
      return right;
    render::Image left = panel(raycaster, view, pose, false, heat_max, overlays);
    if (!caption.empty())
      render::draw_caption(left, caption);
    return render::side_by_side(left, right);
  }

  render::Trail trail(uint32_t vertex, FrameRange range, const std::vector<int32_t>& keys) const {
    render::Trail t;
    t.vertex = vertex;
    t.key_frames = keys;
    std::vector<Vec3> skinned(scene_.vertex_count()), displayed(scene_.vertex_count());
    for (int64_t f = range.first; f <= range.last; ++f) {
      const auto frame = static_cast<int32_t>(f);
      scene_.skin_into(frame, skinned);
      scene_.evaluate_layer(layer_, frame, skinned, displayed, "frame " + std::to_string(frame));
      t.frames.push_back(frame);
      t.skinned.push_back(skinned[vertex]);
      t.displayed.push_back(displayed[vertex]);
    }
    return t;
  }

 private:
  const RenderOptions& options_;
  const PluginApi& api_;
  const LayerHandle& layer_;
  const AnimatedScene& scene_;
  std::vector<glm::uvec3> triangles_;
  std::optional<uint32_t> heat_layer_;  // --layer
};

// One `render`, in named steps: the options (checked before any work), the scene and its layer,
// the view, the pictures, and last the writes.
class RenderRun {
 public:
  RenderRun(const RenderOptions& options, const CLI::App& command, const GlobalOptions& global)
      : o_(options), command_(command), global_(global) {}

  bool given(const char* option) const { return command_.count(option) != 0; }

  void check_options() {
    if (!std::isfinite(o_.fps) || o_.fps <= 0.0)
      bad("--fps " + render::format_number(o_.fps) + ": must be a positive number");
    if (!std::isfinite(o_.zoom) || o_.zoom <= 0.0 || o_.zoom > 1000.0)
      bad("--zoom " + render::format_number(o_.zoom) + ": must be a number in (0, 1000]");
    if (given("--layer") && !o_.heat)
      bad("--layer " + o_.layer + ": needs --heat (it chooses whose offset the heat map shows)");
    sheet_ = given("--frames-sheet");
    if (!sheet_ && !given("--frame"))
      bad("render: --frame F is required (or --frames-sheet A:B:STEP)");
    if (given("--frame") && !is_frame(o_.frame))
      bad("--frame " + std::to_string(o_.frame) + ": outside the 32-bit frame numbers");
    if (sheet_)
      sheet_frames_ = parse_sheet(o_.sheet);
    for (const char* option : {"--width", "--height"}) {
      const int64_t value = std::string(option) == "--width" ? o_.width : o_.height;
      if (given(option) && (value < min_side || value > max_side)) {
        bad(std::string(option) + " " + std::to_string(value) + ": must be " +
            std::to_string(min_side) + ".." + std::to_string(max_side) + " pixels");
      }
    }
    out_ = o_.out;
    if (lower_extension(out_) != ".png")
      bad("--out " + o_.out + ": pictures are written as PNG (a .png path)");
    check_picture_output("--out", out_);
    trail_ = given("--trail");
    if (given("--trail-out")) {
      if (!trail_)
        bad("--trail-out needs --trail VERTEX");
      trail_out_ = fs::path(o_.trail_out);
      const std::string extension = lower_extension(*trail_out_);
      if (extension != ".svg" && extension != ".png")
        bad("--trail-out " + o_.trail_out + ": a .svg or .png path");
      check_picture_output("--trail-out", *trail_out_);
      if (fs::weakly_canonical(*trail_out_) == fs::weakly_canonical(out_))
        bad("--trail-out " + o_.trail_out + ": the same file as --out");
    }
    if (given("--frames"))
      range_option_ = parse_frame_range(o_.frames);
  }

  // The scene, the options that need it (vertex numbers, the range), and the layer: bound, then
  // replayed from the session or loaded from the layer file.
  void load_scene_and_layer(const PluginApi& api) {
    scene_.emplace(io::load_scene(o_.scene),
                   given("--animation") ? std::optional<std::string>(o_.animation) : std::nullopt,
                   o_.fps);
    AnimatedScene& scene = *scene_;
    if (!global_.quiet) {
      for (const std::string& note : scene.scene().notes)
        std::cerr << "pointanim: warning: " << scene.source() << ": " << note << '\n';
    }
    const uint32_t n = scene.vertex_count();
    if (trail_ && (o_.trail_vertex < 0 || o_.trail_vertex >= n))
      bad("--trail " + std::to_string(o_.trail_vertex) + ": " + vertex_range(n));
    if (given("--frames-axes"))
      axes_ = parse_vertices(o_.axes, n);
    range_ = range_option_.value_or(scene.default_range());
    if (!range_option_ && int64_t{range_.last} - range_.first + 1 > max_frame_count)
      bad(scene.source() + ": the animation is longer than " + std::to_string(max_frame_count) +
          " frames; choose a range with --frames A:B");
    if (trail_ && range_.count() > max_trail_frames) {
      bad("--trail: the frame range " + std::to_string(range_.first) + ".." +
          std::to_string(range_.last) + " has more than " + std::to_string(max_trail_frames) +
          " frames; choose a range with --frames A:B");
    }

    const std::string refused = scene.source() + ": the plugin refuses the mesh";
    layer_.emplace(api, scene.mesh(), refused);
    layer_->bind(scene.scene(), scene.source() + ": the plugin cannot bind the mesh");
    if (!o_.input.empty()) {
      const fs::path input = o_.input;
      if (detect_input(input) == InputKind::session) {
        session_ = io::load_session(input);
        PickerHandle picker(api, scene.mesh(), refused);
        const WarningSink warn = [&](const std::string& message) {
          if (!global_.quiet)
            std::cerr << "pointanim: warning: " << message << '\n';
        };
        replay_session(*session_, input.string(), scene, api, *layer_, picker, warn);
      } else {
        layer_->load_file(input.string(), scene.source());
      }
    }
    if (given("--layer")) {
      uint32_t index = 0;
      if (api.pa_layer_stack_find(layer_->get(), o_.layer.c_str(), &index) != PA_OK) {
        std::string names;
        uint32_t count = 0;
        layer_->check(api.pa_layer_stack_count(layer_->get(), &count), "--layer");
        for (uint32_t l = 0; l < count; ++l) {
          const char* name = nullptr;
          layer_->check(api.pa_layer_stack_name(layer_->get(), l, &name), "--layer");
          names += (l == 0 ? "'" : ", '") + std::string(name) + "'";
        }
        bad("--layer " + o_.layer + ": " +
            (o_.input.empty() ? std::string("no stack given") : o_.input) +
            " has no layer of that name (its layers: " + names + ")");
      }
      heat_layer_ = index;
    }
    keys_ = key_frames(api, *layer_);
    drawn_ = sheet_ ? sheet_frames_.frames : std::vector<int32_t>{static_cast<int32_t>(o_.frame)};
  }

  // The session's last camera at its viewport, or the framing default; --width, --height and
  // --zoom applied.
  void choose_view(const Pictures& pictures) {
    std::optional<render::Camera> session_camera;
    if (session_) {
      for (const io::Event& event : session_->events) {
        if (const auto* camera = std::get_if<io::CameraEvent>(&event))
          session_camera = camera->camera;
      }
    }
    uint32_t base_width = default_width, base_height = default_height;
    if (session_camera) {
      base_width = session_->width;
      base_height = session_->height;
    }
    uint32_t width = base_width, height = base_height;
    if (given("--width") && given("--height")) {
      width = static_cast<uint32_t>(o_.width);
      height = static_cast<uint32_t>(o_.height);
    } else if (given("--width")) {
      width = static_cast<uint32_t>(o_.width);
      height = static_cast<uint32_t>(std::clamp<int64_t>(
          std::llround(static_cast<double>(width) * base_height / base_width), min_side, max_side));
    } else if (given("--height")) {
      height = static_cast<uint32_t>(o_.height);
      width = static_cast<uint32_t>(
          std::clamp<int64_t>(std::llround(static_cast<double>(height) * base_width / base_height),
                              min_side, max_side));
    }
    std::vector<int32_t> framed = sample_frames(range_, framing_frames);
    framed.insert(framed.end(), drawn_.begin(), drawn_.end());
    view_.width = width;
    view_.height = height;
    view_.camera = session_camera ? *session_camera
                                  : render::framing_camera(pictures.bounds(framed),
                                                           static_cast<double>(width) / height);
    if (o_.zoom != 1.0 && view_.camera.projection == camera::Projection::orthographic) {
      view_.camera.ortho_height /= o_.zoom;
    } else if (o_.zoom != 1.0) {
      const double half = view_.camera.fov_y_deg * std::numbers::pi / 360.0;
      view_.camera.fov_y_deg = std::atan(std::tan(half) / o_.zoom) * 360.0 / std::numbers::pi;
    }
    try {
      render::validate_view(view_);
    } catch (const std::invalid_argument& e) {
      bad(o_.input + ": " + e.what());
    }
  }

  // The poses of the drawn frames, the heat range over all of them, and the overlays.
  Pictures::Overlays gather_poses(const Pictures& pictures) {
    render::BoundsAccumulator drawn_bounds;
    for (int32_t f : drawn_) {
      poses_.push_back(pictures.pose(f, !axes_.empty()));
      drawn_bounds.add(poses_.back().displayed);
      for (float length : poses_.back().offsets) {
        heat_max_ = std::max(heat_max_, length);
        if (length > 0.0f && (heat_min_ == 0.0f || length < heat_min_))
          heat_min_ = length;
      }
    }
    const float radius = static_cast<float>(drawn_bounds.sphere().radius);
    if (trail_)
      trail_data_ = pictures.trail(static_cast<uint32_t>(o_.trail_vertex), range_, keys_);
    Pictures::Overlays overlays;
    overlays.axes = axes_;
    overlays.axis_length = axis_length_fraction * (radius > 0.0f ? radius : 1.0f);
    overlays.depth_tolerance = depth_tolerance_fraction * (radius > 0.0f ? radius : 1.0f);
    overlays.trail = trail_data_ && !trail_out_ ? &*trail_data_ : nullptr;
    return overlays;
  }

  // The picture (one frame or a contact sheet, with the heat legend) and the trail file's bytes.
  void draw(const Pictures& pictures, const Pictures::Overlays& overlays) {
    const render::Raycaster raycaster;
    std::string heat_title;
    if (!sheet_) {
      picture_ = pictures.frame_picture(raycaster, view_, poses_.front(), heat_max_, overlays,
                                        frame_label(poses_.front().frame, keys_));
      heat_title = "offset length at frame " + std::to_string(poses_.front().frame);
    } else {
      const uint32_t columns = render::sheet_columns(poses_.size());
      const uint32_t panels = columns * (o_.compare ? 2 : 1);
      render::View cell = view_;
      cell.width = std::max<uint32_t>(min_side, view_.width / panels);
      cell.height = std::max<uint32_t>(
          min_side, static_cast<uint32_t>(
                        std::lround(static_cast<double>(cell.width) * view_.height / view_.width)));
      std::vector<render::SheetCell> cells;
      for (const Pose& p : poses_) {
        const bool keyed = std::find(keys_.begin(), keys_.end(), p.frame) != keys_.end();
        cells.push_back({pictures.frame_picture(raycaster, cell, p, heat_max_, overlays, ""),
                         "frame " + std::to_string(p.frame), keyed});
      }
      picture_ = render::contact_sheet(cells, columns);
      heat_title = "offset length, frames " + std::to_string(drawn_.front()) + ".." +
                   std::to_string(drawn_.back()) + " (step " + std::to_string(sheet_frames_.step) +
                   ")";
    }
    if (o_.heat)
      picture_ =
          render::with_heat_legend(picture_, heat_max_, heat_min_, heat_title + ", scene units");

    if (trail_out_) {
      Pictures::Overlays background = overlays;
      background.trail = nullptr;
      const Pose& p = poses_.front();
      render::Image panel = pictures.panel(raycaster, view_, p, true, heat_max_, background);
      render::draw_caption(panel, frame_label(p.frame, keys_));
      if (lower_extension(*trail_out_) == ".svg") {
        const std::string svg = render::trail_svg(view_, *trail_data_, panel);
        trail_bytes_.emplace(svg.begin(), svg.end());
      } else {
        render::Trail t = *trail_data_;
        t.current = p.frame;
        render::draw_trail(panel, view_, t);
        trail_bytes_ = render::encode_png(panel);
      }
    }
  }

  // Everything is made: only now does anything reach the disk.
  void write() const {
    render::write_png(out_, picture_);
    if (trail_out_)
      io::write_file_atomic(*trail_out_, *trail_bytes_);
    if (!global_.quiet) {
      std::cout << "rendered " << out_.string() << " (" << picture_.width() << "x"
                << picture_.height() << ", "
                << (sheet_ ? std::to_string(drawn_.size()) + " frames"
                           : "frame " + std::to_string(drawn_.front()))
                << (o_.heat ? ", largest offset " + render::format_number(heat_max_) : "") << ")";
      if (trail_out_)
        std::cout << "; trail of vertex " << o_.trail_vertex << " in " << trail_out_->string();
      std::cout << '\n';
    }
  }

  AnimatedScene& scene() { return *scene_; }
  LayerHandle& layer() { return *layer_; }
  std::optional<uint32_t> heat_layer() const { return heat_layer_; }

 private:
  const RenderOptions& o_;
  const CLI::App& command_;
  const GlobalOptions& global_;
  bool sheet_ = false, trail_ = false;
  SheetFrames sheet_frames_{};
  fs::path out_;
  std::optional<fs::path> trail_out_;
  std::optional<FrameRange> range_option_;
  std::optional<AnimatedScene> scene_;
  std::optional<LayerHandle> layer_;
  std::optional<io::Session> session_;
  std::optional<uint32_t> heat_layer_;  // --layer: its index in the stack
  std::vector<uint32_t> axes_;
  FrameRange range_{};
  std::vector<int32_t> keys_, drawn_;
  render::View view_;
  std::vector<Pose> poses_;
  float heat_max_ = 0.0f, heat_min_ = 0.0f;  // over every drawn frame
  std::optional<render::Trail> trail_data_;
  render::Image picture_;
  std::optional<std::vector<char>> trail_bytes_;
};

}  // namespace

RenderCommand::RenderCommand(CLI::App& app) {
  command_ = app.add_subcommand("render", "draw the displayed mesh: before/after, heat, trails");
  RenderOptions& o = options_;
  command_->add_option("scene", o.scene, "glTF (.gltf/.glb), OBJ or PLY scene")->required();
  command_->add_option("input", o.input,
                       "click session (its camera is used) or layer file; none: the skinned mesh");
  command_->add_option("--frame", o.frame, "the frame to draw (required without --frames-sheet)");
  command_->add_option("--out", o.out, "the PNG to write")->required();
  command_->add_option("--width", o.width,
                       "panel width in pixels (default: session viewport, 960)");
  command_->add_option("--height", o.height, "panel height in pixels (default: viewport, 540)");
  command_->add_flag("--compare", o.compare, "skinned only (left) beside skinned + layer (right)");
  command_->add_flag("--heat", o.heat, "colour by the stack's offset length, with a legend");
  command_->add_option("--layer", o.layer, "with --heat: colour by this layer's offset alone");
  command_->add_option("--frames-sheet", o.sheet, "contact sheet of frames A:B:STEP");
  command_->add_option("--trail", o.trail_vertex, "plot this vertex's path over the frame range");
  command_->add_option("--trail-out", o.trail_out, "write the trail here (.svg or .png)");
  command_->add_option("--frames-axes", o.axes, "draw the tangent frames of vertices V1,V2,...");
  command_->add_option("--zoom", o.zoom, "narrow the camera's field of view by this factor")
      ->default_val(1.0);
  command_->add_option("--frames", o.frames, "frame range A:B for trails and the framing default");
  command_->add_option("--fps", o.fps, "frames per second: frame f is at time f/fps")
      ->default_val(24.0);
  command_->add_option("--animation", o.animation, "animation index or name (default 0)");
}

int RenderCommand::run(const GlobalOptions& global) const {
  // Declared first so that it is closed last, after the run's plugin handles are destroyed.
  std::optional<Plugin> plugin;
  RenderRun run(options_, *command_, global);
  run.check_options();
  plugin.emplace(open_plugin(global));
  const PluginApi& api = plugin->api();
  run.load_scene_and_layer(api);
  Pictures pictures(options_, api, run.layer(), run.scene());
  if (run.heat_layer())
    pictures.set_heat_layer(*run.heat_layer());
  run.choose_view(pictures);
  const Pictures::Overlays overlays = run.gather_poses(pictures);
  run.draw(pictures, overlays);
  run.write();
  return exit_ok;
}

}  // namespace pa::host
