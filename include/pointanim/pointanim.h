/* Point Animation plugin: the C ABI, the only thing hosts see.
 *
 * Conventions (after Embree's rtc API):
 * - Opaque handles: pa_layer (the deformer of one mesh: bind data, evaluation, and a stack of
 *   one or more named layers, bottom to top, each with keys, interpolation, weight keys, a mask,
 *   mute and solo) and pa_picker (rays, brushes). Layers of a stack are addressed by index
 *   (0 = bottom); calls that name no index (keys, interpolation, edits, strokes, weight keys,
 *   mask) act on the current layer, chosen with pa_layer_stack_select.
 * - A layer is time-driven (keys by frame) or pose-driven (keys at poses of its driver joints,
 *   docs/poses.md). Evaluations and edits read the pose last given to pa_layer_set_pose: for
 *   every pose layer, bottom to top, one rotation per driver; a stack without pose layers needs
 *   none.
 * - Every call returns a pa_status; PA_OK is 0. On failure the handle's last error message
 *   (pa_layer_last_error / pa_picker_last_error) says what went wrong; calls that have no
 *   handle yet (create) leave it in pa_last_error(), which is per thread.
 * - No C++ exception ever crosses this boundary.
 * - Positions are float32 x,y,z triples, vertex-major (3 * vertex_count floats).
 * - Thread safety: calls on distinct handles may run concurrently. On one pa_layer,
 *   pa_layer_evaluate (and other const queries) may run concurrently with each other; every
 *   call that changes a layer (pa_layer_set_pose too) must not overlap any other call on it. A
 *   pa_picker is driven from one thread at a time.
 * - Strings returned by the library stay valid until the next call on the same handle.
 */
#ifndef POINTANIM_H
#define POINTANIM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(PA_BUILDING_PLUGIN)
#define PA_API __attribute__((visibility("default")))
#else
#define PA_API
#endif

/* The ABI version this header describes; compare with pa_abi_version() after dlopen. */
#define PA_ABI_VERSION 7

typedef enum pa_status {
  PA_OK = 0,
  PA_ERROR_INVALID_ARGUMENT = 1,  /* null pointer, wrong size, non-finite number, bad enum */
  PA_ERROR_NOT_BOUND = 2,         /* the layer needs pa_layer_bind first */
  PA_ERROR_NOT_FOUND = 3,         /* no key at that frame, nothing to undo/redo */
  PA_ERROR_TOPOLOGY_MISMATCH = 4, /* a layer file saved on another mesh */
  PA_ERROR_PARSE = 5,             /* a malformed layer file */
  PA_ERROR_IO = 6,                /* a file could not be read or written */
  PA_ERROR_STATE = 7,             /* e.g. drag without press */
  PA_ERROR_OUT_OF_MEMORY = 8,
  PA_ERROR_INTERNAL = 9,
  PA_ERROR_INACTIVE_LAYER = 10 /* an edit on a muted (or not solo) layer: nothing changed */
} pa_status;

typedef enum pa_interpolation {
  PA_INTERPOLATION_STEP = 0,
  PA_INTERPOLATION_LINEAR = 1,
  PA_INTERPOLATION_CATMULL_ROM = 2,
  /* The two sentinels make every 32-bit value representable, so that a wrong value from a host
   * is refused with PA_ERROR_INVALID_ARGUMENT instead of being undefined behaviour in the
   * library (as Vulkan's *_MAX_ENUM); they are never valid arguments. Likewise below. */
  PA_INTERPOLATION_MIN_ENUM = -0x7fffffff - 1,
  PA_INTERPOLATION_MAX_ENUM = 0x7fffffff
} pa_interpolation;

