// `pointanim bench SCENE`: bind, skinning, layer evaluation, BVH refit, a pick and a stroke on
// the scene's own animation, each timed through the C ABI (docs/performance.md has the method).
#include "bench_command.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <numeric>
#include <optional>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>
#include <pointanim/io.hpp>
#include <pointanim/render.hpp>

#include "animated_scene.hpp"
#include "host_error.hpp"
#include "plugin_handles.hpp"
#include "plugin_loader.hpp"

namespace pa::host {

namespace {

using Clock = std::chrono::steady_clock;

double milliseconds_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Median (the mean of the middle two for an even count, as Python's statistics.median) and the
// 90th percentile as sorted[floor(0.9 * (n - 1))]: the definitions of the Blender baseline script,
// so that both sides of a comparison are summarised alike.
struct Summary {
  double median = 0.0;
  double p90 = 0.0;
  size_t count = 0;
};
Summary summarise(std::vector<double> samples) {
  Summary summary;
  summary.count = samples.size();
  if (samples.empty())
    return summary;
  std::sort(samples.begin(), samples.end());
  const size_t n = samples.size();
  summary.median = n % 2 == 1 ? samples[n / 2] : 0.5 * (samples[n / 2 - 1] + samples[n / 2]);
  summary.p90 = samples[static_cast<size_t>(0.9 * static_cast<double>(n - 1))];
  return summary;
}

double peak_rss_mb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0)
    return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports kilobytes
}

// FNV-1a over 32-bit words: a fingerprint of displayed positions, to compare runs (for example
// with --threads 1 and 2, which must give the same bits).
class Checksum {
 public:
  void add(std::span<const Vec3> positions) {
    const auto* words = reinterpret_cast<const uint32_t*>(positions.data());
    for (size_t i = 0; i < positions.size() * 3; ++i) {
      hash_ = (hash_ ^ words[i]) * 0x100000001b3ull;
    }
  }
  std::string hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash_));
    return text;
  }

 private:
  uint64_t hash_ = 0xcbf29ce484222325ull;
};

// The mesh's edge graph (both ends of every polygon edge), CSR, for growing the edited region.
struct EdgeGraph {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> neighbours;
};
EdgeGraph edge_graph(const io::Scene& scene) {
  EdgeGraph graph;
  const uint32_t n = scene.vertex_count;
  std::vector<uint32_t> counts(n + 1, 0);
  auto for_each_edge = [&scene](auto&& visit) {
    size_t corner = 0;
    for (const uint32_t size : scene.polygon_sizes) {
      for (uint32_t c = 0; c < size; ++c) {
        visit(scene.polygon_indices[corner + c], scene.polygon_indices[corner + (c + 1) % size]);
      }
      corner += size;
    }
  };
  for_each_edge([&](uint32_t a, uint32_t b) {
    ++counts[a];
    ++counts[b];
  });
  graph.offsets.assign(n + 1, 0);
  for (uint32_t v = 0; v < n; ++v)
    graph.offsets[v + 1] = graph.offsets[v] + counts[v];
  graph.neighbours.resize(graph.offsets[n]);
  std::vector<uint32_t> cursor(graph.offsets.begin(), graph.offsets.end() - 1);
  for_each_edge([&](uint32_t a, uint32_t b) {
    graph.neighbours[cursor[a]++] = b;
    graph.neighbours[cursor[b]++] = a;
  });
  return graph;
}

struct Bounds {
  glm::dvec3 low{std::numeric_limits<double>::max()};
  glm::dvec3 high{std::numeric_limits<double>::lowest()};
  glm::dvec3 centre() const { return 0.5 * (low + high); }
  double diagonal() const { return glm::length(high - low); }
};
Bounds bounds_of(std::span<const Vec3> positions) {
  Bounds b;
  for (const Vec3 p : positions) {
    b.low = glm::min(b.low, glm::dvec3(p));
    b.high = glm::max(b.high, glm::dvec3(p));
  }
  return b;
}

// The vertex nearest the centre of the rest bounding box (first of equals): the seed of the
// edited region and the vertex the picks aim at.
uint32_t central_vertex(std::span<const Vec3> rest, const Bounds& bounds) {
  uint32_t best = 0;
  double best_distance = std::numeric_limits<double>::max();
  for (uint32_t v = 0; v < rest.size(); ++v) {
    const double distance = glm::length(glm::dvec3(rest[v]) - bounds.centre());
    if (distance < best_distance) {
      best = v;
      best_distance = distance;
    }
  }
  return best;
}

