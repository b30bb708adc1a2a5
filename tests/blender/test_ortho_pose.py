# SPDX-License-Identifier: MIT
"""Orthographic views and Pose Mode (issue 18, item 7).

Orthographic: a front and a side view (orthographic cameras, one with lens shift, whose
projections are off-centre) are sculpted with the add-on's stroke code; the press hits the
vertex Blender projects under the mouse (world_to_camera_view), a move stroke brings it to the
release pixel in the view plane, and the session records the view as an `ortho_camera` event
(layers-and-poses.md) of height ortho_scale. A session mixing front, side and perspective
strokes replays in the reference host to the same positions (1e-5 of the model's size).
Background Blender never redraws a region, so its orthographic user views keep the matrices of
the startup file: the cameras stand for them here; test_ui_habits.py sculpts Blender's own
front view (Numpad 1) under Xvfb.

Pose Mode: with the armature active in Pose Mode the tool's stroke sculpts the layered mesh
under the mouse (Blender's ray cast picks the output object), the armature stays active and
posed, and a press beside the mesh passes the click on."""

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
WIDTH, HEIGHT = 640, 480


class OrthographicViews(t.unittest.TestCase):
    def setUp(self):
        self.addon, self.source = t.layered_scene()
        self.name = self.source.name
        scene = bpy.context.scene
        scene.frame_set(FRAME)
        scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
        scene.render.resolution_percentage = 100
        brush = scene.pointanim_brush
        brush.tool, brush.radius, brush.strength, brush.falloff = "move", 0.3, 1.0, "smooth"

    def displayed(self):
        return t.evaluated_positions(bpy.data.objects[self.name].pointanim.output)

    def camera(self, name, matrix, scale, shift=(0.0, 0.0)):
        """An orthographic camera and the (region, region_3d) of a view through it."""
        data = bpy.data.cameras.new(name)
        data.type, data.ortho_scale, data.sensor_fit = "ORTHO", scale, "VERTICAL"
        data.shift_x, data.shift_y = shift
        camera = bpy.data.objects.new(name, data)
        bpy.context.scene.collection.objects.link(camera)
        camera.matrix_world = matrix
        bpy.context.view_layer.update()
        projection = camera.calc_matrix_camera(
            bpy.context.evaluated_depsgraph_get(), x=WIDTH, y=HEIGHT
        )
        region = types.SimpleNamespace(width=WIDTH, height=HEIGHT)
        region_3d = types.SimpleNamespace(
            is_perspective=False,
            view_matrix=camera.matrix_world.inverted(),
            window_matrix=projection,
        )
        return camera, region, region_3d

    def front(self, shift=(0.0, 0.0)):
        """Numpad 1's direction: looking along +Y, Z up; the camera is *inside* the arm's
        depth range along Y (Blender shows what is behind an orthographic view's origin)."""
        matrix = Matrix.Translation((0.9, 0.0, 0.2)) @ Matrix.Rotation(math.radians(90), 4, "X")
        return self.camera("front", matrix, 3.0, shift)

    def side(self, shift=(0.0, 0.0)):
        """Numpad 3's direction: looking along -X from the right."""
        matrix = (
            Matrix.Translation((6.0, 0.0, 0.1))
            @ Matrix.Rotation(math.radians(90), 4, "Z")
            @ Matrix.Rotation(math.radians(90), 4, "X")
        )
        return self.camera("side", matrix, 2.0, shift)

    def pixel(self, camera, point):
        uv = world_to_camera_view(bpy.context.scene, camera, Vector(point))
        return np.array([uv.x * WIDTH, uv.y * HEIGHT])

    def nearest_vertex(self, camera, positions, near):
        """A vertex near `near` (world) on the camera's side: nothing hides it."""
        forward = -np.array(camera.matrix_world.col[2].xyz)
        candidates = np.flatnonzero(np.linalg.norm(positions - near, axis=1) < 0.25)
        depth = positions[candidates] @ forward
        return int(candidates[np.argmin(depth)])

    def check_view(self, camera, region, region_3d, near, offset):
        before = self.displayed()
        vertex = self.nearest_vertex(camera, before, np.array(near))
        press = self.pixel(camera, before[vertex])
        release = press + np.array(offset)
        stroke = self.addon.sculpt.ViewportStroke(bpy.context, self.source, region, region_3d)
        session_camera = stroke.view.camera
        self.assertIsInstance(session_camera, self.addon.camera.OrthoSessionCamera)
        self.assertAlmostEqual(session_camera.height, camera.data.ortho_scale, places=5)
        # Every vertex is in front of the session's eye (its rays start there).
        eye = np.array(self.addon.geometry.vector_to_blender(session_camera.eye))
        forward = -np.array(camera.matrix_world.col[2].xyz)
        self.assertGreater(float(((before - eye) @ forward).min()), 0.0)
        self.assertTrue(stroke.press(*press))
        self.assertEqual(stroke.hit.nearest_vertex, vertex)
        hit = np.array(self.addon.geometry.vector_to_blender(stroke.hit.position))
        np.testing.assert_allclose(hit, before[vertex], atol=1e-4)
        stroke.drag(*((press + release) / 2))
        stroke.release(*release)
        after = self.displayed()
        np.testing.assert_allclose(self.pixel(camera, after[vertex]), release, atol=0.02)
        self.assertAlmostEqual(float((after[vertex] - before[vertex]) @ forward), 0.0, 5)
        self.assertGreater(np.linalg.norm(after[vertex] - before[vertex]), 1e-2)
        return vertex

    def test_front_view(self):
        self.check_view(*self.front(), near=(1.5, 0.0, 0.0), offset=(25.0, 30.0))

    def test_side_view_off_centre(self):
        camera, region, region_3d = self.side(shift=(0.12, -0.08))
        self.assertNotEqual(region_3d.window_matrix[0][3], 0.0)  # an off-centre projection
        self.check_view(camera, region, region_3d, near=(1.6, 0.0, 0.0), offset=(-20.0, 15.0))

    def test_a_session_of_front_side_and_perspective_strokes_replays_in_the_host(self):
        scene = bpy.context.scene
        session_path = t.work("ortho.json")
        bpy.ops.pointanim.record_session(filepath=session_path)
        views = {"front": self.front(), "side": self.side(shift=(0.05, 0.1))}
        window, area, region, rv3d = t.view3d_region()
        for frame, view, near, offset in (
            (10, "front", (1.5, 0.0, 0.0), (20.0, 25.0)),
            (20, "side", (1.6, 0.0, 0.0), (-15.0, 20.0)),
            (20, "perspective", None, (10.0, -12.0)),
            (36, "front", (1.2, 0.0, 0.0), (0.0, -30.0)),
        ):
            scene.frame_set(frame)
            positions = self.displayed()
            if view == "perspective":
                eye = np.array(rv3d.view_matrix.inverted().translation)
                candidates = np.flatnonzero(np.abs(positions[:, 0] - 1.0) < 0.1)
                vertex = candidates[np.argmin(np.linalg.norm(positions[candidates] - eye, axis=1))]
                pixel = view3d_utils.location_3d_to_region_2d(
                    region, rv3d, Vector(positions[vertex])
                )
                press = np.array([pixel.x, pixel.y])
                stroke = self.addon.sculpt.ViewportStroke(bpy.context, self.source, region, rv3d)
            else:
                camera, fake_region, fake_rv3d = views[view]
                vertex = self.nearest_vertex(camera, positions, np.array(near))
                press = self.pixel(camera, positions[vertex])
                stroke = self.addon.sculpt.ViewportStroke(
                    bpy.context, self.source, fake_region, fake_rv3d
                )
            self.assertTrue(stroke.press(*press), view)
            stroke.drag(*(press + np.array(offset) / 2))
            stroke.release(*(press + np.array(offset)))
        bpy.ops.pointanim.record_session()
        with open(session_path, encoding="utf-8") as file:
            document = json.load(file)
        cameras = [e["type"] for e in document["events"] if "camera" in e["type"]]
        self.assertEqual(cameras, ["ortho_camera", "ortho_camera", "camera", "ortho_camera"])
        heights = [e["height"] for e in document["events"] if e["type"] == "ortho_camera"]
        np.testing.assert_allclose(heights, [3.0, 2.0, 3.0], atol=1e-6)

        blender_pc2 = t.work("ortho_blender.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=blender_pc2, frame_start=0, frame_end=48)
        _, ours = t.read_pc2(blender_pc2)
        _, theirs = t.host_replay_pc2(t.ARM_SCENE, session_path, t.work("ortho_host.pc2"), "0:48")
        size = float(np.linalg.norm(theirs.max(axis=(0, 1)) - theirs.min(axis=(0, 1))))
        difference = np.abs(t.to_gltf(ours) - theirs).max()
        print(f"orthographic session: max |blender - host| {difference:.3g}, model size {size:.3g}")
        self.assertLess(difference, 1e-5 * size)
        # Guards the comparison: the strokes show (the layer is not empty where it is compared).
        self.assertEqual(
            sorted(f for f, _ in self.addon.layers.runtime(self.source).layer.keys()), [10, 20, 36]
        )
        scene.frame_set(20)
        skinned = t.to_gltf(t.evaluated_positions(bpy.data.objects[self.name]))
        self.assertGreater(np.abs(skinned - theirs[20]).max(), 0.01)

    def test_replay_parses_ortho_camera_and_refuses_a_bad_height(self):
        path = t.work("bad_ortho.json")
        event = {"type": "ortho_camera", "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]}
        for height, message in ((None, "needs 'height'"), (0.0, "'height' must be > 0")):
            if height is not None:
                event["height"] = height
            with open(path, "w", encoding="utf-8") as file:
                json.dump(
                    {
                        "format": "pointanim-session",
                        "version": 1,
                        "viewport": {"width": 10, "height": 10},
                        "events": [event],
                    },
                    file,
                )
            with self.assertRaises(RuntimeError) as caught:
                bpy.ops.pointanim.replay_session(filepath=path)
            self.assertIn("event 0", str(caught.exception))
            self.assertIn(message, str(caught.exception))


class PoseMode(t.unittest.TestCase):
    def setUp(self):
        t.sculpt_set_up(self, FRAME)
        armatures = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
        self.assertEqual(len(armatures), 1)
        self.armature = armatures[0]
        for obj in bpy.context.view_layer.objects:
            obj.select_set(False)
        self.armature.select_set(True)
        bpy.context.view_layer.objects.active = self.armature
        bpy.ops.object.mode_set(mode="POSE")
        self.assertEqual(bpy.context.mode, "POSE")

    def override(self):
        return bpy.context.temp_override(window=self.window, area=self.area, region=self.region)

    def displayed(self):
        return t.evaluated_positions(bpy.data.objects[self.name].pointanim.output)

    def stroke(self, points):
        with self.override():
            return bpy.ops.pointanim.stroke(
                stroke=[{"name": "", "x": float(x), "y": float(y)} for x, y in points]
            )

    def test_a_stroke_in_pose_mode_sculpts_the_mesh_under_the_mouse(self):
        with self.override():
            self.assertTrue(bpy.ops.pointanim.stroke.poll())
        before = self.displayed()
        eye = np.array(self.rv3d.view_matrix.inverted().translation)
        candidates = np.flatnonzero(np.abs(before[:, 0] - 1.5) < 0.1)
        vertex = int(candidates[np.argmin(np.linalg.norm(before[candidates] - eye, axis=1))])
        pixel = view3d_utils.location_3d_to_region_2d(
            self.region, self.rv3d, Vector(before[vertex])
        )
        press = np.array([pixel.x, pixel.y])
        release = press + np.array([20.0, 10.0])
        with self.override():
            under = self.addon.sculpt.object_under(bpy.context, *press)
        self.assertEqual(under, bpy.data.objects[self.name])
        self.assertEqual(self.stroke([press, release]), {"FINISHED"})
        layer = self.addon.layers.runtime(bpy.data.objects[self.name]).layer
        self.assertEqual([f for f, _ in layer.keys()], [FRAME])
        landed = view3d_utils.location_3d_to_region_2d(
            self.region, self.rv3d, Vector(self.displayed()[vertex])
        )
        np.testing.assert_allclose([landed.x, landed.y], release, atol=0.02)
        self.assertEqual(bpy.context.mode, "POSE")
        self.assertEqual(bpy.context.view_layer.objects.active, self.armature)

    def test_a_press_beside_the_mesh_passes_the_click_on(self):
        with self.override():
            self.assertIsNone(self.addon.sculpt.object_under(bpy.context, 2.0, 2.0))
        self.assertEqual(self.stroke([(2.0, 2.0), (30.0, 2.0)]), {"CANCELLED"})
        layer = self.addon.layers.runtime(bpy.data.objects[self.name]).layer
        self.assertEqual(layer.keys(), [])

    def test_posing_a_bone_still_updates_the_output(self):
        bone = self.armature.pose.bones[-1]
        before = self.displayed()
        bone.rotation_mode = "XYZ"
        bone.rotation_euler = (0.0, 0.0, 0.5)
        bpy.context.view_layer.update()
        self.assertGreater(np.abs(self.displayed() - before).max(), 1e-2)


t.run()