typedef enum pa_tool {
  PA_TOOL_MOVE = 0,
  PA_TOOL_SMOOTH = 1,
  PA_TOOL_INFLATE = 2,
  PA_TOOL_ERASE = 3,
  PA_TOOL_MASK = 4,   /* paints the current layer's mask toward 0: m <- m (1 - w) */
  PA_TOOL_UNMASK = 5, /* paints it toward 1: m <- m + (1 - m) w */
  PA_TOOL_MIN_ENUM = -0x7fffffff - 1,
  PA_TOOL_MAX_ENUM = 0x7fffffff
} pa_tool;

typedef enum pa_falloff {
  PA_FALLOFF_SMOOTH = 0,
  PA_FALLOFF_LINEAR = 1,
  PA_FALLOFF_CONSTANT = 2,
  PA_FALLOFF_SPHERE = 3,
  PA_FALLOFF_MIN_ENUM = -0x7fffffff - 1,
  PA_FALLOFF_MAX_ENUM = 0x7fffffff
} pa_falloff;

/* The plane later edits are mirrored across: where the rest positions' x, y or z is 0. */
typedef enum pa_mirror {
  PA_MIRROR_NONE = 0,
  PA_MIRROR_X = 1,
  PA_MIRROR_Y = 2,
  PA_MIRROR_Z = 3,
  PA_MIRROR_MIN_ENUM = -0x7fffffff - 1,
  PA_MIRROR_MAX_ENUM = 0x7fffffff
} pa_mirror;

typedef struct pa_layer pa_layer;
typedef struct pa_picker pa_picker;

/* A point on the displayed surface: triangle of the fan triangulation (polygon order), Embree
 * barycentrics (p = (1-u-v) A + u B + v C), world position, nearest corner, ray distance. */
typedef struct pa_surface_point {
  uint32_t triangle;
  float u, v;
  float position[3];
  uint32_t nearest_vertex;
  float distance;
} pa_surface_point;

/* ---- library ---- */

/* The ABI version the library implements (PA_ABI_VERSION of its build). */
PA_API uint32_t pa_abi_version(void);
/* The library's version as "major.minor.patch"; static storage. */
PA_API const char* pa_version_string(void);
/* The message of the last failed call on this thread that had no handle to report to. */
PA_API const char* pa_last_error(void);
/* Frees memory the library returned (pa_layer_save_memory). Null is allowed. */
PA_API void pa_free(void* memory);
/* Limits the threads the library's parallel work (bind, evaluate, frames, edits, BVH builds and
 * refits) may use: count >= 1 runs every later call in a oneTBB task arena of that many threads;
 * 0 restores the default (every CPU the process may use). Only this library's work is limited,
 * not other oneTBB users of the process. Results are the same bits with any count. Not to be
 * called while another call into the library is running. */
PA_API pa_status pa_set_thread_count(uint32_t count);
/* The number of threads the library's parallel work may use now (>= 1). */
PA_API uint32_t pa_thread_count(void);
/* Linear blend skinning for a host that poses its own rig (Blender's Armature modifier with
 * vertex groups): out[v] = sum_i w_vi M_j rest[v] / sum_i w_vi, j = joints[v * influences + i],
 * or base_matrix rest[v] where the weights add up to at most 1e-4. matrices: joint_count
 * row-major 3x4 affine maps (12 floats each); weights >= 0. Errors go to pa_last_error (out
 * may then be partly written). */
PA_API pa_status pa_skin_linear(uint32_t vertex_count, const float* rest_xyz,
                                uint32_t influences, const uint32_t* joints, const float* weights,
                                uint32_t joint_count, const float* matrices,
                                const float* base_matrix, float* out_xyz);
/* out[v] = M (in[v], 1) for a row-major 3x4 affine map M (12 floats), in double, rounded once
 * (a permutation of the axes with signs is exact); in_xyz may be out_xyz. For hosts whose own
 * array arithmetic is slow per frame (Blender's numpy: 0.8 ms for 100k points against about 0.2
 * here). Errors go to pa_last_error. */
PA_API pa_status pa_transform_points(uint32_t count, const float* in_xyz, const float* matrix,
                                     float* out_xyz);

