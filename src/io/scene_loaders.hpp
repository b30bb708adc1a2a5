// The per-format scene loaders behind pa::io::load_scene (private to src/io).
#pragma once

#include <filesystem>

#include <pointanim/io.hpp>

namespace pa::io::detail {

// .gltf (embedded or external buffers) or .glb; throws InputError naming the file and the place.
Scene load_gltf(const std::filesystem::path& path);
// Wavefront OBJ, v and f lines; polygons kept; throws InputError "FILE:LINE: ...".
Scene load_obj(const std::filesystem::path& path);
// Stanford PLY (ascii, binary little/big endian): vertex x y z and face vertex_indices; throws
// InputError "FILE:LINE: ..." (header, ASCII data) or "FILE: byte N: ..." (binary data).
Scene load_ply(const std::filesystem::path& path);

}  // namespace pa::io::detail
