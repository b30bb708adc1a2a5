# SPDX-License-Identifier: MIT
"""The layer's keys are where animators look for keys (issue 18, item 5): keyframes on the
output object's "pointanim key" property, so the timeline and the dope sheet draw them and
Blender's own jump to the previous/next keyframe (screen.keyframe_jump, the Up/Down arrows)
stops at them; they follow every change of the layer (strokes, deletions, replays, undo,
reopening); the panel's previous/next buttons jump by the layer's keys."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402


class KeysInTheTimeline(t.unittest.TestCase):
    def setUp(self):
        self.addon, self.source = t.layered_scene(session=t.ARM_SESSION)
        self.name = self.source.name

    def source_object(self):
        return bpy.data.objects[self.name]

    def curve_frames(self):
        curve = self.addon.layers.key_curve(self.source_object())
        return [] if curve is None else [p.co[0] for p in curve.keyframe_points]

    def layer_frames(self):
        return [float(f) for f, _ in self.addon.layers.runtime(self.source_object()).layer.keys()]

    def blender_jump(self, next):
        """Blender's own Up/Down arrow: screen.keyframe_jump in the 3D view of the window."""
        window, area, region, _ = t.view3d_region()
        with bpy.context.temp_override(window=window, area=area, region=region):
            return bpy.ops.screen.keyframe_jump(next=next)

    def test_the_keys_are_keyframes_of_the_output(self):
        self.assertEqual(self.curve_frames(), [12.0, 48.0])
        output = self.source_object().pointanim.output
        curve = self.addon.layers.key_curve(self.source_object())
        self.assertIs(curve.id_data, output.animation_data.action)
        self.assertTrue(curve.lock)
        self.assertEqual({p.interpolation for p in curve.keyframe_points}, {"CONSTANT"})
        counts = [
            count for _, count in self.addon.layers.runtime(self.source_object()).layer.keys()
        ]
        self.assertEqual([p.co[1] for p in curve.keyframe_points], [float(c) for c in counts])

    def test_blender_jumps_stop_at_the_layer_keys(self):
        scene = bpy.context.scene
        self.assertIs(bpy.context.view_layer.objects.active, self.source_object().pointanim.output)
        scene.frame_set(0)
        self.assertEqual(self.blender_jump(True), {"FINISHED"})
        self.assertEqual(scene.frame_current, 12)
        self.blender_jump(True)
        self.assertEqual(scene.frame_current, 48)
        self.blender_jump(False)
        self.assertEqual(scene.frame_current, 12)

    def test_the_panel_buttons_jump_by_the_layer_keys(self):
        scene = bpy.context.scene
        bpy.context.view_layer.objects.active = self.source_object()  # works from the source too
        scene.frame_set(30)
        self.assertEqual(bpy.ops.pointanim.jump_to_neighbour_key(next=True), {"FINISHED"})
        self.assertEqual(scene.frame_current, 48)
        self.assertEqual(bpy.ops.pointanim.jump_to_neighbour_key(next=True), {"CANCELLED"})
        self.assertEqual(scene.frame_current, 48)
        bpy.ops.pointanim.jump_to_neighbour_key(next=False)
        self.assertEqual(scene.frame_current, 12)

    def test_they_follow_deletions_undo_and_reopening(self):
        bpy.ops.ed.undo_push(message="start")
        bpy.ops.pointanim.delete_key(frame=48)
        bpy.ops.ed.undo_push(message="Delete Key")
        self.assertEqual(self.curve_frames(), [12.0])
        bpy.ops.ed.undo()
        self.assertEqual(self.layer_frames(), [12.0, 48.0])
        self.assertEqual(self.curve_frames(), [12.0, 48.0])
        bpy.ops.pointanim.delete_key(frame=12)
        bpy.ops.pointanim.delete_key(frame=48)
        self.assertEqual(self.curve_frames(), [])
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        self.assertEqual(self.curve_frames(), [12.0, 48.0])
        path = t.work("keys.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        bpy.ops.wm.open_mainfile(filepath=path)
        self.assertEqual(self.curve_frames(), [12.0, 48.0])
        self.assertEqual(self.layer_frames(), [12.0, 48.0])


t.run()
