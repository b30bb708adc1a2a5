# SPDX-License-Identifier: MIT
"""The source's skinned positions computed by the plugin (pa_skin_linear) instead of by Blender.

A frame change with a layer used to cost Blender two mesh evaluations: the hidden source (its
Armature modifier, for the skinned positions the layer reads) and the output (after the handler
writes it). Where the source's only deformation is one Armature modifier that linear blend
skinning reproduces exactly (vertex groups, no envelopes, no preserve volume, no B-Bones, no
shape keys, no other modifier), the add-on poses the vertices itself from the evaluated
armature's bone matrices and keeps the source out of the viewport's depsgraph altogether
(`hide_viewport`): Blender then evaluates the output only. Anywhere else the source is evaluated
as before. docs/blender.md ("Speed") lists the conditions; docs/performance.md the figures.

Blender's Armature modifier, per vertex v in the mesh object's space, with W the mesh object's
world matrix, A the armature object's, and per deforming bone b its pose matrix P_b and rest
matrix R_b (both armature space):
    co_arm = A^-1 W co;  deformed = sum_b w_vb (P_b R_b^-1 co_arm) / sum_b w_vb  (if the sum
    exceeds 1e-4, else co_arm);  result = W^-1 A deformed
The layer wants world positions in glTF axes, so each bone's map is G B_b with
B_b = A P_b R_b^-1 A^-1 W and G the axis change, and unweighted vertices take G W.
"""

import bpy
import numpy as np

from . import geometry

_TO_GLTF = np.eye(4)
_TO_GLTF[:3, :3] = geometry.BLENDER_TO_GLTF


def _matrix(m):
    # Row by row: numpy's own conversion of a mathutils Matrix takes three times as long.
    return np.array([tuple(row) for row in m], dtype=np.float64)


def _matrices(flat):
    """(n, 4, 4) float64 matrices from a foreach_get of a 4x4 matrix property (Blender keeps
    them column by column)."""
    return flat.reshape(-1, 4, 4).transpose(0, 2, 1).astype(np.float64)


def refusal(obj):
    """Why the plugin cannot skin `obj` as its modifiers do ("" when it can). Cheap: a few
    attribute reads, so it is checked at every frame."""
    if obj.type != "MESH":
        return "not a mesh"
    if obj.mode != "OBJECT":
        return f"the source is in {obj.mode.replace('_', ' ').title()} Mode"
    if not obj.hide_get():
        return "the source is shown"  # then Blender draws it, and must evaluate it
    if obj.data.shape_keys is not None:
        return "the source has shape keys"
    if len(obj.modifiers) != 1 or obj.modifiers[0].type != "ARMATURE":
        return "the source's modifiers are not exactly one Armature modifier"
    modifier = obj.modifiers[0]
    armature = modifier.object
    if armature is None or armature.type != "ARMATURE":
        return "the Armature modifier has no armature"
    if not (modifier.show_viewport and modifier.show_render):
        return "the Armature modifier is off in the viewport or in renders"
    if not modifier.use_vertex_groups or modifier.use_bone_envelopes:
        return "the Armature modifier does not deform by vertex groups alone"
    if modifier.use_deform_preserve_volume or modifier.use_multi_modifier:
        return "the Armature modifier preserves volume or is a multi modifier"
    if modifier.vertex_group:
        return "the Armature modifier has a vertex group"
    # With the source out of the depsgraph, only the armature's own visibility keeps it
    # evaluated (hidden with the eye is fine: Blender still evaluates it).
    if armature.hide_viewport or any(c.hide_viewport for c in armature.users_collection):
        return "the armature is disabled in viewports"
    if bpy.context.view_layer.objects.get(armature.name) is None:
        return "the armature is not in the view layer"
    if armature.mode != "OBJECT" and armature.mode != "POSE":
        return "the armature is in Edit Mode"
    if armature.data.pose_position != "POSE":
        return "the armature shows its rest position"
    for bone in armature.data.bones:
        if bone.use_deform and bone.bbone_segments > 1:
            return f"bone '{bone.name}' is a B-Bone"
    if obj.constraints:
        return "the source has constraints"
    animation = obj.animation_data
    if animation is not None and (animation.action is not None or len(animation.drivers) > 0):
        return "the source object itself is animated"
    if obj.parent is not None and (
        obj.parent != armature or obj.parent_type != "OBJECT" or obj.parent_bone
    ):
        return "the source's parent is not its armature object"
    return ""


