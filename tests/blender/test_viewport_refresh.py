# SPDX-License-Identifier: MIT
"""What the viewport shows after a frame change, drawn by Blender in a real window (run under a
virtual X display, xvfb-run): the frame handler's in-place route (the positions written into the
depsgraph's copy of the output mesh, the output re-evaluated through its refresh modifier) must
draw exactly what the route that tags the output mesh draws, frame after frame, in the order an
animator scrubs. A route that left the viewport's batches, normals or bounds of the previous
frame would draw that frame's shape instead. The evaluated mesh, its normals and bounding box
are compared too, and the in-place route must have been taken (not the fallback).

Blender runs this script's steps from a timer and exits with os._exit(status) at the end."""

import os
import sys
import traceback

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAMES = (12, 30, 20, 40, 8, 30)  # scrubbing back and forth, one frame twice
failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what, flush=True)
    if not condition:
        failures.append(what)


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region


def screenshot(name):
    """The 3D view as Blender's viewport draws it (an OpenGL render from the view: the same
    evaluated meshes and batches the window draws), as float RGBA pixels."""
    window, area, region = view3d()
    path = t.work(name + ".png")
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.render.opengl(view_context=True)
    bpy.data.images["Render Result"].save_render(path)
    image = bpy.data.images.load(path, check_existing=False)
    pixels = np.array(image.pixels[:], dtype=np.float32)
    size = tuple(image.size)
    bpy.data.images.remove(image)
    assert size[0] > 100 and size[1] > 100, f"{path}: {size}"
    return pixels


def drawn_differently(a, b):
    """The fraction of pixels whose colour differs by more than one step in 255."""
    step = np.abs(a - b).reshape(-1, 4).max(axis=1)
    return float(np.count_nonzero(step > 1.5 / 255) / step.size)


def evaluated_state(output):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = output.evaluated_get(depsgraph)
    mesh = evaluated.data
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    normals = np.empty_like(co)
    mesh.vertices.foreach_get("co", co)
    mesh.vertices.foreach_get("normal", normals)
    bounds = np.array([tuple(corner) for corner in evaluated.bound_box], dtype=np.float32)
    return co, normals, bounds


def steps():
    addon = t.enable_addon()
    t.empty_scene()
    yield 0.2  # the new file's window and screen are in the context of the next step
    os.makedirs(t.OPTIONS.work, exist_ok=True)
    source = t.import_gltf(t.ARM_SCENE)
    bpy.ops.pointanim.add_layer()
    bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
    output = source.pointanim.output
    scene = bpy.context.scene
    scene.frame_set(FRAMES[0])
    window, area, region = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()  # the output (active after add_layer)
    area.spaces.active.overlay.show_overlays = False  # the mesh alone: no grid, no outline
    yield 0.5

    layers = addon.layers
    routes = []
    write_output = layers.write_output

    def recording_write(*args, **kwargs):
        in_place = write_output(*args, **kwargs)
        routes.append(in_place)
        return in_place

    layers.write_output = recording_write
    seen = {}
    for in_place in (False, True):
        layers.refresh_in_place = in_place
        scene.frame_set(FRAMES[-1] + 1)  # away from the first frame of the sequence
        for index, frame in enumerate(FRAMES):
            routes.clear()
            scene.frame_set(frame)
            yield 0.1
            check(
                routes == [in_place],
                f"frame {frame}: the handler took the {'in-place' if in_place else 'tag'} route",
            )
            seen[in_place, index] = (screenshot(f"frame{frame}_{index}_{in_place}"),)
            seen[in_place, index] += evaluated_state(output)
    layers.write_output = write_output
    layers.refresh_in_place = True

    for index, frame in enumerate(FRAMES):
        tagged, in_place = seen[False, index], seen[True, index]
        for what, a, b in zip(("positions", "bounding box"), tagged[1::2], in_place[1::2]):
            check(np.array_equal(a, b), f"frame {frame}: the same {what} by either route")
        # Blender 3.4 sums vertex normals with atomic float adds across threads, so the last
        # bit may differ between any two evaluations; the drawing packs them to 10 bits.
        normals = float(np.abs(tagged[2] - in_place[2]).max())
        check(normals <= 1e-6, f"frame {frame}: the same normals by either route ({normals:.3g})")
        changed = drawn_differently(tagged[0], in_place[0])
        check(changed <= 1e-4, f"frame {frame}: the same drawing by either route ({changed:.2g})")
    changed = drawn_differently(seen[True, 0][0], seen[True, 1][0])
    check(
        changed > 0.01,
        f"frames {FRAMES[0]} and {FRAMES[1]} differ in {changed:.1%} of the drawing's pixels "
        "(the comparison can fail)",
    )
    changed = drawn_differently(seen[True, 1][0], seen[True, 5][0])
    check(
        changed <= 1e-4, f"frame {FRAMES[1]} draws the same when scrubbed back to ({changed:.2g})"
    )


def driver(generator=steps()):
    window = bpy.context.window_manager.windows[0]
    try:
        with bpy.context.temp_override(window=window, screen=window.screen):
            return next(generator)
    except StopIteration:
        pass
    except Exception:
        traceback.print_exc()
        failures.append("an exception")
    print(f"{len(failures)} failure(s)" if failures else "all checks passed", flush=True)
    os._exit(1 if failures else 0)


bpy.app.timers.register(driver, first_interval=0.5, persistent=True)  # survives read_homefile
