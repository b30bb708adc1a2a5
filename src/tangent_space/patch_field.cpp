// The fold guard: clusters and patches at bind, a rotation per cluster every frame (the best-fit
// rotation of its patch), and the rule that keeps each frame near its blended patch rotation.
#include "patch_field.hpp"

#include "fit_lanes.hpp"
#include "guard_lanes.hpp"
#include "relax.hpp"
#include "simd_wide.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <queue>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

namespace pa::tangent_space::detail {

namespace {

// Seeds are chosen so that none lies within this many edges of another: clusters are about
// that wide (20-40 vertices on regular meshes).
constexpr uint32_t seed_spacing_edges = 2;
// A cluster's patch reaches this many cluster spacings (centroid to neighbouring centroid): wide
// enough to hold the rigid parts on both sides of a pleat, narrow enough to stay on one limb.
constexpr double patch_reach = 3.6;
constexpr uint32_t max_blend_clusters = 4;
constexpr size_t max_patch_clusters = 192;
constexpr uint32_t cluster_grain = 256;

constexpr uint32_t unreached = 0xFFFFFFFFu;

// A cluster whose rigid-fit residual is this fraction of its rest spread weighs half.
constexpr double rigid_residual = 0.005;

}  // namespace

bool fit_rotation(const double m[3][3], glm::dquat& out) {
  double lambda = 0.0;
  return fit_rotation(m, out, lambda);
}

namespace {

// A cluster of fewer vertices than this joins a neighbour (merge_small_clusters): two points
// fit any turn about their line, three barely determine one. (The fold sweep passes with 3 to 5,
// not with 2 or 6: docs/frame-checks.md.)
constexpr uint32_t min_cluster_members = 4;

// Weights closer than this to a vertex's heaviest count as its heaviest too.
constexpr float skin_tie = 1e-4f;

// The skin two vertices share: the sum over joints of the smaller of their weights (1 for the
// same skin, 0 for none in common).
double shared_skin(const SkinHint& skin, uint32_t a, uint32_t b) {
  double shared = 0.0;
  for (uint32_t i = 0; i < skin.influences; ++i) {
    const size_t ka = size_t{a} * skin.influences + i;
    if (!(skin.weights[ka] > 0.0f))
      continue;
    for (uint32_t j = 0; j < skin.influences; ++j) {
      const size_t kb = size_t{b} * skin.influences + j;
      if (skin.joints[kb] == skin.joints[ka])
        shared += std::min(skin.weights[ka], skin.weights[kb]);
    }
  }
  return shared;
}

// Moves every cluster of fewer than min_cluster_members into the neighbouring cluster (joined by
// mesh edges) that shares most skin with it over those edges, smallest clusters first;
// renumbers the clusters left in order of their lowest member and returns their count.
uint32_t merge_small_clusters(const mesh::Adjacency& adjacency, const SkinHint& skin,
                              std::vector<uint32_t>& cluster_of, uint32_t clusters) {
  const auto n = static_cast<uint32_t>(cluster_of.size());
  std::vector<std::vector<uint32_t>> members(clusters);
  for (uint32_t v = 0; v < n; ++v)
    if (cluster_of[v] != unreached)
      members[cluster_of[v]].push_back(v);
  std::vector<uint32_t> order(clusters);
  for (uint32_t c = 0; c < clusters; ++c)
    order[c] = c;
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return members[a].size() < members[b].size(); });
  std::vector<std::pair<uint32_t, double>> score;  // (neighbour cluster, its affinity)
  for (const uint32_t c : order) {
    if (members[c].empty() || members[c].size() >= min_cluster_members)
      continue;
    score.clear();
    for (const uint32_t v : members[c]) {
      for (const uint32_t w : adjacency.ring(v)) {
        const uint32_t d = cluster_of[w];
        if (d == unreached || d == c)
          continue;
        const double affinity = shared_skin(skin, v, w);
        auto at =
            std::find_if(score.begin(), score.end(), [d](const auto& e) { return e.first == d; });
        if (at == score.end())
          score.emplace_back(d, affinity);
        else
          at->second += affinity;
      }
    }
    if (score.empty())
      continue;  // a piece of its own: it stays as it is
    const auto target =
        std::max_element(score.begin(), score.end(), [](const auto& a, const auto& b) {
          return a.second != b.second ? a.second < b.second : a.first > b.first;
        });
    const uint32_t into = target->first;
    for (const uint32_t v : members[c])
      cluster_of[v] = into;
    members[into].insert(members[into].end(), members[c].begin(), members[c].end());
    members[c].clear();
  }
  std::vector<uint32_t> renumbered(clusters, unreached);
  uint32_t count = 0;
  for (uint32_t v = 0; v < n; ++v) {
    const uint32_t c = cluster_of[v];
    if (c == unreached)
      continue;
    if (renumbered[c] == unreached)
      renumbered[c] = count++;
    cluster_of[v] = renumbered[c];
  }
  return count;
}

}  // namespace

bool fit_rotation(const double m[3][3], glm::dquat& out, double& lambda, double upper_bound) {
  double q[4];
  if (!fit_lanes<ScalarDoubleLane>(&m[0][0], upper_bound, q, lambda))
    return false;
  out = glm::dquat(q[0], q[1], q[2], q[3]);
  return true;
}

