// RunBuilder (src/tangent_space/runs.hpp): the runs a relax pass walks, on hand-made degree
// sequences where every run boundary is known.
#include <cstdint>
#include <ostream>
#include <vector>

#include <gtest/gtest.h>

#include "run_checks.hpp"
#include "runs.hpp"

namespace pa::tangent_space {
namespace {

// An adjacency whose vertex v has degrees[v] neighbours (their indices do not matter here).
mesh::Adjacency with_degrees(const std::vector<uint32_t>& degrees) {
  mesh::Adjacency adjacency;
  adjacency.neighbour_offsets.push_back(0);
  for (const uint32_t d : degrees) {
    for (uint32_t k = 0; k < d; ++k)
      adjacency.neighbours.push_back(0);
    adjacency.neighbour_offsets.push_back(static_cast<uint32_t>(adjacency.neighbours.size()));
  }
  return adjacency;
}

void append(std::vector<uint32_t>& degrees, uint32_t degree, uint32_t count) {
  degrees.insert(degrees.end(), count, degree);
}

}  // namespace

// How gtest shows a run in a failure message.
void PrintTo(const VertexRun& run, std::ostream* out) {
  *out << "{" << run.begin << ", " << run.end << ", degree " << run.degree << "}";
}

namespace {

std::vector<VertexRun> runs_of(const mesh::Adjacency& adjacency, const std::vector<uint32_t>& vs) {
  std::vector<VertexRun> runs;
  detail::RunBuilder builder(runs);
  for (const uint32_t v : vs)
    builder.append(v, detail::RunBuilder::run_degree(adjacency, v));
  builder.finish();
  return runs;
}

std::vector<uint32_t> all_vertices(size_t n) {
  std::vector<uint32_t> vertices(n);
  for (uint32_t v = 0; v < n; ++v)
    vertices[v] = v;
  return vertices;
}

TEST(RunBuilder, LongStretchesOfDegreeFourOrSixGetTheirOwnRuns) {
  // 5 of degree 5, 20 of degree 6, 3 of degree 6 after a 5, 16 of degree 4, 15 of degree 6.
  std::vector<uint32_t> degrees;
  append(degrees, 5, 5);   // 0..4
  append(degrees, 6, 20);  // 5..24
  append(degrees, 5, 1);   // 25
  append(degrees, 6, 3);   // 26..28
  append(degrees, 4, 16);  // 29..44
  append(degrees, 6, 15);  // 45..59: one short of a uniform run
  const mesh::Adjacency adjacency = with_degrees(degrees);
  const std::vector<VertexRun> runs = runs_of(adjacency, all_vertices(degrees.size()));
  const std::vector<VertexRun> expected = {
      {0, 5, 0}, {5, 25, 6}, {25, 29, 0}, {29, 45, 4}, {45, 60, 0}};
  EXPECT_EQ(runs, expected);
  EXPECT_EQ(test::expect_valid_runs(adjacency, runs), 36u);
}

TEST(RunBuilder, GapsEndRunsAndFullRunsAreSplit) {
  // 3000 vertices of degree 6: all of them give runs of max_run_length; with every third vertex
  // left out, runs are two vertices long and stay mixed.
  const std::vector<uint32_t> degrees(3000, 6);
  const mesh::Adjacency adjacency = with_degrees(degrees);
  const std::vector<VertexRun> whole = runs_of(adjacency, all_vertices(degrees.size()));
  const std::vector<VertexRun> expected = {{0, 1024, 6}, {1024, 2048, 6}, {2048, 3000, 6}};
  EXPECT_EQ(whole, expected);
  std::vector<uint32_t> gapped;
  for (uint32_t v = 0; v < 3000; ++v) {
    if (v % 3 != 2)
      gapped.push_back(v);
  }
  const std::vector<VertexRun> runs = runs_of(adjacency, gapped);
  ASSERT_EQ(runs.size(), 1000u);
  for (uint32_t r = 0; r < 1000; ++r) {
    EXPECT_EQ(runs[r], (VertexRun{3 * r, 3 * r + 2, 0}));
  }
  EXPECT_EQ(test::expect_valid_runs(adjacency, runs), 0u);
}

TEST(RunBuilder, AStretchCrossingAFullMixedRunIsPromotedInTheNextOne) {
  // 1020 mixed-degree vertices then 30 of degree 6: the mixed run fills up at 1024 (taking four
  // of the 6s), the next run starts mixed and becomes uniform once its stretch is long enough.
  std::vector<uint32_t> degrees;
  for (uint32_t v = 0; v < 1020; ++v)
    degrees.push_back(v % 2 == 0 ? 5 : 7);
  append(degrees, 6, 30);
  const mesh::Adjacency adjacency = with_degrees(degrees);
  const std::vector<VertexRun> runs = runs_of(adjacency, all_vertices(degrees.size()));
  const std::vector<VertexRun> expected = {{0, 1024, 0}, {1024, 1050, 6}};
  EXPECT_EQ(runs, expected);
  EXPECT_EQ(test::expect_valid_runs(adjacency, runs), 26u);
}

TEST(RunBuilder, WithAListShortScatteredRunsAreGatheredIntoListRuns) {
  // Degree 6 everywhere. Vertices 0..2, 10, 12..13 (short, scattered), then 20..39 (a long
  // stretch), then 50 and 60: the short ones go to the list, the two groups on either side of
  // the long run as two list runs.
  const std::vector<uint32_t> degrees(100, 6);
  const mesh::Adjacency adjacency = with_degrees(degrees);
  std::vector<uint32_t> vertices = {0, 1, 2, 10, 12, 13};
  for (uint32_t v = 20; v < 40; ++v)
    vertices.push_back(v);
  vertices.push_back(50);
  vertices.push_back(60);
  std::vector<VertexRun> runs;
  std::vector<uint32_t> list;
  detail::RunBuilder builder(runs, &list);
  for (const uint32_t v : vertices)
    builder.append(v, detail::RunBuilder::run_degree(adjacency, v));
  builder.finish();
  const std::vector<VertexRun> expected = {{0, 6, list_run}, {20, 40, 6}, {6, 8, list_run}};
  EXPECT_EQ(runs, expected);
  EXPECT_EQ(list, (std::vector<uint32_t>{0, 1, 2, 10, 12, 13, 50, 60}));
  EXPECT_EQ(test::expect_valid_runs(adjacency, runs, list), 20u);
}

}  // namespace
}  // namespace pa::tangent_space