/* ---- layer ---- */

/* Creates an unbound layer on a polygon mesh: polygon_count sizes (each >= 3) and
 * sum(sizes) corner indices (each < vertex_count). */
PA_API pa_status pa_layer_create(uint32_t vertex_count, const uint32_t* polygon_sizes,
                                 uint32_t polygon_count, const uint32_t* polygon_indices,
                                 pa_layer** out_layer);
/* Destroys a layer; null is allowed. */
PA_API void pa_layer_destroy(pa_layer* layer);
/* The message of the last failed call on this layer ("" when none). */
PA_API const char* pa_layer_last_error(const pa_layer* layer);
/* Vertex count the layer was created with. */
PA_API pa_status pa_layer_vertex_count(const pa_layer* layer, uint32_t* out_count);

/* Binds to the rest positions (3 * vertex_count floats): adjacency and tangent anchors.
 * Separates set-up from per-frame calls, like a commit. Keys are kept. */
PA_API pa_status pa_layer_bind(pa_layer* layer, const float* rest_xyz);
/* What moves together (vertex_count keys, e.g. a hash of each vertex's skin joints and weights;
 * null: position alone): vertices weld where rest positions and keys are equal. Rebinds a bound
 * layer. */
PA_API pa_status pa_layer_set_weld_keys(pa_layer* layer, const uint64_t* keys);
/* The skin as a hint of what moves as one, for the fold guard's clusters and patches
 * (docs/tangent-space.md): per vertex `influences` joint indices (joints) and weights in [0, 1]
 * (weights), vertex_count * influences of each, as glTF's JOINTS_0/WEIGHTS_0; influences 0 (the
 * pointers ignored): none, the default. Rebinds a bound layer. */
PA_API pa_status pa_layer_set_skin_hint(pa_layer* layer, uint32_t influences,
                                        const uint32_t* joints, const float* weights);
/* Mirrors later edits (pa_layer_set_displayed, pa_layer_apply_stroke) across `axis`'s rest plane
 * (docs/picking.md, "Mirror"); PA_MIRROR_NONE stops. A setting, not history. */
PA_API pa_status pa_layer_set_mirror(pa_layer* layer, pa_mirror axis);
/* Number of vertices welded to a lower-index vertex (they share its frame and offsets). */
PA_API pa_status pa_layer_welded_count(const pa_layer* layer, uint32_t* out_count);
/* Number of vertices whose tangent frame uses a fallback (isolated, degenerate ring). */
PA_API pa_status pa_layer_fallback_count(const pa_layer* layer, uint32_t* out_count);
/* Bytes the layer holds beyond its mesh description: bind data (adjacency, anchors), the
 * evaluation scratch buffers and caches it keeps for reuse, the keys' entries, and the undo/redo
 * history. Any output pointer may be null. */
PA_API pa_status pa_layer_memory(const pa_layer* layer, uint64_t* out_bind_bytes,
                                 uint64_t* out_scratch_bytes, uint64_t* out_key_bytes,
                                 uint64_t* out_history_bytes);

/* Relax settings of the frames' private copy: iterations >= 0, strength in [0, 1]. */
PA_API pa_status pa_layer_set_relax(pa_layer* layer, uint32_t iterations, float strength);
PA_API pa_status pa_layer_get_relax(const pa_layer* layer, uint32_t* out_iterations,
                                    float* out_strength);
/* The current layer's interpolation between keys (and between its weight keys). */
PA_API pa_status pa_layer_set_interpolation(pa_layer* layer, pa_interpolation mode);
PA_API pa_status pa_layer_get_interpolation(const pa_layer* layer, pa_interpolation* out_mode);

/* displayed = skinned + M(frame) * sum over the active layers of weight * mask * interpolated
 * offset (3 * vertex_count floats each; the two buffers may be the same), one set of tangent
 * frames for the stack. `frame` may be fractional. A non-finite skinned position is refused
 * while the untouched vertices are copied: displayed may then hold part of that copy. */
