# SPDX-License-Identifier: MIT
"""How a frame change brings the layer's positions into Blender (layers.write_output): where the
plugin skins the source, in place (the depsgraph's copy of the output mesh written, the output
re-evaluated through its refresh modifier, the render input on the armature, so that the
output depends on nothing that changes every frame); anywhere else by tagging the output mesh.
Both routes must show the same evaluated output, frame after frame; the in-place route must be
taken where it can be and left where it cannot (a second view layer, Blender skinning the
source, the refresh modifier removed); the refresh helper survives a save and goes with the
last layer. test_viewport_refresh compares what the viewport draws."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAMES = (12, 30, 20, 40, 8)


def evaluated_output(source):
    """(positions, bounding box) of the output's evaluated object."""
    output = source.pointanim.output
    evaluated = output.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.data
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    bounds = np.array([tuple(corner) for corner in evaluated.bound_box], dtype=np.float32)
    return co, bounds


class OutputRefresh(t.unittest.TestCase):
    def setUp(self):
        self.addon, self.source = t.layered_scene(session=t.ARM_SESSION)
        self.layers = self.addon.layers
        self.output = self.source.pointanim.output
        self.routes = []
        write_output = self.layers.write_output

        def recording(*args, **kwargs):
            in_place = write_output(*args, **kwargs)
            self.routes.append(in_place)
            return in_place

        self.layers.write_output = recording
        self.addCleanup(setattr, self.layers, "write_output", write_output)
        self.addCleanup(setattr, self.layers, "refresh_in_place", True)

    def frames(self, in_place):
        """Evaluated outputs over FRAMES with the in-place route allowed or not, and the routes
        the frame handler took."""
        self.layers.refresh_in_place = in_place
        bpy.context.scene.frame_set(FRAMES[-1] + 1)
        self.routes.clear()
        shown = []
        for frame in FRAMES:
            bpy.context.scene.frame_set(frame)
            shown.append(evaluated_output(self.source))
        return shown, list(self.routes)

    def assert_same_frames(self, a, b):
        for frame, (one, other) in zip(FRAMES, zip(a, b)):
            np.testing.assert_array_equal(one[0], other[0], err_msg=f"positions at {frame}")
            np.testing.assert_array_equal(one[1], other[1], err_msg=f"bounds at {frame}")

    def render_input_object(self):
        modifier = self.output.modifiers[self.layers.RENDER_INPUT_MODIFIER]
        return modifier[modifier.node_group.inputs["Source"].identifier]

    def test_both_routes_show_the_same_frames(self):
        tagged, routes = self.frames(in_place=False)
        self.assertEqual(routes, [False] * len(FRAMES))
        in_place, routes = self.frames(in_place=True)
        self.assertEqual(routes, [True] * len(FRAMES), "the in-place route was taken")
        self.assert_same_frames(tagged, in_place)
        # Not a comparison that cannot fail: the frames differ.
        self.assertGreater(float(np.abs(in_place[0][0] - in_place[1][0]).max()), 0.05)
        self.assertFalse(np.array_equal(in_place[0][1], in_place[1][1]))
        # The original mesh holds the frame too: what Blender copies again after an edit.
        original = np.empty(len(self.output.data.vertices) * 3, dtype=np.float32)
        self.output.data.vertices.foreach_get("co", original)
        np.testing.assert_array_equal(original, in_place[-1][0])

    def test_the_output_depends_on_the_armature_while_the_plugin_skins(self):
        bpy.context.scene.frame_set(10)
        armature = self.source.modifiers[0].object
        self.assertEqual(self.render_input_object(), armature)
        refresh = self.output.modifiers[self.layers.REFRESH_MODIFIER]
        self.assertTrue(refresh.show_viewport)
        self.assertFalse(refresh.show_render)
        self.assertEqual(refresh.strength, 0.0)
        self.assertEqual(refresh.object.name, self.layers.REFRESH_HELPER)
        # Blender skins the source again (shown): the render input takes it, the refresh is off.
        reference, _ = self.frames(in_place=False)
        self.source.hide_set(False)
        bpy.context.scene.frame_set(11)
        bpy.context.scene.frame_set(12)
        self.assertEqual(self.render_input_object(), self.source)
        self.assertFalse(refresh.show_viewport)
        shown, routes = self.frames(in_place=True)
        self.assertEqual(routes, [False] * len(FRAMES))
        for frame, (one, other) in zip(FRAMES, zip(reference, shown)):
            np.testing.assert_allclose(one[0], other[0], atol=1e-5, err_msg=f"at {frame}")
        self.source.hide_set(True)
        shown, routes = self.frames(in_place=True)
        self.assertEqual(self.render_input_object(), armature)
        self.assertEqual(routes[1:], [True] * (len(FRAMES) - 1))
        self.assert_same_frames(reference[1:], shown[1:])

    def test_a_second_view_layer_takes_the_tag_route(self):
        reference, _ = self.frames(in_place=False)
        bpy.context.scene.view_layers.new("second")
        shown, routes = self.frames(in_place=True)
        self.assertTrue(routes)
        self.assertNotIn(True, routes)
        self.assert_same_frames(reference, shown)

    def test_without_its_refresh_modifier_the_output_is_tagged(self):
        reference, _ = self.frames(in_place=False)
        self.output.modifiers.remove(self.output.modifiers[self.layers.REFRESH_MODIFIER])
        shown, routes = self.frames(in_place=True)
        self.assertEqual(routes, [False] * len(FRAMES))
        self.assert_same_frames(reference, shown)

    def test_the_helper_is_saved_and_goes_with_the_last_layer(self):
        path = t.work("refresh.blend")
        name = self.source.name
        bpy.ops.wm.save_as_mainfile(filepath=path)
        bpy.ops.wm.open_mainfile(filepath=path)
        source = bpy.data.objects[name]
        self.assertIsNotNone(bpy.data.objects.get(self.layers.REFRESH_HELPER))
        modifier = source.pointanim.output.modifiers[self.layers.REFRESH_MODIFIER]
        self.assertEqual(modifier.object.name, self.layers.REFRESH_HELPER)
        self.routes.clear()
        bpy.context.scene.frame_set(20)
        self.assertEqual(self.routes, [True])
        for other in bpy.context.view_layer.objects:
            other.select_set(False)
        source.hide_set(False)
        source.select_set(True)
        bpy.context.view_layer.objects.active = source
        bpy.ops.pointanim.remove_layer()
        self.assertIsNone(bpy.data.objects.get(self.layers.REFRESH_HELPER))


if __name__ == "__main__":
    t.run()
