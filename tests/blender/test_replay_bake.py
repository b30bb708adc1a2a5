# SPDX-License-Identifier: MIT
"""Headless: import the arm, add a layer, replay the recorded elbow fix, bake PC2, and compare
with the reference host's PC2 of the same scene and session.

Why the two caches are comparable vertex by vertex: Blender 3.4's glTF importer keeps the
glTF vertex order for a single-primitive mesh whose every vertex is used by a triangle (it
takes np.unique of the indices, which is the identity then, and merging is off by default),
and the arm's bind pose is its rest pose, so the imported mesh's coordinates are POSITION
(converted to Z up). test_importer_keeps_the_glTF_mesh checks both before anything else.
The arm's keys are every second frame at 24 fps and the importer puts time t at frame t * 24,
so Blender frame f is the host's frame f (time f / 24). CesiumMan is the same check on a
real character."""

import base64
import json
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAMES = (0, 48)
CESIUM_SCENE = os.path.join(t.OPTIONS.source, "sample_scenes", "CesiumMan", "CesiumMan.glb")
CESIUM_SESSION = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "data", "cesium_man_strokes.json"
)


def gltf_document(path):
    """(JSON document, binary chunk or None) of a .gltf or .glb file."""
    with open(path, "rb") as file:
        data = file.read()
    if data[:4] != b"glTF":
        return json.loads(data), None
    json_length = int.from_bytes(data[12:16], "little")
    document = json.loads(data[20 : 20 + json_length])
    binary_start = 20 + json_length + 8  # the BIN chunk's length and type
    return document, data[binary_start:]


def gltf_accessor(path, index):
    document, binary = gltf_document(path)
    accessor = document["accessors"][index]
    view = document["bufferViews"][accessor["bufferView"]]
    uri = document["buffers"][view["buffer"]].get("uri")
    data = base64.b64decode(uri.split(",", 1)[1]) if uri else binary
    dtype = {5126: "<f4", 5125: "<u4", 5123: "<u2"}[accessor["componentType"]]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[accessor["type"]]
    offset = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    return np.frombuffer(data, dtype=dtype, count=accessor["count"] * width, offset=offset).reshape(
        accessor["count"], width
    )


class ReplayAndBakeMatchTheHost:
    """Mixed into a TestCase per scene: SCENE, SESSION, KEYS (the frames of the session's
    keys), TOLERANCE."""

    TOLERANCE = 1e-4

    @classmethod
    def setUpClass(cls):
        cls.addon, cls.source = t.layered_scene(cls.SCENE, cls.SESSION)
        cls.output = cls.source.pointanim.output
        cls.blender_pc2 = t.work(cls.__name__ + ".blender.pc2")
        bpy.ops.pointanim.bake_pc2(
            filepath=cls.blender_pc2, frame_start=FRAMES[0], frame_end=FRAMES[1]
        )
        cls.host_start, cls.host_xyz = t.host_replay_pc2(
            cls.SCENE, cls.SESSION, t.work(cls.__name__ + ".host.pc2"), f"{FRAMES[0]}:{FRAMES[1]}"
        )
        cls.start, cls.xyz = t.read_pc2(cls.blender_pc2)

    def test_importer_keeps_the_glTF_mesh(self):
        document, _ = gltf_document(self.SCENE)
        primitives = document["meshes"][0]["primitives"]
        self.assertEqual(len(primitives), 1)
        position = gltf_accessor(self.SCENE, primitives[0]["attributes"]["POSITION"])
        triangles = gltf_accessor(self.SCENE, primitives[0]["indices"]).reshape(-1, 3)
        mesh = self.source.data
        co = np.empty(len(mesh.vertices) * 3, np.float32)
        mesh.vertices.foreach_get("co", co)
        # The rest shape the layer binds to is POSITION (to float rounding of the importer's
        # skinning into the bind pose), in the same vertex and triangle order.
        np.testing.assert_allclose(t.to_gltf(co.reshape(-1, 3)), position, atol=1e-6)
        loops = np.empty(len(mesh.loops), np.int64)
        mesh.loops.foreach_get("vertex_index", loops)
        np.testing.assert_array_equal(loops.reshape(-1, 3), triangles)

    def test_layer_has_the_session_keys(self):
        keys = self.addon.layers.runtime(self.source).layer.keys()
        self.assertEqual([frame for frame, _ in keys], self.KEYS)
        self.assertTrue(all(count > 0 for _, count in keys))

    def test_pc2_header(self):
        self.assertEqual(self.start, FRAMES[0])
        self.assertEqual(
            self.xyz.shape, (FRAMES[1] - FRAMES[0] + 1, len(self.source.data.vertices), 3)
        )
        self.assertEqual(self.host_start, FRAMES[0])

    def test_blender_bake_matches_host_replay(self):
        ours = t.to_gltf(self.xyz)  # Blender world to glTF axes
        difference = np.abs(ours - self.host_xyz).max()
        print(f"{self.SCENE}: max |blender - host| over frames {FRAMES}: {difference:.3g}")
        self.assertLess(difference, self.TOLERANCE)

    def test_the_layer_changes_the_mesh(self):
        # Guards the comparison above against two caches of the bare skinned mesh.
        frame = self.KEYS[-1]
        bpy.context.scene.frame_set(frame)
        skinned = t.to_gltf(t.skinned_positions(self.source))
        moved = np.linalg.norm(self.host_xyz[frame - FRAMES[0]] - skinned, axis=1)
        self.assertGreater(moved.max(), 0.01)

    def test_output_follows_frame_changes(self):
        scene = bpy.context.scene
        for frame in (30, 5, 47):
            scene.frame_set(frame)
            shown = t.to_gltf(t.evaluated_positions(self.output))
            np.testing.assert_allclose(shown, self.host_xyz[frame - FRAMES[0]], atol=self.TOLERANCE)