PA_API pa_status pa_layer_evaluate(const pa_layer* layer, double frame, const float* skinned_xyz,
                                   float* displayed_xyz);
/* The same without the current layer: pass it to pa_picker_set_mesh as the erase target, so that
 * erase scales the current layer's offset by 1 - w (for a one-layer stack it is skinned). */
PA_API pa_status pa_layer_evaluate_without_current(const pa_layer* layer, double frame,
                                                   const float* skinned_xyz, float* displayed_xyz);
/* The tangent frames at this skinned pose: 9 floats per vertex, x then y then z axis. */
PA_API pa_status pa_layer_frames(const pa_layer* layer, const float* skinned_xyz,
                                 float* frames_xyz9);

/* Commits one undo step: at integer `frame`, sets the displayed positions of `count` vertices
 * (`vertices[i]` gets displayed_xyz[3i..3i+2]), given the skinned pose of that frame, by changing
 * the current layer's key there (created if missing, holding the interpolated value), divided by
 * its weight times mask (vertices where that is below 1e-6 stay); PA_ERROR_INACTIVE_LAYER when
 * the current layer is not active. On a pose layer the key is the one of the pose set with
 * pa_layer_set_pose (within 1e-4 rad), else a new key named `frame` at that pose. */
PA_API pa_status pa_layer_set_displayed(pa_layer* layer, int32_t frame, const float* skinned_xyz,
                                        uint32_t count, const uint32_t* vertices,
                                        const float* displayed_xyz);

/* Number of keys of the current layer. */
PA_API pa_status pa_layer_key_count(const pa_layer* layer, uint32_t* out_count);
/* Key `index` (ascending by frame): its frame and number of stored vertex offsets. */
PA_API pa_status pa_layer_key_info(const pa_layer* layer, uint32_t index, int32_t* out_frame,
                                   uint32_t* out_vertex_count);
/* Deletes the current layer's key at `frame` (of a pose layer: the key made at that frame) as one
 * undo step; PA_ERROR_NOT_FOUND when there is none, PA_ERROR_INACTIVE_LAYER when the layer is not
 * active. */
PA_API pa_status pa_layer_delete_key(pa_layer* layer, int32_t frame);
/* Undo / redo the stack's last committed step (edit, mask stroke, key deletion, weight key or its
 * deletion, on whichever layer); PA_ERROR_NOT_FOUND when nothing to do. */
PA_API pa_status pa_layer_undo(pa_layer* layer);
PA_API pa_status pa_layer_redo(pa_layer* layer);

/* Writes the stack file (docs/layer-file.md) atomically: temporary file, then rename. */
PA_API pa_status pa_layer_save_file(const pa_layer* layer, const char* path);
/* Replaces the stack and settings from a stack file (or a version 1 or 2 layer file, as a
 * one-layer stack) and clears the undo history; the layer is unchanged on any error. */
PA_API pa_status pa_layer_load_file(pa_layer* layer, const char* path);
/* The layer file in memory (not NUL-terminated); free *out_data with pa_free. */
PA_API pa_status pa_layer_save_memory(const pa_layer* layer, char** out_data, size_t* out_size);
PA_API pa_status pa_layer_load_memory(pa_layer* layer, const char* data, size_t size);

/* ---- the stack (settings, not undo steps) ---- */

/* Number of layers in the stack (>= 1; a new pa_layer has one, named "Layer 1"). */
PA_API pa_status pa_layer_stack_count(const pa_layer* layer, uint32_t* out_count);
/* Adds an empty layer named `name` (non-empty, unique in the stack) on top (weight 1, mask 1,
 * catmull-rom) and makes it current; *out_index (may be null) receives its index. */
