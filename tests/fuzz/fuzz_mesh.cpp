// libFuzzer target: the OBJ and PLY readers (pa::io::load_scene by extension) on arbitrary
// bytes. The first byte picks the reader; the rest is the file, written to a private temporary
// file because the loaders read files. Refusal is InputError; a scene that loads must have
// in-range indices and finite positions.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <pointanim/io.hpp>

namespace {

namespace fs = std::filesystem;

const fs::path& work_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("pa_fuzz_mesh_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0)
    return 0;
  const fs::path path = work_dir() / ((data[0] & 1) != 0 ? "input.ply" : "input.obj");
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const pa::io::Scene scene = pa::io::load_scene(path);
    if (scene.rest_positions.size() != scene.vertex_count)
      __builtin_trap();
    for (const glm::vec3& p : scene.rest_positions)
      if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
        __builtin_trap();
    for (uint32_t index : scene.polygon_indices)
      if (index >= scene.vertex_count)
        __builtin_trap();
  } catch (const pa::io::InputError&) {
  }
  return 0;
}