class Arm(ReplayAndBakeMatchTheHost, t.unittest.TestCase):
    SCENE, SESSION, KEYS = t.ARM_SCENE, t.ARM_SESSION, [12, 48]

    def test_erase_key_keeps_its_frame_unchanged(self):
        # elbow_fix.json erases the whole arm at frame 12 with a constant falloff: there the
        # layer adds nothing, so the output is the skinned mesh.
        bpy.context.scene.frame_set(12)
        skinned = t.to_gltf(t.skinned_positions(self.source))
        self.assertLess(np.abs(t.to_gltf(self.xyz[12 - FRAMES[0]]) - skinned).max(), 1e-5)

    def test_mesh_cache_modifier_plays_the_bake(self):
        modifier = self.output.modifiers.get(self.addon.bake.CACHE_MODIFIER_NAME)
        self.assertIsNotNone(modifier)
        self.assertEqual(modifier.cache_format, "PC2")
        self.assertEqual(os.path.abspath(bpy.path.abspath(modifier.filepath)), self.blender_pc2)
        scene = bpy.context.scene
        try:
            # With the handler's output frozen at another frame, what shows is the cache.
            scene.frame_set(40)
            with self.addon.layers.suspended():
                for frame in (7, 40, 48):
                    scene.frame_set(frame)
                    shown = t.evaluated_positions(self.output)
                    np.testing.assert_allclose(shown, self.xyz[frame - FRAMES[0]], atol=1e-6)
        finally:
            modifier.show_viewport = False

    def test_scene_frame_range_is_the_default(self):
        scene = bpy.context.scene
        scene.frame_start, scene.frame_end = 3, 5
        path = t.work("default_range.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=path)
        start, xyz = t.read_pc2(path)
        self.assertEqual((start, len(xyz)), (3, 3))
        np.testing.assert_allclose(t.to_gltf(xyz), self.host_xyz[3:6], atol=1e-4)


class CesiumMan(ReplayAndBakeMatchTheHost, t.unittest.TestCase):
    """A real character: 19 joints, a Z-up root node (the mesh object gets a rotated world
    matrix in Blender), and a session whose third press misses (skipped in both hosts)."""

    SCENE, SESSION, KEYS = CESIUM_SCENE, CESIUM_SESSION, [10, 30]


t.run()