size_t PatchField::bytes() const {
  return (member_offsets.capacity() + members.capacity() + patch_offsets.capacity() +
          patch_clusters.capacity() + blend_clusters.capacity()) *
             sizeof(uint32_t) +
         member_rest.capacity() * sizeof(Vec3) +
         (patch_weights.capacity() + blend_weights.capacity()) * sizeof(float) +
         rest_spread.capacity() * sizeof(double) + rest_frame.capacity() * sizeof(glm::quat);
}

PatchField build_patch_field(const mesh::Topology& frame_topology, const mesh::Adjacency& adjacency,
                             const BindData& bind_data, std::span<const Vec3> rest,
                             std::span<const Frame> rest_frames, const SkinHint& skin) {
  const uint32_t n = frame_topology.vertex_count;
  PatchField field;
  field.vertex_count = n;
  auto active = [&](uint32_t v) {
    return bind_data.frame_vertex(v) == v && !adjacency.incident_triangles(v).empty();
  };
  // With a skin, a cluster does not cross from one dominant joint to another, so that it moves
  // rigidly even where a coarse mesh has a ring or two of vertices per bone: vertices a and b
  // may share a cluster when a joint is (within skin_tie of) the heaviest of both. Without a
  // skin, always. (Ties are kept so: a joint's index, which differs between hosts, decides
  // nothing.)
  std::vector<float> heaviest(skin.influences > 0 ? n : 0, 0.0f);
  for (uint32_t v = 0; v < heaviest.size(); ++v)
    for (uint32_t i = 0; i < skin.influences; ++i)
      heaviest[v] = std::max(heaviest[v], skin.weights[size_t{v} * skin.influences + i]);
  auto together = [&](uint32_t a, uint32_t b) {
    if (skin.influences == 0)
      return true;
    for (uint32_t i = 0; i < skin.influences; ++i) {
      const size_t ka = size_t{a} * skin.influences + i;
      if (skin.weights[ka] < heaviest[a] - skin_tie)
        continue;
      for (uint32_t j = 0; j < skin.influences; ++j) {
        const size_t kb = size_t{b} * skin.influences + j;
        if (skin.joints[kb] == skin.joints[ka] && skin.weights[kb] >= heaviest[b] - skin_tie)
          return true;
      }
    }
    return false;
  };
  // Seeds: in index order, a vertex with no seed within seed_spacing_edges edges.
  std::vector<uint32_t> seed_distance(n, unreached);
  std::vector<uint32_t> seeds;
  std::vector<uint32_t> frontier, next;
  for (uint32_t v = 0; v < n; ++v) {
    if (!active(v) || seed_distance[v] != unreached)
      continue;
    seeds.push_back(v);
    seed_distance[v] = 0;
    frontier.assign(1, v);
    for (uint32_t hop = 1; hop <= seed_spacing_edges && !frontier.empty(); ++hop) {
      next.clear();
      for (const uint32_t u : frontier) {
        for (const uint32_t w : adjacency.ring(u)) {
          if ((seed_distance[w] == unreached || seed_distance[w] > hop) && together(u, w)) {
            seed_distance[w] = hop;
            next.push_back(w);
          }
        }
      }
      std::swap(frontier, next);
    }
  }
  // Clusters: every active vertex joins the seed that reaches it first (breadth first from all
  // seeds at once, in seed order).
  std::vector<uint32_t> cluster_of(n, unreached);
  std::vector<uint32_t> queue;
  queue.reserve(n);
  for (uint32_t c = 0; c < seeds.size(); ++c) {
    cluster_of[seeds[c]] = c;
    queue.push_back(seeds[c]);
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const uint32_t u = queue[head];
    for (const uint32_t w : adjacency.ring(u)) {
      if (cluster_of[w] == unreached && active(w) && together(u, w)) {
        cluster_of[w] = cluster_of[u];
        queue.push_back(w);
      }
    }
  }
  // With a skin, a joint's stretch of a coarse or jagged mesh can leave a cluster of a few
  // vertices, whose best rotation is barely determined (two points fit any turn about their line
  // with no residual): such a cluster joins the neighbouring cluster it shares most skin with.
  uint32_t clusters = static_cast<uint32_t>(seeds.size());
  if (skin.influences > 0)
    clusters = merge_small_clusters(adjacency, skin, cluster_of, clusters);
  field.cluster_count = clusters;
  field.member_offsets.assign(clusters + size_t{1}, 0u);
  for (uint32_t v = 0; v < n; ++v)
    if (cluster_of[v] != unreached)
      ++field.member_offsets[cluster_of[v] + 1];
  for (uint32_t c = 0; c < clusters; ++c)
    field.member_offsets[c + 1] += field.member_offsets[c];
  field.members.resize(field.member_offsets[clusters]);
  {
    std::vector<uint32_t> fill(field.member_offsets.begin(), field.member_offsets.end() - 1);
    for (uint32_t v = 0; v < n; ++v)
      if (cluster_of[v] != unreached)
        field.members[fill[cluster_of[v]]++] = v;
  }
  std::vector<glm::dvec3> centroid(clusters, glm::dvec3(0.0));
  field.member_rest.resize(field.members.size());
  for (uint32_t c = 0; c < clusters; ++c) {
    glm::dvec3 sum(0.0);
    const uint32_t begin = field.member_offsets[c], end = field.member_offsets[c + 1];
    for (uint32_t k = begin; k < end; ++k)
      sum += glm::dvec3(rest[field.members[k]]);
    centroid[c] = sum / static_cast<double>(end - begin);
    double spread = 0.0;
    for (uint32_t k = begin; k < end; ++k) {
      field.member_rest[k] = Vec3(glm::dvec3(rest[field.members[k]]) - centroid[c]);
      spread += glm::dot(glm::dvec3(field.member_rest[k]), glm::dvec3(field.member_rest[k]));
    }
    field.rest_spread.push_back(spread);
  }

  // Cluster graph: clusters joined by a mesh edge, with the distance of their centroids (in
  // CSR form, each link's length computed once: the patch searches below relax every link of
  // every cluster they reach, about 40 clusters each).
  std::vector<std::vector<uint32_t>> linked(clusters);
  for (uint32_t v = 0; v < n; ++v) {
    if (cluster_of[v] == unreached)
      continue;
    for (const uint32_t w : adjacency.ring(v)) {
      if (cluster_of[w] != unreached && cluster_of[w] != cluster_of[v])
        linked[cluster_of[v]].push_back(cluster_of[w]);
    }
  }
  std::vector<uint32_t> link_offsets(clusters + size_t{1}, 0u);
  std::vector<uint32_t> link_targets;
  std::vector<double> link_lengths;
  std::vector<double> spacing(clusters, 0.0);
  for (uint32_t c = 0; c < clusters; ++c) {
    std::sort(linked[c].begin(), linked[c].end());
    linked[c].erase(std::unique(linked[c].begin(), linked[c].end()), linked[c].end());
    double total = 0.0;
    for (const uint32_t d : linked[c]) {
      const double length = glm::length(centroid[d] - centroid[c]);
      link_targets.push_back(d);
      link_lengths.push_back(length);
      total += length;
    }
    link_offsets[c + 1] = static_cast<uint32_t>(link_targets.size());
    spacing[c] = linked[c].empty() ? 0.0 : total / static_cast<double>(linked[c].size());
    std::vector<uint32_t>().swap(linked[c]);
  }

  // Patches: the clusters within patch_reach spacings along the cluster graph (Dijkstra), one
  // search per cluster, in parallel (each writes only its own patch), in chunks of cluster_grain
  // with a static partition as everywhere else here. (ThreadSanitizer cannot see the join of
  // Debian's uninstrumented TBB: a worker's writes read after parallel_for look like races to
  // it. The concurrency tests' meshes fit in one chunk, which the calling thread runs.)
  std::vector<std::vector<std::pair<uint32_t, double>>> patches(clusters);
  tbb::parallel_for(
      tbb::blocked_range<uint32_t>(0, clusters, cluster_grain),
      [&](const tbb::blocked_range<uint32_t>& range) {
        std::vector<double> distance(clusters, INFINITY);
        std::vector<uint32_t> touched;
        using Entry = std::pair<double, uint32_t>;
        std::vector<Entry> heap;  // a min-heap by (distance, cluster), reused between searches
        const std::greater<> later;
        for (uint32_t c = range.begin(); c != range.end(); ++c) {
          const double radius = patch_reach * spacing[c];
          std::vector<std::pair<uint32_t, double>>& found =
              patches[c];  // (cluster, distance), c first
          heap.clear();
          found.reserve(64);  // patches hold 20-60: the capacity growth would reach 64 anyway
          distance[c] = 0.0;
          touched.assign(1, c);
          heap.emplace_back(0.0, c);
          while (!heap.empty()) {
            std::pop_heap(heap.begin(), heap.end(), later);
            const auto [d, u] = heap.back();
            heap.pop_back();
            if (d > distance[u])
              continue;
            found.emplace_back(u, d);
            for (uint32_t k = link_offsets[u]; k < link_offsets[u + 1]; ++k) {
              const uint32_t w = link_targets[k];
              const double through = d + link_lengths[k];
              if (through < radius && through < distance[w]) {
                if (distance[w] == INFINITY)
                  touched.push_back(w);
                distance[w] = through;
                heap.emplace_back(through, w);
                std::push_heap(heap.begin(), heap.end(), later);
              }
            }
          }
          for (const uint32_t t : touched)
            distance[t] = INFINITY;
          // Found in order of distance: the nearest max_patch_clusters are kept (a
          // bound for the per-frame patch mean's buffer; patches on ordinary meshes
          // hold 20-60).
          if (found.size() > max_patch_clusters)
            found.resize(max_patch_clusters);
          std::sort(found.begin() + 1,
                    found.end());  // c first, then ascending cluster index
        }
      },
      tbb::static_partitioner());
  // With a skin: each cluster's mean skin (joint, weight), and a patch's clusters weigh by the
  // skin they share with its own (sum of the smaller weights: 1 for the same skin, 0 for none in
  // common). A paw's patch is then the paw's, an elbow's both bones' in its own proportion.
  std::vector<std::vector<std::pair<uint32_t, double>>> cluster_skin(skin.influences > 0 ? clusters
                                                                                         : 0);
  for (uint32_t c = 0; c < cluster_skin.size(); ++c) {
    std::vector<std::pair<uint32_t, double>>& profile = cluster_skin[c];
    const uint32_t begin = field.member_offsets[c], end = field.member_offsets[c + 1];
    for (uint32_t k = begin; k < end; ++k) {
      for (uint32_t i = 0; i < skin.influences; ++i) {
        const size_t at = size_t{field.members[k]} * skin.influences + i;
        if (skin.weights[at] > 0.0f)
          profile.emplace_back(skin.joints[at], skin.weights[at]);
      }
    }
    std::sort(profile.begin(), profile.end());
    size_t out = 0;
    for (size_t k = 0; k < profile.size(); ++k) {
      if (out > 0 && profile[out - 1].first == profile[k].first)
        profile[out - 1].second += profile[k].second;
      else
        profile[out++] = profile[k];
    }
    profile.resize(out);
    for (auto& entry : profile)
      entry.second /= static_cast<double>(end - begin);
  }
  auto clusters_share = [&](uint32_t a, uint32_t b) {
    if (cluster_skin.empty())
      return 1.0;
    double shared = 0.0;
    auto i = cluster_skin[a].begin(), j = cluster_skin[b].begin();
    while (i != cluster_skin[a].end() && j != cluster_skin[b].end()) {
      if (i->first < j->first) {
        ++i;
      } else if (j->first < i->first) {
        ++j;
      } else {
        shared += std::min(i->second, j->second);
        ++i;
        ++j;
      }
    }
    return std::min(1.0, shared);
  };
  field.patch_offsets.assign(1, 0u);
  for (uint32_t c = 0; c < clusters; ++c) {
    const double radius = patch_reach * spacing[c];
    for (const auto& [d, along] : patches[c]) {
      const double t = radius > 0.0 ? along / radius : 0.0;
      field.patch_clusters.push_back(d);
      field.patch_weights.push_back(
          static_cast<float>((1.0 - t * t) * (1.0 - t * t) * clusters_share(c, d)));
    }
    field.patch_offsets.push_back(static_cast<uint32_t>(field.patch_clusters.size()));
    std::vector<std::pair<uint32_t, double>>().swap(patches[c]);
  }
  // Padding after the last patch, so that the patch mean may read eight entries at a time.
  field.patch_clusters.resize(field.patch_clusters.size() + patch_padding, 0u);
  field.patch_weights.resize(field.patch_weights.size() + patch_padding, 0.0f);

  // Blends: a vertex's own cluster and its neighbours' clusters, nearer centroids weighing more.
  field.blend_clusters.assign(size_t{guard_blend_slots} * n, field.cluster_count);
  field.blend_weights.assign(size_t{guard_blend_slots} * n, 0.0f);
  field.rest_frame.assign(n, glm::quat(1, 0, 0, 0));
  std::vector<std::pair<float, uint32_t>> candidates;
  for (uint32_t v = 0; v < n; ++v) {
    if (cluster_of[v] != unreached) {
      const uint32_t own = cluster_of[v];
      candidates.clear();
      const double soft = 0.25 * (spacing[own] > 0.0 ? spacing[own] : 1.0);
      auto weight_of = [&](uint32_t c) {
        const double d = glm::length(glm::dvec3(rest[v]) - centroid[c]);
        return static_cast<float>(1.0 / (d * d + soft * soft));
      };
      for (const uint32_t w : adjacency.ring(v)) {
        const uint32_t c = cluster_of[w];
        if (c == unreached || c == own)
          continue;
        if (std::none_of(candidates.begin(), candidates.end(),
                         [c](const auto& e) { return e.second == c; }))
          candidates.emplace_back(weight_of(c), c);
      }
      std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
      });
      if (candidates.size() > max_blend_clusters - 1)
        candidates.resize(max_blend_clusters - 1);
      const size_t slots = size_t{guard_blend_slots} * v;
      field.blend_clusters[slots] = own;
      field.blend_weights[slots] = weight_of(own);
      for (size_t k = 0; k < candidates.size(); ++k) {
        field.blend_clusters[slots + 1 + k] = candidates[k].second;
        field.blend_weights[slots + 1 + k] = candidates[k].first;
      }
      const Frame& f = rest_frames[v];
      field.rest_frame[v] = glm::quat_cast(glm::mat3(f.x, f.y, f.z));
    }
  }
  return field;
}

