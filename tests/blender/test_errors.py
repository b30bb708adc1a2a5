# SPDX-License-Identifier: MIT
"""Problems reach the user as one clear message in Blender's report (a script sees it as the
RuntimeError of the operator call), never as a Python traceback."""

import io
import json
import os
import sys
from contextlib import redirect_stderr

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402


def operator_error(call):
    """The report of an operator that must fail, and what it printed on stderr."""
    captured = io.StringIO()
    with redirect_stderr(captured):
        try:
            call()
        except RuntimeError as error:
            return str(error), captured.getvalue()
    raise AssertionError("the operator did not fail")


class ClearMessages(t.unittest.TestCase):
    def setUp(self):
        self.addon = t.enable_addon()
        t.empty_scene()
        self.source = t.import_gltf(t.ARM_SCENE)
        self.name = self.source.name

    def tearDown(self):
        bpy.context.preferences.addons["pointanim"].preferences.plugin_path = t.OPTIONS.plugin

    def assert_clear(self, message, stderr, *parts):
        for part in parts:
            self.assertIn(part, message)
        self.assertNotIn("Traceback", message)
        self.assertNotIn("Traceback", stderr)

    def test_missing_plugin(self):
        missing = t.work("no/such/libpointanim.so")
        bpy.context.preferences.addons["pointanim"].preferences.plugin_path = missing
        message, stderr = operator_error(bpy.ops.pointanim.add_layer)
        self.assert_clear(message, stderr, missing, "does not exist", "Preferences")
        self.assertFalse(self.addon.layers.has_layer(self.source))

    def test_wrong_plugin(self):
        not_a_library = t.work("not_a_library.so")
        with open(not_a_library, "w", encoding="utf-8") as file:
            file.write("this is not an ELF file\n")
        bpy.context.preferences.addons["pointanim"].preferences.plugin_path = not_a_library
        message, stderr = operator_error(bpy.ops.pointanim.add_layer)
        self.assert_clear(message, stderr, not_a_library, "cannot be loaded", "Preferences")

    def test_a_library_that_is_not_the_plugin(self):
        import ctypes.util

        libm = ctypes.util.find_library("m")  # a real shared library without the ABI
        path = next(
            (
                p
                for p in ("/lib/x86_64-linux-gnu/" + libm, "/usr/lib/x86_64-linux-gnu/" + libm)
                if os.path.exists(p)
            ),
            None,
        )
        if path is None:
            self.skipTest("no libm path")
        bpy.context.preferences.addons["pointanim"].preferences.plugin_path = path
        message, stderr = operator_error(bpy.ops.pointanim.add_layer)
        self.assert_clear(
            message, stderr, path, "is not a Point Animation plugin", "pa_abi_version"
        )

    def test_missing_plugin_after_reopen_keeps_the_file_usable(self):
        bpy.ops.pointanim.add_layer()
        path = t.work("with_layer.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        bpy.context.preferences.addons["pointanim"].preferences.plugin_path = t.work("gone.so")
        captured = io.StringIO()
        with redirect_stderr(captured):
            bpy.ops.wm.open_mainfile(filepath=path)
            bpy.context.scene.frame_set(10)  # handlers report, never raise
        self.assertNotIn("Traceback", captured.getvalue())
        source = bpy.data.objects[self.name]
        self.assertIn("gone.so", self.addon.layers.error_of(source))
        message, stderr = operator_error(
            lambda: bpy.ops.pointanim.bake_pc2(filepath=t.work("x.pc2"))
        )
        self.assert_clear(message, stderr, "gone.so")
        self.assertFalse(os.path.exists(t.work("x.pc2")))

    def write_session(self, name, events, **top):
        document = {
            "format": "pointanim-session",
            "version": 1,
            "viewport": {"width": 100, "height": 80},
        }
        document.update(top)
        document["events"] = events
        path = t.work(name)
        with open(path, "w", encoding="utf-8") as file:
            file.write(json.dumps(document))
        return path

    def replay_error(self, path):
        if not self.addon.layers.has_layer(self.source):
            bpy.ops.pointanim.add_layer()
        return operator_error(lambda: bpy.ops.pointanim.replay_session(filepath=path))

    def test_malformed_sessions_name_the_file_and_event(self):
        camera = {
            "type": "camera",
            "eye": [0, 0, 5],
            "target": [0, 0, 0],
            "up": [0, 1, 0],
            "fov_y_deg": 40,
        }
        tool = {"type": "tool", "name": "move", "radius": 0.2}
        cases = [
            (
                "press_first.json",
                [{"type": "press", "x": 1, "y": 2}],
                "event 0",
                "before any 'camera'",
            ),
            (
                "no_tool.json",
                [camera, {"type": "press", "x": 1, "y": 2}],
                "event 1",
                "before any 'tool'",
            ),
            (
                "double_press.json",
                [
                    camera,
                    tool,
                    {"type": "press", "x": 1, "y": 2},
                    {"type": "press", "x": 1, "y": 2},
                ],
                "event 3",
                "inside a stroke",
            ),
            (
                "lonely_drag.json",
                [camera, {"type": "drag", "x": 1, "y": 2}],
                "event 1",
                "without a 'press'",
            ),
            (
                "unknown.json",
                [camera, {"type": "teleport"}],
                "event 1",
                "unknown event type 'teleport'",
            ),
            ("fov.json", [dict(camera, fov_y_deg=180)], "event 0", "fov_y_deg"),
            ("bad_tool.json", [dict(tool, name="hammer")], "event 0", "unknown tool 'hammer'"),
            ("radius.json", [dict(tool, radius=0)], "event 0", "'radius' must be > 0"),
            (
                "misspelled.json",
                [camera, dict(tool, strenght=0.5)],
                "event 1",
                "unknown field 'strenght' in 'tool'",
            ),
            (
                "undo_field.json",
                [camera, {"type": "undo", "comment": "x"}],
                "event 1",
                "unknown field 'comment' in 'undo'",
            ),
            (
                "open_stroke.json",
                [camera, tool, {"type": "press", "x": 1, "y": 2}],
                "",
                "ends inside a stroke",
            ),
        ]
        for name, events, where, what in cases:
            with self.subTest(name):
                path = self.write_session(name, events)
                message, stderr = self.replay_error(path)
                self.assert_clear(message, stderr, path, where, what)

    def test_malformed_stack_events_name_the_event(self):
        """layers-and-poses.md's new events: each bad form is refused naming the event, and the
        replay changes nothing."""
        layer = {"type": "layer", "name": "fix"}
        cases = [
            ("layer_empty.json", [{"type": "layer", "name": ""}], "event 0", "non-empty string"),
            ("layer_number.json", [{"type": "layer", "name": 3}], "event 0", "non-empty string"),
            ("layer_none.json", [{"type": "layer"}], "event 0", "'layer' needs 'name'"),
            (
                "weight_inf.json",
                [layer, {"type": "weight", "frame": 3, "value": 1e400}],
                "event 1",
                "not finite",
            ),
            (
                "weight_frame.json",
                [layer, {"type": "weight", "frame": 1.5, "value": 1}],
                "event 1",
                "'frame' must be an integer",
            ),
            (
                "missing_weight.json",
                [layer, {"type": "delete_weight", "frame": 4}],
                "event 1",
                "no weight key at frame 4 on layer 'fix'",
            ),
            ("mute.json", [{"type": "mute", "value": 1}], "event 0", "true or false"),
            ("solo.json", [{"type": "solo"}], "event 0", "'solo' needs 'value'"),
            (
                "drivers_empty.json",
                [{"type": "drivers", "joints": []}],
                "event 0",
                "'joints' must be a non-empty list of joint names",
            ),
            (
                "drivers_number.json",
                [{"type": "drivers", "joints": ["forearm", 3]}],
                "event 0",
                "'joints' entry 1 must be a non-empty joint name",
            ),
            (
                "drivers_not_a_bone.json",
                [layer, {"type": "drivers", "joints": ["hand"]}],
                "event 1 (drivers)",
                "'hand' is not a bone of the armature",
            ),
            (
                "pose_radius_zero.json",
                [{"type": "pose_radius", "value": 0}],
                "event 0",
                "'value' must be a radius > 0",
            ),
            (
                "pose_radius_time_layer.json",
                [{"type": "pose_radius", "value": 0.5}],
                "event 0 (pose_radius)",
                "time-driven",
            ),
            (
                "layer_in_stroke.json",
                [
                    {
                        "type": "camera",
                        "eye": [0, 0, 5],
                        "target": [0, 0, 0],
                        "up": [0, 1, 0],
                        "fov_y_deg": 40,
                    },
                    {"type": "tool", "name": "mask", "radius": 0.2},
                    {"type": "press", "x": 1, "y": 2},
                    layer,
                ],
                "event 3",
                "'layer' inside a stroke",
            ),
        ]
        for name, events, where, what in cases:
            with self.subTest(name):
                path = self.write_session(name, events)
                message, stderr = self.replay_error(path)
                self.assert_clear(message, stderr, path, where, what)
                names = self.addon.layers.runtime(self.source).layer.stack_names()
                self.assertEqual(names, ["Layer 1"])

    def test_drivers_after_the_layers_first_key(self):
        """As the plugin refuses it: a layer's drivers come before its first key."""
        with open(t.ARM_SESSION, encoding="utf-8") as file:
            document = json.load(file)  # two keys on Layer 1
        events = document["events"] + [{"type": "drivers", "joints": ["forearm"]}]
        path = self.write_session("drivers_after_keys.json", events, viewport=document["viewport"])
        message, stderr = self.replay_error(path)
        self.assert_clear(
            message,
            stderr,
            path,
            f"event {len(events) - 1} (drivers)",
            "layer 'Layer 1' has 2 keys: its drivers must be chosen before its first key",
        )
        self.assertEqual(self.addon.layers.runtime(self.source).layer.keys(), [])

    def test_non_finite_numbers_and_wrong_headers(self):
        path = t.work("nan.json")
        with open(path, "w", encoding="utf-8") as file:
            file.write(
                '{"format": "pointanim-session", "version": 1,'
                ' "viewport": {"width": 10, "height": 10},'
                ' "events": [{"type": "frame", "frame": 1}, {"type": "press", "x": NaN, "y": 0}]}'
            )
        message, stderr = self.replay_error(path)
        self.assert_clear(message, stderr, path, "event 1", "not finite")
        for name, top, what in (
            ("format.json", {"format": "something-else"}, "'format'"),
            ("version.json", {"version": 2}, "version 2"),
            ("viewport.json", {"viewport": {"width": 0, "height": 10}}, "viewport 'width'"),
        ):
            with self.subTest(name):
                message, stderr = self.replay_error(self.write_session(name, [], **top))
                self.assert_clear(message, stderr, what)

    def test_a_damaged_stored_layer(self):
        bpy.ops.pointanim.add_layer()
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        text = self.source.pointanim.layer_text
        text.from_string(text.as_string()[: len(text.as_string()) // 2])  # cut in half
        bpy.ops.ed.undo_push(message="damaged")
        bpy.ops.ed.undo_push(message="again")
        bpy.ops.ed.undo()  # undo reloads the runtime layers from their texts
        source = bpy.data.objects[self.name]
        text_name = source.pointanim.layer_text.name
        self.assertIn(f"the layer stored in text '{text_name}'", self.addon.layers.error_of(source))
        message, stderr = operator_error(lambda: bpy.ops.pointanim.delete_key(frame=12))
        self.assert_clear(message, stderr, f"'{self.name}' cannot be loaded")

    def test_a_modifier_stack_that_changes_the_vertex_count(self):
        self.source.modifiers.new("subdivide", "SUBSURF")
        message, stderr = operator_error(bpy.ops.pointanim.add_layer)
        self.assert_clear(message, stderr, "change its vertex count", "output object")
        self.assertFalse(self.addon.layers.has_layer(self.source))
        self.assertEqual(len(bpy.data.texts), 0)

    def test_deleting_a_missing_key(self):
        bpy.ops.pointanim.add_layer()
        message, stderr = operator_error(lambda: bpy.ops.pointanim.delete_key(frame=7))
        self.assert_clear(message, stderr, "no key at frame 7")

    def test_failed_replay_changes_nothing(self):
        bpy.ops.pointanim.add_layer()
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        keys = self.addon.layers.runtime(self.source).layer.keys()
        with open(t.ARM_SESSION, encoding="utf-8") as file:
            document = json.load(file)
        document["events"].append({"type": "delete_key", "frame": 3})  # fails at the end
        path = t.work("fails_late.json")
        with open(path, "w", encoding="utf-8") as file:
            json.dump(document, file)
        message, stderr = operator_error(lambda: bpy.ops.pointanim.replay_session(filepath=path))
        self.assert_clear(
            message, stderr, f"event {len(document['events']) - 1}", "no key at frame 3"
        )
        self.assertEqual(self.addon.layers.runtime(self.source).layer.keys(), keys)

    def test_operators_without_a_layer(self):
        message, stderr = operator_error(
            lambda: bpy.ops.pointanim.record_session(filepath=t.work("r.json"))
        )
        self.assertNotIn("Traceback", stderr)
        self.assertIn("context is incorrect", message)  # poll: no layer on the active object


t.run()