// A connected region of `count` vertices grown breadth-first from `seed` over the mesh edges
// (continuing from the lowest unreached vertex when a component runs out), with each vertex's
// ring depth. Returned in growth order.
struct EditedRegion {
  std::vector<uint32_t> vertices;
  std::vector<uint32_t> depth;
  uint32_t max_depth = 0;
};
EditedRegion grow_region(const EdgeGraph& graph, uint32_t n, uint32_t seed, uint32_t count) {
  EditedRegion region;
  std::vector<uint8_t> reached(n, 0);
  uint32_t next_unreached = 0;
  size_t head = 0;
  auto add = [&](uint32_t v, uint32_t depth) {
    reached[v] = 1;
    region.vertices.push_back(v);
    region.depth.push_back(depth);
    region.max_depth = std::max(region.max_depth, depth);
  };
  add(seed, 0);
  while (region.vertices.size() < count) {
    if (head == region.vertices.size()) {
      while (reached[next_unreached] != 0)
        ++next_unreached;
      add(next_unreached, 0);
      continue;
    }
    const uint32_t v = region.vertices[head];
    const uint32_t depth = region.depth[head];
    ++head;
    for (uint32_t k = graph.offsets[v]; k < graph.offsets[v + 1] && region.vertices.size() < count;
         ++k) {
      const uint32_t w = graph.neighbours[k];
      if (reached[w] == 0)
        add(w, depth + 1);
    }
  }
  return region;
}

// A view looking at `target` along the rest mesh's thinnest axis (from its + side), far enough
// to see the whole mesh, with the longest axis up: a side view of a tube or a standing figure.
render::View camera_for(const Bounds& rest, const Bounds& now) {
  const glm::dvec3 extent = rest.high - rest.low;
  int thin = 0, longest = 0;
  for (int k = 1; k < 3; ++k) {
    if (extent[k] < extent[thin])
      thin = k;
    if (extent[k] > extent[longest])
      longest = k;
  }
  if (longest == thin)
    longest = (thin + 1) % 3;
  glm::dvec3 direction(0.0), up(0.0);
  direction[thin] = 1.0;
  up[longest] = 1.0;
  render::View view;
  view.camera.target = now.centre();
  view.camera.eye = now.centre() + direction * std::max(2.0 * now.diagonal(), 1e-3);
  view.camera.up = up;
  view.camera.fov_y_deg = 40.0;
  view.width = 1280;
  view.height = 720;
  return view;
}

// Points the picker with `view` and returns the pixel whose ray passes through `probe`; a point
// behind the eye gives a pixel outside the viewport (a miss).
glm::dvec2 aim_at(const PickerHandle& picker, const render::View& view, const glm::dvec3& probe) {
  picker.set_camera(view, "camera");
  const std::optional<render::Projected> projected = render::project(view, probe);
  return projected ? projected->pixel : glm::dvec2(-1.0);
}

void check_options(const BenchOptions& options) {
  if (!(options.edited >= 0.0 && options.edited <= 1.0)) {
    throw HostError(exit_bad_input, "--edited " + std::to_string(options.edited) +
                                        ": must be a fraction of the vertices in [0, 1]");
  }
  if (options.layers < 1 || options.layers > 64) {
    throw HostError(exit_bad_input,
                    "--layers " + std::to_string(options.layers) + ": must be 1..64");
  }
  if (options.relax != -1 && (options.relax < 0 || options.relax > 1000)) {
    throw HostError(exit_bad_input, "--relax " + std::to_string(options.relax) +
                                        ": must be a number of iterations in 0..1000");
  }
  if (options.threads < 0 || options.threads > 1024) {
    throw HostError(exit_bad_input, "--threads " + std::to_string(options.threads) +
                                        ": must be 1..1024 (0: every CPU)");
  }
  if (options.passes < 1 || options.passes > 1000) {
    throw HostError(exit_bad_input,
                    "--passes " + std::to_string(options.passes) + ": must be 1..1000");
  }
  if (!std::isfinite(options.fps) || options.fps <= 0.0) {
    throw HostError(exit_bad_input, "--fps: must be a positive number");
  }
}

// The key frames of the synthetic layer: up to four, spread over the range.
std::vector<int32_t> key_frames(const FrameRange& range) {
  std::vector<int32_t> frames;
  for (int k = 0; k < 4; ++k) {
    const int64_t frame = range.first + (int64_t{range.last} - range.first) * k / 3;
    if (frames.empty() || frames.back() != frame)
      frames.push_back(static_cast<int32_t>(frame));
  }
  return frames;
}

