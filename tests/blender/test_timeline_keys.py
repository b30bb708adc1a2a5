# SPDX-License-Identifier: MIT
"""The layers' keys are where animators look for keys (issue 18, item 5, with the stack of
issue 14): keyframes on the output object's custom properties, one channel group per layer
(named as the layer, top first) with the F-Curve of its keys (`pointanim key: <layer>`) and,
for the current layer, of its weight keys (`pointanim weight: <layer>`, values the weights),
so the timeline and the dope sheet draw them and Blender's own jump to the previous/next
keyframe (screen.keyframe_jump, the Up/Down arrows) stops at them; they follow every change of
the stack (strokes, deletions, replays, the current layer, add, rename, reorder, remove, undo,
reopening, a file made before stacks); the panel's previous/next buttons jump by the current
layer's keys only."""

import os
import sys

import bpy
import numpy as np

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


def blender_jump(next):
    window, area, region, _ = t.view3d_region()
    with bpy.context.temp_override(window=window, area=area, region=region):
        return bpy.ops.screen.keyframe_jump(next=next)


class StackKeysInTheTimeline(t.unittest.TestCase):
    """Two layers: 'Layer 1' with the elbow fix's keys (12, 48), 'fix' on top with a key at
    30 and weight keys at 6 (0.25) and 40 (1.5)."""

    def setUp(self):
        self.addon, source = t.layered_scene(session=t.ARM_SESSION)
        self.name = source.name
        self.layers = self.addon.layers
        bpy.ops.pointanim.stack_add(name="fix")
        state = self.layers.runtime(self.src())
        scene = bpy.context.scene
        scene.frame_set(30)
        skinned = self.layers.skinned_gltf(self.src(), bpy.context.evaluated_depsgraph_get())
        vertices = np.array([0, 1, 2], dtype=np.uint32)
        moved = skinned[vertices] + np.array([0.0, 0.05, 0.0], dtype=np.float32)
        state.layer.set_displayed(30, skinned, vertices, moved)
        self.layers.commit(self.src(), state)
        bpy.ops.pointanim.key_weight(frame=6, value=0.25)
        bpy.ops.pointanim.key_weight(frame=40, value=1.5)
        scene.frame_set(0)

    def src(self):
        return bpy.data.objects[self.name]

    def output(self):
        return self.src().pointanim.output

    def shown(self):
        """[(group, property, [frames], [values])] of the curves, in the action's order."""
        return [
            (
                group,
                name,
                [p.co[0] for p in curve.keyframe_points],
                [p.co[1] for p in curve.keyframe_points],
            )
            for group, name, curve in self.layers.key_curves(self.src())
        ]

    def frames(self):
        return [(group, name, frames) for group, name, frames, _ in self.shown()]

    def layer_keys(self, index):
        """(key frames, weight keys) of layer `index`, read through the ABI."""
        layer = self.layers.runtime(self.src()).layer
        current = layer.stack_current()
        layer.stack_select(index)
        try:
            return [f for f, _ in layer.keys()], layer.weight_keys()
        finally:
            layer.stack_select(current)

    def test_each_layer_has_its_curve_and_the_current_one_its_weights(self):
        self.assertEqual(self.layer_keys(0), ([12, 48], []))
        self.assertEqual(self.layer_keys(1), ([30], [(6, 0.25), (40, 1.5)]))
        shown = self.shown()
        self.assertEqual(
            self.frames(),
            [
                ("fix", "pointanim key: fix", [30.0]),
                ("fix", "pointanim weight: fix", [6.0, 40.0]),
                ("Layer 1", "pointanim key: Layer 1", [12.0, 48.0]),
            ],
        )
        self.assertEqual(shown[1][3], [0.25, 1.5])  # the weights themselves
        self.assertEqual(shown[0][3], [3.0])  # the key's vertex count
        action = self.output().animation_data.action
        self.assertEqual([g.name for g in action.groups], ["fix", "Layer 1"])
        for _, name, curve in self.layers.key_curves(self.src()):
            self.assertTrue(curve.lock and curve.group.lock, name)
            self.assertIn(name, self.output().keys())  # the property the curve animates
        kinds = {name: curve for _, name, curve in self.layers.key_curves(self.src())}
        self.assertEqual(
            {p.interpolation for p in kinds["pointanim key: Layer 1"].keyframe_points},
            {"CONSTANT"},
        )
        # The weight curve's interpolation follows the layer's (Catmull-Rom: Bezier).
        self.assertEqual(kinds["pointanim weight: fix"].keyframe_points[0].interpolation, "BEZIER")
        self.src().pointanim.interpolation = "linear"
        curve = self.layers.weight_curve(self.src())
        self.assertEqual({p.interpolation for p in curve.keyframe_points}, {"LINEAR"})
        self.assertEqual(self.layers.key_curve(self.src()).data_path, '["pointanim key: fix"]')
        curve = self.layers.key_curve(self.src(), "Layer 1")
        self.assertEqual(curve.data_path, '["pointanim key: Layer 1"]')

    def test_they_follow_the_current_layer_rename_move_and_remove_and_undo(self):
        settings = self.src().pointanim
        settings.stack_index = 0  # Layer 1 current: no weight keys to show
        self.assertEqual(
            self.frames(),
            [
                ("fix", "pointanim key: fix", [30.0]),
                ("Layer 1", "pointanim key: Layer 1", [12.0, 48.0]),
            ],
        )
        self.assertNotIn("pointanim weight: fix", self.output().keys())
        settings.stack_index = 1
        bpy.ops.ed.undo_push(message="start")
        settings.stack[1].name = "elbow"
        bpy.ops.ed.undo_push(message="rename")
        renamed = [
            ("elbow", "pointanim key: elbow", [30.0]),
            ("elbow", "pointanim weight: elbow", [6.0, 40.0]),
            ("Layer 1", "pointanim key: Layer 1", [12.0, 48.0]),
        ]
        self.assertEqual(self.frames(), renamed)
        self.assertEqual(
            sorted(k for k in self.output().keys() if k.startswith("pointanim ")),
            ["pointanim key: Layer 1", "pointanim key: elbow", "pointanim weight: elbow"],
        )
        action = self.output().animation_data.action
        self.assertEqual([g.name for g in action.groups], ["elbow", "Layer 1"])
        bpy.ops.pointanim.stack_move(direction="DOWN")  # elbow to the bottom
        bpy.ops.ed.undo_push(message="move")
        self.assertEqual([group for group, _, _ in self.frames()], ["Layer 1", "elbow", "elbow"])
        bpy.ops.pointanim.stack_remove()  # the current layer: elbow
        bpy.ops.ed.undo_push(message="remove")
        self.assertEqual(self.frames(), [("Layer 1", "pointanim key: Layer 1", [12.0, 48.0])])
        self.assertEqual(
            [k for k in self.output().keys() if k.startswith("pointanim ")],
            ["pointanim key: Layer 1"],
        )
        bpy.ops.ed.undo()  # the removal
        self.assertEqual(
            self.frames(),
            [
                ("Layer 1", "pointanim key: Layer 1", [12.0, 48.0]),
                ("elbow", "pointanim key: elbow", [30.0]),
                ("elbow", "pointanim weight: elbow", [6.0, 40.0]),
            ],
        )
        bpy.ops.ed.undo()  # the move
        bpy.ops.ed.undo()  # the rename
        self.assertEqual([f for _, _, f in self.frames()], [[30.0], [6.0, 40.0], [12.0, 48.0]])
        self.assertEqual(self.frames()[0][0], "fix")
        bpy.ops.ed.redo()
        self.assertEqual(self.frames(), renamed)

    def test_they_follow_key_edits_and_reopening(self):
        bpy.ops.pointanim.delete_weight_key(frame=6)
        self.assertEqual(self.frames()[1], ("fix", "pointanim weight: fix", [40.0]))
        self.src().pointanim.stack_index = 0
        bpy.ops.pointanim.delete_key(frame=12)
        self.assertEqual(self.frames()[1], ("Layer 1", "pointanim key: Layer 1", [48.0]))
        self.src().pointanim.stack_index = 1
        path = t.work("stack_keys.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        bpy.ops.wm.open_mainfile(filepath=path)
        self.assertEqual(
            self.frames(),
            [
                ("fix", "pointanim key: fix", [30.0]),
                ("fix", "pointanim weight: fix", [40.0]),
                ("Layer 1", "pointanim key: Layer 1", [48.0]),
            ],
        )

    def test_a_file_from_before_stacks_gets_the_curves_on_load(self):
        """Its one curve on `pointanim key` (the current layer's keys) is replaced."""
        output = self.output()
        action = output.animation_data.action
        for curve in list(action.fcurves):
            action.fcurves.remove(curve)
        for group in list(action.groups):
            action.groups.remove(group)
        for name in [k for k in output.keys() if k.startswith("pointanim ")]:
            del output[name]
        output["pointanim key"] = 0.0
        old = action.fcurves.new('["pointanim key"]', action_group="Point Animation")
        old.keyframe_points.insert(30, 3.0)
        path = t.work("before_stacks.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        bpy.ops.wm.open_mainfile(filepath=path)
        self.assertEqual([f for _, _, f in self.frames()], [[30.0], [6.0, 40.0], [12.0, 48.0]])
        self.assertNotIn("pointanim key", self.output().keys())
        groups = [g.name for g in self.output().animation_data.action.groups]
        self.assertEqual(groups, ["fix", "Layer 1"])

    def test_long_and_quoted_layer_names(self):
        long = 'a very long layer name, longer than Blender\'s custom property names "x"'
        self.src().pointanim.stack[1].name = long
        self.src().pointanim.stack[0].name = long[:60] + " 2"
        names = [name for _, name, _ in self.frames()]
        self.assertEqual(len(set(names)), 3)
        for name in names:
            self.assertLessEqual(len(name.encode("utf-8")), 63)
            self.assertIn(name, self.output().keys())
        self.assertEqual([f for _, _, f in self.frames()], [[30.0], [6.0, 40.0], [12.0, 48.0]])

    def test_jumps(self):
        """Blender's Up/Down stop at every keyframe the dope sheet shows (each layer's keys and
        the current layer's weight keys); the panel's buttons at the current layer's keys."""
        scene = bpy.context.scene
        self.assertIs(bpy.context.view_layer.objects.active, self.output())
        stops = []
        for _ in range(6):
            if blender_jump(True) != {"FINISHED"}:
                break
            stops.append(scene.frame_current)
        self.assertEqual(stops, [6, 12, 30, 40, 48])
        blender_jump(False)
        self.assertEqual(scene.frame_current, 40)
        scene.frame_set(0)
        bpy.ops.pointanim.jump_to_neighbour_key(next=True)
        self.assertEqual(scene.frame_current, 30)  # fix's key, not Layer 1's 12
        self.assertEqual(bpy.ops.pointanim.jump_to_neighbour_key(next=True), {"CANCELLED"})
        self.src().pointanim.stack_index = 0
        scene.frame_set(0)
        bpy.ops.pointanim.jump_to_neighbour_key(next=True)
        self.assertEqual(scene.frame_current, 12)
        bpy.ops.pointanim.jump_to_neighbour_key(next=True)
        self.assertEqual(scene.frame_current, 48)


t.run()
