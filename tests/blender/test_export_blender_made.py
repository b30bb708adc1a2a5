# SPDX-License-Identifier: MIT
"""Headless: Export glTF with Point Animation on characters that did not come from a glTF file.

A skinned cylinder built here with bpy.ops (flat shaded and with a UV seam, so Blender's glTF
exporter splits nearly every vertex and renumbers them), a two-bone armature and an action; a
time layer from a click session replayed through the add-on's operator and a pose layer driven
by the lower bone. The operator, with no Source glTF, writes the character with Blender's glTF
exporter and gives the plugin the vertex map; Blender's glTF importer then loads the result and
its evaluated mesh at every frame matches the add-on's own output at that frame within the
export's tolerance (vertices matched by rest position, independently of the add-on's map).

Also: a pose layer made in Blender on arm_poses (imported, exported from its source glTF) plays
as the host's `pointanim bake --animation` within the tolerance; coincident vertices the skin
cannot tell apart are refused by name and nothing is written."""

import json
import os
import sys

import bpy
import numpy as np
from mathutils import kdtree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAMES = (1, 20)
POSE_SCENE = os.path.join(t.OPTIONS.source, "sample_scenes", "arm_poses", "arm_poses.gltf")
POSE_SESSION = os.path.join(
    t.OPTIONS.source, "sample_scenes", "arm_poses", "sessions", "elbow_pose_fix.json"
)


def skinned_cylinder():
    """A flat-shaded open cylinder along Blender's Z (0..4; glTF's Y), 16 x 17 quads with a UV
    seam, skinned by automatic weights to an armature of two bones (upper 0..2, lower 2..4),
    the lower bending by 1.2 rad about X over frames 1..20. Returns (mesh object, armature)."""
    bpy.ops.mesh.primitive_cylinder_add(
        vertices=16, radius=0.5, depth=4.0, end_fill_type="NOTHING", location=(0, 0, 2)
    )
    cylinder = bpy.context.active_object
    cylinder.name = "Tube"
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.mesh.subdivide(number_cuts=16)
    bpy.ops.object.mode_set(mode="OBJECT")
    mesh = cylinder.data
    for edge in mesh.edges:
        a, b = (mesh.vertices[i].co for i in edge.vertices)
        edge.use_seam = abs(a.y) < 1e-4 and abs(b.y) < 1e-4 and a.x > 0 and b.x > 0
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.uv.unwrap()
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.object.armature_add(location=(0, 0, 0))
    armature = bpy.context.active_object
    bpy.ops.object.mode_set(mode="EDIT")
    upper = armature.data.edit_bones[0]
    upper.name, upper.head, upper.tail = "upper", (0, 0, 0), (0, 0, 2)
    lower = armature.data.edit_bones.new("lower")
    lower.head, lower.tail, lower.parent, lower.use_connect = (0, 0, 2), (0, 0, 4), upper, True
    bpy.ops.object.mode_set(mode="OBJECT")
    cylinder.select_set(True)
    armature.select_set(True)
    bpy.context.view_layer.objects.active = armature
    bpy.ops.object.parent_set(type="ARMATURE_AUTO")
    bone = armature.pose.bones["lower"]
    bone.rotation_mode = "QUATERNION"
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = FRAMES
    for frame, angle in ((FRAMES[0], 0.0), (FRAMES[1], 1.2)):
        bone.rotation_quaternion = (np.cos(angle / 2), np.sin(angle / 2), 0.0, 0.0)
        bone.keyframe_insert("rotation_quaternion", frame=frame)
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    cylinder.select_set(True)
    bpy.context.view_layer.objects.active = cylinder
    return cylinder, armature


def stroke_session(path, frame, press, release):
    """A click session: the camera on the cylinder's joint (glTF axes), a move stroke at
    `frame` from pixel `press` to `release`."""
    middle = [(p + r) / 2 for p, r in zip(press, release)]
    events = [
        {"type": "camera", "eye": [0.0, 2.0, 6.0], "target": [0.0, 2.0, 0.0],
         "up": [0.0, 1.0, 0.0], "fov_y_deg": 40.0},
        {"type": "frame", "frame": frame},
        {"type": "tool", "name": "move", "radius": 0.5, "strength": 1.0, "falloff": "smooth"},
        {"type": "press", "x": press[0], "y": press[1]},
        {"type": "drag", "x": middle[0], "y": middle[1]},
        {"type": "release", "x": release[0], "y": release[1]},
    ]  # fmt: skip
    document = {"format": "pointanim-session", "version": 1,
                "viewport": {"width": 960, "height": 540}, "events": events}  # fmt: skip
    with open(path, "w") as f:
        json.dump(document, f)
    return path


def rest_map(imported, source):
    """Per vertex of the imported mesh the source vertex at its rest position (nearest, in
    world space: both armatures rest where the source's does)."""
    tree = kdtree.KDTree(len(source.data.vertices))
    for index, vertex in enumerate(source.data.vertices):
        tree.insert(source.matrix_world @ vertex.co, index)
    tree.balance()
    found = [tree.find(imported.matrix_world @ v.co) for v in imported.data.vertices]
    assert max(distance for _, _, distance in found) < 1e-5, "an imported vertex is off the mesh"
    return np.array([index for _, index, _ in found])


