# SPDX-License-Identifier: MIT
"""The worked example of click-session-v1 (tests/data/spec_example/), in Blender: the
expected values were computed independently from the spec, so this checks the add-on's own
conventions, not only its agreement with the reference host.

- Replaying arm_rigid_three_keys.json on arm_rigid.gltf shows the expected displayed
  positions (world, glTF axes) at each listed frame, to 1e-4.
- A Blender camera made from the session's camera (sensor fit VERTICAL, the spec's remark)
  seen as a 3D view gives back the session camera, maps each expected pixel to itself, and
  its rays are the expected directions."""

import json
import math
import os
import sys
import types

import bpy
import numpy as np
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

EXAMPLE = os.path.join(t.OPTIONS.source, "tests", "data", "spec_example")
SCENE = os.path.join(EXAMPLE, "arm_rigid.gltf")
SESSION = os.path.join(EXAMPLE, "arm_rigid_three_keys.json")
EXPECTED = os.path.join(EXAMPLE, "arm_rigid_three_keys.expected.json")


def load(path):
    with open(path, encoding="utf-8") as file:
        return json.load(file)


class WorkedExample(t.unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.addon, cls.source = t.layered_scene(SCENE, SESSION)
        cls.expected = load(EXPECTED)
        cls.session = load(SESSION)

    def test_displayed_positions(self):
        output = self.source.pointanim.output
        checked = 0
        for name, vertex in self.expected["vertices"].items():
            for frame, position in vertex["frames"].items():
                bpy.context.scene.frame_set(int(frame))
                shown = t.to_gltf(t.evaluated_positions(output)[vertex["index"]])
                np.testing.assert_allclose(shown, position, atol=1e-4, err_msg=f"{name} {frame}")
                checked += 1
        self.assertEqual(checked, 21)

    def test_a_blender_camera_is_the_session_camera(self):
        event = next(e for e in self.session["events"] if e["type"] == "camera")
        width, height = self.session["viewport"]["width"], self.session["viewport"]["height"]
        to_blender = self.addon.geometry.vector_to_blender
        eye, target, up = (Vector(to_blender(event[k])) for k in ("eye", "target", "up"))
        forward = (target - eye).normalized()
        right = forward.cross(up).normalized()
        camera_up = right.cross(forward)
        rotation = Matrix((right, camera_up, -forward)).transposed()  # columns: camera axes
        data = bpy.data.cameras.new("session")
        data.sensor_fit = "VERTICAL"
        data.angle_y = math.radians(event["fov_y_deg"])
        camera = bpy.data.objects.new("session", data)
        bpy.context.scene.collection.objects.link(camera)
        camera.matrix_world = Matrix.Translation(eye) @ rotation.to_4x4()
        bpy.context.view_layer.update()
        projection = camera.calc_matrix_camera(
            bpy.context.evaluated_depsgraph_get(), x=width, y=height
        )
        region = types.SimpleNamespace(width=width, height=height)
        region_3d = types.SimpleNamespace(
            is_perspective=True,
            view_matrix=camera.matrix_world.inverted(),
            window_matrix=projection,
        )
        view = self.addon.camera.RegionView(region, region_3d)
        np.testing.assert_allclose(view.camera.eye, event["eye"], atol=1e-5)
        direction = np.subtract(view.camera.target, view.camera.eye)
        wanted = np.subtract(event["target"], event["eye"])
        np.testing.assert_allclose(direction, wanted / np.linalg.norm(wanted), atol=1e-6)
        self.assertAlmostEqual(view.camera.fov_y_deg, event["fov_y_deg"], places=4)

        lib = self.addon.layers.library()
        picker = self.addon.abi.Picker(lib, 3, [3], [0, 1, 2])
        c = view.camera
        picker.set_camera(c.eye, c.target, c.up, c.fov_y_deg, width, height)
        for ray in self.expected["rays"]:
            x, y = ray["pixel"]
            # A Blender region pixel has its origin at the bottom left.
            session_x, session_y = view.session_pixel(x, height - y, (width, height))
            self.assertAlmostEqual(session_x, x, places=6)
            self.assertAlmostEqual(session_y, y, places=6)
            np.testing.assert_allclose(
                picker.ray(session_x, session_y), ray["direction"], atol=1e-5
            )
        picker.close()


t.run()
