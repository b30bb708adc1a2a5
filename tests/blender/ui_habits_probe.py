# SPDX-License-Identifier: MIT
"""Run by test_ui_habits.py in a Blender with a window (xvfb-run, --enable-event-simulate)
that enables the add-on from the user's preferences (the zip installed there, no
--factory-startup). Window.event_simulate drives Blender's own keymaps and operators:

- F and Shift+F: wm.radial_control on the brush's radius and strength (the tool's keymap);
- a Ctrl stroke (inverted move) and a Shift stroke (smoothing), recorded in a session;
- a stroke in Blender's front view (View > Viewpoint > Front, orthographic), recorded;
- in Pose Mode, the tool sculpts the mesh under the mouse;
- the onion skin: ghosts computed after the event loop runs, drawn by its gpu draw handler;
- the mask display: drawn by its gpu draw handler while Show Mask is on.

It writes what it saw to a JSON file (the checks, the session, a PC2 bake of what Blender
shows) and exits with os._exit (a timer cannot return an exit status): the test compares.
Arguments after `--`: a JSON object with `scene`, `out`, `work`."""

import json
import os
import sys
import traceback

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

ARGUMENTS = json.loads(sys.argv[sys.argv.index("--") + 1])
FRAME = 24
checks = []  # (what, passed, detail)


def check(condition, what, detail=""):
    checks.append((what, bool(condition), str(detail)))
    print(
        ("ok   " if condition else "FAIL ") + what + (f": {detail}" if detail else ""), flush=True
    )


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return window, area, region, area.spaces.active.region_3d


def world_positions(obj):
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    co = np.empty(len(evaluated.data.vertices) * 3, dtype=np.float32)
    evaluated.data.vertices.foreach_get("co", co)
    m = np.array(evaluated.matrix_world, dtype=np.float64)
    return co.reshape(-1, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3]


