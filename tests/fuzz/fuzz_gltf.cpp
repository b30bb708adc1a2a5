// libFuzzer target: the glTF scene loader (pa::io::load_scene) on arbitrary bytes, written to a
// private temporary file (.glb when the bytes start with "glTF", .gltf otherwise) because the
// loader reads files (external buffers resolve against that folder). A scene that loads must be
// self-consistent (as many finite rest positions as vertices, indices in range) and is skinned
// at its rest pose and at one animation time, where every position must be finite: a check
// that traps, as the ctest replay of the corpus and libFuzzer both see (planted: skin() writing
// NaN into one vertex trapped on every skinned seed; the former target returned them unread).
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include <pointanim/io.hpp>

namespace {

namespace fs = std::filesystem;

const fs::path& work_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("pa_fuzz_gltf_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void require_finite(std::span<const glm::vec3> positions) {
  for (const glm::vec3& p : positions)
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const fs::path path = work_dir() / (binary ? "input.glb" : "input.gltf");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const pa::io::Scene scene = pa::io::load_scene(path);
    if (scene.rest_positions.size() != scene.vertex_count)
      __builtin_trap();
    require_finite(scene.rest_positions);
    for (uint32_t index : scene.polygon_indices)
      if (index >= scene.vertex_count)
        __builtin_trap();
    // Skinning a scene of millions of vertices is not what this target is for.
    if (scene.vertex_count > (1u << 16))
      return 0;
    std::vector<glm::vec3> out(scene.vertex_count);
    pa::io::skin(scene, std::nullopt, 0.0, out);
    require_finite(out);
    if (!scene.animations.empty()) {
      pa::io::skin(scene, 0u, 0.5 * scene.animations[0].end_time, out);
      require_finite(out);
    }
  } catch (const pa::io::InputError&) {
  }
  return 0;
}
