# SPDX-License-Identifier: MIT
"""Pose-driven layers in the add-on (issue 15, layers-and-poses.md "Pose-driven layers").

- The pose read from the pose bones equals the reference host's q_rest^-1 q of the glTF nodes,
  component by component, at every key of every clip of sample_scenes/arm_poses, imported with
  each Bone Dir heuristic of the glTF importer (the default "Temperance" turns the bones: there
  matrix_basis alone is not the host's pose), and with node rotations that differ from the
  skin's bind pose.
- The scene's session (a fix keyed in `bend` at the elbow's 90 degrees on a layer driven by
  the forearm) replayed in Blender and in the host gives the same positions, to 1e-5 of the
  model size, in the keyed clip and in the clips it was not keyed in (`unbend`, `hold`); the
  two stacks hold the same key pose.
- A pose set by hand in Pose Mode (no action) shows what the host shows at the frame with that
  pose; the driver choice (operator and dialog, refused once the layer has keys), the radius
  and the panel; save and reopen; a session recorded with a pose layer replays in the host.
"""

import base64
import json
import os
import sys

import bpy
import numpy as np
from mathutils import Quaternion

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

SCENE = os.path.join(t.OPTIONS.source, "sample_scenes", "arm_poses", "arm_poses.gltf")
SESSION = os.path.join(
    t.OPTIONS.source, "sample_scenes", "arm_poses", "sessions", "elbow_pose_fix.json"
)
CLIPS = ("bend", "unbend", "hold")
FRAMES = (0, 48)
RELATIVE = 1e-5


def read_gltf(path):
    with open(path, encoding="utf-8") as file:
        document = json.load(file)
    data = base64.b64decode(document["buffers"][0]["uri"].split(",", 1)[1])

    def accessor(index):
        entry = document["accessors"][index]
        view = document["bufferViews"][entry["bufferView"]]
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[entry["type"]]
        offset = view.get("byteOffset", 0) + entry.get("byteOffset", 0)
        return np.frombuffer(data, np.float32, entry["count"] * width, offset).reshape(-1, width)

    return document, accessor


def multiply(a, b):
    """Quaternion product of x, y, z, w arrays."""
    x1, y1, z1, w1 = a
    x2, y2, z2, w2 = b
    return np.array(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ]
    )


def host_poses(path):
    """{(clip, node name, frame): r = q_rest^-1 q (x, y, z, w)} at every key of every rotation
    channel: what src/host's io::rotation_from_rest gives there, computed from the file."""
    document, accessor = read_gltf(path)
    poses = {}
    for animation in document["animations"]:
        for channel in animation["channels"]:
            if channel["target"]["path"] != "rotation":
                continue
            node = document["nodes"][channel["target"]["node"]]
            sampler = animation["samplers"][channel["sampler"]]
            rest = np.array(node.get("rotation", [0.0, 0.0, 0.0, 1.0]), np.float64)
            rest_inverse = rest * np.array([-1.0, -1.0, -1.0, 1.0]) / np.dot(rest, rest)
            times = accessor(sampler["input"])[:, 0]
            values = accessor(sampler["output"]).astype(np.float64)
            for time, value in zip(times, values):
                r = multiply(rest_inverse, value / np.linalg.norm(value))
                poses[(animation["name"], node["name"], int(round(time * t.FPS)))] = r
    return poses


def same_rotation(a, b):
    """Largest component difference of two unit quaternions (q and -q are one rotation)."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    return min(np.abs(a - b).max(), np.abs(a + b).max())


class stack:
    """test_stack_replay's helpers (importing that module would run its tests)."""

    @staticmethod
    def play_clip(animation):
        """Makes the glTF importer's action of `animation` the armature's (the host's
        --animation)."""
        actions = [a for a in bpy.data.actions if a.name.startswith(animation + "_")]
        assert len(actions) == 1, f"no single action for '{animation}': {list(bpy.data.actions)}"
        # A bone the clip does not animate keeps what the last clip gave it in Blender; in the
        # host it is at its node's rest (here the bind pose: the identity basis).
        for bone in armature().pose.bones:
            bone.location, bone.scale = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
            bone.rotation_quaternion = (1.0, 0.0, 0.0, 0.0)
        armature().animation_data.action = actions[0]

    @staticmethod
    def model_size(source):
        co = np.empty(len(source.data.vertices) * 3, np.float32)
        source.data.vertices.foreach_get("co", co)
        co = co.reshape(-1, 3)
        return float(np.linalg.norm(co.max(axis=0) - co.min(axis=0)))