// One run of the bench, in the order it measures: the scene, the bind, the synthetic layer, the
// frame loop (skin, evaluate, refit, pick), the strokes, the memory; then the report.
class BenchRun {
 public:
  BenchRun(const BenchOptions& options, const PluginApi& api) : o_(options), api_(api) {}

  void load_scene() {
    const Clock::time_point start = Clock::now();
    scene_.emplace(io::load_scene(o_.scene),
                   o_.animation.empty() ? std::nullopt : std::optional<std::string>(o_.animation),
                   o_.fps);
    load_ms_ = milliseconds_since(start);
    range_ = o_.frames.empty() ? scene_->default_range() : parse_frame_range(o_.frames);
    n_ = scene_->vertex_count();
    rest_bounds_ = bounds_of(scene_->scene().rest_positions);
    probe_ = central_vertex(scene_->scene().rest_positions, rest_bounds_);
    skinned_.resize(n_);
    displayed_.resize(n_);
  }

  void bind() {
    const std::string context = scene_->source();
    layer_.emplace(api_, scene_->mesh(), context + ": the plugin refuses the mesh");
    const Clock::time_point start = Clock::now();
    layer_->bind(scene_->scene(), context + ": the plugin cannot bind the mesh");
    bind_ms_ = milliseconds_since(start);
    layer_->check(api_.pa_layer_fallback_count(layer_->get(), &fallbacks_), "fallback count");
    layer_->check(api_.pa_layer_get_relax(layer_->get(), &relax_iterations_, &relax_strength_),
                  "relax");
    if (o_.relax >= 0) {
      relax_iterations_ = static_cast<uint32_t>(o_.relax);
      layer_->check(api_.pa_layer_set_relax(layer_->get(), relax_iterations_, relax_strength_),
                    "--relax");
    }
  }

  // The synthetic layers: each a connected region of --edited of the vertices, a smooth bump of
  // 2% of the mesh's size in another direction at each of up to four keys. One layer grows from
  // the central vertex; K layers from the vertices nearest K points spaced evenly along the
  // rest box's longest axis (centred apart), each on its own layer of the stack.
  void add_synthetic_keys() {
    const auto edited_count =
        static_cast<uint32_t>(std::llround(o_.edited * static_cast<double>(n_)));
    const auto layer_count = static_cast<uint32_t>(o_.layers);
    const EdgeGraph graph = edited_count > 0 ? edge_graph(scene_->scene()) : EdgeGraph{};
    for (uint32_t l = 0; l < layer_count; ++l) {
      if (l > 0) {
        const std::string name = "Layer " + std::to_string(l + 1);
        layer_->check(api_.pa_layer_stack_add(layer_->get(), name.c_str(), nullptr), "--layers");
      }
      if (edited_count > 0)
        add_region_keys(graph, layer_count == 1 ? probe_ : spaced_seed(l, layer_count),
                        edited_count);
    }
    key_count_ = 0;
    for (uint32_t l = 0; l < layer_count; ++l) {
      uint32_t keys = 0;
      layer_->check(api_.pa_layer_stack_info(layer_->get(), l, &keys, nullptr, nullptr),
                    "key count");
      key_count_ += keys;
    }
  }

  // The vertex nearest the point (l + 0.5) / count of the way along the rest box's longest axis
  // (through the box's centre).
  uint32_t spaced_seed(uint32_t l, uint32_t count) const {
    const glm::dvec3 size = rest_bounds_.high - rest_bounds_.low;
    const int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
    glm::dvec3 target = rest_bounds_.centre();
    target[axis] = rest_bounds_.low[axis] + (l + 0.5) / count * size[axis];
    const std::vector<Vec3>& rest = scene_->scene().rest_positions;
    uint32_t best = 0;
    double best_distance = std::numeric_limits<double>::max();
    for (uint32_t v = 0; v < rest.size(); ++v) {
      const double distance = glm::length(glm::dvec3(rest[v]) - target);
      if (distance < best_distance) {
        best = v;
        best_distance = distance;
      }
    }
    return best;
  }

