# SPDX-License-Identifier: MIT
"""Run by test_farm_render.py inside farm Blenders (the add-on enabled from the user's
preferences, no --factory-startup). One mode per run, after `--`: MODE JSON-ARGUMENTS.

- make: imports a glTF scene, adds a layer, replays a session, saves FILE.blend at frame 0,
  and writes what the test needs (the layer file, the output object's name, its saved mesh).
- engine: registers a Python render engine and makes it the scene's; the `--render-frame`
  that follows on the command line renders with it, and its render() writes the world
  positions of the output object evaluated in the render's depsgraph.
- frame_set: scene.frame_set(frame), then writes the output object's evaluated positions.
- gltf_import: imports a glTF character as a user would (no numpy shim of its own), notes
  what came in and whether it deforms; then disables the add-on and imports again.
"""

import json
import os
import sys

import bpy
import numpy as np

MODE, ARGUMENTS = sys.argv[sys.argv.index("--") + 1 :][:2]
ARGUMENTS = json.loads(ARGUMENTS)


def world_positions(obj, depsgraph):
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.data
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    m = np.array(evaluated.matrix_world, dtype=np.float64)
    return co.reshape(-1, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3]


def make():
    import pointanim

    bpy.ops.wm.read_homefile(use_empty=True)  # the glTF import relies on the add-on's shim
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=ARGUMENTS["scene"])
    (source,) = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    source.select_set(True)
    bpy.context.view_layer.objects.active = source
    bpy.ops.pointanim.add_layer()
    bpy.ops.pointanim.replay_session(filepath=ARGUMENTS["session"])
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = 32, 24
    scene.render.filepath = ARGUMENTS["work"] + ".frame_"
    scene.frame_set(0)
    output = source.pointanim.output
    work = ARGUMENTS["work"]
    with open(work + ".layer.json", "w") as file:
        file.write(source.pointanim.layer_text.as_string())
    saved = np.empty(len(output.data.vertices) * 3, dtype=np.float32)
    output.data.vertices.foreach_get("co", saved)
    indices = list(range(0, len(output.data.vertices), 97))
    bpy.ops.wm.save_as_mainfile(filepath=ARGUMENTS["blend"])
    info = {
        "output": output.name,
        "addon_file": os.path.abspath(pointanim.__file__),
        "sample_indices": indices,
        "saved_sample": saved.reshape(-1, 3)[indices].tolist(),
    }
    with open(work + ".made.json", "w") as file:
        json.dump(info, file)


def _import(path):
    before = set(bpy.data.objects)
    try:
        bpy.ops.import_scene.gltf(filepath=path)
        error = ""
    except Exception as exception:  # the importer's failure, as the user meets it
        error = f"{type(exception).__name__}: {exception}"
    return [o for o in bpy.data.objects if o not in before], error


def gltf_import():
    import addon_utils
    import numpy

    import pointanim

    result = {
        "numpy": numpy.__version__,
        "shimmed": pointanim.compat.numpy_bool_shimmed(),
        "numpy_bool_is_bool": getattr(numpy, "bool", None) is bool,
    }
    bpy.ops.wm.read_homefile(use_empty=True)
    objects, result["error"] = _import(ARGUMENTS["scene"])
    result["types"] = sorted(o.type for o in objects)
    meshes = [o for o in objects if o.type == "MESH"]
    armatures = [o for o in objects if o.type == "ARMATURE"]
    result["armature_modifiers"] = [
        m.object.name if m.object else None
        for o in meshes
        for m in o.modifiers
        if m.type == "ARMATURE"
    ]
    result["armature"] = armatures[0].name if armatures else None
    result["bones"] = len(armatures[0].data.bones) if armatures else 0
    result["actions"] = len(bpy.data.actions)
    if meshes:
        scene = bpy.context.scene
        scene.frame_set(0)
        first = world_positions(meshes[0], bpy.context.evaluated_depsgraph_get())
        scene.frame_set(ARGUMENTS["frame"])
        later = world_positions(meshes[0], bpy.context.evaluated_depsgraph_get())
        result["vertices"] = len(first)
        result["moved"] = float(np.abs(later - first).max())
    addon_utils.disable("pointanim", default_set=False)
    result["after_disable_has_numpy_bool"] = hasattr(numpy, "bool")
    bpy.ops.wm.read_homefile(use_empty=True)
    _, result["error_without_addon"] = _import(ARGUMENTS["scene"])
    with open(ARGUMENTS["out"], "w") as file:
        json.dump(result, file)


class ProbeEngine(bpy.types.RenderEngine):
    """Renders nothing but a blank image; notes what it was given to render."""

    bl_idname = "PA_FARM_PROBE"
    bl_label = "Point Animation farm probe"

    def render(self, depsgraph):
        obj = bpy.data.objects[ARGUMENTS["object"]]
        np.save(ARGUMENTS["out"], world_positions(obj, depsgraph))
        scene = depsgraph.scene
        width = scene.render.resolution_x * scene.render.resolution_percentage // 100
        height = scene.render.resolution_y * scene.render.resolution_percentage // 100
        result = self.begin_result(0, 0, width, height)
        result.layers[0].passes["Combined"].rect = [[0.0, 0.0, 0.0, 1.0]] * (width * height)
        self.end_result(result)


if MODE == "make":
    make()
elif MODE == "engine":
    bpy.utils.register_class(ProbeEngine)
    bpy.context.scene.render.engine = ProbeEngine.bl_idname
    bpy.context.scene.render.filepath = ARGUMENTS["work"] + ".frame_"
elif MODE == "gltf_import":
    gltf_import()
elif MODE == "frame_set":
    bpy.context.scene.frame_set(ARGUMENTS["frame"])
    obj = bpy.data.objects[ARGUMENTS["object"]]
    np.save(ARGUMENTS["out"], world_positions(obj, bpy.context.evaluated_depsgraph_get()))
else:
    raise SystemExit(f"farm_probe.py: unknown mode {MODE}")
