// info, replay, bake and --version.
#include "commands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pointanim/io.hpp>

#include "animated_scene.hpp"
#include "host_error.hpp"
#include "plugin_handles.hpp"
#include "plugin_loader.hpp"
#include "replay.hpp"

#ifndef PA_HOST_VERSION
#define PA_HOST_VERSION "unknown"
#endif

namespace pa::host {

namespace fs = std::filesystem;

namespace {

uint32_t joint_count(const io::Scene& scene) {
  return scene.skin ? static_cast<uint32_t>(scene.skin->joints.size()) : 0u;
}

// The frames to write: --frames, or the spec's default range of the chosen animation.
FrameRange frame_range(const AnimatedScene& scene, const RunOptions& run) {
  if (run.frames)
    return parse_frame_range(*run.frames);
  const FrameRange range = scene.default_range();
  if (int64_t{range.last} - range.first + 1 > max_frame_count) {
    throw HostError(exit_bad_input, scene.source() + ": the animation is longer than " +
                                        std::to_string(max_frame_count) +
                                        " frames; choose a range with --frames A:B");
  }
  return range;
}

// Every run's layer is bound to the scene's rest positions (mesh space, the glTF POSITION
// data): the anchors are barycentric, so the world-space skinned frames can use them.
// Degenerate geometry is not an error, but what fell back is reported (unless --quiet).
void bind_to_rest(const GlobalOptions& global, const PluginApi& api, LayerHandle& layer,
                  const AnimatedScene& scene) {
  layer.bind(scene.scene(), scene.source() + ": the plugin cannot bind the mesh");
  uint32_t fallbacks = 0;
  layer.check(api.pa_layer_fallback_count(layer.get(), &fallbacks), "fallback count");
  if (fallbacks != 0 && !global.quiet) {
    std::cerr << "pointanim: warning: " << scene.source() << ": " << fallbacks
              << " vertices use a fallback tangent frame (isolated or degenerate 1-ring)\n";
  }
}

std::string refused_mesh(const AnimatedScene& scene) {
  return scene.source() + ": the plugin refuses the mesh";
}

// What the loader repaired or ignored (never an error): printed as warnings unless --quiet.
void warn_scene_notes(const GlobalOptions& global, const io::Scene& scene) {
  if (global.quiet)
    return;
  for (const std::string& note : scene.notes) {
    std::cerr << "pointanim: warning: " << scene.source << ": " << note << '\n';
  }
}

void print_summary(const GlobalOptions& global, const std::string& line) {
  if (!global.quiet)
    std::cout << line << '\n';
}

// One key of a pose layer: the frame it was made at and its pose, per driver the angle of its
// rotation from rest in degrees.
struct PoseKeyRow {
  int32_t frame = 0;
  std::vector<double> degrees;
};

// One layer of a stack as `info` lists it.
struct LayerRow {
  std::string name;
  uint32_t keys = 0, weight_keys = 0, masked = 0;
  int mute = 0, solo = 0, active = 0;
  std::vector<std::string> drivers;  // empty: time-driven
  double pose_radius = 0.0;
  std::vector<PoseKeyRow> pose_keys;
};

// The angle of a unit quaternion's rotation, in degrees (0..180).
double rotation_degrees(const float* xyzw) {
  const double w = std::min(1.0, std::abs(static_cast<double>(xyzw[3])));
  return 2.0 * std::acos(w) * 180.0 / M_PI;
}

// Layer `l`'s drivers, radius and key poses (pa_layer_key_pose reads the current layer: `l` is
// made current for the reading, then the current layer is put back).
void read_pose_layer(const PluginApi& api, const LayerHandle& layer, uint32_t l, LayerRow& row) {
  uint32_t drivers = 0;
  layer.check(api.pa_layer_stack_driver_count(layer.get(), l, &drivers), "layer drivers");
  if (drivers == 0)
    return;
  for (uint32_t d = 0; d < drivers; ++d) {
    const char* name = nullptr;
    layer.check(api.pa_layer_stack_driver_name(layer.get(), l, d, &name), "layer drivers");
    row.drivers.push_back(name);
  }
  layer.check(api.pa_layer_stack_pose_radius(layer.get(), l, &row.pose_radius), "pose radius");
  uint32_t current = 0;
  layer.check(api.pa_layer_stack_current(layer.get(), &current), "current layer");
  layer.check(api.pa_layer_stack_select(layer.get(), l), "select layer");
  std::vector<float> pose(4 * size_t{drivers});
  for (uint32_t k = 0; k < row.keys; ++k) {
    PoseKeyRow key;
    uint32_t entries = 0;
    layer.check(api.pa_layer_key_info(layer.get(), k, &key.frame, &entries), "key info");
    layer.check(api.pa_layer_key_pose(layer.get(), k, pose.data()), "key pose");
    for (uint32_t d = 0; d < drivers; ++d)
      key.degrees.push_back(rotation_degrees(pose.data() + 4 * size_t{d}));
    row.pose_keys.push_back(std::move(key));
  }
  layer.check(api.pa_layer_stack_select(layer.get(), current), "select layer");
}

std::vector<LayerRow> layer_rows(const Plugin& plugin, const LayerHandle& layer) {
  const PluginApi& api = plugin.api();
  uint32_t count = 0;
  layer.check(api.pa_layer_stack_count(layer.get(), &count), "layer count");
  std::vector<LayerRow> rows(count);
  for (uint32_t l = 0; l < count; ++l) {
    const char* name = nullptr;
    layer.check(api.pa_layer_stack_name(layer.get(), l, &name), "layer name");
    rows[l].name = name;
    layer.check(api.pa_layer_stack_info(layer.get(), l, &rows[l].keys, &rows[l].weight_keys,
                                        &rows[l].masked),
                "layer info");
    layer.check(
        api.pa_layer_stack_flags(layer.get(), l, &rows[l].mute, &rows[l].solo, &rows[l].active),
        "layer flags");
    read_pose_layer(api, layer, l, rows[l]);
  }
  return rows;
}

// "3 keys", or for a stack of several layers "5 keys in 2 layers".
std::string key_summary(const Plugin& plugin, const LayerHandle& layer) {
  const std::vector<LayerRow> rows = layer_rows(plugin, layer);
  uint32_t keys = 0;
  for (const LayerRow& row : rows)
    keys += row.keys;
  std::string text = std::to_string(keys) + (keys == 1 ? " key" : " keys");
  if (rows.size() > 1)
    text += " in " + std::to_string(rows.size()) + " layers";
  return text;
}

std::string frames_summary(uint32_t written, FrameRange range) {
  if (written == 0)
    return "no frame output requested";
  return "wrote " + std::to_string(written) + " frames (" + std::to_string(range.first) + ".." +
         std::to_string(range.last) + ")";
}

}  // namespace

Plugin open_plugin(const GlobalOptions& global) {
  try {
    return Plugin::open(global.plugin.value_or(default_plugin_path()));
  } catch (const PluginError& e) {
    throw HostError(exit_bad_input, e.what());
  }
}

int run_info(const GlobalOptions& global, const fs::path& scene_path,
             const std::optional<fs::path>& stack, double fps, bool json) {
  const io::Scene scene = io::load_scene(scene_path);
  std::vector<LayerRow> layers;
  if (stack) {
    const Plugin plugin = open_plugin(global);
    const AnimatedScene animated(io::Scene(scene), std::nullopt, fps);
    LayerHandle layer(plugin.api(), animated.mesh(), refused_mesh(animated));
    layer.load_file(stack->string(), animated.source());
    layers = layer_rows(plugin, layer);
  }
  struct AnimationRow {
    uint32_t index;
    std::string name;
    double start, duration;
    int32_t last_frame;
  };
  std::vector<AnimationRow> rows;
  for (uint32_t i = 0; i < scene.animations.size(); ++i) {
    const io::Animation& a = scene.animations[i];
    rows.push_back({i, a.name, a.start_time, a.end_time, io::last_frame(scene, i, fps)});
  }

  if (json) {
    nlohmann::ordered_json doc;
    doc["scene"] = scene_path.string();
    doc["vertices"] = scene.vertex_count;
    doc["triangles"] = scene.triangle_count;
    doc["polygons"] = scene.polygon_sizes.size();
    doc["joints"] = joint_count(scene);
    doc["influences"] = scene.influences;
    doc["skinned"] = !scene.is_static();
    doc["unweighted_vertices"] = scene.unweighted_vertices;
    doc["notes"] = scene.notes;
    doc["fps"] = fps;
    doc["animations"] = nlohmann::ordered_json::array();
    for (const AnimationRow& row : rows) {
      doc["animations"].push_back({{"index", row.index},
                                   {"name", row.name},
                                   {"start", row.start},
                                   {"duration", row.duration},
                                   {"frames", row.last_frame + 1},
                                   {"last_frame", row.last_frame}});
    }
    if (stack) {
      doc["stack"] = stack->string();
      doc["layers"] = nlohmann::ordered_json::array();
      for (const LayerRow& row : layers) {
        doc["layers"].push_back({{"name", row.name},
                                 {"keys", row.keys},
                                 {"weight_keys", row.weight_keys},
                                 {"masked_vertices", row.masked},
                                 {"mute", row.mute != 0},
                                 {"solo", row.solo != 0},
                                 {"active", row.active != 0}});
        nlohmann::ordered_json& entry = doc["layers"].back();
        entry["driver"] = row.drivers.empty() ? "time" : "pose";
        if (!row.drivers.empty()) {
          entry["drivers"] = row.drivers;
          entry["pose_radius"] = row.pose_radius;
          entry["pose_keys"] = nlohmann::ordered_json::array();
          for (const PoseKeyRow& key : row.pose_keys)
            entry["pose_keys"].push_back({{"frame", key.frame}, {"degrees", key.degrees}});
        }
      }
    }
    std::cout << doc.dump(2) << '\n';
    return exit_ok;
  }

  std::printf("scene       %s\n", scene_path.string().c_str());
  std::printf("vertices    %u\n", scene.vertex_count);
  std::printf("triangles   %u", scene.triangle_count);
  if (scene.polygon_sizes.size() != scene.triangle_count) {
    std::printf(" (%zu polygons)", scene.polygon_sizes.size());
  }
  std::printf("\njoints      %u%s\n", joint_count(scene),
              scene.is_static() ? " (static mesh)" : "");
  std::printf("animations  %zu", rows.size());
  if (rows.empty()) {
    std::printf(" (every frame is the rest pose)\n");
  } else {
    std::printf(" (frames at %g fps)\n", fps);
  }
  for (const AnimationRow& row : rows) {
    std::printf("  %2u  %-24s %8.3f s  %6d frames (0..%d)", row.index,
                row.name.empty() ? "(unnamed)" : row.name.c_str(), row.duration, row.last_frame + 1,
                row.last_frame);
    if (row.start != 0.0)
      std::printf("  first key at %.4f s", row.start);
    std::printf("\n");
  }
  if (scene.unweighted_vertices != 0) {
    std::printf("unweighted  %u vertices (bound to the first joint)\n", scene.unweighted_vertices);
  }
  for (const std::string& note : scene.notes)
    std::printf("note        %s\n", note.c_str());
  if (stack) {
    std::printf("stack       %s: %zu %s, bottom to top\n", stack->string().c_str(), layers.size(),
                layers.size() == 1 ? "layer" : "layers");
    for (size_t l = 0; l < layers.size(); ++l) {
      const LayerRow& row = layers[l];
      std::printf("  %2zu  %-24s %5u keys  %4u weight keys  %7u masked vertices%s%s%s\n", l,
                  row.name.c_str(), row.keys, row.weight_keys, row.masked,
                  row.mute ? "  muted" : "", row.solo ? "  solo" : "",
                  row.active ? "" : "  (inactive)");
      if (row.drivers.empty())
        continue;
      std::string drivers;
      for (const std::string& name : row.drivers)
        drivers += (drivers.empty() ? "" : ", ") + name;
      std::printf("      pose-driven by %s, radius %g rad\n", drivers.c_str(), row.pose_radius);
      for (const PoseKeyRow& key : row.pose_keys) {
        std::printf("      key made at frame %d:", key.frame);
        for (size_t d = 0; d < key.degrees.size(); ++d)
          std::printf("%s %s %.1f deg", d == 0 ? "" : ",", row.drivers[d].c_str(), key.degrees[d]);
        std::printf("\n");
      }
    }
  }
  return exit_ok;
}

int run_replay(const GlobalOptions& global, const RunOptions& run, const fs::path& session_path,
               const std::optional<fs::path>& keys_out) {
  check_output_paths(run.outputs, keys_out);
  const Plugin plugin = open_plugin(global);
  AnimatedScene scene(io::load_scene(run.scene), run.animation, run.fps);
  warn_scene_notes(global, scene.scene());
  const FrameRange range = frame_range(scene, run);
  const io::Session session = io::load_session(session_path);

  LayerHandle layer(plugin.api(), scene.mesh(), refused_mesh(scene));
  bind_to_rest(global, plugin.api(), layer, scene);
  PickerHandle picker(plugin.api(), scene.mesh(), refused_mesh(scene));
  const WarningSink warn = [&](const std::string& message) {
    if (!global.quiet)
      std::cerr << "pointanim: warning: " << message << '\n';
  };
  const ReplayCounts counts =
      replay_session(session, session_path.string(), scene, plugin.api(), layer, picker, warn);

  io::AtomicBatch batch;
  const uint32_t written = write_frames(scene, layer, range, run.outputs, !global.quiet, batch);
  if (keys_out) {
    char* data = nullptr;
    size_t size = 0;
    const pa_status status = plugin.api().pa_layer_save_memory(layer.get(), &data, &size);
    if (status != PA_OK) {
      const char* reason = plugin.api().pa_layer_last_error(layer.get());
      throw HostError(exit_failure, keys_out->string() + ": cannot save the layer: " +
                                        (reason != nullptr ? reason : status_name(status)));
    }
    const std::vector<char> bytes(data, data + size);
    plugin.api().pa_free(data);
    batch.stage(*keys_out, bytes);
  }
  batch.commit();
  print_summary(global, "replayed " + std::to_string(counts.events) + " events (" +
                            std::to_string(counts.strokes) + " strokes, " +
                            std::to_string(counts.ignored_strokes) + " ignored), " +
                            key_summary(plugin, layer) + "; " + frames_summary(written, range));
  return exit_ok;
}

int run_bake(const GlobalOptions& global, const RunOptions& run, const fs::path& keys) {
  check_output_paths(run.outputs, std::nullopt);
  const Plugin plugin = open_plugin(global);
  const AnimatedScene scene(io::load_scene(run.scene), run.animation, run.fps);
  warn_scene_notes(global, scene.scene());
  const FrameRange range = frame_range(scene, run);

  LayerHandle layer(plugin.api(), scene.mesh(), refused_mesh(scene));
  bind_to_rest(global, plugin.api(), layer, scene);
  layer.load_file(keys.string(), scene.source());
  io::AtomicBatch batch;
  const uint32_t written = write_frames(scene, layer, range, run.outputs, !global.quiet, batch);
  batch.commit();
  print_summary(global,
                "baked " + key_summary(plugin, layer) + "; " + frames_summary(written, range));
  return exit_ok;
}

int run_version(const GlobalOptions& global) {
  std::cout << "pointanim " << PA_HOST_VERSION << " (plugin ABI " << PA_ABI_VERSION << ")\n";
  try {
    const Plugin plugin = Plugin::open(global.plugin.value_or(default_plugin_path()));
    std::cout << "plugin " << plugin.path().string() << " " << plugin.version() << '\n';
  } catch (const PluginError& e) {
    std::cout << "plugin unavailable: " << e.what() << '\n';
  }
  return exit_ok;
}

}  // namespace pa::host