def output_world(source):
    return t.evaluated_positions(source.pointanim.output)


class BlenderMadeCharacter(t.unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.addon = t.enable_addon()
        t.empty_scene()
        cls.source, cls.armature = skinned_cylinder()
        cls.name = cls.source.name
        assert bpy.ops.pointanim.add_layer() == {"FINISHED"}
        # The time layer: strokes at the half bend and at the full bend.
        for frame, press, release in ((10, (480, 262), (492, 250)), (20, (480, 250), (468, 240))):
            session = stroke_session(t.work(f"tube_{frame}.json"), frame, press, release)
            assert bpy.ops.pointanim.replay_session(filepath=session) == {"FINISHED"}
        # A pose layer on top, driven by the lower bone, keyed at the full bend.
        assert bpy.ops.pointanim.stack_add(name="bend fix") == {"FINISHED"}
        assert bpy.ops.pointanim.set_drivers(bones="lower") == {"FINISHED"}
        session = stroke_session(t.work("tube_pose.json"), 20, (480, 280), (470, 292))
        assert bpy.ops.pointanim.replay_session(filepath=session) == {"FINISHED"}
        cls.state = cls.addon.layers.runtime(cls.source)
        cls.out = t.work("tube.glb")
        if os.path.exists(cls.out):
            os.remove(cls.out)
        cls.result = bpy.ops.pointanim.export_gltf(filepath=cls.out, source_path="")
        # What the add-on shows at every frame (Blender world).
        scene = bpy.context.scene
        cls.shown = {}
        for frame in range(FRAMES[0], FRAMES[1] + 1):
            scene.frame_set(frame)
            cls.shown[frame] = output_world(cls.source)

    def test_the_layers_have_keys_and_move_the_tube(self):
        layer = self.state.layer
        self.assertEqual(layer.stack_count(), 2)
        self.assertEqual(layer.stack_drivers(1), ["lower"])
        rest = np.array([v.co[:] for v in self.source.data.vertices])
        bpy.context.scene.frame_set(FRAMES[1])
        moved = np.linalg.norm(output_world(self.source) - t.skinned_positions(self.source), axis=1)
        self.assertGreater(float(moved.max()), 0.05, "the strokes moved nothing")
        self.assertGreater(len(rest), 500)

    def test_blenders_exporter_split_the_vertices(self):
        self.assertEqual(self.result, {"FINISHED"})
        document, _ = self.addon.gltf_export.read_glb(self.out)
        primitive = document["meshes"][0]["primitives"][0]
        count = document["accessors"][primitive["attributes"]["POSITION"]]["count"]
        # Flat shading splits the vertices at the faces' normals (2.5 copies per vertex here).
        self.assertGreater(count, 2 * len(self.source.data.vertices))
        self.assertTrue(document["meshes"][0]["extras"]["targetNames"])

    def test_blenders_importer_plays_what_the_addon_shows(self):
        report = self.export_report()
        scene = bpy.context.scene
        kept = set(bpy.data.objects)
        imported = t.import_gltf(self.out)
        try:
            self.assertIsNotNone(imported.data.shape_keys, "the importer made no shape keys")
            self.assertIsNotNone(imported.data.shape_keys.animation_data)
            copy_of = rest_map(imported, bpy.data.objects[self.name])
            self.assertEqual(len(set(copy_of.tolist())), len(self.source.data.vertices))
            worst, where = 0.0, None
            for frame in range(FRAMES[0], FRAMES[1] + 1):
                scene.frame_set(frame)
                played = t.evaluated_positions(imported)
                distance = np.linalg.norm(played - self.shown[frame][copy_of], axis=1)
                if distance.max() > worst:
                    worst, where = float(distance.max()), (frame, int(distance.argmax()))
            print(
                f"Blender-made tube, Blender's importer against the add-on's output: largest "
                f"distance {worst:.3g} at {where} (tolerance {report.tolerance:.3g}, "
                f"{report.key_targets} + {report.residual_targets} targets)"
            )
            self.assertLess(worst, report.tolerance + 1e-5)
            # The layers are there to be matched: unfixed, the file is far from the output.
            scene.frame_set(FRAMES[1])
            skinned = t.skinned_positions(bpy.data.objects[self.name])
            self.assertGreater(
                float(np.linalg.norm(skinned - self.shown[FRAMES[1]], axis=1).max()),
                20 * report.tolerance,
            )
        finally:
            for o in set(bpy.data.objects) - kept:
                bpy.data.objects.remove(o)

    def export_report(self):
        """The plugin's report of the same export (the operator reports only a line)."""
        source = bpy.data.objects[self.name]
        again = t.work("tube_again.glb")
        report, _ = self.addon.gltf_export.export_gltf(bpy.context, source, "", again, -1.0)
        with open(self.out, "rb") as ours, open(again, "rb") as other:
            self.assertEqual(ours.read(), other.read(), "two exports of one stack differ")
        return report

    def test_the_source_stays_hidden_and_the_selection_is_kept(self):
        source = bpy.data.objects[self.name]
        output = source.pointanim.output
        for o in bpy.context.view_layer.objects:
            o.select_set(o is output)
        bpy.context.view_layer.objects.active = output
        hidden = (source.hide_viewport, source.hide_get())
        self.assertEqual(
            bpy.ops.pointanim.export_gltf(filepath=t.work("tube_kept.glb"), source_path=""),
            {"FINISHED"},
        )
        self.assertEqual((source.hide_viewport, source.hide_get()), hidden)
        self.assertEqual([o for o in bpy.context.view_layer.objects if o.select_get()], [output])
        self.assertIs(bpy.context.view_layer.objects.active, output)


class AmbiguousVertexMap(t.unittest.TestCase):
    def test_coincident_vertices_the_skin_cannot_tell_apart_are_refused(self):
        addon = t.enable_addon()
        t.empty_scene()
        source, armature = skinned_cylinder()
        # Two unwelded quads of the tube: their corners get copies at the same rest positions
        # and the same bone weights; a group that is no bone (glTF has no place for it) keeps
        # them apart in the layer's weld keys, so the copies cannot be told apart.
        mesh = source.data
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.select_all(action="DESELECT")
        bpy.ops.object.mode_set(mode="OBJECT")
        mesh.polygons[5].select = True
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.split()
        bpy.ops.object.mode_set(mode="OBJECT")
        apart = source.vertex_groups.new(name="not a bone")
        apart.add([v.index for v in mesh.vertices if v.select], 1.0, "REPLACE")
        split = [v.index for v in mesh.vertices if v.select]
        self.assertEqual(len(split), 4)
        assert bpy.ops.pointanim.add_layer() == {"FINISHED"}
        out = t.work("ambiguous.glb")
        if os.path.exists(out):
            os.remove(out)
        with self.assertRaises(RuntimeError) as caught:
            bpy.ops.pointanim.export_gltf(filepath=out, source_path="")
        message = str(caught.exception)
        print(message)
        self.assertIn("cannot be told apart", message)
        self.assertIn("mesh vertices", message)
        self.assertIn(str(split[0]), message)
        self.assertNotIn("Traceback", message)
        self.assertFalse(os.path.exists(out))


class PoseLayerFromTheSourceGltf(t.unittest.TestCase):
    """arm_poses imported, its pose layer made in Blender from elbow_pose_fix.json keyed in
    `bend`, exported from the source glTF: Blender's importer plays each clip as the host's
    `pointanim bake --animation` of the add-on's stack."""

    def test_every_clip_plays_as_the_hosts_bake(self):
        addon, source = t.layered_scene(POSE_SCENE)
        play_clip("bend")
        result = bpy.ops.pointanim.replay_session(filepath=POSE_SESSION, reset=True)
        self.assertEqual(result, {"FINISHED"})
        state = addon.layers.runtime(source)
        self.assertEqual(state.layer.stack_drivers(1), ["forearm"])
        stack = t.work("arm_poses.stack")
        state.layer.save_file(stack)
        out = t.work("arm_poses.glb")
        self.assertEqual(
            bpy.ops.pointanim.export_gltf(filepath=out, source_path=POSE_SCENE), {"FINISHED"}
        )
        report, _ = state.layer.export_gltf(POSE_SCENE, t.work("arm_poses_report.glb"), t.FPS)
        t.empty_scene()
        imported = t.import_gltf(out)
        for clip in ("bend", "unbend", "hold"):
            baked = t.work(f"arm_poses.{clip}.pc2")
            done = t.host("--quiet", "bake", POSE_SCENE, stack, "--animation", clip, "--pc2", baked)
            self.assertEqual(done.returncode, 0, done.stderr)
            _, bake_xyz = t.read_pc2(baked)
            play_clip(clip)
            worst = t.largest_distance_to_bake(imported, bake_xyz)
            print(
                f"arm_poses {clip}: Blender's importer against bake, largest distance "
                f"{worst:.3g} (tolerance {report.tolerance:.3g})"
            )
            self.assertLess(worst, report.tolerance + 1e-5, clip)


def play_clip(animation):
    """Makes the glTF importer's action of `animation` the armature's, its shape-key action
    the mesh's (the host's --animation)."""
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    actions = [a for a in bpy.data.actions if a.name.startswith(animation + "_")]
    bones = [a for a in actions if any(c.data_path.startswith("pose.bones") for c in a.fcurves)]
    assert len(bones) == 1, f"no single action for '{animation}': {list(bpy.data.actions)}"
    for bone in armature.pose.bones:
        bone.location, bone.scale = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
        bone.rotation_quaternion = (1.0, 0.0, 0.0, 0.0)
    armature.animation_data.action = bones[0]
    for obj in bpy.data.objects:
        keys = obj.data.shape_keys if obj.type == "MESH" else None
        if keys is not None and keys.animation_data is not None:
            weights = [a for a in actions if a not in bones]
            if weights:
                keys.animation_data.action = weights[0]


t.run()