class Plan:
    """What pa_skin_linear needs for one source: the deforming bones in a fixed order, each
    vertex's (bone, weight) pairs, and the rest positions. Built once (a loop over the vertices'
    groups) and reused while `key()` of the source stays the same."""

    def __init__(self, obj):
        bones = obj.modifiers[0].object.data.bones
        deforming = {}
        for group in obj.vertex_groups:
            bone = bones.get(group.name)
            if bone is not None and bone.use_deform:
                deforming[group.index] = bone.name
        names = sorted(set(deforming.values()))
        slot = {name: index for index, name in enumerate(names)}
        rows = []
        for vertex in obj.data.vertices:
            rows.append(
                [
                    (slot[deforming[g.group]], g.weight)
                    for g in vertex.groups
                    if g.group in deforming and g.weight != 0.0
                ]
            )
        influences = max((len(r) for r in rows), default=0)
        count = len(rows)
        self.joints = np.zeros((count, influences), dtype=np.uint32)
        self.weights = np.zeros((count, influences), dtype=np.float32)
        for v, row in enumerate(rows):
            for i, (joint, weight) in enumerate(row):
                self.joints[v, i] = joint
                self.weights[v, i] = weight
        self.bone_names = names
        self.rest = geometry.vertex_positions(obj.data)
        self.key = key(obj)
        # Per frame only the pose matrices are read, all bones in one foreach_get (a Python
        # loop over the bones cost 1.2 ms per frame on CesiumMan's 19, more than the layer's
        # evaluation): which pose bones are ours, and their rest matrices inverted once (the
        # rest pose changes only in the armature's Edit Mode, which drops the plan).
        armature = obj.modifiers[0].object
        pose_bones = armature.pose.bones
        self.pose_slots = np.array([pose_bones.find(name) for name in names], dtype=np.intp)
        self.pose_buffer = np.empty(len(pose_bones) * 16, dtype=np.float32)
        rest_buffer = np.empty(len(bones) * 16, dtype=np.float32)
        bones.foreach_get("matrix_local", rest_buffer)
        rest_slots = np.array([bones.find(name) for name in names], dtype=np.intp)
        rest_local = _matrices(rest_buffer)[rest_slots]
        self.rest_inverse = np.linalg.inv(rest_local) if len(names) else rest_local
        self.maps = np.empty((len(names), 3, 4), dtype=np.float32)

    def skin(self, lib, obj, depsgraph, out):
        """World positions in glTF axes into `out` ((n, 3) float32) through `lib` (the abi
        Library), or None when the armature is not evaluated in `depsgraph` (its pose would be
        stale)."""
        # Looked up at every call: undo replaces objects, so a kept reference would go stale.
        armature = obj.modifiers[0].object.evaluated_get(depsgraph)
        if not armature.is_evaluated:
            return None
        a = _matrix(armature.matrix_world)
        if obj.parent is not None:
            w = a @ _matrix(obj.matrix_parent_inverse) @ _matrix(obj.matrix_basis)
        else:
            w = _matrix(obj.matrix_basis)
        # The pose has the plan's bones: key() holds their count, and reordering or renaming
        # them takes the armature's Edit Mode, which refusal() turns down (dropping the plan).
        armature.pose.bones.foreach_get("matrix", self.pose_buffer)
        chan = _matrices(self.pose_buffer)[self.pose_slots] @ self.rest_inverse
        maps = (_TO_GLTF @ a) @ chan @ (np.linalg.inv(a) @ w)
        self.maps[...] = maps[:, :3, :]
        base = (_TO_GLTF @ w)[:3, :].astype(np.float32)
        return lib.skin_linear(self.rest, self.joints, self.weights, self.maps, base, out)


def key(obj):
    """What a Plan depends on beyond refusal(): the mesh and armature data, the vertex groups
    (names and count) and the vertex count. Weights painted since are not seen: painting needs
    Weight Paint Mode, which refusal() turns down, and leaving it drops the plan (see layers)."""
    modifier = obj.modifiers[0]
    return (
        obj.data.as_pointer(),
        len(obj.data.vertices),
        modifier.object.data.as_pointer(),
        tuple(group.name for group in obj.vertex_groups),
        len(modifier.object.data.bones),
    )
