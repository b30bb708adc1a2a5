# SPDX-License-Identifier: MIT
"""What a frame change costs inside Blender with a Point Animation layer (issue 18's speed part).

    blender -b --factory-startup --python bench/blender_frame_bench.py -- \
        --addon hosts/blender --plugin build/bin/libpointanim.so --scene SCENE.glb \
        [--frames A:B] [--passes 3] [--warmup 5] [--keys 2] [--json OUT]

One Blender process, one run, three phases on the scene's skinned mesh, which has a layer
with --keys dense keys (every vertex moved) spread over the frames:
  no_layer           the layer's handler suspended, its output object disabled, the source
                     shown with the user's shading (Auto Smooth as imported): the imported mesh
                     with its Armature modifier, as before the layer
  corrective_smooth  the same plus Blender's Corrective Smooth (factor 0.5, 10 iterations,
                     ORCO, SIMPLE), for comparison; the modifier exists only in this phase
  layer              the layer shown: the source hidden, the handler writes the output object
The phases alternate frame by frame (a shared machine's load then touches them alike): for
every frame of --frames, --passes times, each phase is switched on, two untimed frame changes
follow, then scene.frame_set(f) is timed (perf_counter); summaries are medians. In the layer
phase the add-on's own steps are timed too (wrapped, same calls): reading the skinned mesh
(`read`: pa_skin_linear where the add-on skins the source, `source_skinned_by` says whether
it did in every timed frame, else Blender's evaluated mesh), the plugin's evaluation
(`evaluate`), writing the output (`write`) and the handler as a whole; blender_for_the_output_ms = layer - no_layer - handler: what Blender spends on the
output object (re-evaluating its mesh after the write: normals, bounds) beyond the no-layer
frame.
Prints one line "BENCH_JSON {...}" (and writes it to --json).
"""

import argparse
import json
import os
import statistics
import sys
import time

import bpy
import numpy as np


def options():
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender_frame_bench.py")
    parser.add_argument("--addon", required=True, help="the folder holding pointanim/")
    parser.add_argument("--plugin", required=True, help="libpointanim.so")
    parser.add_argument("--scene", required=True, help="a skinned glTF scene")
    parser.add_argument("--frames", default="", help="A:B (default: the imported range)")
    parser.add_argument("--passes", type=int, default=3)
    parser.add_argument("--warmup", type=int, default=5)
    parser.add_argument("--keys", type=int, default=2, help="dense keys in the layer")
    parser.add_argument("--json", default="", help="also write the result here")
    return parser.parse_args(argv)


def median(values):
    return statistics.median(values) if values else float("nan")


class Timers:
    """Wraps functions of the add-on: the time of each call, per name, in ms."""

    def __init__(self):
        self.samples = {}
        self.restore = []

    def wrap(self, owner, name, label):
        original = getattr(owner, name)

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                self.samples.setdefault(label, []).append((time.perf_counter() - start) * 1e3)

        setattr(owner, name, timed)
        self.restore.append((owner, name, original))

    def clear(self):
        self.samples = {}

    def undo(self):
        for owner, name, original in reversed(self.restore):
            setattr(owner, name, original)


