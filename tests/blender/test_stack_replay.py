# SPDX-License-Identifier: MIT
"""Layer stacks (issue 14, layers-and-poses.md): the same stack session replayed in Blender and
in the reference host gives the same displayed positions, to 1e-5 of the model size.

- Replayed: the regression suite's stack sessions (tests/sessions/sessions/arm_stack_*.json:
  several layers, weight keys, a stroke and an erase on a weighted layer, mask and unmask
  strokes, mute and solo, undo across layers) replayed by the add-on and by `pointanim replay`
  on the clip the suite uses; the two stacks also agree layer by layer (names, flags, weight
  keys, key frames, masks: the host's --keys file loaded beside the add-on's).
- Recorded: a stack made in Blender with the add-on's own controls (the layer list's add,
  selection and mute/solo toggles, the weight field and Key Weight, viewport strokes with the
  move, erase and mask tools, Blender's undo) while recording; the reference host replays the
  recorded session to what Blender shows."""

import json
import os
import sys

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAMES = (0, 48)
SESSIONS = os.path.join(t.OPTIONS.source, "tests", "sessions")
RELATIVE = 1e-5  # of the model size (the rest mesh's bounding-box diagonal)


def manifest_entry(name):
    with open(os.path.join(SESSIONS, "manifest.json"), encoding="utf-8") as file:
        entries = json.load(file)["sessions"]
    return next(entry for entry in entries if entry["name"] == name)


def play_clip(animation):
    """Makes the glTF importer's action of `animation` the armature's (the host's --animation)."""
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    actions = [
        a for a in bpy.data.actions if a.name == animation or a.name.startswith(animation + "_")
    ]
    assert (
        len(actions) == 1
    ), f"no single action for '{animation}': {[a.name for a in bpy.data.actions]}"
    armature.animation_data.action = actions[0]


def model_size(source):
    co = np.empty(len(source.data.vertices) * 3, np.float32)
    source.data.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    return float(np.linalg.norm(co.max(axis=0) - co.min(axis=0)))


def stack_summary(layer):
    """Per layer: (name, mute, solo, key frames, weight keys) and the masks, of a pa_layer."""
    current = layer.stack_current()
    rows, masks = [], []
    try:
        for index in range(layer.stack_count()):
            layer.stack_select(index)
            mute, solo, _ = layer.stack_flags(index)
            rows.append(
                (
                    layer.stack_name(index),
                    mute,
                    solo,
                    [frame for frame, _ in layer.keys()],
                    [(frame, round(value, 9)) for frame, value in layer.weight_keys()],
                )
            )
            masks.append(layer.mask())
    finally:
        layer.stack_select(current)
    return current, rows, masks