namespace {

// One cluster's patch as the patch mean reads it: its clusters and distance weights, and the
// frame's cluster states (rotation, rigidity, rigidity^8 at state_stride).
struct PatchEntries {
  const uint32_t* clusters;
  const float* weights;
  uint32_t count;
  const float* states;
  const float* state(uint32_t i) const { return states + state_stride * size_t{clusters[i]}; }
};

// The patch mean's sums are taken as eight interleaved partial sums (entry i into partial i % 8)
// added in one fixed tree at the end: the AVX2 loop keeps a partial per lane, its scalar twin an
// array of eight, and both give the same bits (no multiply-add is contracted in either).
constexpr uint32_t mean_lanes = 8;

// The eight partials added as the AVX2 reduction adds its lanes: ((0+4)+(2+6)) + ((1+5)+(3+7)).
float reduce_partials(const float p[mean_lanes]) {
  const float a0 = p[0] + p[4], a1 = p[1] + p[5], a2 = p[2] + p[6], a3 = p[3] + p[7];
  return (a0 + a2) + (a1 + a3);
}

// The patch's most rigid cluster (ties: the larger distance weight, then the first).
uint32_t patch_reference(const PatchEntries& patch) {
  uint32_t reference = 0;
  float best_rigidity = -1.0f, best_weight = -1.0f;
  for (uint32_t i = 0; i < patch.count; ++i) {
    const float rigidity = patch.state(i)[4], weight = patch.weights[i];
    if (rigidity > best_rigidity || (rigidity == best_rigidity && weight > best_weight)) {
      best_rigidity = rigidity;
      best_weight = weight;
      reference = i;
    }
  }
  return reference;
}

// The sums of the patch's rotations signed against `ref`: weighted by distance x rigidity into
// `sum` and, when `with_first`, by distance x rigidity^8 into `first`. True when every entry is
// within 0.75 of `ref` (quaternion dot product).
template <bool with_first>
bool patch_sums(const PatchEntries& patch, const float* ref, float* first, float* sum) {
  float first_partials[4][mean_lanes] = {}, partials[4][mean_lanes] = {};
  bool near = true;
  for (uint32_t i = 0; i < patch.count; ++i) {
    const float* s = patch.state(i);
    const uint32_t lane = i % mean_lanes;
    const float dot = s[0] * ref[0] + s[1] * ref[1] + s[2] * ref[2] + s[3] * ref[3];
    near = near && std::fabs(dot) >= 0.75f;
    const float weight = patch.weights[i] * s[4];
    const float w = dot < 0.0f ? -weight : weight;
    for (int k = 0; k < 4; ++k)
      partials[k][lane] += w * s[k];
    if constexpr (with_first) {
      const float sharp = patch.weights[i] * s[5];
      const float sw = dot < 0.0f ? -sharp : sharp;
      for (int k = 0; k < 4; ++k)
        first_partials[k][lane] += sw * s[k];
    }
  }
  for (int k = 0; k < 4; ++k) {
    sum[k] = reduce_partials(partials[k]);
    if constexpr (with_first)
      first[k] = reduce_partials(first_partials[k]);
  }
  return near;
}

#if PA_WIDE_SIMD
// A patch's entries as the eight-lane loops read them: per block of eight entries, the states'
// rotation (w, x, y, z), rigidity and rigidity^8 (one register each), the distance weights and
// the mask of the lanes in use; zeros in unused lanes.
struct PatchBlocks {
  static constexpr uint32_t max_blocks = (max_patch_clusters + mean_lanes - 1) / mean_lanes;
  static constexpr int values = 8;  // q0..q3, rigidity, rigidity^8, weight, used
  alignas(32) float block[max_blocks][values][mean_lanes];
  uint32_t count = 0;
};

// Loads the patch's states eight at a time (each state's 32 bytes in one load, the 8 x 8 block
// transposed in registers: AVX2 gathers are slower on the processors measured) and returns the
// patch_reference entry.
PA_WIDE_SIMD_TARGET uint32_t load_patch_blocks(const PatchEntries& patch, PatchBlocks& out) {
  static_assert(state_stride == 8 && patch_padding >= mean_lanes);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256 best_rigidity = _mm256_set1_ps(-1.0f), best_weight = _mm256_set1_ps(-1.0f);
  __m256i best_index = _mm256_setzero_si256();
  out.count = (patch.count + mean_lanes - 1) / mean_lanes;
  for (uint32_t b = 0; b < out.count; ++b) {
    const uint32_t i = b * mean_lanes;
    const __m256 used = _mm256_castsi256_ps(
        _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int32_t>(patch.count - i)), lane));
    // (Entries past the patch are read, not used: the arrays are padded, patch_padding.)
    __m256 r[8];
    for (uint32_t j = 0; j < mean_lanes; ++j)
      r[j] = _mm256_loadu_ps(patch.state(i + j));
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    const __m256 component[6] = {
        _mm256_permute2f128_ps(s0, s4, 0x20), _mm256_permute2f128_ps(s1, s5, 0x20),
        _mm256_permute2f128_ps(s2, s6, 0x20), _mm256_permute2f128_ps(s3, s7, 0x20),
        _mm256_permute2f128_ps(s0, s4, 0x31), _mm256_permute2f128_ps(s1, s5, 0x31)};
    float(*block)[mean_lanes] = out.block[b];
    for (int k = 0; k < 6; ++k)
      _mm256_store_ps(block[k], _mm256_and_ps(component[k], used));
    const __m256 weights = _mm256_and_ps(_mm256_loadu_ps(patch.weights + i), used);
    _mm256_store_ps(block[6], weights);
    _mm256_store_ps(block[7], used);
    // The reference, lane by lane (unused lanes never win).
    const __m256 rigidity = _mm256_blendv_ps(_mm256_set1_ps(-2.0f), component[4], used);
    const __m256 better =
        _mm256_or_ps(_mm256_cmp_ps(rigidity, best_rigidity, _CMP_GT_OQ),
                     _mm256_and_ps(_mm256_cmp_ps(rigidity, best_rigidity, _CMP_EQ_OQ),
                                   _mm256_cmp_ps(weights, best_weight, _CMP_GT_OQ)));
    best_rigidity = _mm256_blendv_ps(best_rigidity, rigidity, better);
    best_weight = _mm256_blendv_ps(best_weight, weights, better);
    const __m256i index = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int32_t>(i)), lane);
    best_index = _mm256_blendv_epi8(best_index, index, _mm256_castps_si256(better));
  }
  alignas(32) float rigidities[mean_lanes], weights[mean_lanes];
  alignas(32) uint32_t indices[mean_lanes];
  _mm256_store_ps(rigidities, best_rigidity);
  _mm256_store_ps(weights, best_weight);
  _mm256_store_si256(reinterpret_cast<__m256i*>(indices), best_index);
  // Each lane holds its own first best entry; across lanes the best, ties to the first.
  uint32_t best = 0;
  for (uint32_t j = 1; j < mean_lanes; ++j) {
    const bool wins = rigidities[j] > rigidities[best] ||
                      (rigidities[j] == rigidities[best] &&
                       (weights[j] > weights[best] ||
                        (weights[j] == weights[best] && indices[j] < indices[best])));
    if (wins)
      best = j;
  }
  return indices[best];
}

