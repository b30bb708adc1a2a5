# SPDX-License-Identifier: MIT
"""The panel, the tool's settings and the preferences draw without errors in every state
(no mesh, a mesh without layer, a layer with keys, a missing plugin), and show what they
should: background Blender never draws, so their draw() runs here on a layout that records
the calls."""

import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402


class RecordingLayout:
    """Stands in for bpy.types.UILayout: records labels, properties and operators."""

    def __init__(self, log):
        self.log = log
        self.alert = False

    def _child(self, *args, **kwargs):
        return RecordingLayout(self.log)

    row = column = box = split = _child

    def label(self, text="", icon="NONE"):
        self.log.append(("label", text, icon))

    def prop(self, data, name, **kwargs):
        getattr(data, name)  # the property must exist and read
        self.log.append(("prop", name))

    def operator(self, idname, **kwargs):
        category, name = idname.split(".")
        self.assertable = getattr(getattr(bpy.ops, category), name)  # must be registered
        self.log.append(("operator", idname, kwargs.get("text", "")))
        return _OperatorProperties()


class _OperatorProperties:
    pass


def draw_panel(context):
    log = []
    panel = bpy.types.VIEW3D_PT_pointanim
    panel.draw(
        type(
            "FakePanel", (), {"layout": RecordingLayout(log), "_error": staticmethod(panel._error)}
        )(),
        context,
    )
    return log


