# SPDX-License-Identifier: MIT
"""The pose of a stack's pose layers, read from the pose bones of the source's armature.

A pose (layers-and-poses.md, "Pose-driven layers") is, per driver joint, r = q_rest^-1 q: the
glTF node's local rotation relative to its static rotation, its components in the node's own
frame. Blender's pose bone holds the rotation relative to its rest, `matrix_basis`, in the
bone's frame, and a glTF import does not always make the two frames one:

- the importer turns glTF's Y-up axes into Blender's Z-up ones (K, +90 degrees about X);
- it turns each bone by its Bone Dir heuristic so that the bone's Y runs along the bone (C_j,
  the vnode's `rotation_before`): with "Blender" C_j = K, with the default "Temperance" a
  signed axis permutation that depends on where the children are;
- it rests the bone at the skin's bind pose, which may differ from the node's own rotation:
  then the node's rest shows as a pose B0_j (the basis it sets before any animation).

The importer writes basis_j = B0_j N_j^-1 r_j N_j with N_j = K^-1 C_j, hence the rule

    r_j = N_j (B0_j^-1 basis_j) N_j^-1.

N_j and B0_j are lost after the import, so the add-on keeps them on each bone while the glTF
importer runs (GltfImportExtension below, custom properties of the armature's bones). A bone
without them (a rig made in Blender, or imported before the add-on was enabled) uses
N_j = B0_j = identity: r_j is matrix_basis itself, which is what Blender's glTF exporter writes
(its node frames are the bones'). A conjugation by N_j keeps every rotation angle, so the
distances between poses (and so what a pose layer shows) are the same with either rule; only
the components of the key poses in the stack file need the exact one, to be the host's.

The pose is the bones' own rotation channels (animated or posed by hand): constraints (IK,
Copy Rotation) are not in matrix_basis and do not drive a pose layer.
"""

import math

import numpy as np
from mathutils import Matrix, Quaternion, Vector

FRAME_PROPERTY = "pointanim gltf frame"  # N_j (w, x, y, z)
REST_PROPERTY = "pointanim gltf rest"  # B0_j (w, x, y, z)


class PoseError(RuntimeError):
    """A pose layer's drivers cannot be read from the source's rig (reported, not raised)."""


def armature_of(obj):
    """The armature object of the source's first Armature modifier that has one, or None."""
    for modifier in obj.modifiers:
        if modifier.type == "ARMATURE" and modifier.object is not None:
            if modifier.object.type == "ARMATURE":
                return modifier.object
    return None


def bone_names(obj):
    """The bones a pose layer of `obj` can be driven by (its armature's, in its order)."""
    armature = armature_of(obj)
    return [bone.name for bone in armature.data.bones] if armature is not None else []


def _stored_quaternion(bone, name):
    value = bone.get(name)
    if value is None or len(value) != 4:
        return None
    return Quaternion([float(c) for c in value])


def conjugation(bone):
    """(N_j, B0_j^-1) of a data bone: identity for a bone the glTF importer did not note."""
    frame = _stored_quaternion(bone, FRAME_PROPERTY)
    rest = _stored_quaternion(bone, REST_PROPERTY)
    return (
        frame if frame is not None else Quaternion(),
        rest.inverted() if rest is not None else Quaternion(),
    )


def bone_rotation(armature, name, evaluated=None):
    """r_j of bone `name` (w, x, y, z, a unit mathutils Quaternion): its pose relative to the
    glTF node's rest in the node's frame (module docstring). `evaluated` is the armature's
    evaluated copy (the frame's animated values), else the original is read."""
    pose = (evaluated if evaluated is not None else armature).pose
    pose_bone = pose.bones.get(name) if pose is not None else None
    bone = armature.data.bones.get(name)
    if pose_bone is None or bone is None:
        raise PoseError(f"the armature '{armature.name}' has no bone '{name}'")
    basis = pose_bone.matrix_basis.to_3x3().normalized().to_quaternion()
    frame, rest_inverse = conjugation(bone)
    result = frame @ rest_inverse @ basis @ frame.inverted()
    result.normalize()
    return result


