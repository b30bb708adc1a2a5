// Welds and small pieces at bind (private to the module): which vertices are one surface point,
// and which pieces the relax leaves alone.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <pointanim/mesh.hpp>
#include <pointanim/tangent_space.hpp>

namespace pa::tangent_space::detail {

// Per vertex the lowest index of the vertices with bitwise the same rest position (+0 and -0
// alike) and, when keys are given, the same key.
std::vector<uint32_t> weld_representatives(std::span<const Vec3> rest,
                                           std::span<const uint64_t> keys);

// `topology` with every corner replaced by its representative (same polygons, same triangle
// order: triangle indices keep their meaning).
mesh::Topology welded_topology(const mesh::Topology& topology,
                               std::span<const uint32_t> representative);

// Empties the rings of the vertices of pieces (connected by edges) with fewer than
// small_piece_vertices vertices, so that the relax leaves them as they are; returns how many.
uint32_t unlink_small_pieces(mesh::Adjacency& adjacency);

}  // namespace pa::tangent_space::detail
