# SPDX-License-Identifier: MIT
"""The real viewport path, with Blender's window and event loop: run under a virtual X
display (xvfb-run) with --enable-event-simulate. The Point Animation tool is made active in
the 3D view, and Window.event_simulate feeds mouse moves, a left press, drags and the release
through Blender's keymaps: the tool's keymap invokes the modal stroke operator, whose modal()
handles the drags and finishes on release; Blender pushes its undo step; the circle cursor is
drawn. The test then checks the stroke with Blender's own projection and undoes it.

Blender runs this script's steps from a timer (the event loop must run between them) and
exits with os._exit(status) at the end, since a timer cannot return an exit status."""

import os
import sys
import traceback

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAME = 24
failures = []


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what, flush=True)
    if not condition:
        failures.append(what)


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region, area.spaces.active.region_3d


def displayed(name):
    return t.evaluated_positions(bpy.data.objects[name].pointanim.output)


def steps():
    """A generator: each yield lets Blender's event loop run for `value` seconds."""
    addon = t.enable_addon()
    t.empty_scene()
    yield 0.2  # the new file's window and screen are in the context of the next step
    source = t.import_gltf(t.ARM_SCENE)
    name = source.name
    bpy.ops.pointanim.add_layer()
    bpy.context.scene.frame_set(FRAME)
    window, area, region, rv3d = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()  # frame the output object (active after add_layer)
        bpy.ops.wm.tool_set_by_id(name="pointanim.sculpt_tool")
    yield 0.5  # redraw: the region's matrices now describe the framed view
    window, area, region, rv3d = view3d()
    check(rv3d.is_perspective, "the startup view is a perspective view")
    bpy.ops.ed.undo_push(message="set-up")  # scripts push no undo steps: the stroke's is next

    before = displayed(name)
    eye = np.array(rv3d.view_matrix.inverted().translation)
    candidates = np.flatnonzero(np.abs(before[:, 0] - 1.5) < 0.1)
    vertex = int(candidates[np.argmin(np.linalg.norm(before[candidates] - eye, axis=1))])
    projected = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(before[vertex]))
    to_window = Vector((region.x, region.y))

    def simulate(kind, value, point):
        p = point + to_window
        window.event_simulate(type=kind, value=value, x=int(round(p.x)), y=int(round(p.y)))

    press = Vector((round(projected.x), round(projected.y)))  # events carry whole pixels
    release = press + Vector((40.0, 25.0))
    simulate("MOUSEMOVE", "NOTHING", press)
    yield 0.2
    check(
        addon.sculpt.cursor.position == (press.x, press.y),
        "the tool's hover keymap tracks the mouse",
    )
    draws_before = addon.sculpt.cursor.draw_count
    area.tag_redraw()
    yield 0.3
    check(addon.sculpt.cursor.draw_count > draws_before, "the brush circle is drawn")

    simulate("LEFTMOUSE", "PRESS", press)
    yield 0.2
    for step in (0.25, 0.5, 0.75, 1.0):
        simulate("MOUSEMOVE", "NOTHING", press + step * (release - press))
        yield 0.1
    simulate("LEFTMOUSE", "RELEASE", release)
    yield 0.5

    layer = addon.layers.runtime(bpy.data.objects[name]).layer
    check([f for f, _ in layer.keys()] == [FRAME], f"one key at frame {FRAME}: {layer.keys()}")
    after = displayed(name)
    window, area, region, rv3d = view3d()
    landed = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(after[vertex]))
    # The press is a fraction of a pixel beside the vertex (whole pixels), where the weight
    # is 1 to far below this tolerance: the vertex moves by the mouse's motion on screen.
    expected = release + (projected - press)
    check(
        landed is not None and (landed - expected).length < 0.05,
        f"the grabbed vertex follows the mouse to {tuple(expected)}: {landed}",
    )
    last = (
        bpy.context.window_manager.operators[-1] if bpy.context.window_manager.operators else None
    )
    check(
        last is not None and last.bl_idname == "POINTANIM_OT_stroke",
        "the stroke is the last operator",
    )
    check(
        last is not None and len(last.properties.stroke) == 6, "it stored press, 4 drags, release"
    )
    brush = bpy.context.scene.pointanim_brush
    check(
        last is not None
        and (last.properties.tool, last.properties.falloff) == (brush.tool, brush.falloff)
        and abs(last.properties.radius - brush.radius) < 1e-6
        and abs(last.properties.strength - brush.strength) < 1e-6,
        "it stored the brush it was made with (its redo panel's settings)",
    )

    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.undo()
    yield 0.3
    layer = addon.layers.runtime(bpy.data.objects[name]).layer
    check(layer.keys() == [], "one undo removes the stroke")
    check(np.abs(displayed(name) - before).max() < 1e-6, "and shows the mesh as before")
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.ed.redo()
    yield 0.3
    check(np.abs(displayed(name) - after).max() < 1e-6, "redo shows the stroke again")

    # The sidebar's default width, which test_ui_draw fits the panel's texts to.
    area.spaces.active.show_region_ui = True
    yield 0.5
    window, area, region, rv3d = view3d()
    sidebar = next(r for r in area.regions if r.type == "UI")
    scale = bpy.context.preferences.system.ui_scale
    check(
        abs(sidebar.width / scale - 220) <= 1,
        f"the sidebar opens 220 pixels wide at scale 1: {sidebar.width} at {scale:.3f}",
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