def steps():
    """A generator: each yield lets Blender's event loop run for `value` seconds."""
    import pointanim

    check(
        os.path.dirname(pointanim.__file__).startswith(ARGUMENTS["user_scripts"]),
        "the add-on is the one installed from the zip",
        pointanim.__file__,
    )
    bpy.ops.wm.read_homefile(use_empty=True)
    yield 0.3
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 24, 1.0
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=ARGUMENTS["scene"])
    (source,) = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    (armature,) = [o for o in bpy.data.objects if o not in before and o.type == "ARMATURE"]
    name = source.name
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    source.select_set(True)
    bpy.context.view_layer.objects.active = source
    bpy.ops.pointanim.add_layer()
    scene.frame_set(FRAME)
    window, area, region, rv3d = view3d()
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_selected()
        bpy.ops.wm.tool_set_by_id(name="pointanim.sculpt_tool")
    yield 0.5
    window, area, region, rv3d = view3d()

    def output():
        return bpy.data.objects[name].pointanim.output

    def displayed():
        return world_positions(output())

    def simulate(kind, value, point, **modifiers):
        p = Vector(point) + Vector((region.x, region.y))
        window.event_simulate(
            type=kind, value=value, x=int(round(p.x)), y=int(round(p.y)), **modifiers
        )

    def project(point):
        pixel = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(point))
        return None if pixel is None else np.array([pixel.x, pixel.y])

    def front_vertex(positions, near_x):
        eye = np.array(rv3d.view_matrix.inverted().translation)
        forward = -np.array(rv3d.view_matrix.inverted().col[2].xyz)
        candidates = np.flatnonzero(np.abs(positions[:, 0] - near_x) < 0.1)
        if len(candidates) == 0:  # the arm bent away from x = near_x: the nearest in x
            candidates = np.argsort(np.abs(positions[:, 0] - near_x))[:40]
        if rv3d.is_perspective:
            depth = np.linalg.norm(positions[candidates] - eye, axis=1)
        else:
            depth = positions[candidates] @ forward
        return int(candidates[np.argmin(depth)])

    def drag(press, release, **modifiers):
        """A stroke by events; modifiers held from the press to the release."""
        simulate("MOUSEMOVE", "NOTHING", press, **modifiers)
        yield 0.1
        simulate("LEFTMOUSE", "PRESS", press, **modifiers)
        yield 0.2
        for step in (0.5, 1.0):
            simulate("MOUSEMOVE", "NOTHING", press + step * (release - press), **modifiers)
            yield 0.1
        simulate("LEFTMOUSE", "RELEASE", release, **modifiers)
        yield 0.4

    def last_operator():
        operators = bpy.context.window_manager.operators
        return operators[-1] if len(operators) else None

    # F: the radial control on the radius, drawn at the brush's depth (radius_zoom).
    brush = scene.pointanim_brush
    brush.tool, brush.radius, brush.strength = "move", 0.3, 1.0
    centre = np.array([region.width / 2, region.height / 2])
    with bpy.context.temp_override(window=window, area=area, region=region):
        zoom = bpy.context.scene.pointanim_brush.radius_zoom[0]
    simulate("MOUSEMOVE", "NOTHING", centre)
    yield 0.2
    simulate("F", "PRESS", centre)
    yield 0.2
    simulate("F", "RELEASE", centre)
    yield 0.2
    # The ring's centre is the mouse less the radius's pixels along x (Blender's set-up).
    ring = centre - np.array([0.3 * zoom, 0.0])
    simulate("MOUSEMOVE", "NOTHING", ring + np.array([0.5 * zoom, 0.0]))
    yield 0.2
    simulate("LEFTMOUSE", "PRESS", ring + np.array([0.5 * zoom, 0.0]))
    yield 0.2
    simulate("LEFTMOUSE", "RELEASE", ring + np.array([0.5 * zoom, 0.0]))
    yield 0.3
    brush = bpy.context.scene.pointanim_brush
    check(
        abs(brush.radius - 0.5) < 2.0 / zoom,
        "F sets the radius the ring shows at the brush's depth",
        f"radius {brush.radius:.4f}, expected 0.5 within {2.0 / zoom:.4f} ({zoom:.1f} px/unit)",
    )
    radius_after_f = brush.radius
    simulate("F", "PRESS", centre, shift=True)
    yield 0.2
    simulate("F", "RELEASE", centre, shift=True)
    yield 0.2
    # A factor's ring is 35 + 165 * value pixels (at resolution scale 1), centred where the
    # mouse was less that radius along x: 82.5 pixels towards its centre is strength 0.5.
    scale = bpy.context.preferences.system.ui_scale
    half = centre - np.array([82.5 * scale, 0.0])
    simulate("MOUSEMOVE", "NOTHING", half)
    yield 0.2
    simulate("LEFTMOUSE", "PRESS", half)
    yield 0.2
    simulate("LEFTMOUSE", "RELEASE", half)
    yield 0.3
    brush = bpy.context.scene.pointanim_brush
    check(
        abs(brush.strength - 0.5) < 0.02,
        "Shift+F sets the strength the ring shows",
        f"{brush.strength:.4f} (ui scale {scale:.3f})",
    )
    check(abs(brush.radius - radius_after_f) < 1e-6, "and leaves the radius", brush.radius)
    strength = brush.strength
    simulate("F", "PRESS", centre)
    yield 0.2
    simulate("MOUSEMOVE", "NOTHING", centre + np.array([80.0, 30.0]))
    yield 0.2
    simulate("ESC", "PRESS", centre + np.array([80.0, 30.0]))
    yield 0.3
    brush = bpy.context.scene.pointanim_brush
    check(abs(brush.radius - radius_after_f) < 1e-6, "Esc leaves the radius as it was")
    brush.radius, brush.strength = 0.3, 1.0

    # Recorded: a Ctrl stroke, a Shift stroke, then one in the front orthographic view.
    bpy.ops.pointanim.record_session(filepath=ARGUMENTS["work"] + ".session.json")
    bpy.ops.ed.undo_push(message="recording")
    before = displayed()
    vertex = front_vertex(before, 1.5)
    press = np.round(project(before[vertex]))
    release = press + np.array([30.0, 18.0])
    yield from drag(press, release, ctrl=True)
    operator = last_operator()
    check(
        operator is not None
        and operator.bl_idname == "POINTANIM_OT_stroke"
        and operator.properties.mode == "INVERT",
        "Ctrl + drag runs the inverted stroke",
        operator and operator.properties.mode,
    )
    landed = project(displayed()[vertex])
    grabbed = project(before[vertex])
    expected = grabbed - (release - press)
    check(
        landed is not None and np.linalg.norm(landed - expected) < 0.05,
        "Ctrl moves the grabbed vertex against the mouse",
        f"{landed} expected {expected}",
    )
    check(bpy.context.scene.pointanim_brush.strength == 1.0, "the brush's strength stays 1")

    scene.frame_set(30)
    before = displayed()
    vertex = front_vertex(before, 1.0)
    press = np.round(project(before[vertex]))
    yield from drag(press, press + np.array([20.0, 0.0]), shift=True)
    operator = last_operator()
    check(
        operator is not None
        and operator.properties.mode == "SMOOTH"
        and operator.properties.tool == "move",
        "Shift + drag runs the smoothing stroke (the brush's tool stays Move)",
        operator and (operator.properties.mode, operator.properties.tool),
    )
    moved = np.linalg.norm(displayed() - before, axis=1)
    check(0 < np.count_nonzero(moved > 1e-6), "the smoothing stroke changed the mesh")

    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_axis(type="FRONT")
        bpy.ops.view3d.view_selected()
    yield 0.6
    window, area, region, rv3d = view3d()
    check(not rv3d.is_perspective, "View > Front is orthographic (auto perspective)")
    scene.frame_set(40)
    before = displayed()
    vertex = front_vertex(before, 1.5)
    press = np.round(project(before[vertex]))
    release = press + np.array([-25.0, 20.0])
    yield from drag(press, release)
    landed = project(displayed()[vertex])
    expected = project(before[vertex]) + (release - press)
    check(
        landed is not None and np.linalg.norm(landed - expected) < 0.05,
        "a move stroke in the front view brings the vertex to the mouse",
        f"{landed} expected {expected}",
    )
    bpy.ops.pointanim.record_session()
    bpy.ops.pointanim.bake_pc2(filepath=ARGUMENTS["work"] + ".pc2", frame_start=0, frame_end=48)
    bpy.ops.pointanim.show_live()  # the bake's Mesh Cache would hide the next stroke

    # Pose Mode: the armature active, the tool sculpts the mesh under the mouse.
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    armature.select_set(True)
    bpy.context.view_layer.objects.active = armature
    bpy.ops.object.mode_set(mode="POSE")
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.wm.tool_set_by_id(name="pointanim.sculpt_tool")
    yield 0.5
    window, area, region, rv3d = view3d()
    tool = bpy.context.workspace.tools.from_space_view3d_mode("POSE", create=False)
    check(tool is not None and tool.idname == "pointanim.sculpt_tool", "the tool in Pose Mode")
    scene.frame_set(12)
    layer = pointanim.layers.runtime(bpy.data.objects[name]).layer
    keys_before = [f for f, _ in layer.keys()]
    before = displayed()
    vertex = front_vertex(before, 1.2)
    press = np.round(project(before[vertex]))
    yield from drag(press, press + np.array([0.0, 25.0]))
    layer = pointanim.layers.runtime(bpy.data.objects[name]).layer
    keys = [f for f, _ in layer.keys()]
    check(keys == sorted(keys_before + [12]), "a stroke in Pose Mode adds the key", keys)
    moved = np.abs(displayed() - before).max()
    operator = last_operator()
    points = [(p.x, p.y) for p in operator.properties.stroke] if operator else None
    check(
        moved > 1e-2,
        "and moves the mesh under the mouse",
        f"{moved:.3g}, press {press}, keys {layer.keys()}, stroke {points}",
    )
    check(
        bpy.context.mode == "POSE" and bpy.context.view_layer.objects.active == armature,
        "the armature stays active in Pose Mode",
    )
    # Onion skin: off until switched on; then ghosts are computed after the event loop runs
    # and drawn by the gpu draw handler; the frame and the shown mesh stay as they were.
    onion = pointanim.onion
    check(onion.draw_handle is not None, "a window's Blender has the onion skin draw handler")
    ghosts = onion._ghosts.get(bpy.data.objects[name].pointanim.uid)
    check(ghosts is None or not ghosts.frames, "no ghosts while the onion skin is off")
    shown = displayed()
    draws = onion.draw_count
    settings = bpy.data.objects[name].pointanim
    settings.onion_skin, settings.onion_count, settings.onion_step = True, 2, 3

    def ghost_frames():
        ghosts = onion._ghosts.get(bpy.data.objects[name].pointanim.uid)
        return [(g, offset) for g, offset, _ in ghosts.frames] if ghosts else []

    def until(condition):
        """The event loop runs (a loaded machine's software GL may take a second a turn)."""
        for _ in range(40):
            if condition():
                return
            area.tag_redraw()
            yield 0.25

    yield from until(lambda: ghost_frames() and onion.draw_count > draws)
    ghosts = onion._ghosts.get(bpy.data.objects[name].pointanim.uid)
    frames = [(g, offset) for g, offset, _ in ghosts.frames] if ghosts else []
    check(frames == [(6, -2), (9, -1), (15, 1), (18, 2)], "ghosts at 12 -/+ 3 and 6", frames)
    check(onion.draw_count > draws, "the ghosts are drawn", onion.draw_count - draws)
    check(scene.frame_current == 12, "the frame stays", scene.frame_current)
    check(np.abs(displayed() - shown).max() == 0.0, "the shown mesh stays")
    scene.frame_set(20)
    yield from until(lambda: [g for g, _ in ghost_frames()] == [14, 17, 23, 26])
    ghosts = onion._ghosts.get(bpy.data.objects[name].pointanim.uid)
    frames = [g for g, _, _ in ghosts.frames] if ghosts else []
    check(frames == [14, 17, 23, 26], "the ghosts follow a frame change", frames)
    ghost = dict((g, p) for g, _, p in ghosts.frames)[17]
    scene.frame_set(17)
    check(np.abs(displayed() - ghost).max() < 1e-5, "a ghost is the mesh shown at its frame")
    settings.onion_skin = False
    yield from until(lambda: not ghost_frames())
    draws = onion.draw_count
    area.tag_redraw()
    yield 1.0
    check(onion.draw_count == draws, "switched off, nothing is drawn")
    # The sidebar's layer list, drawn by Blender itself (a real UILayout and UIList): two
    # layers added, the sidebar shown and its tabs turned (Ctrl+Wheel) to Point Animation.
    ui = pointanim.ui
    bpy.context.view_layer.objects.active = output()
    bpy.ops.pointanim.stack_add(name="fix")
    settings = bpy.data.objects[name].pointanim
    check([item.name for item in settings.stack] == ["Layer 1", "fix"], "two layers listed")
    area.spaces.active.show_region_ui = True
    yield 0.5
    sidebar = next(r for r in area.regions if r.type == "UI")
    drawn = ui.rows_drawn
    for _ in range(12):
        area.tag_redraw()
        yield 0.4
        if ui.rows_drawn > drawn:
            break
        centre = (sidebar.x + sidebar.width // 2, sidebar.y + sidebar.height // 2)
        window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=centre[0], y=centre[1])
        window.event_simulate(
            type="WHEELDOWNMOUSE", value="PRESS", x=centre[0], y=centre[1], ctrl=True
        )
    check(ui.rows_drawn > drawn, "the sidebar draws the layer list", ui.rows_drawn - drawn)
    with open(ARGUMENTS["work"] + ".layer.json", "w") as file:
        file.write(bpy.data.objects[name].pointanim.layer_text.as_string())
    # The mask display: its draw handler draws the current layer's mask once Show Mask is on
    # (after the layer file above: the mask is set here, not by the recorded session).
    sculpt = pointanim.sculpt
    check(sculpt.mask_draw_handle is not None, "a window's Blender has the mask draw handler")
    obj = bpy.data.objects[name]
    state = pointanim.layers.runtime(obj)
    mask = np.linspace(0.0, 1.0, state.vertex_count, dtype=np.float32)
    state.layer.set_mask(mask)
    pointanim.layers.commit(obj, state)
    scene.pointanim_brush.tool = "move"
    draws = sculpt.mask_draw_count
    area.tag_redraw()
    yield 1.0
    check(sculpt.mask_draw_count == draws, "Show Mask off: no mask is drawn")
    obj.pointanim.show_mask = True
    yield from until(lambda: sculpt.mask_draw_count > draws)
    check(sculpt.mask_draw_count > draws, "Show Mask on: the mask is drawn")
    shade = sculpt._mask_shades.get(obj.pointanim.uid)
    check(
        shade is not None and np.array_equal(shade.values, mask),
        "the mask drawn is the current layer's",
    )

    # A mask edit and a frame change redraw it by themselves (no tag_redraw of the test's).
    def drawn_without_tagging(condition):
        for _ in range(20):
            if condition():
                return
            yield 0.25

    painted = (1.0 - mask).astype(np.float32)
    state = pointanim.layers.runtime(obj)
    state.layer.set_mask(painted)
    pointanim.layers.commit(obj, state)

    def drawn_mask():
        shade = sculpt._mask_shades.get(obj.pointanim.uid)
        return shade is not None and np.array_equal(shade.values, painted)

    yield from drawn_without_tagging(drawn_mask)
    check(drawn_mask(), "a mask edit is drawn without a redraw asked for")
    positions = sculpt._mask_shades[obj.pointanim.uid].positions.copy()
    scene.frame_set(40)

    def drawn_frame():
        shade = sculpt._mask_shades.get(obj.pointanim.uid)
        return shade is not None and np.abs(shade.positions - positions).max() > 1e-3

    yield from drawn_without_tagging(drawn_frame)
    check(drawn_frame(), "a frame change draws the mask on the mesh shown there")
    obj.pointanim.show_mask = False
    yield 0.5
    draws = sculpt.mask_draw_count
    area.tag_redraw()
    yield 1.0
    check(sculpt.mask_draw_count == draws, "Show Mask off again: nothing is drawn")


def driver(generator=steps()):
    window = bpy.context.window_manager.windows[0]
    try:
        with bpy.context.temp_override(window=window, screen=window.screen):
            return next(generator)
    except StopIteration:
        pass
    except Exception:
        traceback.print_exc()
        checks.append(("no exception", False, traceback.format_exc()))
    with open(ARGUMENTS["out"], "w") as file:
        json.dump(checks, file, indent=1)
    os._exit(0)


bpy.app.timers.register(driver, first_interval=0.5, persistent=True)
