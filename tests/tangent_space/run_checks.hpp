// Checks of a list of VertexRun shared by the bind, region and runs tests (header only).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <gtest/gtest.h>

#include <pointanim/tangent_space.hpp>

#include "runs.hpp"

namespace pa::test {

// Runs are non-empty, ascending, disjoint and at most max_run_length long; a run of degree 4 or
// 6 holds only vertices of that ring size; no mixed run holds a whole stretch of
// RunBuilder::min_uniform_length consecutive vertices of ring size 4 or 6 (the builder gives
// those their own run); list runs index `list`, ascending too. Returns how many vertices lie in
// runs of degree 4 or 6.
inline size_t expect_valid_runs(const mesh::Adjacency& adjacency,
                                std::span<const tangent_space::VertexRun> runs,
                                std::span<const uint32_t> list = {}) {
  size_t uniform = 0;
  uint32_t next_free = 0;  // every vertex of a later run is at least this
  for (size_t r = 0; r < runs.size(); ++r) {
    const tangent_space::VertexRun run = runs[r];
    EXPECT_LT(run.begin, run.end) << "run " << r;
    EXPECT_LE(run.end - run.begin, tangent_space::max_run_length) << "run " << r;
    if (run.degree == tangent_space::list_run) {
      EXPECT_LE(run.end, list.size()) << "run " << r;
      for (uint32_t i = run.begin; i < run.end && i < list.size(); ++i) {
        EXPECT_GE(list[i], next_free) << "list run " << r << " entry " << i;
        next_free = list[i] + 1;
      }
      continue;
    }
    EXPECT_GE(run.begin, next_free) << "run " << r;
    next_free = run.end;
    uint32_t stretch_degree = 0;
    uint32_t stretch = 0;
    for (uint32_t v = run.begin; v < run.end; ++v) {
      const auto size = static_cast<uint32_t>(adjacency.ring(v).size());
      const uint32_t degree = size == 4 || size == 6 ? size : 0;
      if (run.degree != 0) {
        EXPECT_EQ(size, run.degree) << "vertex " << v << " in run " << r;
        continue;
      }
      stretch = degree != 0 && degree == stretch_degree ? stretch + 1 : 1;
      stretch_degree = degree;
      EXPECT_FALSE(degree != 0 && stretch >= tangent_space::detail::RunBuilder::min_uniform_length)
          << "a stretch of degree " << degree << " ends at vertex " << v << " inside mixed run "
          << r;
    }
    uniform += run.degree != 0 ? run.end - run.begin : 0;
  }
  return uniform;
}

}  // namespace pa::test
