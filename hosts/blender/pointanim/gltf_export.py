# SPDX-License-Identifier: MIT
"""Export glTF with Point Animation: the plugin's pa_export_gltf on the object's layer stack.

The export itself is the plugin's (docs/export.md): this module only finds the inputs. The
plugin writes a glTF scene again with the stack as morph targets, so it needs a glTF file of
the character:

- the file the mesh was imported from (Source glTF), when it still is that file's mesh: Blender's
  glTF importer keeps the vertex order of a single-primitive mesh, so the layer's vertices are
  the file's;
- otherwise (a character modelled or edited in Blender) the one Blender's own glTF exporter
  writes of the mesh, its armature and the armature's action, into a temporary folder. That
  exporter splits vertices at UV seams and sharp edges and renumbers them, so the plugin gets a
  vertex map with it: per glTF vertex the Blender vertex it is a copy of (same rest position,
  and where several Blender vertices share it, the same skin), and evaluates the layer on the
  Blender mesh, every copy showing its vertex's offset (pa_export_options.layer_vertex_of).
"""

import json
import os
import shutil
import struct
import tempfile

import bpy
import numpy as np
from mathutils import kdtree

from . import abi, geometry, layers


class VertexMapError(layers.LayerError):
    """The glTF's vertices cannot all be told apart as copies of the mesh's."""


def scene_fps(scene):
    return scene.render.fps / scene.render.fps_base


def export_gltf(context, obj, source_path, out_path, tolerance=-1.0):
    """Writes out_path from `obj`'s layer stack and a glTF of the character: source_path when
    given, else the one Blender's glTF exporter writes (see the module's docstring). Returns the
    plugin's ExportReport and its notes. Raises LayerError for a missing source, a mesh that is
    not the source's, a vertex map that stays ambiguous; PluginError for the plugin's other
    refusals. Nothing is written on any error (the plugin writes a temporary file and renames
    it)."""
    state = layers.runtime(obj)
    fps = scene_fps(context.scene)
    if source_path:
        if not os.path.isfile(source_path):
            raise layers.LayerError(f"{source_path}: no such glTF file")
        try:
            return state.layer.export_gltf(source_path, out_path, fps, tolerance)
        except abi.PluginError as error:
            if error.status == 4:  # PA_ERROR_TOPOLOGY_MISMATCH
                raise layers.LayerError(
                    f"{error}: the mesh '{obj.data.name}' is not the mesh of {source_path}; "
                    "export needs the glTF file the mesh was imported from, unchanged (or an "
                    "empty Source glTF: then Blender's glTF exporter writes the character)"
                ) from None
            raise
    folder = tempfile.mkdtemp(prefix="pointanim-export-")
    try:
        character = os.path.join(folder, "character.glb")
        write_character(context, obj, character)
        layer_vertex_of = vertex_map(obj, character)
        return state.layer.export_gltf(
            character, out_path, fps, tolerance, layer_vertex_of=layer_vertex_of
        )
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def armature_of(obj):
    """The armature the source mesh is skinned by (its first enabled Armature modifier's)."""
    for modifier in obj.modifiers:
        if modifier.type == "ARMATURE" and modifier.object is not None:
            return modifier.object
    raise layers.LayerError(
        f"'{obj.name}' has no Armature modifier with an armature: export writes morph targets "
        "for a skinned mesh"
    )


def write_character(context, obj, path):
    """Blender's glTF exporter on the source mesh and its armature alone (the output object
    and the rest of the scene left out): skin with four influences per vertex as glTF viewers
    play it, the armature's action sampled at every frame of the scene's range (glTF time =
    frame / fps), modifiers not applied (the skin is the file's), the mesh's shape keys kept as
    morph targets. The add-on hides the source; it is shown and selected while the exporter
    runs, and the selection, active object and visibility are put back afterwards."""
    armature = armature_of(obj)
    view_layer = context.view_layer
    kept_selection = [o for o in view_layer.objects if o.select_get()]
    kept_active = view_layer.objects.active
    kept_hidden = {o: (o.hide_viewport, o.hide_get()) for o in (obj, armature)}
    try:
        for o in kept_selection:
            o.select_set(False)
        for o in (obj, armature):
            o.hide_viewport = False
            o.hide_set(False)
            o.select_set(True)
        view_layer.objects.active = obj
        with layers.suspended():  # the exporter's frame changes need no output updates
            result = bpy.ops.export_scene.gltf(
                filepath=path,
                check_existing=False,
                export_format="GLB",
                use_selection=True,
                use_active_scene=True,
                use_mesh_edges=False,
                use_mesh_vertices=False,
                export_apply=False,
                export_yup=True,
                export_skins=True,
                export_all_influences=False,
                export_def_bones=False,
                export_animations=True,
                export_frame_range=True,
                export_force_sampling=True,
                export_nla_strips=False,
                export_nla_strips_merged_animation_name=(
                    armature.animation_data.action.name
                    if armature.animation_data and armature.animation_data.action
                    else "Animation"
                ),
                export_current_frame=False,
                export_morph=True,
                export_cameras=False,
                export_lights=False,
            )
    finally:
        for o in view_layer.objects:
            o.select_set(o in kept_selection)
        view_layer.objects.active = kept_active
        for o, (hide_viewport, hidden) in kept_hidden.items():
            o.hide_viewport = hide_viewport
            o.hide_set(hidden)
    if result != {"FINISHED"} or not os.path.isfile(path):
        raise layers.LayerError(f"Blender's glTF exporter did not write '{obj.name}' ({result})")


