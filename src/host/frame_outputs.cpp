// Evaluating a frame range and writing PC2/MDD/OBJ outputs atomically.
#include "frame_outputs.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <system_error>
#include <vector>

#include "host_error.hpp"
#include "progress.hpp"

namespace pa::host {

namespace fs = std::filesystem;

namespace {

void check_file_output(const char* option, const fs::path& path) {
  std::error_code error;
  if (fs::is_directory(path, error)) {
    throw HostError(exit_bad_input, std::string(option) + " " + path.string() + ": is a folder");
  }
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(parent, error)) {
    throw HostError(exit_bad_input, std::string(option) + " " + path.string() + ": folder " +
                                        parent.string() + " does not exist");
  }
}

}  // namespace

void check_output_paths(const OutputPaths& outputs, const std::optional<fs::path>& keys) {
  if (outputs.pc2)
    check_file_output("--pc2", *outputs.pc2);
  if (outputs.mdd)
    check_file_output("--mdd", *outputs.mdd);
  if (keys)
    check_file_output("--keys", *keys);
  if (outputs.obj_dir) {
    std::error_code error;
    const fs::path& dir = *outputs.obj_dir;
    if (fs::exists(dir, error) && !fs::is_directory(dir, error)) {
      throw HostError(exit_bad_input, "--obj-dir " + dir.string() + ": is not a folder");
    }
    const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
    if (!fs::is_directory(dir, error) && !fs::is_directory(parent, error)) {
      throw HostError(exit_bad_input, "--obj-dir " + dir.string() + ": folder " + parent.string() +
                                          " does not exist");
    }
  }
}

fs::path obj_file_name(int32_t frame) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.obj", static_cast<int>(frame));
  return name;
}

uint32_t write_frames(const AnimatedScene& scene, const LayerHandle& layer, FrameRange range,
                      const OutputPaths& outputs, bool show_progress, io::AtomicBatch& batch) {
  if (!outputs.any_frames())
    return 0;
  const uint32_t n = scene.vertex_count();
  // Outputs are held in memory until every frame is done (whole or not at all), so a range that
  // would need more than the documented limit is refused before any work (docs/cli.md).
  const uint64_t copies = ((outputs.pc2 || outputs.mdd) ? 1u : 0u) + (outputs.obj_dir ? 1u : 0u);
  const uint64_t bytes = copies * uint64_t{range.count()} * n * sizeof(Vec3);
  if (bytes > max_output_bytes) {
    throw HostError(exit_bad_input,
                    scene.source() + ": " + std::to_string(range.count()) + " frames of " +
                        std::to_string(n) + " vertices need " + std::to_string(bytes >> 20) +
                        " MiB of output, more than the limit of " +
                        std::to_string(max_output_bytes >> 20) +
                        " MiB; write a shorter range with --frames A:B (one job per range)");
  }
  std::optional<io::CacheWriter> cache;
  if (outputs.pc2 || outputs.mdd)
    cache.emplace(n, range.first, scene.fps());
  std::vector<std::vector<Vec3>> obj_frames;

  std::vector<Vec3> skinned(n);
  std::vector<Vec3> displayed(n);
  // One bar for evaluating and, with --obj-dir, for writing the OBJ files (the slow part).
  Progress progress("frames", uint64_t{range.count()} * (outputs.obj_dir ? 2 : 1), show_progress);
  for (int64_t f = range.first; f <= range.last; ++f) {
    const auto frame = static_cast<int32_t>(f);
    scene.skin_into(frame, skinned);
    scene.evaluate_layer(layer, frame, skinned, displayed, "frame " + std::to_string(frame));
    if (cache)
      cache->add_frame(displayed);
    if (outputs.obj_dir)
      obj_frames.push_back(displayed);
    progress.advance();
  }

  // Every frame is done: only now does anything reach the disk.
  const auto write = [&batch](const fs::path& path, const std::vector<char>& bytes) {
    batch.stage(path, bytes);
  };
  if (outputs.pc2)
    write(*outputs.pc2, cache->pc2_bytes());
  if (outputs.mdd)
    write(*outputs.mdd, cache->mdd_bytes());
  if (outputs.obj_dir) {
    fs::create_directories(*outputs.obj_dir);
    const io::Scene& s = scene.scene();
    for (uint32_t i = 0; i < obj_frames.size(); ++i) {
      write(*outputs.obj_dir / obj_file_name(range.first + static_cast<int32_t>(i)),
            io::obj_bytes(obj_frames[i], s.polygon_sizes, s.polygon_indices));
      progress.advance();
    }
  }
  progress.finish();
  return range.count();
}

}  // namespace pa::host
