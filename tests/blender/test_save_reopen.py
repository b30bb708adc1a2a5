# SPDX-License-Identifier: MIT
"""The layer is saved inside the .blend and comes back on reopen, evaluating the same; and
Blender's undo and redo bring the layer back to its earlier states."""

import os
import sys
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

PROBE_FRAMES = (0, 20, 48)


def shown(output, frame):
    bpy.context.scene.frame_set(frame)
    return t.evaluated_positions(output)


class SavedInsideTheBlend(t.unittest.TestCase):
    def setUp(self):
        self.addon, self.source = t.layered_scene(session=t.ARM_SESSION)
        self.name = self.source.name
        self.source.pointanim.interpolation = "linear"  # a setting that must survive too

    def test_reopened_file_has_the_layer_and_evaluates_the_same(self):
        output = self.source.pointanim.output
        before = {f: shown(output, f) for f in PROBE_FRAMES}
        keys = self.addon.layers.runtime(self.source).layer.keys()
        path = t.work("saved.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)

        t.empty_scene()  # forget everything, runtime layers included
        self.assertEqual(len(bpy.data.objects), 0)
        self.assertEqual(self.addon.layers._runtimes, {})
        bpy.ops.wm.open_mainfile(filepath=path)

        source = bpy.data.objects[self.name]
        self.assertTrue(self.addon.layers.has_layer(source))
        self.assertEqual(source.pointanim.interpolation, "linear")
        self.assertEqual(self.addon.layers.runtime(source).layer.keys(), keys)
        output = source.pointanim.output
        self.assertIsNotNone(output)
        for frame in reversed(PROBE_FRAMES):  # other order: no leftover of the last frame
            np.testing.assert_allclose(shown(output, frame), before[frame], atol=1e-6)

    def test_undo_and_redo_of_a_key_deletion(self):
        output = self.source.pointanim.output
        bpy.ops.ed.undo_push(message="before delete")
        with_key = shown(output, 30)
        bpy.ops.pointanim.delete_key("EXEC_DEFAULT", True, frame=48)  # True: push an undo step
        runtime = self.addon.layers.runtime
        self.assertEqual([f for f, _ in runtime(self.source).layer.keys()], [12])
        without_key = shown(output, 30)
        self.assertGreater(np.abs(with_key - without_key).max(), 1e-3)

        bpy.ops.ed.undo()
        source = bpy.data.objects[self.name]  # undo rebuilt the data: fetch it again
        self.assertEqual([f for f, _ in runtime(source).layer.keys()], [12, 48])
        np.testing.assert_allclose(shown(source.pointanim.output, 30), with_key, atol=1e-6)

        bpy.ops.ed.redo()
        source = bpy.data.objects[self.name]
        self.assertEqual([f for f, _ in runtime(source).layer.keys()], [12])
        np.testing.assert_allclose(shown(source.pointanim.output, 30), without_key, atol=1e-6)


t.run()