PA_API pa_status pa_layer_stack_add(pa_layer* layer, const char* name, uint32_t* out_index);
/* The index of the layer named `name`; PA_ERROR_NOT_FOUND when the stack has none. */
PA_API pa_status pa_layer_stack_find(const pa_layer* layer, const char* name, uint32_t* out_index);
/* Makes layer `index` the current layer. */
PA_API pa_status pa_layer_stack_select(pa_layer* layer, uint32_t index);
/* The index of the current layer. */
PA_API pa_status pa_layer_stack_current(const pa_layer* layer, uint32_t* out_index);
/* The name of layer `index`, valid until the next call that changes the stack. */
PA_API pa_status pa_layer_stack_name(const pa_layer* layer, uint32_t index, const char** out_name);
/* Renames layer `index` (non-empty, unique in the stack). */
PA_API pa_status pa_layer_stack_rename(pa_layer* layer, uint32_t index, const char* name);
/* Removes layer `index` and its undo steps; the last layer is refused (invalid argument). */
PA_API pa_status pa_layer_stack_remove(pa_layer* layer, uint32_t index);
/* Moves layer `from` to position `to`; the others keep their order. */
PA_API pa_status pa_layer_stack_move(pa_layer* layer, uint32_t from, uint32_t to);
/* Sets layer `index`'s mute flag (0 or 1). */
PA_API pa_status pa_layer_stack_set_mute(pa_layer* layer, uint32_t index, int mute);
/* Sets layer `index`'s solo flag (0 or 1): while any layer is solo, only solo layers show. */
PA_API pa_status pa_layer_stack_set_solo(pa_layer* layer, uint32_t index, int solo);
/* Layer `index`'s mute and solo flags and whether it is active (shown); pointers may be null. */
PA_API pa_status pa_layer_stack_flags(const pa_layer* layer, uint32_t index, int* out_mute,
                                      int* out_solo, int* out_active);
/* Layer `index`'s keys, weight keys and vertices whose mask is below 1; pointers may be null. */
PA_API pa_status pa_layer_stack_info(const pa_layer* layer, uint32_t index, uint32_t* out_keys,
                                     uint32_t* out_weight_keys, uint32_t* out_masked_vertices);

/* ---- pose-driven layers (settings, not undo steps; docs/poses.md) ---- */

/* Makes layer `index` pose-driven by `count` >= 1 joints (non-empty, unique names, which the
 * host maps to its skeleton); refused (invalid argument) when the layer has keys. */
PA_API pa_status pa_layer_stack_set_drivers(pa_layer* layer, uint32_t index,
                                            const char* const* names, uint32_t count);
/* The number of driver joints of layer `index` (0 for a time-driven layer). */
PA_API pa_status pa_layer_stack_driver_count(const pa_layer* layer, uint32_t index,
                                             uint32_t* out_count);
/* The name of driver `driver` of layer `index`, valid until the next call that changes the
 * stack. */
PA_API pa_status pa_layer_stack_driver_name(const pa_layer* layer, uint32_t index,
                                            uint32_t driver, const char** out_name);
/* Sets pose layer `index`'s RBF radius, radians, finite and > 0 (a new pose layer has 0.5). */
PA_API pa_status pa_layer_stack_set_pose_radius(pa_layer* layer, uint32_t index, double radius);
/* The RBF radius of pose layer `index`. */
PA_API pa_status pa_layer_stack_pose_radius(const pa_layer* layer, uint32_t index,
                                            double* out_radius);
/* The number of rotations a pose of this stack holds: the drivers of all its pose layers. */
PA_API pa_status pa_layer_pose_size(const pa_layer* layer, uint32_t* out_count);
/* Sets the pose later evaluations and edits use: `count` (pa_layer_pose_size) rotations as x, y,
 * z, w quaternions, each driver's local rotation relative to its rest, for every pose layer
 * bottom to top in its driver order (null with count 0: none). Refused (invalid argument) for
 * another count or a rotation that is not finite or not unit to 1e-3; the pose is then unchanged.
 * Changing the stack's drivers makes the pose stale: evaluations refuse it until it is set again. */