class Drawing(t.unittest.TestCase):
    def setUp(self):
        self.addon = t.enable_addon()
        t.empty_scene()

    def tearDown(self):
        bpy.context.preferences.addons["pointanim"].preferences.plugin_path = t.OPTIONS.plugin

    def test_no_mesh_selected(self):
        log = draw_panel(bpy.context)
        self.assertIn(("label", "Select a mesh object", "INFO"), log)

    def test_mesh_without_layer_offers_add(self):
        t.import_gltf(t.ARM_SCENE)
        log = draw_panel(bpy.context)
        self.assertIn(("operator", "pointanim.add_layer", ""), log)

    def test_layer_with_keys(self):
        source = t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        bpy.context.scene.frame_set(48)
        log = draw_panel(bpy.context)
        labels = [entry[1] for entry in log if entry[0] == "label"]
        self.assertIn("Keys (2)", labels)
        jumps = [entry[2] for entry in log if entry[:2] == ("operator", "pointanim.jump_to_key")]
        self.assertEqual(jumps, ["Frame 12", "Frame 48"])
        keys = self.addon.layers.runtime(source).layer.keys()
        for frame, count in keys:
            self.assertIn(f"{count} vertices", labels)
        props = [entry[1] for entry in log if entry[0] == "prop"]
        self.assertEqual(props, ["interpolation", "relax_iterations", "relax_strength"])
        for idname in (
            "pointanim.bake_pc2",
            "pointanim.record_session",
            "pointanim.replay_session",
        ):
            self.assertIn(idname, [entry[1] for entry in log if entry[0] == "operator"])

    def test_a_shown_bake_is_stated_with_one_button_back_to_live(self):
        import types

        source = t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        output = source.pointanim.output
        path = t.work("panel_bake.pc2")
        bpy.ops.pointanim.bake_pc2(filepath=path, frame_start=4, frame_end=40)
        log = draw_panel(bpy.context)
        labels = [entry[1] for entry in log if entry[0] == "label"]
        self.assertIn("Showing the bake, not live edits", labels)
        text = " ".join(labels)
        self.assertIn("panel_bake.pc2, frames 4\u201340, in the viewport and in renders", text)
        self.assertEqual(
            [e for e in log if e[:2] == ("operator", "pointanim.show_live")],
            [("operator", "pointanim.show_live", "")],
        )
        # Off in the viewport only: renders still show it, and the panel says so.
        modifier = output.modifiers[self.addon.bake.CACHE_MODIFIER_NAME]
        modifier.show_viewport = False
        text = " ".join(e[1] for e in draw_panel(bpy.context) if e[0] == "label")
        self.assertIn("in renders only", text)
        modifier.show_viewport = True

        # A replay while the bake shows says so.
        reports = []
        fake = types.SimpleNamespace(
            filepath=t.ARM_SESSION,
            reset=True,
            report=lambda kinds, message: reports.append((kinds, message)),
        )
        result = self.addon.operators.POINTANIM_OT_replay_session.execute(fake, bpy.context)
        self.assertEqual(result, {"FINISHED"})
        warnings = [m for kinds, m in reports if kinds == {"WARNING"}]
        self.assertEqual(len(warnings), 1, reports)
        self.assertIn("the replay changed the layer", warnings[0])
        self.assertIn("panel_bake.pc2", warnings[0])

        # One button: back to live, in the viewport and in renders.
        self.assertEqual(bpy.ops.pointanim.show_live(), {"FINISHED"})
        self.assertFalse(modifier.show_viewport or modifier.show_render)
        labels = [e[1] for e in draw_panel(bpy.context) if e[0] == "label"]
        self.assertNotIn("Showing the bake, not live edits", labels)
        self.assertFalse(bpy.types.POINTANIM_OT_show_live.poll(bpy.context))
        reports.clear()
        self.addon.operators.POINTANIM_OT_replay_session.execute(fake, bpy.context)
        self.assertEqual([m for kinds, m in reports if kinds == {"WARNING"}], [])

    def test_missing_plugin_is_shown_in_the_panel(self):
        t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        self.addon.layers.drop_all()
        bpy.context.preferences.addons["pointanim"].preferences.plugin_path = t.work("missing.so")
        log = draw_panel(bpy.context)
        errors = [entry for entry in log if entry[0] == "label" and entry[2] == "ERROR"]
        self.assertEqual(len(errors), 1)
        text = " ".join(entry[1] for entry in log if entry[0] == "label")
        self.assertIn("missing.so", text.replace(" ", ""))

    def test_changed_topology_offers_the_transfer(self):
        source = t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        import bmesh

        bm = bmesh.new()
        bm.from_mesh(source.data)
        bm.verts.ensure_lookup_table()
        bmesh.ops.delete(bm, geom=[bm.verts[0]], context="VERTS")
        bm.to_mesh(source.data)
        bm.free()
        self.addon.layers.drop_all()
        log = draw_panel(bpy.context)
        operators = [entry[1] for entry in log if entry[0] == "operator"]
        self.assertIn("pointanim.transfer_layer", operators)
        text = " ".join(entry[1] for entry in log if entry[0] == "label")
        self.assertIn("changed topology", text)

    def test_tool_settings_and_preferences(self):
        log = []
        self.addon.sculpt.POINTANIM_TL_sculpt.draw_settings(bpy.context, RecordingLayout(log), None)
        self.assertEqual([e[1] for e in log], ["tool", "radius", "strength", "falloff"])
        log = []
        preferences = bpy.context.preferences.addons["pointanim"].preferences
        type(preferences).draw(
            type("FakePrefs", (), {"layout": RecordingLayout(log), "plugin_path": ""})(),
            bpy.context,
        )
        loaded = [e for e in log if e[0] == "label" and e[2] == "CHECKMARK"]
        self.assertEqual(len(loaded), 1)
        self.assertIn(t.OPTIONS.plugin, loaded[0][1])

    def test_tool_is_registered_for_object_mode(self):
        from bl_ui.space_toolsystem_common import ToolSelectPanelHelper

        cls = ToolSelectPanelHelper._tool_class_from_space_type("VIEW_3D")

        def idnames(items):
            for item in items:
                if hasattr(item, "idname"):  # a ToolDef (itself a named tuple)
                    yield item.idname
                elif callable(item):  # a generator of tools for the context
                    yield from idnames(item(bpy.context))
                elif isinstance(item, tuple):  # a group of tools
                    yield from idnames(item)

        self.assertIn("pointanim.sculpt_tool", list(idnames(cls._tools["OBJECT"])))


t.run()
