# SPDX-License-Identifier: MIT
"""Sculpt mode's habits on the Point Animation tool (issue 18, item 6, without X-mirror):
Ctrl held at the press inverts the tool (move against the mouse, inflate becomes deflate),
Shift smooths, F / Shift+F are Blender's radial control on the brush's radius and strength.
Strokes run through the operator as its keymap calls it (`mode`), on the startup file's 3D
view; a recorded session states what each stroke did (an inverted inflate as `inflate` with a
negative strength, a Shift stroke as `smooth`) and the reference host replays it to the same
positions. The modal paths (the keys themselves, the radial control's ring) run under Xvfb in
test_ui_habits.py."""

import json
import os
import sys

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAME = 24
KEYMAP = "3D View Tool: {}, Point Animation"


class SculptHabits(t.unittest.TestCase):
    def setUp(self):
        t.sculpt_set_up(self, FRAME)

    def override(self):
        return bpy.context.temp_override(window=self.window, area=self.area, region=self.region)

    def displayed(self):
        return t.evaluated_positions(bpy.data.objects[self.name].pointanim.output)

    def layer(self):
        return self.addon.layers.runtime(bpy.data.objects[self.name]).layer

    def front_vertex(self, positions, near_x):
        eye = np.array(self.rv3d.view_matrix.inverted().translation)
        candidates = np.flatnonzero(np.abs(positions[:, 0] - near_x) < 0.1)
        return int(candidates[np.argmin(np.linalg.norm(positions[candidates] - eye, axis=1))])

    def project(self, point):
        pixel = view3d_utils.location_3d_to_region_2d(self.region, self.rv3d, Vector(point))
        self.assertIsNotNone(pixel)
        return np.array([pixel.x, pixel.y])

    def stroke(self, points, mode="NORMAL", **brush):
        """The operator as the tool's keymap runs it (mode NORMAL, or INVERT with Ctrl,
        SMOOTH with Shift), then the undo step the window manager pushes."""
        with self.override():
            result = bpy.ops.pointanim.stroke(
                stroke=[{"name": "", "x": float(x), "y": float(y)} for x, y in points],
                mode=mode,
                **brush,
            )
        if result == {"FINISHED"}:
            bpy.ops.ed.undo_push(message="Point Animation Stroke")
        return result

    def test_the_tool_map_is_sculpt_modes(self):
        """Both tools (Object and Pose Mode) map Ctrl and Shift clicks to the inverted and the
        smoothing stroke, F and Shift+F to the radial control on the brush, whose paths
        resolve in a 3D view's context; the radius's zoom is the view's pixels per unit."""
        keyconfig = bpy.context.window_manager.keyconfigs.addon
        for mode in ("Object", "Pose"):
            keymap = keyconfig.keymaps.get(KEYMAP.format(mode))
            self.assertIsNotNone(keymap, mode)
            items = {}
            for item in keymap.keymap_items:
                keys = (item.type, item.value, item.ctrl, item.shift)
                items[keys] = item
            ctrl = items[("LEFTMOUSE", "PRESS", True, False)]
            shift = items[("LEFTMOUSE", "PRESS", False, True)]
            plain = items[("LEFTMOUSE", "PRESS", False, False)]
            for item, expected in ((plain, "NORMAL"), (ctrl, "INVERT"), (shift, "SMOOTH")):
                self.assertEqual(item.idname, "pointanim.stroke")
                self.assertEqual(item.properties.mode, expected)
            radius = items[("F", "PRESS", False, False)]
            strength = items[("F", "PRESS", False, True)]
            self.assertEqual(radius.idname, "wm.radial_control")
            self.assertEqual(strength.idname, "wm.radial_control")
            self.assertEqual(radius.properties.data_path_primary, "scene.pointanim_brush.radius")
            self.assertEqual(radius.properties.zoom_path, "scene.pointanim_brush.radius_zoom")
            self.assertEqual(
                strength.properties.data_path_primary, "scene.pointanim_brush.strength"
            )
        brush = bpy.context.scene.pointanim_brush
        # wm.radial_control takes distance and factor properties (a factor shows as a ring).
        self.assertEqual(brush.bl_rna.properties["radius"].subtype, "DISTANCE")
        self.assertEqual(brush.bl_rna.properties["strength"].subtype, "FACTOR")
        with self.override():
            self.assertAlmostEqual(bpy.context.path_resolve("scene.pointanim_brush.radius"), 0.3)
            zoom = tuple(bpy.context.path_resolve("scene.pointanim_brush.radius_zoom"))
        output = bpy.data.objects[self.name].pointanim.output
        corners = [output.matrix_world @ Vector(c) for c in output.bound_box]
        centre = sum(corners, Vector()) / 8.0
        right = self.rv3d.view_matrix.inverted().col[0].xyz.normalized()
        expected = np.linalg.norm(self.project(centre + 0.3 * right) - self.project(centre))
        self.assertAlmostEqual(zoom[0] * 0.3, expected, places=3)
        self.assertEqual(zoom[0], zoom[1])
        self.assertGreater(zoom[0], 10.0)  # not the 1 of no view: a circle of some pixels
        self.assertEqual(tuple(brush.radius_zoom), (1.0, 1.0))  # no view in this context

    def test_ctrl_inverts_inflate_into_deflate(self):
        bpy.context.scene.pointanim_brush.tool = "inflate"
        bpy.ops.ed.undo_push(message="start")
        before = self.displayed()
        vertex = self.front_vertex(before, 1.0)
        press = self.project(before[vertex])
        self.assertEqual(self.stroke([press, press]), {"FINISHED"})
        inflated = self.displayed() - before
        bpy.ops.ed.undo()
        np.testing.assert_allclose(self.displayed(), before, atol=1e-6)
        self.assertEqual(self.stroke([press, press], mode="INVERT"), {"FINISHED"})
        deflated = self.displayed() - before
        self.assertGreater(np.abs(inflated).max(), 1e-3)
        np.testing.assert_allclose(deflated, -inflated, atol=1e-6)
        # The scene's brush is left as the user set it (the inversion is the stroke's).
        brush = bpy.context.scene.pointanim_brush
        self.assertEqual((brush.tool, brush.strength), ("inflate", 1.0))

    def test_ctrl_moves_against_the_mouse(self):
        before = self.displayed()
        vertex = self.front_vertex(before, 1.5)
        press = self.project(before[vertex])
        release = press + np.array([20.0, 12.0])
        self.assertEqual(self.stroke([press, release], mode="INVERT"), {"FINISHED"})
        # The grabbed vertex (weight 1) moves by the drag's opposite in the view plane.
        landed = self.project(self.displayed()[vertex])
        np.testing.assert_allclose(landed, press - (release - press), atol=0.02)

    def test_shift_smooths_with_the_brush(self):
        """A Shift stroke with the move tool does what the smooth tool does."""
        bpy.ops.ed.undo_push(message="start")
        before = self.displayed()
        vertex = self.front_vertex(before, 1.0)
        press = self.project(before[vertex])
        points = [press, press + np.array([30.0, 0.0])]
        self.assertEqual(self.stroke(points, tool="smooth", strength=0.8), {"FINISHED"})
        smoothed = self.displayed()
        bpy.ops.ed.undo()
        self.assertEqual(self.layer().keys(), [])
        self.assertEqual(self.stroke(points, mode="SMOOTH", strength=0.8), {"FINISHED"})
        shifted = self.displayed()
        self.assertGreater(np.abs(shifted - before).max(), 1e-5)
        np.testing.assert_allclose(shifted, smoothed, atol=1e-7)

    def test_the_invert_table(self):
        invert = self.addon.sculpt.stroke_brush
        self.assertEqual(
            invert(("inflate", 0.2, 0.7, "linear"), "INVERT"), ("inflate", 0.2, -0.7, "linear")
        )
        self.assertEqual(
            invert(("move", 0.2, 1.0, "smooth"), "INVERT"), ("move", 0.2, -1.0, "smooth")
        )
        self.assertEqual(
            invert(("smooth", 0.2, 0.5, "smooth"), "INVERT"), ("smooth", 0.2, -0.5, "smooth")
        )
        self.assertEqual(
            invert(("erase", 0.2, 0.5, "smooth"), "INVERT"), ("erase", 0.2, 0.5, "smooth")
        )
        self.assertEqual(
            invert(("erase", 0.2, 0.5, "sphere"), "SMOOTH"), ("smooth", 0.2, 0.5, "sphere")
        )
        self.assertEqual(
            invert(("move", 0.2, 0.5, "smooth"), "NORMAL"), ("move", 0.2, 0.5, "smooth")
        )
        # Ctrl swaps the mask tools, at the brush's own strength.
        self.assertEqual(
            invert(("mask", 0.2, 0.5, "linear"), "INVERT"), ("unmask", 0.2, 0.5, "linear")
        )
        self.assertEqual(
            invert(("unmask", 0.2, 0.5, "linear"), "INVERT"), ("mask", 0.2, 0.5, "linear")
        )
        # Every tool the table inverts is the binding's.
        for tool, (inverse, _) in self.addon.sculpt.INVERTED.items():
            self.assertIn(tool, self.addon.abi.TOOLS)
            self.assertIn(inverse, self.addon.abi.TOOLS)

    def test_recorded_inverted_and_smoothing_strokes_replay_in_the_reference_host(self):
        scene = bpy.context.scene
        brush = scene.pointanim_brush
        session_path = t.work("habits.json")
        bpy.ops.pointanim.record_session(filepath=session_path)
        bpy.ops.ed.undo_push(message="recording")
        for frame, near_x, offset, tool, mode in (
            (10, 1.0, (0.0, 0.0), "inflate", "INVERT"),
            (20, 1.5, (25.0, 10.0), "move", "INVERT"),
            (20, 1.2, (10.0, 0.0), "move", "SMOOTH"),
            (36, 1.4, (-15.0, 12.0), "move", "NORMAL"),
        ):
            scene.frame_set(frame)
            brush = bpy.context.scene.pointanim_brush
            brush.tool, brush.strength = tool, 0.9
            positions = self.displayed()
            press = self.project(positions[self.front_vertex(positions, near_x)])
            release = press + np.array(offset)
            self.assertEqual(
                self.stroke([press, (press + release) / 2, release], mode), {"FINISHED"}
            )
        bpy.ops.pointanim.record_session()
        with open(session_path, encoding="utf-8") as file:
            document = json.load(file)
        tools = [(e["name"], e["strength"]) for e in document["events"] if e["type"] == "tool"]
        self.assertEqual(
            [(n, round(s, 6)) for n, s in tools],
            [("inflate", -0.9), ("move", -0.9), ("smooth", 0.9), ("move", 0.9)],
        )
        blender_pc2 = t.work("habits_blender.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=blender_pc2, frame_start=0, frame_end=48)
        _, ours = t.read_pc2(blender_pc2)
        _, theirs = t.host_replay_pc2(t.ARM_SCENE, session_path, t.work("habits_host.pc2"), "0:48")
        size = float(np.linalg.norm(theirs.max(axis=(0, 1)) - theirs.min(axis=(0, 1))))
        per_frame = np.abs(t.to_gltf(ours) - theirs).max(axis=(1, 2))
        difference = per_frame.max()
        print(
            f"habits: max |blender - host| {difference:.3g} (frame {per_frame.argmax()}; "
            f"even frames, the glTF's keys: {per_frame[::2].max():.3g}), model size {size:.3g}"
        )
        self.assertLess(difference, 1e-5 * size)
        skinned = []
        for frame in (10, 20, 36):
            bpy.context.scene.frame_set(frame)
            skinned.append(t.to_gltf(t.evaluated_positions(bpy.data.objects[self.name])))
        # Guards the comparison: every stroke changed what is shown.
        for frame, positions in zip((10, 20, 36), skinned):
            self.assertGreater(np.abs(positions - theirs[frame]).max(), 1e-3, frame)

    def test_a_mirrored_stroke_is_recorded_and_replays_in_the_reference_host(self):
        """Mirror Y (the object's local XZ plane, the plugin's rest plane z = 0 of the glTF
        arm) is recorded as the tool event's "mirror": "z"; the host replays it to Blender's
        positions, and the mirror made a difference (the same session without it differs)."""
        scene = bpy.context.scene
        session_path = t.work("mirror.json")
        bpy.ops.pointanim.record_session(filepath=session_path)
        bpy.ops.ed.undo_push(message="recording")
        scene.frame_set(24)
        brush = scene.pointanim_brush
        brush.tool, brush.strength, brush.mirror = "move", 1.0, "Y"
        positions = self.displayed()
        press = self.project(positions[self.front_vertex(positions, 1.3)])
        release = press + np.array((20.0, 15.0))
        self.assertEqual(self.stroke([press, (press + release) / 2, release]), {"FINISHED"})
        brush.mirror = "NONE"
        bpy.ops.pointanim.record_session()
        with open(session_path, encoding="utf-8") as file:
            document = json.load(file)
        tools = [e for e in document["events"] if e["type"] == "tool"]
        self.assertEqual([e.get("mirror") for e in tools], ["z"])
        blender_pc2 = t.work("mirror_blender.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=blender_pc2, frame_start=0, frame_end=48)
        _, ours = t.read_pc2(blender_pc2)
        _, theirs = t.host_replay_pc2(t.ARM_SCENE, session_path, t.work("mirror_host.pc2"), "0:48")
        size = float(np.linalg.norm(theirs.max(axis=(0, 1)) - theirs.min(axis=(0, 1))))
        difference = np.abs(t.to_gltf(ours) - theirs).max()
        print(f"mirror: max |blender - host| {difference:.3g}, model size {size:.3g}")
        self.assertLess(difference, 1e-5 * size)
        for event in tools:
            del event["mirror"]
        plain_path = t.work("mirror_plain.json")
        with open(plain_path, "w", encoding="utf-8") as file:
            json.dump(document, file)
        _, plain = t.host_replay_pc2(t.ARM_SCENE, plain_path, t.work("mirror_plain.pc2"), "0:48")
        self.assertGreater(np.abs(plain[24] - theirs[24]).max(), 1e-2)


t.run()