PA_API pa_status pa_layer_set_pose(pa_layer* layer, const float* rotations_xyzw, uint32_t count);
/* Key `index` (ascending by frame) of the current layer, a pose layer: the pose it was made at,
 * one x, y, z, w rotation per driver (room for 4 * pa_layer_stack_driver_count floats). */
PA_API pa_status pa_layer_key_pose(const pa_layer* layer, uint32_t index, float* out_rotations_xyzw);

/* ---- the current layer's weight track and mask (undo steps) ---- */

/* Sets or replaces the weight key at `frame` (any finite value) as one undo step;
 * PA_ERROR_INACTIVE_LAYER when the current layer is not active. */
PA_API pa_status pa_layer_set_weight_key(pa_layer* layer, int32_t frame, double value);
/* Deletes the weight key at `frame` as one undo step; PA_ERROR_NOT_FOUND when there is none. */
PA_API pa_status pa_layer_delete_weight_key(pa_layer* layer, int32_t frame);
/* Number of weight keys. */
PA_API pa_status pa_layer_weight_key_count(const pa_layer* layer, uint32_t* out_count);
/* Weight key `index` (ascending by frame): its frame and value. */
PA_API pa_status pa_layer_weight_key_info(const pa_layer* layer, uint32_t index, int32_t* out_frame,
                                          double* out_value);
/* The weight at `frame` (1 without weight keys; interpolated like offsets, held outside). */
PA_API pa_status pa_layer_weight_at(const pa_layer* layer, double frame, double* out_weight);
/* Replaces the mask with vertex_count values in [0, 1] (null: 1 everywhere) as one undo step. */
PA_API pa_status pa_layer_set_mask(pa_layer* layer, const float* mask);
/* Writes the mask, vertex_count values. */
PA_API pa_status pa_layer_get_mask(const pa_layer* layer, float* out_mask);

/* ---- transfer (topology change) ---- */

/* What pa_layer_transfer did. */
typedef struct pa_transfer_report {
  uint32_t vertex_count;         /* vertices of the new mesh */
  uint32_t matched;              /* within the tolerance: they received interpolated offsets */
  uint32_t unmatched;            /* farther from the old surface: no offset */
  uint32_t keys;                 /* keys transferred (every key of the source, same frames) */
  uint32_t degenerate_triangles; /* zero-area triangles of the old surface (searched as edges) */
  double tolerance;              /* the tolerance used, in scene units */
  double max_distance;           /* largest distance of a matched vertex to the old surface */
} pa_transfer_report;

/* Maps the keys of the current layer of `source` (a layer on the old mesh, whose rest positions are
 * source_rest_xyz) onto `target` (a layer on the new mesh, rest positions target_rest_xyz): for
 * each new rest vertex the closest point on the old rest surface, where every key's tangent-space
 * offsets are interpolated by barycentric weights. New vertices farther than `tolerance` (scene
 * units; a negative value selects the default, 1% of the old mesh's bounding-box diagonal) get no
 * offset. Replaces the keys of the target's current layer, copies interpolation and relax settings,
 * clears its undo history; the target is unchanged on any error. `out_unmatched_vertices` may be
 * null, else it receives the unmatched new vertices, ascending (room for the target's vertex
 * count). A result that could exceed 2^28 key entries is refused (PA_ERROR_INVALID_ARGUMENT), and
 * so is a pose-driven current layer on either side (not transferable yet). */
PA_API pa_status pa_layer_transfer(const pa_layer* source, const float* source_rest_xyz,
                                   pa_layer* target, const float* target_rest_xyz, double tolerance,
                                   pa_transfer_report* out_report,
                                   uint32_t* out_unmatched_vertices);

/* ---- export to glTF morph targets (docs/export.md) ---- */

