// The one tinygltf load of a .gltf or .glb (pa::io, src/io/gltf_scene.cpp): the container and
// JSON checks and the messages naming the file are io's, for every module that reads the glTF
// document itself: io's scene loader, and the exporter, which writes the document back. Needs
// tinygltf on the include path (link TinyGLTF::TinyGLTF).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace pa::io {

// What becomes of images given by a URI (data or file); images in buffer views are never read.
enum class GltfImages {
  skip,          // not read: only geometry and animation matter (the scene loader)
  keep_encoded,  // their encoded bytes kept in Image::image, as_is (the exporter embeds them)
};

struct GltfModel {
  tinygltf::Model model;
  std::vector<std::string> notes;  // tinygltf's warnings and non-fatal errors, one line each
};

// Throws InputError naming the file and the place: not glTF (by content; a .glb that does not
// start with 'glTF'), a truncated or malformed GLB container, JSON nested too deep, larger than
// 4 GiB, or what tinygltf refuses.
GltfModel load_gltf_model(const std::filesystem::path& path, GltfImages images);

}  // namespace pa::io
