# SPDX-License-Identifier: MIT
"""The source skinned by the plugin (hosts/blender/pointanim/rig.py, pa_skin_linear) instead of
by Blender's Armature modifier: the same positions, and Blender's evaluation everywhere the
plugin's would differ.

For the arm, CesiumMan and the Fox (every clip frame of a stretch): the plugin's skinned
positions equal the Armature modifier's evaluated mesh to 1e-5 of the model's size (measured
about 1e-7), the source is kept out of the viewport's depsgraph while the plugin skins it, and the
output equals the layer evaluated on Blender's own skinned positions. Each condition of
rig.refusal() that Blender's result depends on (another modifier, shape keys, preserve volume,
envelopes, a B-Bone, an animated source object, the source shown) hands the source back to Blender, and the output
follows it at once. Removing the layer gives the user's viewport setting back."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

CESIUM = os.path.join(t.OPTIONS.source, "sample_scenes", "CesiumMan", "CesiumMan.glb")
FOX = os.path.join(t.OPTIONS.source, "sample_scenes", "Fox", "Fox.glb")


def blender_skinned(addon, source):
    """The source's skinned world positions (glTF axes) as Blender's modifiers give them."""
    return t.to_gltf(t.skinned_positions(source))


def blender_evaluates(source):
    """Whether the viewport's depsgraph evaluates the source's modifiers: its evaluated copy
    differs from the rest mesh at a posed frame (an object kept out of the depsgraph still has
    an evaluated copy, holding the rest shape; depsgraph.objects lists only visible objects, so
    it cannot tell)."""
    evaluated = source.evaluated_get(bpy.context.evaluated_depsgraph_get())
    shown = np.empty(len(evaluated.data.vertices) * 3, dtype=np.float32)
    evaluated.data.vertices.foreach_get("co", shown)
    rest = np.empty(len(source.data.vertices) * 3, dtype=np.float32)
    source.data.vertices.foreach_get("co", rest)
    return not np.array_equal(shown, rest)


def output_world_gltf(source):
    mesh = source.pointanim.output.data
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    m = np.array(source.pointanim.output.matrix_world, dtype=np.float64)
    return t.to_gltf(co.reshape(-1, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3])


class PluginSkinning(t.unittest.TestCase):
    def check_scene(self, path, frames, session=None):
        addon, source = t.layered_scene(path, session)
        layers = addon.layers
        state = layers.runtime(source)
        size = float(np.ptp(t.to_gltf(t.evaluated_positions(source.pointanim.output)), 0).max())
        scene = bpy.context.scene
        worst = 0.0
        for frame in frames:
            scene.frame_set(frame)
            depsgraph = bpy.context.evaluated_depsgraph_get()
            self.assertEqual(state.rig_refusal, "", f"{path} frame {frame}")
            self.assertIsNotNone(state.rig_plan)
            self.assertTrue(source.hide_viewport, "the source is kept out of the depsgraph")
            self.assertFalse(blender_evaluates(source), "the source is not evaluated")
            ours = layers.skinned_gltf(source, depsgraph).astype(np.float64)
            blender = blender_skinned(addon, source)
            worst = max(worst, float(np.abs(ours - blender).max()) / size)
            np.testing.assert_allclose(ours, blender, rtol=0, atol=1e-5 * size)
            # The output is the layer on those positions (to float rounding of the write).
            expected = state.layer.evaluate(float(frame), blender.astype(np.float32))
            np.testing.assert_allclose(
                output_world_gltf(source), expected, rtol=0, atol=1e-5 * size
            )
        print(f"{os.path.basename(path)}: plugin against Armature modifier {worst:.2e} of the size")
        self.assertGreater(worst, 0.0)  # two computations, not one read twice
        return addon, source

    def test_arm(self):
        self.check_scene(t.ARM_SCENE, (0, 13, 30, 48), t.ARM_SESSION)

    def test_cesium_man(self):
        self.check_scene(CESIUM, (0, 7, 20, 33))

    def test_fox(self):
        self.check_scene(FOX, (1, 10, 25))

    def test_blender_evaluates_where_the_plugin_would_differ(self):
        addon, source = t.layered_scene(CESIUM)
        layers = addon.layers
        state = layers.runtime(source)
        scene = bpy.context.scene
        armature = source.modifiers[0].object
        size = float(np.ptp(blender_skinned(addon, source), 0).max())

        def settle(frame):
            # A handback shows from the next update (the add-on's timer asks for it; a test has
            # no event loop to run timers, so it updates as the timer would).
            scene.frame_set(frame)
            layers.update_all(scene, bpy.context.evaluated_depsgraph_get())

        def expect_blender(why):
            settle(12)
            self.assertIn(why, state.rig_refusal)
            self.assertIsNone(state.rig_plan)
            self.assertFalse(source.hide_viewport)
            self.assertTrue(blender_evaluates(source))
            blender = blender_skinned(addon, source)
            expected = state.layer.evaluate(12.0, blender.astype(np.float32))
            np.testing.assert_allclose(
                output_world_gltf(source), expected, rtol=0, atol=1e-5 * size
            )

        def expect_plugin():
            settle(13)
            self.assertEqual(state.rig_refusal, "")
            self.assertTrue(source.hide_viewport)
            self.assertFalse(blender_evaluates(source))
            blender = blender_skinned(addon, source)
            expected = state.layer.evaluate(13.0, blender.astype(np.float32))
            np.testing.assert_allclose(
                output_world_gltf(source), expected, rtol=0, atol=1e-5 * size
            )

        expect_plugin()
        smooth = source.modifiers.new("extra", "SMOOTH")
        expect_blender("exactly one Armature modifier")
        source.modifiers.remove(smooth)
        expect_plugin()
        source.modifiers[0].use_deform_preserve_volume = True
        expect_blender("preserves volume")
        source.modifiers[0].use_deform_preserve_volume = False
        source.modifiers[0].use_bone_envelopes = True
        expect_blender("vertex groups alone")
        source.modifiers[0].use_bone_envelopes = False
        expect_plugin()
        source.shape_key_add(name="Basis")
        expect_blender("shape keys")
        source.shape_key_clear()
        expect_plugin()
        bone = armature.data.bones[source.vertex_groups[0].name]
        bone.bbone_segments = 4
        expect_blender("B-Bone")
        bone.bbone_segments = 1
        expect_plugin()
        source.keyframe_insert("location", frame=1)
        expect_blender("animated")
        source.animation_data_clear()
        expect_plugin()
        armature.hide_set(True)  # hidden with the eye, Blender still evaluates the armature
        expect_plugin()
        armature.hide_set(False)
        armature.hide_viewport = True  # disabled: its pose would be stale
        expect_blender("armature is disabled")
        armature.hide_viewport = False
        expect_plugin()
        source.hide_set(False)  # the user shows the source: Blender draws it, so evaluates it
        expect_blender("shown")
        source.hide_set(True)
        expect_plugin()

    def test_remove_gives_the_viewport_setting_back(self):
        addon, source = t.layered_scene(CESIUM)
        bpy.context.scene.frame_set(5)
        self.assertTrue(source.hide_viewport)
        for other in bpy.context.view_layer.objects:
            other.select_set(False)
        source.pointanim.output.select_set(True)
        bpy.context.view_layer.objects.active = source.pointanim.output
        bpy.ops.pointanim.remove_layer()
        self.assertFalse(source.hide_viewport)


t.run()