def degrees(rotation_xyzw):
    """The angle of a rotation (x, y, z, w), degrees 0..180, as `pointanim info` prints it."""
    return 2.0 * math.degrees(math.acos(min(1.0, abs(float(rotation_xyzw[3])))))


def stack_drivers(layer):
    """[(layer index, [driver names])] of the stack's pose layers, bottom to top."""
    result = []
    for index in range(layer.stack_count()):
        names = layer.stack_drivers(index)
        if names:
            result.append((index, names))
    return result


def current_pose(obj, layer, depsgraph=None):
    """The pose pa_layer_set_pose takes for the stack of `layer` on `obj` now: (pose_size, 4)
    float32 x, y, z, w, every pose layer's drivers bottom to top; None for a stack without pose
    layers. PoseError names the layer when its drivers cannot be read."""
    if layer.pose_size() == 0:
        return None
    armature = armature_of(obj)
    evaluated = None
    if armature is not None and depsgraph is not None:
        candidate = armature.evaluated_get(depsgraph)
        evaluated = candidate if candidate.is_evaluated else None
    rows = []
    for index, names in stack_drivers(layer):
        if armature is None:
            raise PoseError(
                f"layer '{layer.stack_name(index)}' is driven by {', '.join(names)}, but "
                f"'{obj.name}' has no Armature modifier with an armature to read them from"
            )
        for name in names:
            try:
                r = bone_rotation(armature, name, evaluated)
            except PoseError as error:
                message = f"layer '{layer.stack_name(index)}' is driven by '{name}': {error}"
                raise PoseError(message) from None
            rows.append((r.x, r.y, r.z, r.w))
    return np.array(rows, dtype=np.float32).reshape(-1, 4)


# ------------------------------------------------------------------ the glTF importer's frames


def _axis_change(gltf):
    """K: the importer's glTF-to-Blender rotation of vectors, from its own conversion."""
    axes = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    columns = [Vector(gltf.loc_gltf_to_blender(axis)).normalized() for axis in axes]
    return Matrix([[c[row] for c in columns] for row in range(3)]).to_quaternion()


class GltfImportExtension:
    """Blender 3.4's glTF importer calls the hooks of `glTF2ImportUserExtension` classes of
    enabled add-ons (the add-on exports this one under that name). After the nodes are made,
    every bone gets its N_j and B0_j (module docstring) while the importer still knows them."""

    def gather_import_scene_after_nodes_hook(self, gltf_scene, blender_scene, gltf):
        # The importer does not guard its extensions' hooks: an error here would abort the
        # user's import. The frames only make the key poses' components the host's (the poses'
        # distances are the same without them), so an importer whose internals differ gets a
        # warning and a finished import.
        try:
            self._keep_bone_frames(gltf)
        except Exception as error:  # noqa: BLE001 - any importer difference
            print(
                "Point Animation: the glTF bones' frames were not recorded (%s: %s); pose keys of "
                "this import are stored in Blender's bone frames" % (type(error).__name__, error)
            )

    @staticmethod
    def _keep_bone_frames(gltf):
        from io_scene_gltf2.blender.imp.gltf2_blender_vnode import VNode

        axis_change = _axis_change(gltf)
        inverse = axis_change.inverted()
        for vnode in gltf.vnodes.values():
            if vnode.type != VNode.Bone:
                continue
            name = getattr(vnode, "blender_bone_name", None)
            armature_vnode = gltf.vnodes.get(getattr(vnode, "bone_arma", None))
            armature = getattr(armature_vnode, "blender_object", None)
            if name is None or armature is None or armature.type != "ARMATURE":
                continue
            bone = armature.data.bones.get(name)
            pose_bone = armature.pose.bones.get(name)
            if bone is None or pose_bone is None:
                continue
            frame = inverse @ vnode.rotation_before
            rest = pose_bone.matrix_basis.to_3x3().normalized().to_quaternion()
            bone[FRAME_PROPERTY] = list(frame.normalized())
            bone[REST_PROPERTY] = list(rest.normalized())
