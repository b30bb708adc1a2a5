# SPDX-License-Identifier: MIT
"""Onion skin (issue 18, item 8): ghosts of the displayed mesh at frames before and after the
current one. Off by default. The ghost at frame g is what the output shows at g (checked
against frame_set(g) and the output itself), computing them leaves the frame, the output's
evaluated mesh and a pose not keyed yet as they were, cached frames are not set again, and
the layer's edits show in the ghosts without setting frames. A background Blender has no GPU:
no draw handler is added (test_ui_habits.py draws them in a window)."""

import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAME = 24


class OnionSkin(t.unittest.TestCase):
    def setUp(self):
        self.addon, self.source = t.layered_scene(session=t.ARM_SESSION)
        self.name = self.source.name
        self.onion = self.addon.onion
        bpy.context.scene.frame_set(FRAME)

    def obj(self):
        return bpy.data.objects[self.name]

    def displayed(self):
        return t.evaluated_positions(self.obj().pointanim.output)

    def switch_on(self, count=2, step=3):
        settings = self.obj().pointanim
        settings.onion_skin, settings.onion_count, settings.onion_step = True, count, step

    def test_off_by_default_and_no_draw_handler_in_the_background(self):
        self.assertFalse(self.obj().pointanim.onion_skin)
        bpy.context.scene.frame_set(FRAME + 1)
        bpy.context.scene.frame_set(FRAME)
        ghosts = self.onion._ghosts.get(self.obj().pointanim.uid)
        self.assertTrue(ghosts is None or (not ghosts.frames and not ghosts.skinned))
        self.assertTrue(bpy.app.background)
        self.assertFalse(self.onion.can_draw())
        self.assertIsNone(self.onion.draw_handle)
        self.onion.request(gather=True)  # nothing to schedule where nothing draws
        self.assertFalse(bpy.app.timers.is_registered(self.onion.refresh))

    def test_ghost_frames(self):
        frames = self.onion.ghost_frames(24, 2, 3)
        self.assertEqual(frames, [(18, -2), (21, -1), (27, 1), (30, 2)])
        self.assertEqual(self.onion.ghost_frames(5, 1, 1), [(4, -1), (6, 1)])
        self.assertEqual(len(self.onion.ghost_frames(0, 99, 1)), 2 * self.onion.MAX_COUNT)

    def test_ghosts_are_the_displayed_mesh_of_their_frames(self):
        self.switch_on()
        shown = self.displayed()
        ghosts = self.onion.compute(bpy.context, self.obj())
        # Nothing the user sees changed: the frame and the output's evaluated mesh.
        self.assertEqual(bpy.context.scene.frame_current, FRAME)
        np.testing.assert_array_equal(self.displayed(), shown)
        self.assertEqual([(g, o) for g, o, _ in ghosts], [(18, -2), (21, -1), (27, 1), (30, 2)])
        for frame, _, positions in ghosts:
            bpy.context.scene.frame_set(frame)
            np.testing.assert_allclose(positions, self.displayed(), atol=1e-6)
            self.assertGreater(np.abs(positions - shown).max(), 1e-3, frame)  # it moves

    def test_cached_frames_are_not_set_again(self):
        self.switch_on()
        changes = []

        def count(*args):
            changes.append(bpy.context.scene.frame_current)

        bpy.app.handlers.frame_change_post.append(count)
        try:
            self.onion.compute(bpy.context, self.obj())
            self.assertEqual(sorted(set(changes)), [18, 21, 24, 27, 30])
            changes.clear()
            self.onion.compute(bpy.context, self.obj())
            self.assertEqual(changes, [])
            # Without frame changes, frames not cached are left out.
            self.obj().pointanim.onion_step = 5
            ghosts = self.onion.compute(bpy.context, self.obj(), allow_frame_changes=False)
            self.assertEqual(changes, [])
            self.assertEqual([g for g, _, _ in ghosts], [])  # 14, 19, 29, 34: none cached
            # A frame change keeps its frame's skinned mesh for the ghosts (handler).
            bpy.context.scene.frame_set(29)
            bpy.context.scene.frame_set(FRAME)
            ghosts = self.onion.compute(bpy.context, self.obj(), allow_frame_changes=False)
            self.assertEqual([g for g, _, _ in ghosts], [29])
            # The cache keeps the frames within twice the ghosts' reach (2 x 5 frames).
            bpy.context.scene.frame_set(47)
            bpy.context.scene.frame_set(FRAME)
            cached = self.onion.ghosts_of(self.obj()).skinned
            self.assertIn(47, cached)
            self.onion.compute(bpy.context, self.obj(), allow_frame_changes=False)
            self.assertNotIn(47, cached)
            self.assertIn(29, cached)
        finally:
            bpy.app.handlers.frame_change_post.remove(count)

    def test_a_pose_not_keyed_yet_is_kept(self):
        self.switch_on()
        armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
        animated = {c.data_path for c in armature.animation_data.action.fcurves}
        bone = next(
            b
            for b in armature.pose.bones
            if f'pose.bones["{b.name}"].rotation_quaternion' in animated
        )
        shown = self.displayed()
        from mathutils import Quaternion

        # Not keyed: setting the frame (the ghosts' way to other frames) would drop it.
        bone.rotation_quaternion = bone.rotation_quaternion @ Quaternion((0, 0, 1), 0.4)
        posed = self.displayed()
        self.assertGreater(np.abs(posed - shown).max(), 1e-2)
        rotation = tuple(bone.rotation_quaternion)
        self.onion.compute(bpy.context, self.obj())
        self.assertEqual(tuple(bone.rotation_quaternion), rotation)
        np.testing.assert_allclose(self.displayed(), posed, atol=1e-6)
        self.assertEqual(bpy.context.scene.frame_current, FRAME)
        # Posing at this frame changes no ghost: they are not evaluated again.
        version = self.onion.ghosts_of(self.obj()).version
        bone.rotation_quaternion = bone.rotation_quaternion @ Quaternion((1, 0, 0), 0.2)
        self.displayed()  # the depsgraph update, as while a bone is dragged
        self.onion.compute(bpy.context, self.obj(), allow_frame_changes=False)
        self.assertEqual(self.onion.ghosts_of(self.obj()).version, version)

    def test_layer_edits_show_without_setting_frames(self):
        self.switch_on()
        before = self.onion.compute(bpy.context, self.obj())
        version = self.onion.ghosts_of(self.obj()).version
        bpy.ops.pointanim.delete_key(frame=12)
        after = self.onion.compute(bpy.context, self.obj(), allow_frame_changes=False)
        self.assertGreater(self.onion.ghosts_of(self.obj()).version, version)
        self.assertEqual([g for g, _, _ in after], [g for g, _, _ in before])
        ghost = after[0][2]  # frame 18, between the keys 12 and 48: it changes
        self.assertGreater(np.abs(ghost - before[0][2]).max(), 1e-3)
        bpy.context.scene.frame_set(18)
        np.testing.assert_allclose(ghost, self.displayed(), atol=1e-6)

    def test_the_panel_offers_it(self):
        settings = self.obj().pointanim
        for name in ("onion_skin", "onion_count", "onion_step"):
            self.assertIn(name, settings.bl_rna.properties)
        self.assertEqual((settings.onion_count, settings.onion_step), (2, 2))


t.run()