def main():
    args = options()
    import addon_utils

    sys.path.insert(0, os.path.abspath(args.addon))
    addon_utils.enable("pointanim", default_set=True)
    bpy.context.preferences.addons["pointanim"].preferences.plugin_path = args.plugin
    import pointanim
    from pointanim import abi, geometry, layers

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=args.scene)
    (source,) = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    if args.frames:
        first, last = (int(v) for v in args.frames.split(":"))
    else:
        first, last = scene.frame_start, scene.frame_end
    frames = list(range(first, last + 1))
    result = {
        "scene": os.path.basename(args.scene),
        "vertices": len(source.data.vertices),
        "frames": [first, last],
        "passes": args.passes,
        "threads": scene.render.threads,
        "blender": bpy.app.version_string,
    }

    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    source.select_set(True)
    bpy.context.view_layer.objects.active = source
    users_auto_smooth = source.data.use_auto_smooth
    bpy.ops.pointanim.add_layer()
    layered_auto_smooth = source.data.use_auto_smooth  # the add-on may turn it off
    state = layers.runtime(source)
    output = source.pointanim.output
    count = state.vertex_count
    size = float(np.ptp(geometry.vertex_positions(source.data), axis=0).max())
    for index in range(args.keys):
        frame = first + (index + 1) * (last - first) // (args.keys + 1)
        scene.frame_set(frame)
        skinned = layers.skinned_gltf(source, bpy.context.evaluated_depsgraph_get())
        rng = np.random.default_rng(index)
        moved = skinned + (0.01 * size * rng.standard_normal(skinned.shape)).astype(np.float32)
        state.layer.set_displayed(frame, skinned, np.arange(count, dtype=np.uint32), moved)
    layers.commit(source, state)
    result["key_frames"] = [frame for frame, _ in state.layer.keys()]
    result["key_vertices"] = [vertices for _, vertices in state.layer.keys()]

    # Corrective Smooth exists only in its own phase: a second modifier on the source, even one
    # off in the viewport, makes the add-on hand the source back to Blender's Armature
    # modifier (rig.refusal), so the layer phase would not measure what a user gets.
    def add_smooth():
        smooth = source.modifiers.new("bench corrective smooth", "CORRECTIVE_SMOOTH")
        smooth.factor, smooth.iterations = 0.5, 10
        smooth.rest_source, smooth.smooth_type = "ORCO", "SIMPLE"

    # The machine may be shared: the phases alternate frame by frame (each switch is followed
    # by untimed frame changes), so a change of load touches them alike.
    def no_layer(on):
        layers._suspended = 0 if not on else 1
        output.hide_viewport = on
        source.hide_set(not on)
        if on:  # the add-on keeps the source out of the depsgraph while the plugin skins it
            source.hide_viewport = False
        source.data.use_auto_smooth = users_auto_smooth if on else layered_auto_smooth

    def corrective(on):
        no_layer(on)
        if on:
            add_smooth()
        else:
            source.modifiers.remove(source.modifiers["bench corrective smooth"])

    def layer(on):
        layers._suspended = 0
        output.hide_viewport = False
        source.hide_set(True)
        source.data.use_auto_smooth = layered_auto_smooth

    phases = {"no_layer": no_layer, "corrective_smooth": corrective, "layer": layer}
    timers = Timers()
    timers.wrap(layers, "skinned_gltf", "read")
    timers.wrap(abi.Layer, "evaluate", "evaluate")
    timers.wrap(layers, "write_output", "write")
    timers.wrap(pointanim.handlers.layers, "update_all", "handler")
    samples = {name: [] for name in phases}
    steps = {}
    skinned_by = set()  # who skinned the source in the timed layer frames (rig.refusal)
    for frame in frames[: args.warmup]:
        scene.frame_set(frame)
    for _ in range(args.passes):
        for frame in frames:
            for name, switch in phases.items():
                switch(True)
                for other in (frame + 1, frame - 1):
                    scene.frame_set(other)
                timers.clear()
                start = time.perf_counter()
                scene.frame_set(frame)
                samples[name].append((time.perf_counter() - start) * 1e3)
                if name == "layer":
                    for step, values in timers.samples.items():
                        steps.setdefault(step, []).append(sum(values))
                    skinned_by.add(layers.runtime(source, verify=False).rig_refusal or "the plugin")
                switch(False)
    timers.undo()
    layers._suspended = 0
    for name, values in samples.items():
        result[name + "_ms"] = median(values)
    result["layer_steps_ms"] = {name: median(values) for name, values in steps.items()}
    result["source_skinned_by"] = sorted(skinned_by)
    result["layer_minus_no_layer_ms"] = result["layer_ms"] - result["no_layer_ms"]
    result["add_on_ms"] = result["layer_steps_ms"].get("handler", float("nan"))
    result["add_on_own_ms"] = result["add_on_ms"] - result["layer_steps_ms"].get("evaluate", 0.0)
    result["blender_for_the_output_ms"] = result["layer_minus_no_layer_ms"] - result["add_on_ms"]
    line = json.dumps(result)
    print("BENCH_JSON " + line, flush=True)
    if args.json:
        with open(args.json, "w") as file:
            file.write(line + "\n")


main()
