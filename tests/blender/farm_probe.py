# SPDX-License-Identifier: MIT
"""Run by test_farm_render.py inside farm Blenders (the add-on enabled from the user's
preferences, no --factory-startup). One mode per run, after `--`: MODE JSON-ARGUMENTS.

- make: imports a glTF scene, adds a layer, replays a session, saves FILE.blend at frame 0,
  and writes what the test needs (the layer file, the output object's name, its saved mesh).
- engine: registers a Python render engine and makes it the scene's; the `--render-frame`
  that follows on the command line renders with it, and its render() writes the world
  positions of the output object evaluated in the render's depsgraph.
- frame_set: scene.frame_set(frame), then writes the output object's evaluated positions.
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

    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool  # Blender 3.4's glTF importer on numpy 1.24
    bpy.ops.wm.read_homefile(use_empty=True)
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
elif MODE == "frame_set":
    bpy.context.scene.frame_set(ARGUMENTS["frame"])
    obj = bpy.data.objects[ARGUMENTS["object"]]
    np.save(ARGUMENTS["out"], world_positions(obj, bpy.context.evaluated_depsgraph_get()))
else:
    raise SystemExit(f"farm_probe.py: unknown mode {MODE}")