/* What pa_export_gltf exports. */
typedef struct pa_export_options {
  double fps;                 /* frame f is at time f / fps, as the host evaluates it; > 0 */
  double tolerance;           /* largest distance to pa_layer_evaluate at any frame, scene units;
                               * negative: 1e-3 of the skinned mesh's bounding-box diagonal */
  uint32_t animation_count;   /* 0: every animation of the scene */
  const uint32_t* animations; /* animation_count indices into the scene's animations */
  /* 0 (layer_vertex_of ignored): the layer is on the scene's mesh. Else the scene's vertex count
   * and layer_vertex_of[v] = the layer vertex scene vertex v shows: the layer stays on its own
   * mesh (a host's, which the scene's splits and renumbers), each copy gets its vertex's offset,
   * mask and frame; every layer vertex needs a copy. */
  uint32_t vertex_map_count;
  const uint32_t* layer_vertex_of;
} pa_export_options;

/* What pa_export_gltf wrote. Errors are distances in scene units; frames are checked from 0 to
 * the last frame of each exported animation. */
typedef struct pa_export_report {
  uint32_t existing_targets;  /* morph targets the mesh had (kept, before the new ones) */
  uint32_t key_targets;       /* one per key of the active layers */
  uint32_t residual_targets;  /* added where the key targets' error was largest */
  uint32_t negated_copies;    /* of those, targets stored twice so that every weight is in
                               * [0, 1] (Blender's shape keys clamp weights) */
  uint32_t sparse_targets;    /* new targets stored as sparse accessors */
  uint32_t clips;             /* animations given a weights channel */
  uint32_t frames;            /* frames checked, summed over the clips */
  uint32_t support_vertices;  /* vertices the new targets move */
  uint32_t singular_vertices; /* vertices whose blended skin matrix is near-singular at a frame */
  uint32_t singular_samples;  /* (vertex, frame) pairs where it is */
  int32_t step_weights;       /* 1: STEP weight samplers (every active layer steps), 0: LINEAR */
  double size;                /* largest bounding-box diagonal of the skinned mesh at a frame */
  double tolerance;           /* the tolerance used */
  double key_frame_tolerance; /* the bound of key frames: 1e-5 of the size */
  double max_error;           /* largest distance of a played-back vertex to the layer's result */
  uint32_t worst_animation;   /* where max_error is: animation, frame and vertex */
  int32_t worst_frame;
  uint32_t worst_vertex;
  double max_regular_error;   /* the same where the vertex's blended skin matrix is not
                               * near-singular (there no pre-skin delta reaches every offset):
                               * what the tolerance holds */
  double max_key_frame_error; /* the same over the key frames */
  uint64_t file_bytes;        /* size of the written .glb */
  const char* notes;          /* what was approximated or kept as it was, one per line ("" when
                               * nothing); valid until the next pa_export_gltf on the layer */
} pa_export_report;

/* Writes out_glb_path (atomically: temporary file, then rename) as the glTF scene at
 * scene_path (.gltf or .glb: every node, skin, material, animation and morph target kept) plus,
 * on its skinned mesh, morph targets whose weights channels, one per exported animation, make
 * any glTF viewer show what pa_layer_evaluate shows (within options->tolerance at every frame,
 * 1e-5 of the size at key frames, and at every frame where an animation reaches a pose key's
 * pose). Pose layers are posed per frame from the animation, as the reference host poses them for
 * bake (the pose set with pa_layer_set_pose is not used). `layer` must be created on that scene's
 * mesh (merged primitives, in order) and bound to its rest positions, or be given a vertex map
 * (options->layer_vertex_of) onto it. Bad input (not a skinned glTF, another mesh, a bad vertex
 * map, an animation index past the scene's, a bad fps or tolerance, a pose layer driven by a
 * joint the scene's skin lacks) writes nothing. */
PA_API pa_status pa_export_gltf(const pa_layer* layer, const char* scene_path,
                                const char* out_glb_path, const pa_export_options* options,
                                pa_export_report* out_report);

