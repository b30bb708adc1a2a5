// `pointanim frames-report SCENE`: the plugin's frames over one clip, measured per joint region
// with the shared measurement of frames_report.hpp (the frame tests use the same code).
#include "frames_report_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>
#include <pointanim/io.hpp>

#include "animated_scene.hpp"
#include "frames_report.hpp"
#include "host_error.hpp"
#include "plugin_handles.hpp"
#include "plugin_loader.hpp"

namespace pa::host {

namespace {

// The offsets are keyed at the clip's first frame, as a sculptor fixing a rest pose would.
constexpr uint32_t key_frame = 0;

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

nlohmann::ordered_json worst_json(const Worst& worst, int32_t first_frame) {
  nlohmann::ordered_json doc;
  doc["degrees"] = worst.degrees;
  doc["vertex"] = worst.vertex;
  doc["frame"] = first_frame + static_cast<int32_t>(worst.frame);
  doc["offset"] = std::string(offset_directions()[worst.direction].name);
  return doc;
}

struct Row {
  std::string name;
  uint32_t vertices;
  Worst flip;
  Worst jump;
  Worst excess_jump;
};

void print_table(const std::vector<Row>& rows, int32_t first_frame) {
  size_t width = std::string("joint region").size();
  for (const Row& row : rows)
    width = std::max(width, row.name.size());
  const int name_width = static_cast<int>(width);
  std::printf("%-*s %8s  %6s %6s %5s  %6s %6s %5s  %6s %6s %5s\n", name_width, "joint region",
              "vertices", "flip", "vertex", "frame", "jump", "vertex", "frame", "excess", "vertex",
              "frame");
  auto cell = [first_frame](const Worst& worst) {
    char text[40];
    std::snprintf(text, sizeof text, "%6.1f %6u %5d", worst.degrees, worst.vertex,
                  first_frame + static_cast<int32_t>(worst.frame));
    return std::string(text);
  };
  for (const Row& row : rows) {
    std::printf("%-*s %8u  %s  %s  %s\n", name_width, row.name.c_str(), row.vertices,
                cell(row.flip).c_str(), cell(row.jump).c_str(), cell(row.excess_jump).c_str());
  }
}

}  // namespace

FramesReportCommand::FramesReportCommand(CLI::App& app) {
  command_ = app.add_subcommand(
      "frames-report", "per joint region, the worst flip and jump of offsets keyed at frame 0");
  command_->add_option("scene", scene_, "skinned glTF (.gltf/.glb) scene")->required();
  command_->add_option("--animation", animation_, "animation index or name (default 0)");
  command_->add_option("--fps", fps_, "frames per second: frame f is at time f/fps")
      ->default_val(24.0);
  command_->add_flag("--json", json_, "print one JSON object");
}

int FramesReportCommand::run(const GlobalOptions& global) const {
  if (!std::isfinite(fps_) || fps_ <= 0.0)
    throw HostError(exit_bad_input, "--fps " + format("%g", fps_) + ": must be a positive number");
  AnimatedScene animated(
      io::load_scene(scene_),
      command_->count("--animation") != 0 ? std::optional(animation_) : std::nullopt, fps_);
  const io::Scene& scene = animated.scene();
  if (scene.is_static()) {
    throw HostError(exit_bad_input, scene.source +
                                        ": the mesh has no skin; frames-report measures the "
                                        "joint regions of a skinned mesh");
  }
  const FrameRange range = animated.default_range();
  if (range.count() > 1'000'000) {
    throw HostError(exit_bad_input,
                    scene.source + ": the animation is longer than 1000000 frames at this --fps");
  }

  const Plugin plugin = open_plugin(global);
  const PluginApi& api = plugin.api();
  LayerHandle layer(api, animated.mesh(), scene.source + ": the plugin refuses the mesh");
  layer.bind(scene, scene.source + ": the plugin cannot bind the mesh");
  uint32_t fallbacks = 0;
  layer.check(api.pa_layer_fallback_count(layer.get(), &fallbacks), "fallback count");
  if (fallbacks != 0 && !global.quiet) {
    std::cerr << "pointanim: warning: " << scene.source << ": " << fallbacks
              << " vertices use a fallback tangent frame (isolated or degenerate 1-ring)\n";
  }

  std::vector<float> frame_floats(size_t{scene.vertex_count} * 9);
  const FrameSource source = [&](std::span<const Vec3> skinned, std::span<TangentFrame> out) {
    layer.check(api.pa_layer_frames(layer.get(), floats(skinned), frame_floats.data()),
                scene.source + ": frames");
    for (size_t v = 0; v < out.size(); ++v) {
      const float* f = frame_floats.data() + 9 * v;
      out[v] = TangentFrame{Vec3(f[0], f[1], f[2]), Vec3(f[3], f[4], f[5]), Vec3(f[6], f[7], f[8])};
    }
  };

  const SkinnedSequence poses(scene, animated.animation(), fps_, range.first, range.last);
  const std::vector<uint32_t> representative =
      weld_representatives(scene.rest_positions, skin_move_keys(scene));
  const uint32_t keys[] = {key_frame};
  const FrameMeasurement measurement = measure_frames(poses, source, representative, keys);

  // Consecutive frame pairs measured (every sample but those of the first frame).
  const uint64_t pairs =
      measurement.samples - uint64_t{measurement.vertex_count} * offset_direction_count;
  const std::vector<uint32_t> dominant = dominant_joints(scene);
  const auto joint_count = static_cast<uint32_t>(scene.skin->joints.size());
  const std::vector<RegionWorst> regions = worst_by_region(measurement, dominant, joint_count);
  std::vector<Row> rows;
  std::vector<uint32_t> row_joint;
  for (uint32_t j = 0; j < joint_count; ++j) {
    if (regions[j].vertices == 0)
      continue;  // a joint that dominates no vertex has no region
    rows.push_back(Row{joint_name(scene, j), regions[j].vertices, regions[j].flip, regions[j].jump,
                       regions[j].excess_jump});
    row_joint.push_back(j);
  }

  const std::optional<uint32_t> animation = animated.animation();
  const std::string animation_name = animation ? scene.animations[*animation].name : std::string();
  if (json_) {
    nlohmann::ordered_json doc;
    doc["scene"] = scene.source;
    if (animation) {
      doc["animation"] = {{"index", *animation}, {"name", animation_name}};
    } else {
      doc["animation"] = nullptr;
    }
    doc["fps"] = fps_;
    doc["first_frame"] = range.first;
    doc["last_frame"] = range.last;
    doc["key_frame"] = range.first + static_cast<int32_t>(key_frame);
    doc["offsets"] = nlohmann::ordered_json::array();
    for (const OffsetDirection& direction : offset_directions())
      doc["offsets"].push_back(std::string(direction.name));
    doc["limits"] = {{"flip_degrees", max_flip_degrees},
                     {"aim_flip_degrees", aim_flip_degrees},
                     {"jump_degrees", max_jump_degrees}};
    doc["regions"] = nlohmann::ordered_json::array();
    for (size_t r = 0; r < rows.size(); ++r) {
      nlohmann::ordered_json region;
      region["joint"] = row_joint[r];
      region["node"] = scene.skin->joints[row_joint[r]];
      region["name"] = rows[r].name;
      region["vertices"] = rows[r].vertices;
      region["flip"] = worst_json(rows[r].flip, range.first);
      region["jump"] = worst_json(rows[r].jump, range.first);
      region["excess_jump"] = worst_json(rows[r].excess_jump, range.first);
      doc["regions"].push_back(std::move(region));
    }
    nlohmann::ordered_json all;
    all["vertices"] = measurement.vertex_count;
    all["flip"] = worst_json(measurement.flip, range.first);
    all["jump"] = worst_json(measurement.jump, range.first);
    all["excess_jump"] = worst_json(measurement.excess_jump, range.first);
    all["samples"] = measurement.samples;
    all["frame_pairs"] = pairs;
    all["flips_over_limit"] = measurement.flips_over_limit;
    all["flips_over_aim"] = measurement.flips_over_aim;
    all["jumps_over_limit"] = measurement.jumps_over_limit;
    all["excess_jumps_over_limit"] = measurement.excess_jumps_over_limit;
    all["reference_turn_degrees"] = measurement.reference_turn.degrees;
    all["welded_vertices"] = measurement.welded_vertices;
    all["weld_gap"] = measurement.weld_gap;
    doc["all"] = std::move(all);
    std::cout << doc.dump() << '\n';
    return exit_ok;
  }

  const std::string clip =
      animation ? "animation " + std::to_string(*animation) + " \"" + animation_name + "\""
                : std::string("no animation (rest pose)");
  std::printf(
      "%s: %s, frames %d..%d at %g fps; unit offsets along z, x and the diagonal keyed "
      "at frame %d\n",
      scene.source.c_str(), clip.c_str(), range.first, range.last, fps_,
      range.first + static_cast<int32_t>(key_frame));
  rows.push_back(Row{"all", measurement.vertex_count, measurement.flip, measurement.jump,
                     measurement.excess_jump});
  print_table(rows, range.first);
  std::printf(
      "flips over %g deg: %llu of %llu samples (over %g: %llu); jumps over %g deg: %llu "
      "of %llu frame pairs, %llu beyond the skeleton's turn (which is at most %.1f deg "
      "per frame)\n",
      max_flip_degrees, static_cast<unsigned long long>(measurement.flips_over_limit),
      static_cast<unsigned long long>(measurement.samples), aim_flip_degrees,
      static_cast<unsigned long long>(measurement.flips_over_aim), max_jump_degrees,
      static_cast<unsigned long long>(measurement.jumps_over_limit),
      static_cast<unsigned long long>(pairs),
      static_cast<unsigned long long>(measurement.excess_jumps_over_limit),
      measurement.reference_turn.degrees);
  std::printf(
      "co-located vertices (same rest position and skin): %u; largest gap between their "
      "unit offsets: %.3g (0: they move as one; 2: opposite)\n",
      measurement.welded_vertices, measurement.weld_gap);
  return exit_ok;
}

}  // namespace pa::host