def armature():
    return next(o for o in bpy.data.objects if o.type == "ARMATURE")


class PoseFromBones(t.unittest.TestCase):
    """pose.bone_rotation against the host's pose of the glTF nodes."""

    def compare(self, path, heuristic):
        addon = t.enable_addon()
        t.empty_scene()
        bpy.ops.import_scene.gltf(filepath=path, bone_heuristic=heuristic)
        rig = armature()
        worst = worst_basis = 0.0
        poses = host_poses(path)
        for (clip, name, frame), expected in sorted(poses.items()):
            stack.play_clip(clip)
            bpy.context.scene.frame_set(frame)
            evaluated = rig.evaluated_get(bpy.context.evaluated_depsgraph_get())
            mine = addon.pose.bone_rotation(rig, name, evaluated)
            worst = max(worst, same_rotation((mine.x, mine.y, mine.z, mine.w), expected))
            basis = evaluated.pose.bones[name].matrix_basis.to_quaternion()
            worst_basis = max(
                worst_basis, same_rotation((basis.x, basis.y, basis.z, basis.w), expected)
            )
        print(
            f"{heuristic}: {len(poses)} poses, worst {worst:.3g} (matrix_basis alone {worst_basis:.3g})"
        )
        self.assertGreater(len(poses), 50)
        self.assertLess(worst, 1e-6)
        return worst_basis

    def test_temperance_turns_the_bones_and_the_conjugation_undoes_it(self):
        self.assertGreater(self.compare(SCENE, "TEMPERANCE"), 0.5)

    def test_fortune(self):
        self.assertGreater(self.compare(SCENE, "FORTUNE"), 0.5)

    def test_blender_bone_dir_keeps_the_node_frames(self):
        self.assertLess(self.compare(SCENE, "BLENDER"), 1e-6)

    def test_an_importer_whose_internals_differ_still_imports(self):
        """The importer does not guard its extensions' hooks: if recording the bone frames fails
        (an importer whose internals differ, simulated here), the import finishes with a
        warning, the bones have no frames, and the poses keep their angles."""
        import contextlib
        import io

        addon = t.enable_addon()
        t.empty_scene()
        saved = addon.pose._axis_change

        def broken(gltf):
            raise AttributeError("'BlenderGlTF' object has no attribute 'loc_gltf_to_blender'")

        addon.pose._axis_change = broken
        printed = io.StringIO()
        try:
            with contextlib.redirect_stdout(printed):
                bpy.ops.import_scene.gltf(filepath=SCENE)
        finally:
            addon.pose._axis_change = saved
        self.assertIn(
            "the glTF bones' frames were not recorded (AttributeError", printed.getvalue()
        )
        rig = armature()
        meshes = [o for o in bpy.data.objects if o.type == "MESH"]
        self.assertTrue(meshes and len(rig.data.bones) > 1, "the import finished")
        self.assertTrue(all(addon.pose.FRAME_PROPERTY not in b for b in rig.data.bones))
        # Without the frames a pose is matrix_basis itself; its angle is the host's.
        poses = host_poses(SCENE)
        # The largest turn of any key (its angle is what must match).
        (clip, name, frame), expected = min(poses.items(), key=lambda item: abs(item[1][3]))
        stack.play_clip(clip)
        bpy.context.scene.frame_set(frame)
        evaluated = rig.evaluated_get(bpy.context.evaluated_depsgraph_get())
        mine = addon.pose.bone_rotation(rig, name, evaluated)
        self.assertLess(abs(expected[3]), 0.9, "a key turned by more than 50 degrees")
        self.assertAlmostEqual(abs(mine.w), abs(expected[3]), places=5)

    def test_node_rest_other_than_the_bind_pose(self):
        """Static node rotations that the inverse bind matrices do not share: the importer
        rests the bones at the bind pose and shows the nodes' rest as a pose."""
        with open(SCENE, encoding="utf-8") as file:
            document = json.load(file)
        names = [node.get("name") for node in document["nodes"]]
        half = np.radians(20.0) / 2
        document["nodes"][names.index("upper")]["rotation"] = [0.0, 0.0, np.sin(half), np.cos(half)]
        document["nodes"][names.index("forearm")]["rotation"] = [
            np.sin(half / 2),
            0.0,
            0.0,
            np.cos(half / 2),
        ]
        path = t.work("arm_poses_turned_rest.gltf")
        with open(path, "w", encoding="utf-8") as file:
            json.dump(document, file)
        self.assertGreater(self.compare(path, "TEMPERANCE"), 0.5)
        rest = armature().data.bones["upper"][self.addon_pose().REST_PROPERTY]
        self.assertGreater(abs(Quaternion(rest).angle), 0.1)  # the bind pose is not the rest

    def addon_pose(self):
        import pointanim

        return pointanim.pose