# ---------------------------------------------------------------- reading the exporter's .glb

_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
               5126: np.float32}  # fmt: skip
_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def read_glb(path):
    """(document, binary chunk) of a .glb."""
    with open(path, "rb") as f:
        data = f.read()
    magic, _version, _length = struct.unpack_from("<III", data, 0)
    if magic != 0x46546C67:
        raise layers.LayerError(f"{path}: not a .glb")
    offset, document, binary = 12, None, b""
    while offset + 8 <= len(data):
        size, kind = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8 : offset + 8 + size]
        if kind == 0x4E4F534A:
            document = json.loads(chunk)
        elif kind == 0x004E4942:
            binary = chunk
        offset += 8 + size
    return document, binary


def accessor(document, binary, index):
    """A dense accessor (what Blender's exporter writes) as a float64 (count, width) array;
    normalised integers scaled to [0, 1]."""
    spec = document["accessors"][index]
    dtype = np.dtype(_COMPONENTS[spec["componentType"]])
    width, count = _WIDTHS[spec["type"]], spec["count"]
    view = document["bufferViews"][spec["bufferView"]]
    start = view.get("byteOffset", 0) + spec.get("byteOffset", 0)
    stride = view.get("byteStride", width * dtype.itemsize)
    rows = np.ndarray(
        (count, width), dtype=dtype, buffer=binary, offset=start,
        strides=(stride, dtype.itemsize),
    )  # fmt: skip
    values = rows.astype(np.float64)
    if spec.get("normalized") and dtype.kind == "u":
        values /= np.iinfo(dtype).max
    return values


def skinned_mesh(document, binary):
    """The skinned mesh as the plugin merges it (the first node with a mesh and a skin, its
    primitives in order): rest positions (n, 3), per vertex its skin as {joint name: weight}."""
    node = next((n for n in document.get("nodes", []) if "mesh" in n and "skin" in n), None)
    if node is None:
        raise layers.LayerError("Blender's glTF exporter wrote no skinned mesh")
    joints = document["skins"][node["skin"]]["joints"]
    names = [document["nodes"][j].get("name", str(j)) for j in joints]
    positions, skins = [], []
    for primitive in document["meshes"][node["mesh"]]["primitives"]:
        attributes = primitive["attributes"]
        positions.append(accessor(document, binary, attributes["POSITION"]))
        count = len(positions[-1])
        influences = [(accessor(document, binary, attributes[f"JOINTS_{s}"]),
                       accessor(document, binary, attributes[f"WEIGHTS_{s}"]))
                      for s in range(8) if f"JOINTS_{s}" in attributes]  # fmt: skip
        for v in range(count):
            skin = {}
            for joint_rows, weight_rows in influences:
                for j, w in zip(joint_rows[v], weight_rows[v]):
                    if w > 0.0:
                        name = names[int(j)]
                        skin[name] = skin.get(name, 0.0) + float(w)
            skins.append(skin)
    return np.concatenate(positions).astype(np.float32), skins


# ---------------------------------------------------------------- the vertex map

# Rest positions of a glTF vertex and its Blender vertex agree to rounding (the exporter swaps
# axes and carries them into the armature's space), well within this fraction of the mesh's
# size.
POSITION_TOLERANCE = 1e-6
# Skins agree within this sum of weight differences (the exporter keeps four influences and
# normalises them, as blender_skin does).
SKIN_TOLERANCE = 1e-3
LISTED = 8  # vertices named in a refusal


