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
CESIUM_SCENE = os.path.join(t.OPTIONS.source, "sample_scenes", "CesiumMan", "CesiumMan.glb")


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

    def test_the_stack_comes_back_whole(self):
        """Layers, their order and names, the current layer, mute, solo, weight keys, masks
        and per-layer interpolation survive save and reopen, and the list shows them."""
        settings = self.source.pointanim
        bpy.ops.pointanim.stack_add(name="fix")
        settings.interpolation = "step"
        bpy.ops.pointanim.key_weight(frame=0, value=0.0)
        bpy.ops.pointanim.key_weight(frame=40, value=1.5)
        mask = np.linspace(0.0, 1.0, len(self.source.data.vertices), dtype=np.float32)
        state = self.addon.layers.runtime(self.source)
        state.layer.set_mask(mask)
        self.addon.layers.commit(self.source, state)
        bpy.ops.pointanim.stack_add(name="muted")
        settings.stack[2].mute = True
        settings.stack[0].solo = True
        settings.stack[0].solo = False
        settings.stack[1].solo = True
        settings.stack_index = 1
        output = settings.output
        before = {f: shown(output, f) for f in PROBE_FRAMES}
        text = self.addon.layers.stored_text(self.source)
        path = t.work("stack.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        t.empty_scene()
        bpy.ops.wm.open_mainfile(filepath=path)
        source = bpy.data.objects[self.name]
        settings = source.pointanim
        self.assertEqual(self.addon.layers.stored_text(source), text)
        layer = self.addon.layers.runtime(source).layer
        self.assertEqual(layer.stack_names(), ["Layer 1", "fix", "muted"])
        self.assertEqual([item.name for item in settings.stack], ["Layer 1", "fix", "muted"])
        self.assertEqual(settings.stack_index, 1)
        self.assertEqual(
            [(i.mute, i.solo, i.active) for i in settings.stack],
            [(False, False, False), (False, True, True), (True, False, False)],
        )
        self.assertEqual(settings.interpolation, "step")
        self.assertEqual(layer.weight_keys(), [(0, 0.0), (40, 1.5)])
        np.testing.assert_array_equal(layer.mask(), mask)
        layer.stack_select(0)
        self.assertEqual(layer.interpolation(), "linear")  # set by setUp on Layer 1
        self.assertEqual(len(layer.keys()), 2)
        layer.stack_select(1)
        for frame in reversed(PROBE_FRAMES):
            np.testing.assert_allclose(shown(settings.output, frame), before[frame], atol=1e-6)
        # The solo layer has no keys: the output is the skinned mesh; unsolo shows Layer 1's.
        settings.stack[1].solo = False
        self.assertGreater(np.abs(shown(settings.output, 48) - before[48]).max(), 1e-3)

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


class TheHiddenSourceComputesNoNormals(t.unittest.TestCase):
    """CesiumMan comes in with custom normals (Auto Smooth on): its split normals are recomputed
    with every evaluation. Under a layer the source is hidden and only its positions are read,
    so its Auto Smooth is off; the output keeps the user's shading; reopening keeps both; Remove
    Layer gives the source its own back (docs/performance.md: what this saves per frame)."""

    def test_auto_smooth_moves_to_the_output_and_back(self):
        addon = t.enable_addon()
        t.empty_scene()
        source = t.import_gltf(CESIUM_SCENE)
        name = source.name
        self.assertTrue(source.data.use_auto_smooth and source.data.has_custom_normals)
        bpy.ops.pointanim.add_layer()
        output = source.pointanim.output
        self.assertFalse(source.data.use_auto_smooth)
        self.assertTrue(output.data.use_auto_smooth and output.data.has_custom_normals)
        bpy.context.scene.frame_set(20)
        evaluated = output.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
        evaluated.calc_normals_split()
        normals = np.empty(len(evaluated.loops) * 3, np.float32)
        evaluated.loops.foreach_get("normal", normals)
        self.assertTrue(np.all(np.isfinite(normals)) and np.abs(normals).max() > 0.5)
        path = t.work("smooth.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        bpy.ops.wm.open_mainfile(filepath=path)
        source = bpy.data.objects[name]
        self.assertFalse(source.data.use_auto_smooth)
        self.assertTrue(source.pointanim.output.data.use_auto_smooth)
        bpy.context.view_layer.objects.active = source
        bpy.ops.pointanim.remove_layer()
        self.assertTrue(bpy.data.objects[name].data.use_auto_smooth)
        del addon


t.run()
