# SPDX-License-Identifier: MIT
"""Headless: Export glTF with Point Animation on the arm's recorded elbow fix.

The add-on has no export of its own: it calls the plugin's pa_export_gltf, so the file it writes
is the reference host's `pointanim export` of the same stack, byte for byte. Blender's glTF
importer then loads that file (the targets become shape keys animated by the weights channel)
and its evaluated mesh at every frame of the clip matches `pointanim bake` of the stack within
the export's tolerance. A mesh that is not the source glTF's is refused with a message that
says so (without a source glTF the add-on uses Blender's exporter: test_export_blender_made.py)."""

import io
import json
import os
import sys
from contextlib import redirect_stderr

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

SIMPLE_SKIN = os.path.join(t.OPTIONS.source, "sample_scenes", "SimpleSkin", "SimpleSkin.gltf")


class ExportFromBlender(t.unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.addon, cls.source = t.layered_scene(t.ARM_SCENE, t.ARM_SESSION)
        cls.out = t.work("arm_from_blender.glb")
        cls.result = bpy.ops.pointanim.export_gltf(filepath=cls.out, source_path=t.ARM_SCENE)
        cls.stack = t.work("arm_from_blender.layer.json")
        cls.addon.layers.runtime(cls.source).layer.save_file(cls.stack)
        cls.host_out = t.work("arm_from_host.glb")
        done = t.host("export", t.ARM_SCENE, cls.stack, "--gltf", cls.host_out, "--json")
        if done.returncode != 0:
            raise AssertionError(f"pointanim export failed: {done.stderr}")
        cls.report = json.loads(done.stdout)

    def test_the_operator_finishes_and_writes_the_hosts_file(self):
        self.assertEqual(self.result, {"FINISHED"})
        with open(self.out, "rb") as ours, open(self.host_out, "rb") as hosts:
            self.assertEqual(ours.read(), hosts.read(), "the add-on and the host wrote other bytes")

    def test_blenders_importer_plays_it_as_bake_does(self):
        baked = t.work("arm_from_blender.pc2")
        done = t.host(
            "--quiet", "bake", t.ARM_SCENE, self.stack, "--animation", "0", "--pc2", baked
        )
        self.assertEqual(done.returncode, 0, done.stderr)
        _, bake_xyz = t.read_pc2(baked)
        t.empty_scene()
        imported = t.import_gltf(self.out)
        keys = imported.data.shape_keys
        self.assertIsNotNone(keys, "the importer made no shape keys")
        self.assertEqual(len(keys.key_blocks) - 1, self.report["targets"])  # minus the basis
        self.assertIsNotNone(keys.animation_data, "the weights channel was not imported")
        worst = t.largest_distance_to_bake(imported, bake_xyz)
        print(
            f"Blender's importer against bake, bend90: largest distance {worst:.3g} "
            f"(tolerance {self.report['tolerance']:.3g})"
        )
        # bend90 never folds the elbow flat: every vertex is held to the tolerance (plus the
        # float32 rounding of Blender's own skinning).
        self.assertLess(worst, self.report["tolerance"] + 1e-5)

    def test_another_mesh_is_refused_clearly(self):
        t.empty_scene()
        t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        captured = io.StringIO()
        with redirect_stderr(captured):
            with self.assertRaises(RuntimeError) as caught:
                bpy.ops.pointanim.export_gltf(
                    filepath=t.work("refused.glb"), source_path=SIMPLE_SKIN
                )
        message = str(caught.exception)
        self.assertIn("another mesh", message)
        self.assertIn("imported from", message)
        self.assertNotIn("Traceback", message + captured.getvalue())
        self.assertIn("empty Source glTF", message)  # the way out: Blender's exporter
        self.assertFalse(os.path.exists(t.work("refused.glb")))


t.run()