  // The keys of one synthetic layer (the current one): the region grown from `seed`.
  void add_region_keys(const EdgeGraph& graph, uint32_t seed, uint32_t edited_count) {
    const EditedRegion region = grow_region(graph, n_, seed, edited_count);
    std::vector<uint32_t> order(region.vertices.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(),
              [&](uint32_t a, uint32_t b) { return region.vertices[a] < region.vertices[b]; });
    std::vector<uint32_t> vertices(order.size());
    for (size_t i = 0; i < order.size(); ++i)
      vertices[i] = region.vertices[order[i]];
    const auto count = static_cast<uint32_t>(vertices.size());
    edited_vertices_ += count;
    const std::vector<int32_t> keys = key_frames(range_);
    const double amplitude = 0.02 * rest_bounds_.diagonal();
    for (size_t k = 0; k < keys.size(); ++k) {
      scene_->skin_into(keys[k], skinned_);
      const glm::dvec3 direction = glm::normalize(
          glm::dvec3(k % 4 == 0 ? 1.0 : 0.3, k % 4 == 1 ? 1.0 : 0.2, k % 4 >= 2 ? 1.0 : 0.1));
      std::vector<Vec3> moved(vertices.size());
      for (size_t i = 0; i < order.size(); ++i) {
        const double t = region.max_depth == 0
                             ? 0.0
                             : static_cast<double>(region.depth[order[i]]) / region.max_depth;
        const double bump = amplitude * (1.0 - t * t) * (k % 2 == 0 ? 1.0 : -0.5);
        moved[i] = Vec3(glm::dvec3(skinned_[vertices[i]]) + bump * direction);
      }
      const Clock::time_point start = Clock::now();
      layer_->check(api_.pa_layer_set_displayed(layer_->get(), keys[k], const_floats(skinned_),
                                                count, vertices.data(), const_floats(moved)),
                    "synthetic key");
      edit_samples_.push_back(milliseconds_since(start));
    }
  }

  // The frame loop: skin, evaluate, refit (the first set_mesh builds the BVH), one pick; the
  // checksum covers the first pass's displayed positions.
  void frame_loop() {
    picker_.emplace(api_, scene_->mesh(), scene_->source() + ": the plugin refuses the mesh");
    bool built = false;
    for (int64_t pass = 0; pass < o_.passes; ++pass) {
      for (int32_t frame = range_.first; frame <= range_.last; ++frame) {
        Clock::time_point start = Clock::now();
        scene_->skin_into(frame, skinned_);
        skin_samples_.push_back(milliseconds_since(start));

        start = Clock::now();
        layer_->evaluate(frame, skinned_, displayed_, "evaluate");
        evaluate_samples_.push_back(milliseconds_since(start));
        if (pass == 0)
          checksum_.add(displayed_);

        const glm::dvec2 pixel = aim_at(*picker_, camera_for(rest_bounds_, bounds_of(displayed_)),
                                        glm::dvec3(displayed_[probe_]));
        start = Clock::now();
        picker_->check(api_.pa_picker_set_mesh(picker_->get(), const_floats(displayed_),
                                               const_floats(skinned_)),
                       "refit");
        if (built) {
          refit_samples_.push_back(milliseconds_since(start));
        } else {
          build_ms_ = milliseconds_since(start);
          built = true;
        }

        int hit = 0;
        pa_surface_point point{};
        start = Clock::now();
        picker_->check(api_.pa_picker_pick(picker_->get(), pixel[0], pixel[1], &hit, &point),
                       "pick");
        pick_samples_.push_back(1000.0 * milliseconds_since(start));
        pick_hits_ += hit != 0 ? 1u : 0u;
      }
    }
  }

  // Strokes: a move stroke at the probe's pixel (press, a 20-pixel drag, release, commit into
  // the layer) on up to 20 frames of the range, each undone afterwards so the layer stays as is.
  void strokes() {
    frame_count_ = range_.count();
    const uint32_t stroke_frames = std::min<uint32_t>(frame_count_, 20);
    picker_->check(api_.pa_picker_set_brush(picker_->get(), PA_TOOL_MOVE,
                                            0.05 * rest_bounds_.diagonal(), 1.0, PA_FALLOFF_SMOOTH),
                   "brush");
    for (uint32_t s = 0; s < stroke_frames; ++s) {
      const auto frame =
          static_cast<int32_t>(range_.first + int64_t{s} * frame_count_ / stroke_frames);
      scene_->skin_into(frame, skinned_);
      layer_->evaluate(frame, skinned_, displayed_, "evaluate");
      const glm::dvec2 pixel = aim_at(*picker_, camera_for(rest_bounds_, bounds_of(displayed_)),
                                      glm::dvec3(displayed_[probe_]));
      picker_->check(
          api_.pa_picker_set_mesh(picker_->get(), const_floats(displayed_), const_floats(skinned_)),
          "refit");
      int hit = 0;
      pa_surface_point point{};
      const Clock::time_point start = Clock::now();
      picker_->check(api_.pa_picker_press(picker_->get(), pixel[0], pixel[1], &hit, &point),
                     "press");
      if (hit == 0)
        continue;  // the probe is not on screen at this frame
      picker_->check(api_.pa_picker_drag(picker_->get(), pixel[0] + 10.0, pixel[1]), "drag");
      picker_->check(api_.pa_picker_release(picker_->get(), pixel[0] + 20.0, pixel[1]), "release");
      layer_->check(
          api_.pa_layer_apply_stroke(layer_->get(), picker_->get(), frame, const_floats(skinned_)),
          "stroke");
      stroke_samples_.push_back(milliseconds_since(start));
      layer_->check(api_.pa_layer_undo(layer_->get()), "undo");
    }
  }