class ReplayedStackSessions(t.unittest.TestCase):
    """Each of the suite's stack sessions, in both hosts."""

    def replay_both(self, name, last_frame=FRAMES[1]):
        entry = manifest_entry(name)
        scene = os.path.join(t.OPTIONS.source, entry["scene"])
        session = os.path.join(t.OPTIONS.source, entry["session"])
        addon, source = t.layered_scene(scene)
        play_clip(entry["animation"])
        result = bpy.ops.pointanim.replay_session(filepath=session, reset=True)
        self.assertEqual(result, {"FINISHED"})
        source = bpy.data.objects[source.name]
        ours_path = t.work(name + ".blender.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=ours_path, frame_start=FRAMES[0], frame_end=FRAMES[1])
        _, ours = t.read_pc2(ours_path)
        keys_path = t.work(name + ".host.stack")
        run = t.host(
            "--quiet",
            "replay",
            scene,
            session,
            "--animation",
            entry["animation"],
            "--pc2",
            t.work(name + ".host.pc2"),
            "--frames",
            "%d:%d" % FRAMES,
            "--keys",
            keys_path,
        )
        self.assertEqual(run.returncode, 0, run.stderr)
        _, theirs = t.read_pc2(t.work(name + ".host.pc2"))
        size = model_size(source)
        compared = slice(0, last_frame - FRAMES[0] + 1)
        difference = np.abs(t.to_gltf(ours) - theirs)[compared].max()
        print(f"{name}: max |blender - host| = {difference:.3g} (model size {size:.3g})")
        self.assertLess(difference, RELATIVE * size)

        # The stacks themselves: the host's stack file loaded on the same mesh.
        state = addon.layers.runtime(source)
        host_state = addon.layers.Runtime(state.lib, source.data)
        try:
            host_state.layer.load_file(keys_path)
            current, rows, masks = stack_summary(state.layer)
            host_current, host_rows, host_masks = stack_summary(host_state.layer)
        finally:
            host_state.close()
        self.assertEqual((current, rows), (host_current, host_rows))
        for mine, host_mask in zip(masks, host_masks):
            np.testing.assert_allclose(mine, host_mask, atol=1e-5)
        # The skinned mesh alone would not pass as the stack: the layers move it.
        bpy.context.scene.frame_set(24)
        skinned = t.to_gltf(t.skinned_positions(source))
        self.assertGreater(np.abs(theirs[24] - skinned).max(), 0.01)
        return rows, masks

    def test_weighted_layers_and_an_erase_on_a_weighted_layer(self):
        rows, _ = self.replay_both("arm_stack_weighted")
        self.assertEqual([row[0] for row in rows], ["Layer 1", "fix"])
        self.assertEqual(rows[1][4], [(0, 0.0), (48, 1.5)])

    def test_mask_and_unmask_strokes(self):
        # bend180's last frame folds the forearm flat onto the upper arm: there the two hosts'
        # skinned meshes (5e-7 apart) give tangent frames 0.085 apart, with or without layers
        # (the plugin's fold conditioning, issue 13), so that frame is left out.
        _, masks = self.replay_both("arm_stack_masked", last_frame=47)
        painted = masks[1]
        self.assertLess(painted.min(), 0.5)  # the mask strokes painted it
        self.assertTrue(np.all(masks[0] == 1.0))

    def test_mute_and_solo(self):
        rows, _ = self.replay_both("arm_stack_mute_solo")
        self.assertEqual([row[0] for row in rows], ["Layer 1", "upper", "lower"])
        self.assertEqual(rows[1][3], [16])  # the stroke on the muted 'upper' was ignored

    def test_one_history_across_layers(self):
        rows, _ = self.replay_both("arm_stack_undo_layers")
        self.assertEqual([row[0] for row in rows], ["Layer 1", "a", "b"])


class RecordedStack(t.unittest.TestCase):
    """A stack made in the viewport and the panel while recording, replayed by the host."""

    def setUp(self):
        t.sculpt_set_up(self, 24)

    def override(self):
        return bpy.context.temp_override(window=self.window, area=self.area, region=self.region)

    def src(self):
        return bpy.data.objects[self.name]  # undo rebuilds the data: fetch it again

    def displayed(self):
        return t.evaluated_positions(self.src().pointanim.output)

    def project(self, point):
        pixel = view3d_utils.location_3d_to_region_2d(self.region, self.rv3d, Vector(point))
        self.assertIsNotNone(pixel)
        return float(pixel.x), float(pixel.y)

    def front_vertex(self, positions, near_x):
        eye = np.array(self.rv3d.view_matrix.inverted().translation)
        candidates = np.flatnonzero(np.abs(positions[:, 0] - near_x) < 0.1)
        return int(candidates[np.argmin(np.linalg.norm(positions[candidates] - eye, axis=1))])

    def stroke(self, frame, near_x, offset, tool, radius=0.3, strength=1.0, mode="NORMAL"):
        scene = bpy.context.scene
        scene.frame_set(frame)
        brush = scene.pointanim_brush
        brush.tool, brush.radius, brush.strength = tool, radius, strength
        positions = self.displayed()
        press = self.project(positions[self.front_vertex(positions, near_x)])
        release = (press[0] + offset[0], press[1] + offset[1])
        with self.override():
            result = bpy.ops.pointanim.stroke(
                stroke=[{"name": "", "x": x, "y": y} for x, y in (press, release)], mode=mode
            )
        if result == {"FINISHED"}:
            bpy.ops.ed.undo_push(message="Point Animation Stroke")
        return result

    def settings(self):
        return self.src().pointanim

    def item(self, name):
        stack = self.settings().stack
        return next(item for item in stack if item.name == name)

    def push(self, message):
        bpy.ops.ed.undo_push(message=message)

    def test_what_you_see_on_a_weighted_and_masked_layer(self):
        """A move stroke on a layer of weight 0.4 over another layer's offsets brings the
        grabbed vertex to the release pixel (the key is divided by the weight); masked to 0
        the same stroke changes nothing."""
        self.assertEqual(self.stroke(24, 1.35, (10.0, 10.0), "move"), {"FINISHED"})
        bpy.ops.pointanim.stack_add(name="weighted")
        self.settings().weight = 0.4
        before = self.displayed()
        vertex = self.front_vertex(before, 1.5)
        press = self.project(before[vertex])
        release = (press[0] - 14.0, press[1] + 9.0)
        self.brush.tool, self.brush.radius, self.brush.strength = "move", 0.3, 1.0
        with self.override():
            points = [{"name": "", "x": x, "y": y} for x, y in (press, release)]
            self.assertEqual(bpy.ops.pointanim.stroke(stroke=points), {"FINISHED"})
        after = self.displayed()
        np.testing.assert_allclose(self.project(after[vertex]), release, atol=0.02)
        layer = self.addon.layers.runtime(self.src()).layer
        self.assertEqual([f for f, _ in layer.keys()], [24])
        # Masked to 0 everywhere: a stroke there leaves what is shown as it was.
        state = self.addon.layers.runtime(self.src())
        state.layer.set_mask(np.zeros(state.vertex_count, np.float32))
        self.addon.layers.commit(self.src(), state)
        masked = self.displayed()
        press = self.project(masked[vertex])
        with self.override():
            points = [{"name": "", "x": x, "y": y} for x, y in (press, (press[0] + 20, press[1]))]
            bpy.ops.pointanim.stroke(stroke=points)
        np.testing.assert_allclose(self.displayed(), masked, atol=1e-6)

    def test_recording_a_stack_made_before_it_and_what_it_cannot_describe(self):
        """The stack's layers, flags and interpolations at the start are written first (a
        replay starts from one empty layer); renaming an edited layer is warned about."""
        bpy.ops.pointanim.stack_add(name="fix")
        self.item("fix").mute = True
        bpy.ops.pointanim.stack_add(name="b")
        self.settings().interpolation = "linear"
        self.settings().stack_index = 1
        path = t.work("recorded_later.json")
        bpy.ops.pointanim.record_session(filepath=path)
        self.push("recording")
        self.settings().stack_index = 2
        self.push("select b")
        self.assertEqual(self.stroke(16, 1.4, (8.0, 10.0), "move"), {"FINISHED"})
        self.assertEqual(self.stroke(40, 1.1, (-8.0, 6.0), "move"), {"FINISHED"})
        # Dragging the weight field keys it at every step; Blender undoes the drag at once.
        bpy.context.scene.frame_set(30)
        for value in (0.9, 0.7, 0.5):
            self.settings().weight = value
        self.push("weight drag")
        self.settings().weight = 0.25
        self.push("weight typed")
        bpy.ops.ed.undo()
        bpy.ops.ed.undo()
        bpy.ops.ed.redo()  # the drag's 0.5 again
        self.assertAlmostEqual(self.settings().weight, 0.5)
        recorder = self.addon.session.recorder
        self.assertFalse(recorder.diverged)
        self.assertEqual(recorder.warnings, [])
        self.item("b").name = "b2"
        self.push("rename")
        self.assertEqual(len(recorder.warnings), 1)
        self.assertIn("'b' was renamed or removed", recorder.warnings[0])
        self.item("b2").name = "b"  # back: the session can go on
        self.push("rename back")
        bpy.ops.pointanim.record_session()
        with open(path, encoding="utf-8") as file:
            events = json.load(file)["events"]
        undo = [e["type"] for e in events if e["type"] in ("weight", "undo", "redo")]
        self.assertEqual(undo, ["weight"] * 4 + ["undo"] * 4 + ["redo"] * 3)
        settings = [e for e in events if e["type"] in ("layer", "mute", "interpolation")]
        self.assertEqual(
            settings[:5],
            [
                {"type": "layer", "name": "fix"},
                {"type": "mute", "value": True},
                {"type": "layer", "name": "b"},
                {"type": "interpolation", "mode": "linear"},
                {"type": "layer", "name": "fix"},
            ],
        )
        ours_path = t.work("recorded_later.blender.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=ours_path, frame_start=FRAMES[0], frame_end=FRAMES[1])
        _, ours = t.read_pc2(ours_path)
        _, theirs = t.host_replay_pc2(
            t.ARM_SCENE, path, t.work("recorded_later.host.pc2"), "%d:%d" % FRAMES
        )
        self.assertLess(np.abs(t.to_gltf(ours) - theirs).max(), RELATIVE * model_size(self.src()))
        bpy.context.scene.frame_set(28)  # between the keys: linear, not Catmull-Rom
        skinned = t.to_gltf(t.evaluated_positions(self.src()))
        self.assertGreater(np.abs(theirs[28] - skinned).max(), 0.01)

    def test_a_stack_made_in_blender_replays_in_the_host(self):
        path = t.work("recorded_stack.json")
        bpy.ops.pointanim.record_session(filepath=path)
        self.push("recording")
        self.assertEqual(self.stroke(12, 1.5, (0.0, 15.0), "move"), {"FINISHED"})
        # (under the erase below: there the stack without the erased layer is not skinned)
        self.assertEqual(self.stroke(30, 1.3, (-10.0, 12.0), "move"), {"FINISHED"})
        # A second layer from the list's + button, weighted, moved where its weight is 0.5.
        self.assertEqual(bpy.ops.pointanim.stack_add(), {"FINISHED"})
        self.push("add layer")
        self.assertEqual([item.name for item in self.settings().stack], ["Layer 1", "Layer 2"])
        self.assertEqual(self.settings().stack_index, 1)
        bpy.context.scene.frame_set(0)
        self.settings().weight = 0.25  # the field keys the weight at this frame
        self.push("weight")
        bpy.context.scene.frame_set(40)
        self.assertEqual(bpy.ops.pointanim.key_weight(value=0.75), {"FINISHED"})
        self.push("weight key")
        bpy.context.scene.frame_set(20)
        self.assertAlmostEqual(self.settings().weight, 0.5)
        self.assertEqual(self.stroke(20, 1.0, (12.0, 10.0), "move"), {"FINISHED"})
        # Its mask painted at the elbow (Ctrl: unmask back a little), then moved across it.
        self.assertEqual(self.stroke(20, 1.0, (0.0, 0.0), "mask", 0.15), {"FINISHED"})
        self.assertEqual(
            self.stroke(20, 1.0, (0.0, 0.0), "mask", 0.1, 0.5, mode="INVERT"), {"FINISHED"}
        )
        self.assertEqual(self.stroke(30, 1.1, (0.0, -12.0), "move"), {"FINISHED"})
        # An erase on the weighted layer beside its mask (its target: the stack without it,
        # where Layer 1 moved the arm too; under the mask an erase changes nothing).
        self.assertEqual(self.stroke(30, 1.3, (0.0, 0.0), "erase", 0.15, 0.5), {"FINISHED"})
        # A third layer, then Blender's undo of its last stroke.
        bpy.ops.pointanim.stack_add(name="tweak")
        self.push("add tweak")
        self.assertEqual(self.stroke(36, 1.4, (-10.0, 8.0), "move"), {"FINISHED"})
        self.assertEqual(self.stroke(36, 0.7, (8.0, 8.0), "move"), {"FINISHED"})
        bpy.ops.ed.undo()
        # Layer 1 soloed from the list, 'Layer 2' muted: 'tweak' shows nothing.
        self.item("Layer 2").mute = True
        self.push("mute")
        self.item("Layer 1").solo = True
        self.push("solo")
        # A stroke on the muted layer is ignored (a warning), on the soloed one it counts.
        self.settings().stack_index = 1
        self.push("select")
        self.assertEqual(self.stroke(24, 1.2, (5.0, 5.0), "move"), {"CANCELLED"})
        self.settings().stack_index = 0
        self.push("select")
        self.assertEqual(self.stroke(44, 1.3, (6.0, -6.0), "move"), {"FINISHED"})
        self.item("Layer 1").solo = False
        self.push("solo off")
        # Blender's undo of a setting: recorded as the events that restore it.
        self.item("tweak").mute = True
        self.push("mute tweak")
        bpy.ops.ed.undo()
        self.assertFalse(self.item("tweak").mute)
        bpy.ops.pointanim.record_session()

        with open(path, encoding="utf-8") as file:
            document = json.load(file)
        kinds = [event["type"] for event in document["events"]]
        for kind in ("layer", "weight", "mute", "solo", "undo"):
            self.assertIn(kind, kinds)
        mutes = [event["value"] for event in document["events"] if event["type"] == "mute"]
        self.assertEqual(mutes, [True, True, False])  # Layer 2; tweak, and its undo
        tools = {event["name"] for event in document["events"] if event["type"] == "tool"}
        self.assertTrue({"move", "mask", "unmask", "erase"} <= tools, tools)

        ours_path = t.work("recorded_stack.blender.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=ours_path, frame_start=FRAMES[0], frame_end=FRAMES[1])
        _, ours = t.read_pc2(ours_path)
        _, theirs = t.host_replay_pc2(
            t.ARM_SCENE, path, t.work("recorded_stack.host.pc2"), "%d:%d" % FRAMES
        )
        size = model_size(self.src())
        difference = np.abs(t.to_gltf(ours) - theirs).max()
        print(f"recorded stack: max |blender - host| = {difference:.3g} (model size {size:.3g})")
        self.assertLess(difference, RELATIVE * size)
        bpy.context.scene.frame_set(20)
        skinned = t.to_gltf(t.evaluated_positions(self.src()))
        self.assertGreater(np.abs(theirs[20] - skinned).max(), 0.01)

        # And the add-on's own replay of what it recorded gives what it showed.
        bpy.ops.pointanim.replay_session(filepath=path, reset=True)
        again_path = t.work("recorded_stack.again.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=again_path, frame_start=FRAMES[0], frame_end=FRAMES[1])
        _, again = t.read_pc2(again_path)
        self.assertLess(np.abs(again - ours).max(), RELATIVE * size)


class StackControls(t.unittest.TestCase):
    """The layer list's operators and the mask's vertex group round trip, one undo step each."""

    def setUp(self):
        self.addon, source = t.layered_scene(session=t.ARM_SESSION)
        self.name = source.name

    def src(self):
        return bpy.data.objects[self.name]

    def layer(self):
        return self.addon.layers.runtime(self.src()).layer

    def names(self):
        return [item.name for item in self.src().pointanim.stack]

    def test_add_rename_move_remove(self):
        self.assertEqual(self.names(), ["Layer 1"])
        self.assertFalse(bpy.types.POINTANIM_OT_stack_remove.poll(bpy.context))
        bpy.ops.pointanim.stack_add()
        bpy.ops.pointanim.stack_add(name="Layer 1")  # taken: Blender's .001
        self.assertEqual(self.names(), ["Layer 1", "Layer 2", "Layer 1.001"])
        settings = self.src().pointanim
        self.assertEqual(settings.stack_index, 2)
        settings.stack[2].name = "Layer 2"  # taken again
        self.assertEqual(self.names(), ["Layer 1", "Layer 2", "Layer 2.001"])
        settings.stack[2].name = "fix"
        bpy.ops.pointanim.stack_move(direction="DOWN")
        self.assertEqual(self.names(), ["Layer 1", "fix", "Layer 2"])
        self.assertEqual(settings.stack_index, 1)  # the moved layer stays current
        bpy.ops.pointanim.stack_move(direction="UP")
        bpy.ops.pointanim.stack_move(direction="UP")  # already on top: nothing to do
        self.assertEqual(self.names(), ["Layer 1", "Layer 2", "fix"])
        settings.stack_index = 0
        self.assertEqual(self.layer().stack_current(), 0)
        self.assertEqual([f for f, _ in self.layer().keys()], [12, 48])  # Layer 1's keys
        bpy.ops.ed.undo_push(message="before remove")
        bpy.ops.pointanim.stack_remove("EXEC_DEFAULT", True)  # True: push an undo step
        self.assertEqual(self.names(), ["Layer 2", "fix"])
        self.assertEqual(self.layer().keys(), [])
        bpy.ops.ed.undo()
        self.assertEqual(self.names(), ["Layer 1", "Layer 2", "fix"])
        self.assertEqual([f for f, _ in self.layer().keys()], [12, 48])

    def test_mute_solo_and_the_weight_refuse_edits_on_a_hidden_layer(self):
        settings = self.src().pointanim
        output = settings.output
        bpy.context.scene.frame_set(48)
        shown = t.evaluated_positions(output)
        settings.stack[0].mute = True
        skinned = t.skinned_positions(self.src())
        np.testing.assert_allclose(t.evaluated_positions(output), skinned, atol=1e-6)
        self.assertFalse(settings.stack[0].active)
        with self.assertRaises(RuntimeError) as raised:
            bpy.ops.pointanim.key_weight()
        self.assertIn("muted", str(raised.exception))
        with self.assertRaises(RuntimeError):
            bpy.ops.pointanim.delete_key(frame=48)
        self.assertEqual(len(self.layer().keys()), 2)
        settings.stack[0].mute = False
        bpy.ops.pointanim.stack_add()
        settings.stack[1].solo = True  # Layer 1 is not solo: hidden
        np.testing.assert_allclose(t.evaluated_positions(output), skinned, atol=1e-6)
        self.assertFalse(settings.stack[0].active)
        settings.stack[1].solo = False
        np.testing.assert_allclose(t.evaluated_positions(output), shown, atol=1e-6)
        # The weight: the field keys it at this frame; the keys' own operators.
        settings.stack_index = 0
        settings.weight = 0.5
        self.assertEqual(self.layer().weight_keys(), [(48, 0.5)])
        moved = shown - skinned
        np.testing.assert_allclose(t.evaluated_positions(output) - skinned, 0.5 * moved, atol=1e-5)
        bpy.ops.pointanim.delete_weight_key(frame=48)
        self.assertEqual(self.layer().weight_keys(), [])
        with self.assertRaises(RuntimeError) as raised:
            bpy.ops.pointanim.delete_weight_key(frame=48)
        self.assertIn("no weight key at frame 48", str(raised.exception))
        self.assertAlmostEqual(settings.weight, 1.0)

    def test_mask_from_and_to_a_vertex_group(self):
        output = self.src().pointanim.output
        bpy.context.view_layer.objects.active = output
        # The output carries no copy of the skin's groups (Blender would copy them with every
        # evaluation); a skin group's weights still make a mask: they are the source's.
        self.assertEqual([g.name for g in output.vertex_groups], [])
        self.assertEqual([g.name for g in self.src().vertex_groups], ["upper", "forearm"])
        vertices = self.src().data.vertices
        forearm = self.src().vertex_groups["forearm"].index
        weights = np.zeros(len(vertices), np.float32)
        for vertex in vertices:
            for element in vertex.groups:
                if element.group == forearm:
                    weights[vertex.index] = element.weight
        self.assertGreater(np.count_nonzero(weights), 0)
        self.assertLess(np.count_nonzero(weights), len(vertices))
        bpy.ops.pointanim.mask_from_vertex_group(group="forearm")
        np.testing.assert_array_equal(self.layer().mask(), np.clip(weights, 0.0, 1.0))
        with self.assertRaises(RuntimeError) as raised:
            bpy.ops.pointanim.mask_from_vertex_group(group="elbow")
        self.assertIn("has a vertex group 'elbow'", str(raised.exception))
        # A group painted on the output itself comes first.
        group = output.vertex_groups.new(name="painted")
        co = np.array([v.co for v in vertices])
        half = [int(i) for i in np.flatnonzero(co[:, 0] > 1.0)]
        group.add(half, 0.25, "REPLACE")
        bpy.ops.pointanim.mask_from_vertex_group(group="painted")
        mask = self.layer().mask()
        expected = np.zeros(len(vertices), np.float32)
        expected[half] = 0.25
        np.testing.assert_array_equal(mask, expected)
        bpy.context.scene.frame_set(48)
        skinned = t.skinned_positions(self.src())
        shown = t.evaluated_positions(output) - skinned
        self.assertLess(np.abs(shown[co[:, 0] <= 1.0]).max(), 1e-6)  # masked out
        bpy.ops.pointanim.mask_to_vertex_group()
        written = output.vertex_groups["Mask Layer 1"]
        self.assertEqual(output.vertex_groups.active.name, "Mask Layer 1")
        back = np.array([written.weight(i) for i in range(len(vertices))], np.float32)
        np.testing.assert_array_equal(back, expected)


t.run()
