# SPDX-License-Identifier: MIT
"""Moving mesh data between Blender and the plugin, and the two coordinate systems.

The plugin, the reference host and click sessions use glTF axes (Y up); Blender is Z up.
The conversion is the one Blender's glTF importer uses:
    glTF (x, y, z) = Blender (x, z, -y)        Blender (x, y, z) = glTF (x, -z, y)
It is a rotation (no scaling), so lengths such as the brush radius are the same in both.

All per-vertex data moves with foreach_get/foreach_set on flat float32 buffers and is
transformed with numpy: there is no per-vertex Python loop here.
"""

import numpy as np

# Rows map Blender coordinates to glTF coordinates: g = BLENDER_TO_GLTF @ b.
BLENDER_TO_GLTF = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
GLTF_TO_BLENDER = BLENDER_TO_GLTF.T


def to_gltf(blender_xyz):
    """(n, 3) Blender coordinates to glTF ones; a pure axis permutation with one sign, so it
    is exact in float32."""
    b = np.asarray(blender_xyz, dtype=np.float32).reshape(-1, 3)
    return np.ascontiguousarray(np.stack([b[:, 0], b[:, 2], -b[:, 1]], axis=1))


def to_blender(gltf_xyz):
    g = np.asarray(gltf_xyz, dtype=np.float32).reshape(-1, 3)
    return np.ascontiguousarray(np.stack([g[:, 0], -g[:, 2], g[:, 1]], axis=1))


def vector_to_gltf(v):
    """One Blender vector (3 numbers) to a glTF tuple of Python floats."""
    return (float(v[0]), float(v[2]), -float(v[1]))


def vector_to_blender(v):
    return (float(v[0]), -float(v[2]), float(v[1]))


def matrix_array(matrix):
    """A mathutils 4x4 Matrix as a float64 numpy array."""
    return np.array([list(row) for row in matrix], dtype=np.float64)


def transform_points(matrix4, xyz):
    """(n, 3) float32 points through a 4x4 affine matrix (float64 arithmetic)."""
    m = np.asarray(matrix4, dtype=np.float64)
    p = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    return np.ascontiguousarray((p @ m[:3, :3].T + m[:3, 3]).astype(np.float32))


def affine_float32(matrix4):
    """(rotation part transposed, translation) of a 4x4 affine matrix as float32 arrays, for
    transform_into: points as rows times the transposed 3x3."""
    m = np.asarray(matrix4, dtype=np.float64)
    return np.ascontiguousarray(m[:3, :3].T, dtype=np.float32), m[:3, 3].astype(np.float32)


def transform_into(points, rotation_t, translation, out):
    """out = points @ rotation_t + translation, float32, without temporaries (the per-frame
    path: one BLAS call and at most one add; a permutation with signs, such as the axis
    conversion alone, is exact)."""
    np.matmul(points, rotation_t, out=out)
    if translation.any():
        out += translation
    return out


def vertex_positions(mesh):
    """The mesh's vertex coordinates as float32 (n, 3)."""
    buffer = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", buffer)
    return buffer.reshape(-1, 3)


def set_vertex_positions(mesh, xyz):
    buffer = np.ascontiguousarray(xyz, dtype=np.float32).reshape(-1)
    mesh.vertices.foreach_set("co", buffer)
    mesh.update()


def polygon_topology(mesh):
    """(polygon sizes, corner vertex indices in polygon order), uint32, as pa_layer_create
    takes them. Blender stores a polygon's corners as consecutive loops from loop_start."""
    count = len(mesh.polygons)
    sizes = np.empty(count, dtype=np.int64)
    starts = np.empty(count, dtype=np.int64)
    mesh.polygons.foreach_get("loop_total", sizes)
    mesh.polygons.foreach_get("loop_start", starts)
    loop_vertices = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", loop_vertices)
    expected_starts = np.concatenate(([0], np.cumsum(sizes)[:-1])) if count else sizes
    if np.array_equal(starts, expected_starts):
        corners = loop_vertices[: int(sizes.sum())]
    else:  # loops not in polygon order: gather each polygon's run
        offsets = np.repeat(starts - expected_starts, sizes)
        corners = loop_vertices[np.arange(int(sizes.sum())) + offsets]
    return sizes.astype(np.uint32), corners.astype(np.uint32)


def topology_signature(vertex_count, sizes, corners):
    """A cheap fingerprint to notice that a mesh's topology changed under a layer."""
    return (
        int(vertex_count),
        len(sizes),
        len(corners),
        int(np.sum(corners, dtype=np.uint64)),
        int(np.sum(corners[::7].astype(np.uint64) * np.arange(1, len(corners[::7]) + 1))),
    )


def skin_hint(mesh, max_influences=8):
    """Per vertex its vertex groups (index, weight), the heaviest max_influences of them, weights
    normalised to sum 1 as the Armature modifier does: the fold guard's hint of what moves as one
    (pa_layer_set_skin_hint). Returns (joints, weights) arrays of shape (vertex_count, k), k = 0
    when no vertex has a group."""
    rows = []
    for vertex in mesh.vertices:
        groups = sorted(
            ((float(g.weight), g.group) for g in vertex.groups if g.weight > 0.0), reverse=True
        )[:max_influences]
        rows.append(groups)
    influences = max((len(r) for r in rows), default=0)
    joints = np.zeros((len(rows), influences), dtype=np.uint32)
    weights = np.zeros((len(rows), influences), dtype=np.float32)
    for index, groups in enumerate(rows):
        total = sum(w for w, _ in groups)
        for slot, (weight, group) in enumerate(groups):
            joints[index, slot] = group
            weights[index, slot] = min(1.0, weight / total)
    return joints, weights


def weld_keys(mesh):
    """Per vertex a key of its vertex groups and weights (what moves together under an Armature
    modifier), so that vertices sharing a position but not their weights are not welded."""
    keys = np.empty(len(mesh.vertices), dtype=np.uint64)
    for index, vertex in enumerate(mesh.vertices):
        groups = sorted(
            (g.group, round(float(g.weight), 6)) for g in vertex.groups if g.weight != 0.0
        )
        keys[index] = hash(tuple(groups)) & 0xFFFFFFFFFFFFFFFF
    return keys