PA_WIDE_SIMD_TARGET inline float reduce_lanes(__m256 v) {
  const __m128 halves = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  const __m128 pairs = _mm_add_ps(halves, _mm_movehl_ps(halves, halves));
  return _mm_cvtss_f32(_mm_add_ss(pairs, _mm_shuffle_ps(pairs, pairs, 1)));
}

// patch_sums over the loaded blocks, eight entries at a time (the same bits).
template <bool with_first>
PA_WIDE_SIMD_TARGET bool patch_sums_wide(const PatchBlocks& blocks, const float* ref, float* first,
                                         float* sum) {
  __m256 first_partials[4], partials[4], reference[4];
  for (int k = 0; k < 4; ++k) {
    first_partials[k] = partials[k] = _mm256_setzero_ps();
    reference[k] = _mm256_set1_ps(ref[k]);
  }
  const __m256 sign_bit = _mm256_set1_ps(-0.0f);
  __m256 far = _mm256_setzero_ps();
  for (uint32_t b = 0; b < blocks.count; ++b) {
    const float(*block)[mean_lanes] = blocks.block[b];
    __m256 q[4];
    for (int k = 0; k < 4; ++k)
      q[k] = _mm256_load_ps(block[k]);
    const __m256 weights = _mm256_load_ps(block[6]);
    const __m256 dot = _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(q[0], reference[0]),
                                                                 _mm256_mul_ps(q[1], reference[1])),
                                                   _mm256_mul_ps(q[2], reference[2])),
                                     _mm256_mul_ps(q[3], reference[3]));
    // !(|dot| >= 0.75), NaN included, on the lanes in use.
    far = _mm256_or_ps(far, _mm256_and_ps(_mm256_load_ps(block[7]),
                                          _mm256_cmp_ps(_mm256_andnot_ps(sign_bit, dot),
                                                        _mm256_set1_ps(0.75f), _CMP_NGE_UQ)));
    const __m256 flip =
        _mm256_and_ps(_mm256_cmp_ps(dot, _mm256_setzero_ps(), _CMP_LT_OQ), sign_bit);
    const __m256 w = _mm256_xor_ps(_mm256_mul_ps(weights, _mm256_load_ps(block[4])), flip);
    for (int k = 0; k < 4; ++k)
      partials[k] = _mm256_add_ps(partials[k], _mm256_mul_ps(w, q[k]));
    if constexpr (with_first) {
      const __m256 sw = _mm256_xor_ps(_mm256_mul_ps(weights, _mm256_load_ps(block[5])), flip);
      for (int k = 0; k < 4; ++k)
        first_partials[k] = _mm256_add_ps(first_partials[k], _mm256_mul_ps(sw, q[k]));
    }
  }
  for (int k = 0; k < 4; ++k) {
    sum[k] = reduce_lanes(partials[k]);
    if constexpr (with_first)
      first[k] = reduce_lanes(first_partials[k]);
  }
  return _mm256_movemask_ps(far) == 0;
}
#endif

