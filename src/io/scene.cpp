// load_scene: picks the loader from the file's extension.
#include <algorithm>
#include <cctype>
#include <string>

#include "scene_loaders.hpp"

namespace pa::io {

Scene load_scene(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".gltf" || extension == ".glb")
    return detail::load_gltf(path);
  if (extension == ".obj")
    return detail::load_obj(path);
  if (extension == ".ply")
    return detail::load_ply(path);
  throw InputError(path.string() + ": unsupported scene kind '" + extension +
                   "' (expected .gltf, .glb, .obj or .ply)");
}

}  // namespace pa::io