def blender_skin(obj, vertex, influences=4):
    """A Blender vertex's skin as the glTF exporter writes it: its heaviest `influences` groups
    that are bones of the armature, normalised to sum 1, as {bone name: weight}."""
    bones = armature_of(obj).data.bones
    groups = sorted(
        (
            (float(g.weight), obj.vertex_groups[g.group].name)
            for g in vertex.groups
            if g.weight > 0.0 and obj.vertex_groups[g.group].name in bones
        ),
        reverse=True,
    )[:influences]
    total = sum(w for w, _ in groups)
    return {name: w / total for w, name in groups} if total > 0.0 else {}


def skin_distance(a, b):
    return sum(abs(a.get(name, 0.0) - b.get(name, 0.0)) for name in set(a) | set(b))


def _listed(indices):
    text = ", ".join(str(i) for i in indices[:LISTED])
    return text + (f", ... ({len(indices)} in all)" if len(indices) > LISTED else "")


def vertex_map(obj, glb_path):
    """Per vertex of the glTF Blender's exporter wrote, the vertex of obj's mesh (the layer's)
    it is a copy of: the mesh vertices at its rest position; where there are several, those
    whose skin is the glTF vertex's; where several remain, the lowest, if they are welded in
    the layer (equal rest position and weld key: one surface point, same frame and offsets).
    Raises VertexMapError naming the vertices when a glTF vertex has no such vertex or stays
    ambiguous, or a mesh vertex has no copy (in no face: the exporter leaves it out)."""
    document, binary = read_glb(glb_path)
    gltf_rest, gltf_skins = skinned_mesh(document, binary)
    mesh = obj.data
    rest = geometry.to_gltf(geometry.vertex_positions(mesh))
    # A skinned mesh's node transform means nothing in glTF, so the exporter writes its rest
    # positions in the armature's space: the mesh's object space carried there.
    to_armature = geometry.matrix_array(armature_of(obj).matrix_world.inverted() @ obj.matrix_world)
    exported = geometry.to_gltf(
        geometry.transform_points(to_armature, geometry.vertex_positions(mesh))
    )
    size = float(np.linalg.norm(rest.max(axis=0) - rest.min(axis=0))) if len(rest) else 0.0
    radius = max(POSITION_TOLERANCE * size, 1e-12)
    tree = kdtree.KDTree(len(exported))
    for index, position in enumerate(exported):
        tree.insert(position.tolist(), index)
    tree.balance()
    weld_keys = geometry.weld_keys(mesh)
    skins = {}

    def skin_of(index):
        if index not in skins:
            skins[index] = blender_skin(obj, mesh.vertices[index])
        return skins[index]

    layer_vertex_of = np.empty(len(gltf_rest), dtype=np.uint32)
    missing, ambiguous = [], []
    for v, position in enumerate(gltf_rest):
        candidates = sorted(index for _, index, _ in tree.find_range(position.tolist(), radius))
        if len(candidates) > 1:
            distances = [skin_distance(skin_of(c), gltf_skins[v]) for c in candidates]
            best = min(distances)
            candidates = [c for c, d in zip(candidates, distances) if d <= best + SKIN_TOLERANCE]
        if not candidates:
            missing.append(v)
            continue
        first = candidates[0]
        if any(
            weld_keys[c] != weld_keys[first] or not np.array_equal(rest[c], rest[first])
            for c in candidates[1:]
        ):
            ambiguous.append((v, candidates))
            continue
        layer_vertex_of[v] = first
    where = f"{glb_path} (Blender's glTF export of '{obj.name}')"
    if missing:
        raise VertexMapError(
            f"{where}: glTF vertices {_listed(missing)} are at no rest position of the mesh "
            f"'{mesh.name}'"
        )
    if ambiguous:
        described = "; ".join(
            f"glTF vertex {v}: mesh vertices {_listed(c)}" for v, c in ambiguous[:LISTED]
        )
        raise VertexMapError(
            f"{where}: {len(ambiguous)} glTF vertices cannot be told apart: they share their "
            f"rest position and their glTF skin with several vertices of the mesh "
            f"'{mesh.name}' that are not welded in the layer ({described}). Merge those "
            "vertices, or give them different positions or weights"
        )
    covered = np.zeros(len(rest), dtype=bool)
    covered[layer_vertex_of] = True
    if not covered.all():
        raise VertexMapError(
            f"{where}: vertices {_listed(np.flatnonzero(~covered).tolist())} of the mesh "
            f"'{mesh.name}' are in no face, and Blender's glTF exporter leaves them out: delete "
            "them (Mesh > Clean Up > Delete Loose) to export"
        )
    return layer_vertex_of
