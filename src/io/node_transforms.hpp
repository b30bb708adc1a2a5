// Node hierarchy evaluation in double precision (private to src/io; the public
// node_world_transforms rounds this to float).
#pragma once

#include <optional>
#include <vector>

#include <glm/mat4x4.hpp>

#include <pointanim/io.hpp>

namespace pa::io::detail {

// World transforms of every node at `time` of `animation` (nullopt: rest pose), in double.
std::vector<glm::dmat4> node_world_transforms_double(const Scene& scene,
                                                     std::optional<uint32_t> animation,
                                                     double time);

}  // namespace pa::io::detail
