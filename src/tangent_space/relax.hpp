// Jacobi Laplacian relax of a private copy of the deformed positions (private to the module).
#pragma once

#include <span>

#include <pointanim/tangent_space.hpp>

namespace pa::tangent_space {

// Runs relax.iterations passes of p' = p + strength * (mean of 1-ring neighbours - p) from
// `deformed` through scratch.relaxed / relaxed_next (sized by the caller to one more element
// than there are vertices: the four-lane loads of the last vertex read into it) and returns the
// result; with 0 iterations, `deformed` itself. Vertices without neighbours stay fixed.
// The relaxed copy is stored relative to the deformed position of bind_data.origin_vertex (or of
// the first vertex with a finite position when that one is not finite): a local origin near the
// middle of the mesh, so a mesh far from the world origin keeps the precision of its edges.
// Callers only ever use differences of relaxed positions.
// With a region, pass p computes only the region's vertices of that pass (the result is valid
// on the region's last pass, the same bits as without a region); null means every vertex.
std::span<const Vec3> relax_positions(const BindData& bind_data, const RelaxSettings& relax,
                                      const Region* region, std::span<const Vec3> deformed,
                                      Scratch& scratch);

namespace detail {

// Whether the relax and the frames run two vertices per instruction (AVX2, simd_wide.hpp) where
// they can. Both forms give the same bits; the switch exists so that tests and benchmarks can
// compare them.
bool wide_simd_enabled();

// Turns the two-vertex loops on (where the processor has them) or off; returns whether they are
// on.
bool enable_wide_simd(bool enabled);

}  // namespace detail

}  // namespace pa::tangent_space