  void read_memory() {
    layer_->check(api_.pa_layer_memory(layer_->get(), &bind_bytes_, &scratch_bytes_, &key_bytes_,
                                       &history_bytes_),
                  "memory");
  }

  // The measurements as one JSON object (docs/performance.md lists the fields).
  nlohmann::ordered_json json() const;
  // The same for people, one line a measurement.
  void print() const;

 private:
  double per_vertex() const { return n_ == 0 ? 0.0 : 1.0 / static_cast<double>(n_); }

  const BenchOptions& o_;
  const PluginApi& api_;
  std::optional<AnimatedScene> scene_;
  std::optional<LayerHandle> layer_;
  std::optional<PickerHandle> picker_;
  FrameRange range_{};
  uint32_t n_ = 0, probe_ = 0;
  Bounds rest_bounds_;
  std::vector<Vec3> skinned_, displayed_;
  double load_ms_ = 0.0, bind_ms_ = 0.0, build_ms_ = 0.0;
  uint32_t fallbacks_ = 0, relax_iterations_ = 0, edited_vertices_ = 0, key_count_ = 0;
  uint32_t pick_hits_ = 0, frame_count_ = 0;
  float relax_strength_ = 0.0f;
  std::vector<double> edit_samples_, skin_samples_, evaluate_samples_, refit_samples_,
      pick_samples_, stroke_samples_;
  Checksum checksum_;
  uint64_t bind_bytes_ = 0, scratch_bytes_ = 0, key_bytes_ = 0, history_bytes_ = 0;
};

nlohmann::ordered_json BenchRun::json() const {
  const Summary skin = summarise(skin_samples_);
  const Summary evaluate = summarise(evaluate_samples_);
  const Summary refit = summarise(refit_samples_);
  const Summary pick = summarise(pick_samples_);
  const Summary stroke = summarise(stroke_samples_);
  const Summary edit = summarise(edit_samples_);
  nlohmann::ordered_json doc;
  doc["scene"] = o_.scene;
  doc["vertices"] = n_;
  doc["triangles"] = scene_->scene().triangle_count;
  doc["layers"] = o_.layers;
  doc["edited_vertices"] = edited_vertices_;
  doc["keys"] = key_count_;
  doc["relax_iterations"] = relax_iterations_;
  doc["relax_strength"] = relax_strength_;
  doc["threads"] = api_.pa_thread_count();
  doc["frames"] = frame_count_;
  doc["passes"] = o_.passes;
  doc["load_ms"] = load_ms_;
  doc["bind_ms"] = bind_ms_;
  doc["fallback_vertices"] = fallbacks_;
  doc["edit_median_ms"] = edit.median;
  doc["skin_median_ms"] = skin.median;
  doc["skin_p90_ms"] = skin.p90;
  doc["evaluate_median_ms"] = evaluate.median;
  doc["evaluate_p90_ms"] = evaluate.p90;
  doc["evaluate_samples"] = evaluate.count;
  doc["bvh_build_ms"] = build_ms_;
  doc["refit_median_ms"] = refit.median;
  doc["refit_p90_ms"] = refit.p90;
  doc["pick_median_us"] = pick.median;
  doc["pick_p90_us"] = pick.p90;
  doc["pick_hits"] = pick_hits_;
  doc["stroke_median_ms"] = stroke.median;
  doc["stroke_p90_ms"] = stroke.p90;
  doc["strokes"] = stroke.count;
  doc["bind_bytes_per_vertex"] = static_cast<double>(bind_bytes_) * per_vertex();
  doc["scratch_bytes_per_vertex"] = static_cast<double>(scratch_bytes_) * per_vertex();
  doc["key_bytes"] = key_bytes_;
  doc["history_bytes"] = history_bytes_;
  doc["peak_rss_mb"] = peak_rss_mb();
  doc["displayed_checksum"] = checksum_.hex();
  return doc;
}