// A cluster's sums over members [begin, end) (b: deformed position minus o, a: rest position
// relative to the rest centroid): m[3i + j] = sum a_i b_j, m[9..11] = sum b, m[12] = sum |b|^2.
void sum_members(const PatchField& field, const Vec3* q, Vec3 o, uint32_t begin, uint32_t end,
                 double m[13]) {
  for (uint32_t k = begin; k < end; ++k) {
    const Vec3 b = q[field.members[k]] - o;
    const Vec3 a = field.member_rest[k];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        m[3 * i + j] += static_cast<double>(a[i]) * static_cast<double>(b[j]);
    m[9] += b.x;
    m[10] += b.y;
    m[11] += b.z;
    m[12] += static_cast<double>(glm::dot(b, b));
  }
}

#if PA_WIDE_SIMD
// sum_members with a row of m per instruction (the same products and sums: the same bits).
PA_WIDE_SIMD_TARGET void sum_members_wide(const PatchField& field, const Vec3* q, Vec3 o,
                                          uint32_t begin, uint32_t end, double m[13]) {
  __m256d rows[3] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd()};
  __m256d moved = _mm256_setzero_pd();
  double spread = 0.0;
  for (uint32_t k = begin; k < end; ++k) {
    const Vec3 b = q[field.members[k]] - o;
    const Vec3 a = field.member_rest[k];
    const __m256d bd = _mm256_cvtps_pd(_mm_setr_ps(b.x, b.y, b.z, 0.0f));
    for (int i = 0; i < 3; ++i)
      rows[i] =
          _mm256_add_pd(rows[i], _mm256_mul_pd(_mm256_set1_pd(static_cast<double>(a[i])), bd));
    moved = _mm256_add_pd(moved, bd);
    spread += static_cast<double>(glm::dot(b, b));
  }
  alignas(32) double lanes[4];
  for (int i = 0; i < 3; ++i) {
    _mm256_store_pd(lanes, rows[i]);
    std::copy(lanes, lanes + 3, m + 3 * i);
  }
  _mm256_store_pd(lanes, moved);
  std::copy(lanes, lanes + 3, m + 9);
  m[12] = spread;
}
#endif

}  // namespace

