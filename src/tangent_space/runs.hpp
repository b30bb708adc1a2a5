// Private to tangent_space: building lists of VertexRun (bind's runs of the whole mesh,
// build_region's runs of each pass) with the same rules everywhere.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <pointanim/tangent_space.hpp>

namespace pa::tangent_space {

// Vertices a relax pass computes together: consecutive indices [begin, end). Meshes number
// their vertices coherently (rings, strips), so a pass over runs streams its adjacency instead of
// reading an index per vertex. `degree` is the ring size every vertex of the run has when that is
// 4 or 6 (the regular quad and triangle cases, relaxed without reading per-vertex ring offsets),
// else 0 (mixed degrees, read per vertex). Runs are at most max_run_length long, so that threads
// can share a pass's runs evenly. A region also has list runs (degree == list_run): vertices
// too scattered for runs of their own, [begin, end) then indexing RegionPasses::pass_list.
struct VertexRun {
  uint32_t begin = 0;
  uint32_t end = 0;
  uint32_t degree = 0;

  bool operator==(const VertexRun&) const = default;
};
inline constexpr uint32_t list_run = 0xFFFFFFFFu;
inline constexpr uint32_t max_run_length = 1024;

namespace detail {

// Every vertex of a bind as runs, ascending (BindData::relax_runs).
struct RelaxRuns {
  std::vector<VertexRun> runs;
};

// A region's passes (Region::passes): pass p (0 = first) relaxes the vertices of
// pass_runs[pass_offsets[p] .. pass_offsets[p + 1]), ascending and disjoint; or every vertex when
// pass_dense[p] is 1 (then its range is empty). pass_list holds the vertices of the list runs,
// ascending within each.
struct RegionPasses {
  std::vector<uint32_t> pass_offsets;
  std::vector<VertexRun> pass_runs;
  std::vector<uint32_t> pass_list;
  std::vector<uint8_t> pass_dense;
};

// Appends ascending vertices as runs to the end of `runs`. Consecutive vertices share a run; a
// stretch of at least min_uniform_length consecutive vertices of one ring size 4 or 6 becomes a
// run of that degree, anything else a mixed run (degree 0). Short stretches stay mixed because
// a pass pays a little per run (and a mispredicted branch when degrees alternate). With a list,
// mixed runs shorter than min_run_length go to it instead, gathered into list runs: on meshes
// numbered without order, runs of one or two vertices would cost more than they save. The run
// being built is kept aside and stored when the next one starts or at finish().
class RunBuilder {
 public:
  static constexpr uint32_t min_uniform_length = 16;
  static constexpr uint32_t min_run_length = 4;

  explicit RunBuilder(std::vector<VertexRun>& runs, std::vector<uint32_t>* list = nullptr)
      : runs_(runs), list_(list), first_run_(runs.size()) {}

  // The run degree of v: its ring size when that is 4 or 6 (the degrees with a fixed-stride
  // loop), else 0.
  static uint32_t run_degree(const mesh::Adjacency& adjacency, uint32_t v) {
    const uint32_t degree = adjacency.neighbour_offsets[v + 1] - adjacency.neighbour_offsets[v];
    return degree == 4 || degree == 6 ? degree : 0;
  }

  // Appends v, greater than every vertex appended so far, of run degree `degree` (run_degree).
  void append(uint32_t v, uint32_t degree) {
    if (open_ && current_.end == v) {
      stretch_length_ = degree == stretch_degree_ ? stretch_length_ + 1 : 1;
      stretch_degree_ = degree;
      const bool full = current_.end - current_.begin >= max_run_length;
      if (current_.degree != 0) {
        if (current_.degree == degree && !full) {
          current_.end = v + 1;
          return;
        }
        // A uniform run ends: a full one goes on with the same degree, else a mixed run starts.
        start(VertexRun{v, v + 1, current_.degree == degree ? degree : 0});
      } else if (full) {
        start(VertexRun{v, v + 1, 0});
      } else {
        current_.end = v + 1;
      }
      promote_stretch();
      return;
    }
    stretch_length_ = 1;
    stretch_degree_ = degree;
    start(VertexRun{v, v + 1, 0});
    promote_stretch();
  }

  // Stores the last run; call it once, after the last vertex.
  void finish() {
    if (open_)
      store(current_);
    open_ = false;
  }

 private:
  void start(VertexRun run) {
    if (open_)
      store(current_);
    current_ = run;
    open_ = true;
  }

  // A short mixed run goes to the list, joining the list run before it when there is one (list
  // runs index the list, so theirs are consecutive too); any other run is stored as it is.
  void store(VertexRun run) {
    if (list_ == nullptr || run.degree != 0 || run.end - run.begin >= min_run_length) {
      runs_.push_back(run);
      return;
    }
    const auto list_begin = static_cast<uint32_t>(list_->size());
    for (uint32_t v = run.begin; v < run.end; ++v)
      list_->push_back(v);
    const auto list_end = static_cast<uint32_t>(list_->size());
    if (runs_.size() > first_run_ && runs_.back().degree == list_run &&
        runs_.back().end == list_begin && list_end - runs_.back().begin <= max_run_length) {
      runs_.back().end = list_end;
    } else {
      runs_.push_back(VertexRun{list_begin, list_end, list_run});
    }
  }

  // A mixed run whose last min_uniform_length vertices share a ring size of 4 or 6 gives them
  // up to a new uniform run (the stretch may have begun in the previous run: only this run's
  // part of it moves).
  void promote_stretch() {
    if (current_.degree != 0 || stretch_degree_ == 0 || stretch_length_ < min_uniform_length)
      return;
    const uint32_t stretch_begin = std::max(current_.begin, current_.end - min_uniform_length);
    if (stretch_begin > current_.begin) {
      runs_.push_back(VertexRun{current_.begin, stretch_begin, 0});  // long enough for a run
      current_.begin = stretch_begin;
    }
    current_.degree = stretch_degree_;
  }

  std::vector<VertexRun>& runs_;
  std::vector<uint32_t>* list_;
  size_t first_run_;
  VertexRun current_;
  bool open_ = false;
  uint32_t stretch_degree_ = 0;
  uint32_t stretch_length_ = 0;
};

}  // namespace detail
}  // namespace pa::tangent_space
