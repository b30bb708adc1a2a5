# SPDX-License-Identifier: MIT
"""The viewport path: strokes driven by synthetic mouse events on a 3D view region (the
factory startup's Layout view, whose matrices Blender keeps in background mode), turned into
picker calls by the add-on's stroke code, one undo step each; and recorded as a session that
the reference host replays to the same positions.

The checks use Blender's own projection (bpy_extras.view3d_utils, world_to_camera_view),
not the add-on's camera code: a vertex pressed at its projected pixel is the hit, and after a
move stroke with full weight it projects to the release pixel."""

import json
import math
import os
import sys
import types

import bpy
import numpy as np
from bpy_extras import view3d_utils
from bpy_extras.object_utils import world_to_camera_view
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAME = 24


def event(kind, value, x, y):
    return types.SimpleNamespace(type=kind, value=value, mouse_region_x=x, mouse_region_y=y)


class ViewportStrokes(t.unittest.TestCase):
    def setUp(self):
        t.sculpt_set_up(self, FRAME)

    def override(self):
        return bpy.context.temp_override(window=self.window, area=self.area, region=self.region)

    def layer(self):
        return self.addon.layers.runtime(bpy.data.objects[self.name]).layer

    def displayed(self):
        """Displayed world positions (Blender axes) of the output at the current frame."""
        return t.evaluated_positions(bpy.data.objects[self.name].pointanim.output)

    def front_vertex(self, positions, near_x):
        """A vertex near x = near_x facing the view (nearest to the eye): nothing hides it."""
        eye = np.array(self.rv3d.view_matrix.inverted().translation)
        candidates = np.flatnonzero(np.abs(positions[:, 0] - near_x) < 0.1)
        distances = np.linalg.norm(positions[candidates] - eye, axis=1)
        return int(candidates[np.argmin(distances)])

    def project(self, point):
        pixel = view3d_utils.location_3d_to_region_2d(self.region, self.rv3d, Vector(point))
        self.assertIsNotNone(pixel)
        return float(pixel.x), float(pixel.y)

    def test_press_hits_the_vertex_under_the_mouse_and_move_follows_it(self):
        before = self.displayed()
        vertex = self.front_vertex(before, 1.5)
        press = self.project(before[vertex])
        release = (press[0] + 25.0, press[1] + 12.0)
        with self.override():
            stroke = self.addon.sculpt.ViewportStroke(bpy.context, self.source)
            self.assertTrue(stroke.press(*press))
            hit = np.array(self.addon.geometry.vector_to_blender(stroke.hit.position))
            np.testing.assert_allclose(hit, before[vertex], atol=1e-4)
            self.assertEqual(stroke.hit.nearest_vertex, vertex)
            # The modal operator's event handling, fed synthetic events.
            for step in (0.25, 0.5, 0.75):
                x = press[0] + step * (release[0] - press[0])
                y = press[1] + step * (release[1] - press[1])
                self.assertEqual(
                    stroke.handle(event("MOUSEMOVE", "NOTHING", x, y)), {"RUNNING_MODAL"}
                )
                # The live preview is on the output while dragging.
                moved = np.linalg.norm(self.displayed()[vertex] - before[vertex])
                self.assertGreater(moved, 0.0)
            self.assertEqual(stroke.handle(event("LEFTMOUSE", "RELEASE", *release)), {"FINISHED"})
        self.assertEqual([f for f, _ in self.layer().keys()], [FRAME])
        after = self.displayed()
        # Weight 1 at the grabbed vertex (t = 0): it moves to the release ray, in the plane
        # through the hit perpendicular to the view direction.
        np.testing.assert_allclose(self.project(after[vertex]), release, atol=0.02)
        forward = -np.array(self.rv3d.view_matrix.inverted().col[2].xyz)
        self.assertAlmostEqual(float(np.dot(after[vertex] - before[vertex], forward)), 0.0, 5)
        # Far from the brush nothing moves.
        far = np.linalg.norm(before - before[vertex], axis=1) > 0.3 + 1e-3
        np.testing.assert_array_equal(after[far], before[far])

    def test_escape_cancels_the_stroke(self):
        before = self.displayed()
        vertex = self.front_vertex(before, 1.0)
        press = self.project(before[vertex])
        with self.override():
            stroke = self.addon.sculpt.ViewportStroke(bpy.context, self.source)
            self.assertTrue(stroke.press(*press))
            stroke.handle(event("MOUSEMOVE", "NOTHING", press[0] + 30, press[1]))
            self.assertEqual(
                stroke.handle(event("ESC", "PRESS", press[0] + 30, press[1])), {"CANCELLED"}
            )
        self.assertEqual(self.layer().keys(), [])
        np.testing.assert_array_equal(self.displayed(), before)

    def test_a_press_beside_the_mesh_starts_nothing(self):
        with self.override():
            stroke = self.addon.sculpt.ViewportStroke(bpy.context, self.source)
            self.assertFalse(stroke.press(2.0, 2.0))  # the region's corner: empty space
        self.assertEqual(self.layer().keys(), [])

    def test_a_stroke_while_a_bake_shows_says_so(self):
        bpy.ops.pointanim.bake_pc2(filepath=t.work("shown.pc2"), frame_start=20, frame_end=30)
        before = self.displayed()
        vertex = self.front_vertex(before, 1.5)
        press = self.project(before[vertex])
        points = [types.SimpleNamespace(x=x, y=y) for x, y in (press, (press[0] + 20, press[1]))]
        reports = []
        fake = types.SimpleNamespace(
            stroke=points, report=lambda kinds, message: reports.append((kinds, message))
        )
        fake._brush = lambda context: self.addon.sculpt.brush_settings(context.scene)
        fake._warn_if_bake_shown = types.MethodType(
            self.addon.sculpt.POINTANIM_OT_stroke._warn_if_bake_shown, fake
        )
        with self.override():
            result = self.addon.sculpt.POINTANIM_OT_stroke.execute(fake, bpy.context)
        self.assertEqual(result, {"FINISHED"})
        self.assertEqual(len(self.layer().keys()), 1)  # the stroke did edit the layer
        warnings = [m for kinds, m in reports if kinds == {"WARNING"}]
        self.assertEqual(len(warnings), 1, reports)
        self.assertIn("this stroke changed the layer", warnings[0])
        self.assertIn("shown.pc2, frames 20\u201330", warnings[0])
        self.assertIn("Back to Live", warnings[0])
        # What is seen is the bake (unchanged), as the warning says.
        np.testing.assert_allclose(self.displayed(), before, atol=1e-6)
        bpy.ops.pointanim.show_live()
        self.assertGreater(np.abs(self.displayed() - before).max(), 1e-3)
        reports.clear()
        press = self.project(self.displayed()[vertex])
        fake.stroke = [
            types.SimpleNamespace(x=x, y=y) for x, y in (press, (press[0], press[1] + 9))
        ]
        with self.override():  # live again: no warning
            result = self.addon.sculpt.POINTANIM_OT_stroke.execute(fake, bpy.context)
        self.assertEqual((result, reports), ({"FINISHED"}, []))

    def test_the_redo_panel_brush_redoes_the_stroke_with_it(self):
        bpy.ops.ed.undo_push(message="start")
        before = self.displayed()
        vertex = self.front_vertex(before, 1.5)
        press = self.project(before[vertex])
        points = [press, (press[0] + 20, press[1] + 10)]
        self.assertEqual(self.stroke_operator(points), {"FINISHED"})  # the scene's radius 0.3
        wide = np.linalg.norm(self.displayed() - before, axis=1)
        bpy.ops.ed.undo()
        np.testing.assert_allclose(self.displayed(), before, atol=1e-6)
        # What Adjust Last Operation does after the user changes the radius there.
        brush = bpy.context.scene.pointanim_brush  # undo replaced the scene's data
        brush.radius = 0.3
        self.assertEqual(self.stroke_operator(points, radius=0.05), {"FINISHED"})
        narrow = np.linalg.norm(self.displayed() - before, axis=1)
        brush = bpy.context.scene.pointanim_brush
        self.assertAlmostEqual(brush.radius, 0.3)  # the scene's brush is left alone
        self.assertGreater(np.count_nonzero(wide > 1e-6), 2 * np.count_nonzero(narrow > 1e-6))
        self.assertGreater(np.count_nonzero(narrow > 1e-6), 0)

    def stroke_operator(self, points, **brush):
        """The operator's execute() (its `stroke` property), then the undo step Blender pushes
        for a FINISHED operator with the UNDO option. (Blender 3.4 in background mode crashes
        when a script asks bpy.ops to push it with a window in the context, so the test pushes
        it as the window manager does, after the operator.)"""
        self.assertIn("UNDO", bpy.types.POINTANIM_OT_stroke.bl_options)
        with self.override():
            result = bpy.ops.pointanim.stroke(
                stroke=[{"name": "", "x": x, "y": y} for x, y in points], **brush
            )
        if result == {"FINISHED"}:
            bpy.ops.ed.undo_push(message=bpy.types.POINTANIM_OT_stroke.bl_label)
        return result

    def test_each_stroke_is_one_undo_step(self):
        bpy.ops.ed.undo_push(message="start")
        before = self.displayed()
        vertex = self.front_vertex(before, 1.5)
        press = self.project(before[vertex])
        self.assertEqual(
            self.stroke_operator([press, (press[0] + 10, press[1]), (press[0] + 20, press[1])]),
            {"FINISHED"},
        )
        first = self.displayed()
        self.assertEqual(len(self.layer().keys()), 1)
        press2 = self.project(first[vertex])
        self.stroke_operator([press2, (press2[0], press2[1] + 15)])
        second = self.displayed()
        self.assertGreater(np.abs(second - first).max(), 1e-3)

        bpy.ops.ed.undo()
        np.testing.assert_allclose(self.displayed(), first, atol=1e-6)
        bpy.ops.ed.undo()
        self.assertEqual(self.layer().keys(), [])
        np.testing.assert_allclose(self.displayed(), before, atol=1e-6)
        bpy.ops.ed.redo()
        bpy.ops.ed.redo()
        np.testing.assert_allclose(self.displayed(), second, atol=1e-6)

    def test_recorded_session_replays_in_the_reference_host(self):
        scene = bpy.context.scene
        session_path = t.work("recorded.json")
        bpy.ops.pointanim.record_session(filepath=session_path)
        bpy.ops.ed.undo_push(message="recording")
        strokes = []
        for frame, near_x, offset, tool in (
            (10, 1.5, (20.0, 8.0), "move"),
            (30, 1.0, (0.0, 25.0), "move"),
            (30, 0.6, (0.0, 0.0), "inflate"),
            (40, 1.2, (-15.0, 10.0), "move"),
        ):
            scene.frame_set(frame)
            self.brush.tool = tool
            positions = self.displayed()
            press = self.project(positions[self.front_vertex(positions, near_x)])
            release = (press[0] + offset[0], press[1] + offset[1])
            middle = ((press[0] + release[0]) / 2, (press[1] + release[1]) / 2)
            self.assertEqual(self.stroke_operator([press, middle, release]), {"FINISHED"})
            strokes.append(frame)
        bpy.ops.ed.undo()  # Blender's undo of the last stroke: recorded as an `undo` event
        self.source = bpy.data.objects[self.name]
        self.source.pointanim.interpolation = "linear"
        bpy.ops.pointanim.delete_key(frame=10)
        bpy.ops.pointanim.record_session()  # stop: writes the file

        with open(session_path, encoding="utf-8") as file:
            document = json.load(file)
        kinds = [e["type"] for e in document["events"]]
        self.assertEqual(kinds.count("press"), 4)
        self.assertEqual(kinds.count("undo"), 1)
        self.assertEqual(kinds[-2:], ["interpolation", "delete_key"])
        self.assertEqual(
            document["viewport"], {"width": self.region.width, "height": self.region.height}
        )
        camera = next(e for e in document["events"] if e["type"] == "camera")
        eye = self.rv3d.view_matrix.inverted().translation
        np.testing.assert_allclose(camera["eye"], [eye.x, eye.z, -eye.y], atol=1e-6)
        self.assertEqual(sorted(f for f, _ in self.layer().keys()), [30])

        blender_pc2 = t.work("recorded_blender.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=blender_pc2, frame_start=0, frame_end=48)
        _, ours = t.read_pc2(blender_pc2)
        _, theirs = t.host_replay_pc2(
            t.ARM_SCENE, session_path, t.work("recorded_host.pc2"), "0:48"
        )
        difference = np.abs(t.to_gltf(ours) - theirs).max()
        self.assertLess(difference, 1e-4, f"max |blender - host| = {difference}")
        bpy.context.scene.frame_set(30)  # the undo above replaced the Scene struct
        skinned = t.evaluated_positions(bpy.data.objects[self.name])
        self.assertGreater(np.abs(t.to_gltf(skinned) - theirs[30]).max(), 0.01)

    def test_off_centre_camera_projection(self):
        """A camera with lens shift has an off-centre projection matrix; a pixel still maps to
        the ray Blender renders it with (world_to_camera_view)."""
        scene = bpy.context.scene
        data = bpy.data.cameras.new("shifted")
        data.shift_x, data.shift_y, data.sensor_fit, data.lens = 0.15, -0.1, "VERTICAL", 35.0
        camera = bpy.data.objects.new("shifted", data)
        scene.collection.objects.link(camera)
        camera.matrix_world = Matrix.Translation((1.2, -5.0, 0.8)) @ Matrix.Rotation(
            math.radians(85), 4, "X"
        )
        scene.render.resolution_x, scene.render.resolution_y = 640, 480
        scene.render.resolution_percentage = 100
        bpy.context.view_layer.update()
        depsgraph = bpy.context.evaluated_depsgraph_get()
        projection = camera.calc_matrix_camera(depsgraph, x=640, y=480)
        self.assertNotEqual(projection[0][2], 0.0)
        region = types.SimpleNamespace(width=640, height=480)
        region_3d = types.SimpleNamespace(
            is_perspective=True,
            view_matrix=camera.matrix_world.inverted(),
            window_matrix=projection,
        )
        positions = self.displayed()
        eye = np.array(camera.matrix_world.translation)
        candidates = np.flatnonzero(np.abs(positions[:, 0] - 1.4) < 0.1)
        vertex = int(candidates[np.argmin(np.linalg.norm(positions[candidates] - eye, axis=1))])
        uv = world_to_camera_view(scene, camera, Vector(positions[vertex]))
        stroke = self.addon.sculpt.ViewportStroke(bpy.context, self.source, region, region_3d)
        self.assertTrue(stroke.press(uv.x * 640, uv.y * 480))
        hit = np.array(self.addon.geometry.vector_to_blender(stroke.hit.position))
        np.testing.assert_allclose(hit, positions[vertex], atol=1e-4)
        stroke.cancel()


t.run()