void compute_cluster_rotations(const PatchField& field, std::span<const Vec3> deformed,
                               const std::vector<uint32_t>* sum_clusters,
                               const std::vector<uint32_t>* rotated_clusters, Scratch& scratch) {
  float* states = scratch.cluster_states.data();
  float* rotations = scratch.cluster_rotations.data();
  const Vec3* q = deformed.data();
  auto origin_of = [&](uint32_t c) { return q[field.members[field.member_offsets[c]]]; };
  const bool wide = wide_simd_enabled();
  // A cluster's sums: its cross-covariance (for the fit), its moved spread and an upper bound of
  // the fit's eigenvalue.
  auto sum_cluster = [&](uint32_t c, double matrix[9], double& moved_spread, double& bound) {
    double m[13] = {};
    const Vec3 o = origin_of(c);
    const uint32_t begin = field.member_offsets[c], end = field.member_offsets[c + 1];
#if PA_WIDE_SIMD
    if (wide)
      sum_members_wide(field, q, o, begin, end, m);
    else
#endif
      sum_members(field, q, o, begin, end, m);
    std::copy(m, m + 9, matrix);
    const double count = end - begin;
    moved_spread = m[12] - (m[9] * m[9] + m[10] * m[10] + m[11] * m[11]) / count;
    // (rest spread + moved spread) / 2 bounds the largest eigenvalue (QCP's E0), and is close
    // to it for a near-rigid cluster: Newton then takes one or two steps.
    bound = 0.5 * (field.rest_spread[c] + moved_spread);
  };
  // How far the cluster is from moving rigidly: the residual of its own best rotation relative
  // to its rest spread (0 when rigid). Stretched or collapsed clusters (a linear blend zone, a
  // pleat) then weigh little in every patch, whose rotation the rigid parts around decide.
  auto store_cluster = [&](uint32_t c, double moved_spread, bool fitted, const double r[4],
                           double lambda) {
    const double rest_spread = field.rest_spread[c];
    const double residual =
        rest_spread > 0.0 ? std::max(0.0, rest_spread + moved_spread - 2.0 * lambda) / rest_spread
                          : 0.0;
    const double ratio = residual / rigid_residual;
    float* state = states + state_stride * size_t{c};
    double rigidity = 1.0 / (1.0 + ratio * ratio);
    if (fitted) {
      for (int i = 0; i < 4; ++i)
        state[i] = static_cast<float>(r[i]);
    } else {
      rigidity = 0.0;  // no rotation: weighs nothing
      state[0] = 1.0f;
      state[1] = state[2] = state[3] = 0.0f;
    }
    const double squared = rigidity * rigidity, fourth = squared * squared;
    state[4] = static_cast<float>(rigidity);
    state[5] = static_cast<float>(fourth * fourth);  // rigidity^8
  };
  // Four clusters per fit where AVX2 runs (fit_rotations4 gives fit_lanes' bits lane by lane).
  auto fit_clusters = [&](const uint32_t* ids, uint32_t count) {
    double matrices[4][9] = {}, moved_spreads[4] = {}, bounds[4] = {}, rotations4[4][4] = {},
           lambdas[4] = {};
    for (uint32_t j = 0; j < count; ++j)
      sum_cluster(ids[j], matrices[j], moved_spreads[j], bounds[j]);
    uint32_t fitted = 0;
#if PA_WIDE_SIMD
    if (wide) {
      fitted = fit_rotations4(matrices, bounds, count, rotations4, lambdas);
    } else
#endif
    {
      for (uint32_t j = 0; j < count; ++j)
        if (fit_lanes<ScalarDoubleLane>(matrices[j], bounds[j], rotations4[j], lambdas[j]))
          fitted |= 1u << j;
    }
    for (uint32_t j = 0; j < count; ++j)
      store_cluster(ids[j], moved_spreads[j], (fitted >> j) & 1u, rotations4[j], lambdas[j]);
  };
  // A cluster's patch rotation: the weighted mean of its patch's own rotations (normalised sum
  // of quaternions), each weighted by distance and rigidity. Averaging rotations rather than
  // fitting the union of points keeps a bend's halves in proportion: two rigid halves 170
  // degrees apart average to 85, where one fit of both would be decided by which half holds a
  // few more points. Signs follow the most rigid cluster of the patch: a rigid one's rotation is
  // exact, so the halves of a joint turned by nearly 180 degrees are still averaged the short way
  // round (a collapsed, non-rigid cluster as the reference could set them against each other).
  auto rotate_cluster = [&](uint32_t c) {
    const uint32_t begin = field.patch_offsets[c], end = field.patch_offsets[c + 1];
    const PatchEntries patch{field.patch_clusters.data() + begin,
                             field.patch_weights.data() + begin, end - begin, states};
    // Two sums: the first, weighted by rigidity^8, is decided by the (near) exactly rigid
    // clusters, signed against the most rigid one; the second, with the true weights, is signed
    // against the first. A cluster turned a few degrees by a neighbouring joint then sides with its
    // limb even when the limbs are nearly 180 degrees apart (its sign against the far limb's
    // rotation alone would be a coin toss).
    // Both sums are taken in one pass, signed against the reference. Where every entry is within
    // 0.75 of it (a quaternion angle of 41 degrees), the first sum is too (the cone is convex), so
    // every entry's sign against the first sum is the one it has against the reference (their
    // angle is under 83 degrees) and the second sum is already the one signed against the first.
    // Otherwise the second sum is taken again, against the first.
    float first[4], sum[4];
#if PA_WIDE_SIMD
    if (wide) {
      PatchBlocks blocks;
      const float* ref = patch.state(load_patch_blocks(patch, blocks));
      if (!patch_sums_wide<true>(blocks, ref, first, sum))
        patch_sums_wide<false>(blocks, first, nullptr, sum);
    } else
#endif
    {
      const float* ref = states + state_stride * size_t{patch.clusters[patch_reference(patch)]};
      if (!patch_sums<true>(patch, ref, first, sum))
        patch_sums<false>(patch, first, nullptr, sum);
    }
    const float length =
        std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2] + sum[3] * sum[3]);
    float* out = rotations + rotation_stride * size_t{c};
    if (length > 1e-12f && std::isfinite(length)) {
      for (int i = 0; i < 4; ++i)
        out[i] = sum[i] / length;
    } else {
      out[0] = 2.0f;  // no rotation: left out of every blend
      out[1] = out[2] = out[3] = 0.0f;
    }
  };
  auto run = [](const std::vector<uint32_t>* list, uint32_t all, const auto& body) {
    const uint32_t count = list ? static_cast<uint32_t>(list->size()) : all;
    tbb::parallel_for(
        tbb::blocked_range<uint32_t>(0, count, cluster_grain),
        [&](const tbb::blocked_range<uint32_t>& range) {
          for (uint32_t i = range.begin(); i != range.end(); ++i)
            body(list ? (*list)[i] : i);
        },
        tbb::static_partitioner());
  };
  {
    const uint32_t count =
        sum_clusters ? static_cast<uint32_t>(sum_clusters->size()) : field.cluster_count;
    tbb::parallel_for(
        tbb::blocked_range<uint32_t>(0, count, cluster_grain),
        [&](const tbb::blocked_range<uint32_t>& range) {
          uint32_t ids[4];
          for (uint32_t i = range.begin(); i < range.end(); i += 4) {
            const uint32_t n = std::min(4u, range.end() - i);
            for (uint32_t j = 0; j < n; ++j)
              ids[j] = sum_clusters ? (*sum_clusters)[i + j] : i + j;
            fit_clusters(ids, n);
          }
        },
        tbb::static_partitioner());
  }
  run(rotated_clusters, field.cluster_count, rotate_cluster);
}