class SessionInBothHosts(t.unittest.TestCase):
    """elbow_pose_fix.json keyed in `bend`, compared in every clip."""

    @classmethod
    def setUpClass(cls):
        cls.stack_path = t.work("pose.host.stack")
        run = t.host(
            "--quiet", "replay", SCENE, SESSION, "--animation", "bend", "--keys", cls.stack_path
        )
        assert run.returncode == 0, run.stderr

    def setUp(self):
        self.addon, source = t.layered_scene(SCENE)
        self.name = source.name
        stack.play_clip("bend")
        self.assertEqual(
            bpy.ops.pointanim.replay_session(filepath=SESSION, reset=True), {"FINISHED"}
        )

    def src(self):
        return bpy.data.objects[self.name]

    def host_clip(self, clip):
        out = t.work(f"pose.host.{clip}.pc2")
        run = t.host(
            "--quiet",
            "bake",
            SCENE,
            self.stack_path,
            "--animation",
            clip,
            "--pc2",
            out,
            "--frames",
            "%d:%d" % FRAMES,
        )
        self.assertEqual(run.returncode, 0, run.stderr)
        return t.read_pc2(out)[1]

    def blender_clip(self, clip):
        stack.play_clip(clip)
        out = t.work(f"pose.blender.{clip}.pc2")
        result = bpy.ops.pointanim.bake_pc2(
            filepath=out, frame_start=FRAMES[0], frame_end=FRAMES[1]
        )
        self.assertEqual(result, {"FINISHED"})
        return t.to_gltf(t.read_pc2(out)[1])

    def skinned(self, clip, frame):
        stack.play_clip(clip)
        bpy.context.scene.frame_set(frame)
        return t.to_gltf(t.skinned_positions(self.src()))

    def test_the_stacks_agree(self):
        state = self.addon.layers.runtime(self.src())
        layer = state.layer
        self.assertEqual(layer.stack_names(), ["Layer 1", "elbow corrective"])
        self.assertEqual(layer.stack_drivers(1), ["forearm"])
        self.assertAlmostEqual(layer.stack_pose_radius(1), 0.6)
        host = self.addon.layers.Runtime(state.lib, self.src().data)
        try:
            host.layer.load_file(self.stack_path)
            host.layer.stack_select(1)
            layer.stack_select(1)
            self.assertEqual([f for f, _ in layer.keys()], [48])
            self.assertEqual(layer.keys(), host.layer.keys())
            mine, theirs = layer.key_pose(0), host.layer.key_pose(0)
        finally:
            host.close()
        # Component by component (the conjugation), not only the angle.
        self.assertLess(same_rotation(mine[0], theirs[0]), 1e-6)
        self.assertAlmostEqual(self.addon.pose.degrees(mine[0]), 90.0, places=3)

    def test_keyed_in_one_clip_the_same_in_every_clip(self):
        size = stack.model_size(self.src())
        for clip in CLIPS:
            ours, theirs = self.blender_clip(clip), self.host_clip(clip)
            difference = np.abs(ours - theirs).max()
            print(f"{clip}: max |blender - host| = {difference:.3g} (model size {size:.3g})")
            self.assertLess(difference, RELATIVE * size, clip)
        # The fix is there where the elbow is at 90 degrees (unbend 0, hold throughout) and
        # gone at rest (unbend 48).
        theirs = self.host_clip("unbend")
        self.assertGreater(np.abs(theirs[0] - self.skinned("unbend", 0)).max(), 0.01)
        np.testing.assert_allclose(theirs[48], self.skinned("unbend", 48), atol=1e-5)
        theirs = self.host_clip("hold")
        for frame in (0, 24, 48):
            self.assertGreater(np.abs(theirs[frame] - self.skinned("hold", frame)).max(), 0.01)

    def test_a_pose_set_by_hand(self):
        """No action: the forearm turned in Pose Mode to the pose of `bend` at frames 24 (45
        degrees) and 48 (the key's 90 degrees) shows what the host shows there."""
        theirs = self.host_clip("bend")
        rig = armature()
        poses = {}
        for frame in (24, 48):
            stack.play_clip("bend")
            bpy.context.scene.frame_set(frame)
            poses[frame] = Quaternion(rig.pose.bones["forearm"].rotation_quaternion)
        rig.animation_data.action = None
        for obj in bpy.context.view_layer.objects:
            obj.select_set(False)
        rig.select_set(True)
        bpy.context.view_layer.objects.active = rig
        bpy.ops.object.mode_set(mode="POSE")
        output = self.src().pointanim.output
        size = stack.model_size(self.src())
        bpy.context.scene.frame_set(5)  # any frame: a pose layer reads the pose, not the frame
        for frame in (24, 48, 24):
            bone = rig.pose.bones["forearm"]
            bone.rotation_mode = "QUATERNION"
            bone.rotation_quaternion = poses[frame]
            bpy.context.view_layer.update()  # the depsgraph handler updates the output
            shown = t.to_gltf(t.evaluated_positions(output))
            difference = np.abs(shown - theirs[frame]).max()
            print(f"posed by hand as bend {frame}: max |blender - host| = {difference:.3g}")
            self.assertLess(difference, RELATIVE * size)
        # The same rotation as Euler angles is the same pose.
        bone = rig.pose.bones["forearm"]
        euler = poses[48].to_euler("XYZ")
        bone.rotation_mode = "XYZ"
        bone.rotation_euler = euler
        bpy.context.view_layer.update()
        shown = t.to_gltf(t.evaluated_positions(output))
        self.assertLess(np.abs(shown - theirs[48]).max(), RELATIVE * size)
        bpy.ops.object.mode_set(mode="OBJECT")

    def test_drivers_refused_once_the_layer_has_keys(self):
        layer = self.addon.layers.runtime(self.src()).layer
        self.assertEqual(layer.stack_current(), 1)
        with self.assertRaises(RuntimeError) as raised:
            bpy.ops.pointanim.set_drivers(bones="upper")
        self.assertIn("layer 'elbow corrective' has 1 key", str(raised.exception))
        self.assertIn("before its first key", str(raised.exception))
        self.assertEqual(layer.stack_drivers(1), ["forearm"])
        # A time layer with keys too.
        self.src().pointanim.stack_index = 0
        bpy.context.scene.frame_set(10)
        layer.stack_select(0)
        with self.assertRaises(RuntimeError) as raised:
            bpy.ops.pointanim.set_drivers(bones="nothing")
        self.assertIn("'nothing' is not a bone of the armature", str(raised.exception))
        self.assertIn("upper, forearm", str(raised.exception))

    def test_onion_ghosts_have_the_pose_of_their_frame(self):
        """In `unbend` the fix fades with the elbow: each ghost shows its own frame's pose."""
        stack.play_clip("unbend")
        source = self.src()
        source.pointanim.onion_skin = True
        source.pointanim.onion_count, source.pointanim.onion_step = 2, 4
        bpy.context.scene.frame_set(12)
        ghosts = self.addon.onion.compute(bpy.context, source)
        self.assertEqual([g for g, _, _ in ghosts], [4, 8, 16, 20])
        output = source.pointanim.output
        for frame, _, positions in ghosts:
            bpy.context.scene.frame_set(frame)
            np.testing.assert_allclose(positions, t.evaluated_positions(output), atol=1e-5)
        moved = [np.abs(p - ghosts[0][2]).max() for _, _, p in ghosts[1:]]
        self.assertGreater(min(moved), 1e-3)

    def test_a_driver_that_is_no_longer_a_bone_is_reported(self):
        rig = armature()
        rig.data.bones["forearm"].name = "lower"
        bpy.context.scene.frame_set(12)
        message = self.addon.layers.error_of(self.src())
        self.assertIn("layer 'elbow corrective' is driven by 'forearm'", message)
        self.assertIn("the armature 'arm' has no bone 'forearm'", message)
        rig.data.bones["lower"].name = "forearm"
        bpy.context.scene.frame_set(13)
        self.assertEqual(self.addon.layers.error_of(self.src()), "")

    def test_choose_drivers_and_radius_then_save_and_reopen(self):
        settings = self.src().pointanim
        self.assertEqual(bpy.ops.pointanim.stack_add(name="shoulder"), {"FINISHED"})
        self.assertEqual(bpy.ops.pointanim.set_drivers(bones="upper, forearm"), {"FINISHED"})
        layer = self.addon.layers.runtime(self.src()).layer
        self.assertEqual(layer.stack_drivers(2), ["upper", "forearm"])
        self.assertAlmostEqual(settings.pose_radius, 0.5)
        settings.pose_radius = 0.3
        self.assertAlmostEqual(layer.stack_pose_radius(2), 0.3)
        settings.pose_radius = -1.0  # the property's minimum: never 0 or below
        self.assertGreater(layer.stack_pose_radius(2), 0.0)
        settings.pose_radius = 0.3
        # Without keys the drivers can change; the dialog's ticks are the operator's choice.
        self.assertEqual(bpy.ops.pointanim.set_drivers(bones="upper"), {"FINISHED"})
        self.assertEqual(layer.stack_drivers(2), ["upper"])
        self.assertAlmostEqual(layer.stack_pose_radius(2), 0.3)
        with self.assertRaises(RuntimeError) as raised:
            bpy.ops.pointanim.set_drivers(bones=" ")
        self.assertIn("at least one driver bone", str(raised.exception))
        stack.play_clip("hold")
        bpy.context.scene.frame_set(36)
        before = t.evaluated_positions(settings.output)
        path = t.work("pose_layers.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        bpy.ops.wm.open_mainfile(filepath=path)
        source = bpy.data.objects[self.name]
        layer = self.addon.layers.runtime(source).layer
        self.assertEqual([layer.stack_drivers(i) for i in range(3)], [[], ["forearm"], ["upper"]])
        self.assertAlmostEqual(layer.stack_pose_radius(1), 0.6)
        self.assertAlmostEqual(layer.stack_pose_radius(2), 0.3)
        self.assertIn(self.addon.pose.FRAME_PROPERTY, armature().data.bones["forearm"])
        bpy.context.scene.frame_set(36)
        np.testing.assert_allclose(
            t.evaluated_positions(source.pointanim.output), before, atol=1e-6
        )


class RecordedPoseLayer(t.unittest.TestCase):
    """A pose layer made with the panel's controls and a viewport stroke while recording: the
    session holds its drivers and radius before its stroke, and the host replays it (keyed in
    `bend`) to what Blender shows in `hold`."""

    def test_recorded_and_replayed_in_the_host(self):
        from bpy_extras import view3d_utils
        from mathutils import Vector

        addon, source = t.layered_scene(SCENE)
        name = source.name
        stack.play_clip("bend")
        window, area, region, rv3d = t.view3d_region()
        path = t.work("recorded_pose.json")
        bpy.ops.pointanim.record_session(filepath=path)
        self.assertEqual(bpy.ops.pointanim.stack_add(name="elbow"), {"FINISHED"})
        self.assertEqual(bpy.ops.pointanim.set_drivers(bones="forearm"), {"FINISHED"})
        bpy.data.objects[name].pointanim.pose_radius = 0.7
        scene = bpy.context.scene
        scene.frame_set(48)
        brush = scene.pointanim_brush
        brush.tool, brush.radius, brush.strength, brush.falloff = "move", 0.3, 1.0, "smooth"
        output = bpy.data.objects[name].pointanim.output
        shown = t.evaluated_positions(output)
        eye = np.array(rv3d.view_matrix.inverted().translation)
        near = np.flatnonzero(np.abs(shown[:, 0] - 1.0) < 0.15)
        vertex = int(near[np.argmin(np.linalg.norm(shown[near] - eye, axis=1))])
        press = view3d_utils.location_3d_to_region_2d(region, rv3d, Vector(shown[vertex]))
        self.assertIsNotNone(press)
        points = [(press.x, press.y), (press.x + 12.0, press.y + 9.0)]
        with bpy.context.temp_override(window=window, area=area, region=region):
            result = bpy.ops.pointanim.stroke(
                stroke=[{"name": "", "x": float(x), "y": float(y)} for x, y in points]
            )
        self.assertEqual(result, {"FINISHED"})
        bpy.ops.pointanim.record_session()
        with open(path, encoding="utf-8") as file:
            events = json.load(file)["events"]
        kinds = [event["type"] for event in events]
        self.assertLess(kinds.index("drivers"), kinds.index("pose_radius"))
        self.assertLess(kinds.index("pose_radius"), kinds.index("press"))
        self.assertIn({"type": "drivers", "joints": ["forearm"]}, events)
        radius = next(event["value"] for event in events if event["type"] == "pose_radius")
        self.assertAlmostEqual(radius, 0.7, places=6)  # Blender's float properties are float32
        self.assertEqual(
            radius, addon.layers.runtime(bpy.data.objects[name]).layer.stack_pose_radius(1)
        )
        layer = addon.layers.runtime(bpy.data.objects[name]).layer
        self.assertEqual([f for f, _ in layer.keys()], [48])

        stack_path = t.work("recorded_pose.host.stack")
        run = t.host("--quiet", "replay", SCENE, path, "--animation", "bend", "--keys", stack_path)
        self.assertEqual(run.returncode, 0, run.stderr)
        out = t.work("recorded_pose.host.hold.pc2")
        run = t.host(
            "--quiet",
            "bake",
            SCENE,
            stack_path,
            "--animation",
            "hold",
            "--pc2",
            out,
            "--frames",
            "%d:%d" % FRAMES,
        )
        self.assertEqual(run.returncode, 0, run.stderr)
        theirs = t.read_pc2(out)[1]
        stack.play_clip("hold")
        ours_path = t.work("recorded_pose.blender.hold.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=ours_path, frame_start=FRAMES[0], frame_end=FRAMES[1])
        ours = t.to_gltf(t.read_pc2(ours_path)[1])
        size = stack.model_size(bpy.data.objects[name])
        difference = np.abs(ours - theirs).max()
        print(f"recorded pose layer, hold: max |blender - host| = {difference:.3g}")
        self.assertLess(difference, RELATIVE * size)
        bpy.context.scene.frame_set(30)
        skinned = t.to_gltf(t.skinned_positions(bpy.data.objects[name]))
        self.assertGreater(np.abs(theirs[30] - skinned).max(), 0.005)


t.run()