void BenchRun::print() const {
  const Summary skin = summarise(skin_samples_);
  const Summary evaluate = summarise(evaluate_samples_);
  const Summary refit = summarise(refit_samples_);
  const Summary pick = summarise(pick_samples_);
  const Summary stroke = summarise(stroke_samples_);
  std::printf("scene          %s\n", o_.scene.c_str());
  std::printf(
      "mesh           %u vertices, %u triangles; %u edited vertices, %u keys in %lld layers\n", n_,
      scene_->scene().triangle_count, edited_vertices_, key_count_,
      static_cast<long long>(o_.layers));
  std::printf("settings       %u relax iterations (strength %g), %u threads, %u frames x %lld\n",
              relax_iterations_, static_cast<double>(relax_strength_), api_.pa_thread_count(),
              frame_count_, static_cast<long long>(o_.passes));
  std::printf("bind           %10.3f ms\n", bind_ms_);
  std::printf("skinning       %10.3f ms median  %10.3f ms p90\n", skin.median, skin.p90);
  std::printf("evaluate       %10.3f ms median  %10.3f ms p90\n", evaluate.median, evaluate.p90);
  std::printf("bvh refit      %10.3f ms median  %10.3f ms p90  (build %.3f ms)\n", refit.median,
              refit.p90, build_ms_);
  std::printf("pick           %10.3f us median  %10.3f us p90  (%u of %zu hit)\n", pick.median,
              pick.p90, pick_hits_, pick.count);
  std::printf("stroke         %10.3f ms median  %10.3f ms p90  (%zu strokes)\n", stroke.median,
              stroke.p90, stroke.count);
  std::printf(
      "memory         %.1f B/vertex bind, %.1f B/vertex scratch, %llu B keys; peak RSS "
      "%.1f MB\n",
      static_cast<double>(bind_bytes_) * per_vertex(),
      static_cast<double>(scratch_bytes_) * per_vertex(),
      static_cast<unsigned long long>(key_bytes_), peak_rss_mb());
  std::printf("checksum       %s\n", checksum_.hex().c_str());
}

}  // namespace

BenchCommand::BenchCommand(CLI::App& app) {
  command_ = app.add_subcommand("bench", "time bind, skinning, evaluation, refit, pick and stroke");
  BenchOptions& o = options_;
  command_->add_option("scene", o.scene, "glTF (.gltf/.glb), OBJ or PLY scene")->required();
  command_->add_option("--frames", o.frames, "frame range A:B (default: the whole animation)");
  command_->add_option("--animation", o.animation, "animation index or name (default 0)");
  command_->add_option("--fps", o.fps, "frames per second: frame f is at time f/fps")
      ->default_val(24.0);
  command_->add_option("--relax", o.relax, "relax iterations (default: the layer's default)");
  command_
      ->add_option("--edited", o.edited,
                   "fraction of the vertices each synthetic layer offsets (0: no keys)")
      ->default_val(1.0);
  command_
      ->add_option("--layers", o.layers,
                   "synthetic layers of --edited each, their regions centred apart")
      ->default_val(1);
  command_->add_option("--threads", o.threads, "threads of the plugin (default: every CPU)");
  command_->add_option("--passes", o.passes, "times the frame range is replayed")->default_val(1);
  command_->add_flag("--json", o.json, "print one JSON object");
}

int BenchCommand::run(const GlobalOptions& global) const {
  check_options(options_);
  const Plugin plugin = open_plugin(global);
  const PluginApi& api = plugin.api();
  if (options_.threads > 0 &&
      api.pa_set_thread_count(static_cast<uint32_t>(options_.threads)) != PA_OK) {
    throw HostError(exit_bad_input, std::string("--threads: ") + api.pa_last_error());
  }
  BenchRun bench(options_, api);
  bench.load_scene();
  bench.bind();
  bench.add_synthetic_keys();
  bench.frame_loop();
  bench.strokes();
  bench.read_memory();
  if (options_.json)
    std::cout << bench.json().dump() << '\n';
  else
    bench.print();
  return exit_ok;
}

}  // namespace pa::host