static_assert(guard_inner_degrees == 3.0f && guard_outer_degrees == 20.0f,
              "guard_lanes.hpp holds their sines and cosines");
static_assert(max_blend_clusters == guard_blend_slots);

GuardView guard_view(const PatchField& field, const float* rotations) {
  static_assert(rotation_stride == 4 && sizeof(glm::quat) == 4 * sizeof(float));
  return GuardView{field.blend_clusters.data(), field.blend_weights.data(),
                   reinterpret_cast<const float*>(field.rest_frame.data()), rotations};
}

GuardAction guard_frame(const PatchField& field, const float* rotations, uint32_t v, Frame& frame) {
  GuardLanes<float> in{};
  const float* rows[guard_blend_slots];
  const uint32_t used = blend_rows(guard_view(field, rotations), v, rows, in.weight);
  for (uint32_t k = 0; k < used; ++k)
    for (int i = 0; i < 4; ++i)
      in.q[k][i] = rows[k][i];
  const glm::quat& rest = field.rest_frame[v];
  in.rest[0] = rest.w;
  in.rest[1] = rest.x;
  in.rest[2] = rest.y;
  in.rest[3] = rest.z;
  for (int c = 0; c < 3; ++c) {
    in.axis[c] = frame.x[c];
    in.axis[3 + c] = frame.y[c];
    in.axis[6 + c] = frame.z[c];
  }
  const GuardDecision<ScalarLane> decision = guard_rule<ScalarLane>(in);
  if (decision.kept)
    return GuardAction::kept;
  const float* axis = decision.axis;
  frame = Frame{Vec3(axis[0], axis[1], axis[2]), Vec3(axis[3], axis[4], axis[5]),
                Vec3(axis[6], axis[7], axis[8])};
  return decision.replaced ? GuardAction::replaced : GuardAction::turned;
}

#if !PA_WIDE_SIMD
uint32_t guard_frames8(const GuardView&, const uint32_t*, uint32_t, float*) {
  return 0;  // never called: wide_simd_enabled() is false
}
#endif

}  // namespace pa::tangent_space::detail