/* ---- picker ---- */

/* Creates a picker on the same polygon mesh description as pa_layer_create. */
PA_API pa_status pa_picker_create(uint32_t vertex_count, const uint32_t* polygon_sizes,
                                  uint32_t polygon_count, const uint32_t* polygon_indices,
                                  pa_picker** out_picker);
PA_API void pa_picker_destroy(pa_picker* picker);
PA_API const char* pa_picker_last_error(const pa_picker* picker);

/* Sets the displayed positions of the current frame and those erase moves toward
 * (pa_layer_evaluate_without_current: the skinned ones for one layer); refits the BVH. */
PA_API pa_status pa_picker_set_mesh(pa_picker* picker, const float* displayed_xyz,
                                    const float* skinned_xyz);
/* Perspective camera of click-session-v1: eye, target, up (3 floats each as doubles). */
PA_API pa_status pa_picker_set_camera(pa_picker* picker, const double eye[3],
                                      const double target[3], const double up[3], double fov_y_deg,
                                      uint32_t width, uint32_t height);
/* Orthographic camera (the `ortho_camera` session event): eye, target, up as for
 * pa_picker_set_camera, `view_height` > 0 the view's vertical extent in world units. Rays start
 * at eye + sx r + sy u and run along the view direction. */
PA_API pa_status pa_picker_set_ortho_camera(pa_picker* picker, const double eye[3],
                                            const double target[3], const double up[3],
                                            double view_height, uint32_t width, uint32_t height);
/* The unit ray direction through pixel (x, y); its origin is pa_picker_ray_origin (the eye for
 * a perspective camera). */
PA_API pa_status pa_picker_ray(const pa_picker* picker, double x, double y,
                               double out_direction[3]);
/* The origin of the ray through pixel (x, y). */
PA_API pa_status pa_picker_ray_origin(const pa_picker* picker, double x, double y,
                                      double out_origin[3]);
/* Casts the pixel's ray: *out_hit = 1 and *out_point filled when it hits, else *out_hit = 0. */
PA_API pa_status pa_picker_pick(const pa_picker* picker, double x, double y, int* out_hit,
                                pa_surface_point* out_point);
/* Sets the brush for later strokes: radius > 0 world units. */
PA_API pa_status pa_picker_set_brush(pa_picker* picker, pa_tool tool, double radius,
                                     double strength, pa_falloff falloff);

/* Starts a stroke at pixel (x, y); *out_hit = 0 when the ray misses (no stroke starts). */
PA_API pa_status pa_picker_press(pa_picker* picker, double x, double y, int* out_hit,
                                 pa_surface_point* out_point);
/* Updates the stroke's preview; then pa_picker_result_* describe the previewed positions. */
PA_API pa_status pa_picker_drag(pa_picker* picker, double x, double y);
/* Ends the stroke; pa_picker_result_* then hold its final result. */
PA_API pa_status pa_picker_release(pa_picker* picker, double x, double y);
/* The last drag/release result: number of touched vertices, then their indices (ascending)
 * and new displayed positions (3 floats each). Buffers are the caller's. */
PA_API pa_status pa_picker_result_count(const pa_picker* picker, uint32_t* out_count);
PA_API pa_status pa_picker_result_get(const pa_picker* picker, uint32_t* out_vertices,
                                      float* out_displayed_xyz);
/* The last drag/release result's brush weights w (one per touched vertex, in result order). */
PA_API pa_status pa_picker_result_weights(const pa_picker* picker, float* out_weights);
/* Commits the last release's result into `layer`'s current layer at `frame`: mask and unmask
 * paint its mask with the weights, other tools are pa_layer_set_displayed with the result. */
PA_API pa_status pa_layer_apply_stroke(pa_layer* layer, const pa_picker* picker, int32_t frame,
                                       const float* skinned_xyz);

#ifdef __cplusplus
}
#endif

#endif /* POINTANIM_H */
