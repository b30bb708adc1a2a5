# SPDX-License-Identifier: MIT
"""The panel, the tool's settings and the preferences draw without errors in every state
(no mesh, a mesh without layer, a layer with keys, a missing plugin), and show what they
should: background Blender never draws, so their draw() runs here on a layout that records
the calls."""

import json
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402


# The 3D view's sidebar at its default width: 220 pixels at resolution scale 1 (Blender 3.4's
# UI_SIDEBAR_PANEL_WIDTH; test_ui_modal measures it in a real window), less its column of
# category tabs (one UI unit) and a panel's margins on both sides. A box takes a margin on each
# side, an icon one UI unit; a text needs a margin inside its button. Blender sizes a row's
# items by their estimated widths (text, icon and a UI unit and a half) and shrinks them all
# alike when they do not fit: a text is cut when its share is less than it needs. With these
# numbers the old key rows are cut as the issue saw them ("Frame… 1167 verti…").
SIDEBAR = 220
TABS = 20
PANEL_MARGIN = 2 * 14
BOX_MARGIN = 2 * 6
ICON = 20
TEXT_MARGIN = 10
ESTIMATE_MARGIN = 30
SIDEBAR_CONTENT = SIDEBAR - TABS - PANEL_MARGIN


class RecordingLayout:
    """Stands in for bpy.types.UILayout: records labels, properties and operators, in order
    (`log`) and as the tree of rows, columns and boxes they were drawn in (`items`)."""

    def __init__(self, log, kind="column"):
        self.log = log
        self.kind = kind
        self.items = []
        self.alert = False
        self.use_property_split = False

    def _child(self, kind):
        child = RecordingLayout(self.log, kind)
        self.items.append(child)
        return child

    def row(self, **kwargs):
        return self._child("row")

    def column(self, **kwargs):
        return self._child("column")

    def box(self):
        return self._child("box")

    split = row

    def separator(self, **kwargs):
        pass

    def template_list(
        self, listtype, list_id, dataptr, propname, active_dataptr, active_propname, **kwargs
    ):
        """Draws the list as Blender would: each item through the registered UIList's
        draw_item, in its filter_items order (logged as ("list", ...), then the items)."""
        ui_list = getattr(bpy.types, listtype)  # must be registered; its methods, unbound
        items = getattr(dataptr, propname)
        active = getattr(active_dataptr, active_propname)
        self.log.append(("list", listtype, propname, active_propname, active))
        _, order = ui_list.filter_items(None, bpy.context, dataptr, propname)
        order = order or list(range(len(items)))
        rows = [None] * len(items)
        for index, place in enumerate(order):  # neworder: the place each item is drawn at
            rows[place] = index
        listed = self._child("box")
        for index in rows:
            ui_list.draw_item(
                None,
                bpy.context,
                listed._child("row"),
                dataptr,
                items[index],
                0,
                active_dataptr,
                active_propname,
                index,
            )

    def label(self, text="", icon="NONE"):
        self.log.append(("label", text, icon))
        self.items.append((text, icon))

    def prop(self, data, name, text=None, **kwargs):
        value = getattr(data, name)  # the property must exist and read
        self.log.append(("prop", name, value))
        rna = getattr(data, "bl_rna", None)
        if rna is None:  # a stand-in object (the tests' fakes)
            self.items.append((text or name, kwargs.get("icon", "NONE")))
            return
        if text is None:
            text = rna.properties[name].name
        if isinstance(value, (int, float)) and not isinstance(value, bool) and text:
            text = f"{text}: {value:.3f}" if isinstance(value, float) else f"{text}: {value}"
        elif isinstance(value, str) and not text:
            prop = rna.properties[name]
            if prop.type == "ENUM":
                text = prop.enum_items[value].name if value else ""
        self.items.append((text, kwargs.get("icon", "NONE")))

    def operator(self, idname, text=None, icon="NONE", **kwargs):
        category, name = idname.split(".")
        getattr(getattr(bpy.ops, category), name)  # must be registered
        self.log.append(("operator", idname, text or ""))
        if text is None:
            text = getattr(bpy.types, f"{category.upper()}_OT_{name}").bl_label
        self.items.append((text, icon))
        return _OperatorProperties()


class _OperatorProperties:
    pass


def text_width(text):
    import blf

    blf.size(0, 11)  # the UI's widget text (11 points at scale 1)
    return blf.dimensions(0, text)[0]


def _needed(text, icon):
    return text_width(text) + (ICON if icon not in ("NONE", "") else 0) + TEXT_MARGIN


def _estimate(item):
    """Blender's estimate of a row item's width (a nested layout: its widest text's)."""
    if isinstance(item, RecordingLayout):
        widths = [_estimate(i) for i in item.items]
        return (sum(widths) if item.kind == "row" else max(widths, default=0)) + (
            BOX_MARGIN if item.kind == "box" else 0
        )
    text, icon = item
    if not text:
        return ICON
    return _needed(text, icon) - TEXT_MARGIN + ESTIMATE_MARGIN


def cut_texts(layout, width=SIDEBAR_CONTENT):
    """[(text, width needed, width it gets)] of every label and button that is cut when
    `layout` is `width` pixels wide."""
    if layout.kind == "box":
        width -= BOX_MARGIN
    if layout.kind == "row":
        estimates = [_estimate(i) for i in layout.items]
        scale = min(1.0, width / max(sum(estimates), 1))
        shares = [e * scale for e in estimates]
    else:
        shares = [width] * len(layout.items)
    cut = []
    for item, available in zip(layout.items, shares):
        if isinstance(item, RecordingLayout):
            cut += cut_texts(item, available)
        elif item[0] and _needed(*item) > available:
            cut.append((item[0], round(_needed(*item)), round(available)))
    return cut


def panel_texts(context):
    """Every text of the panel's layout tree (labels, properties, operator buttons)."""

    def texts(layout):
        for item in layout.items:
            if isinstance(item, RecordingLayout):
                yield from texts(item)
            else:
                yield item[0]

    return list(texts(panel_layout(context)))


def draw_panel(context, layout=None):
    log = []
    layout = layout if layout is not None else RecordingLayout(log)
    layout.log = log
    panel = bpy.types.VIEW3D_PT_pointanim
    members = {"layout": layout}
    for name, member in vars(panel).items():  # its helpers (_error, _stack, ...)
        if isinstance(member, staticmethod):
            members[name] = member
    panel.draw(type("FakePanel", (), members)(), context)
    return log


def panel_layout(context):
    layout = RecordingLayout([])
    draw_panel(context, layout)
    return layout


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
        self.assertEqual(jumps, ["12", "48"])
        self.assertIn("Frame", labels)
        self.assertIn("Vertices", labels)
        keys = self.addon.layers.runtime(source).layer.keys()
        for frame, count in keys:
            self.assertIn(str(count), labels)
        props = [entry[1] for entry in log if entry[0] == "prop"]
        self.assertEqual(
            props,
            # the layer list's one row, then the current layer's weight, its mask display
            # and settings
            [
                "name",
                "mute",
                "solo",
                "weight",
                "show_mask",
                "interpolation",
                "relax_iterations",
                "relax_strength",
                "onion_skin",
            ],
        )
        source.pointanim.onion_skin = True  # its count and step appear while it is on
        props = [entry[1] for entry in draw_panel(bpy.context) if entry[0] == "prop"]
        self.assertEqual(props[-3:], ["onion_skin", "onion_count", "onion_step"])
        for idname in (
            "pointanim.bake_pc2",
            "pointanim.record_session",
            "pointanim.replay_session",
        ):
            self.assertIn(idname, [entry[1] for entry in log if entry[0] == "operator"])

    def test_the_layer_list_weight_and_mask(self):
        source = t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        bpy.ops.pointanim.stack_add(name="fix")
        bpy.ops.pointanim.stack_add(name="tweak")
        settings = source.pointanim
        settings.stack_index = 1
        bpy.context.scene.frame_set(10)
        settings.weight = 0.5
        bpy.ops.pointanim.key_weight(frame=30, value=1.25)
        settings.stack[2].mute = True
        log = draw_panel(bpy.context)
        self.assertIn(("list", "POINTANIM_UL_stack", "stack", "stack_index", 1), log)
        rows = [e[2] for e in log if e[0] == "prop" and e[1] in ("name", "mute", "solo")]
        # top first: tweak (muted), fix, Layer 1
        self.assertEqual(rows, ["tweak", True, False, "fix", False, False, "Layer 1", False, False])
        # The list's search field filters by name (Blender's flag for the shown items).
        import types

        ui_list = types.SimpleNamespace(filter_name="fi", bitflag_filter_item=1 << 30)
        flags, order = bpy.types.POINTANIM_UL_stack.filter_items(
            ui_list, bpy.context, settings, "stack"
        )
        self.assertEqual([bool(f & (1 << 30)) for f in flags], [False, True, False])
        self.assertEqual(order, [2, 1, 0])
        operators = [e[1] for e in log if e[0] == "operator"]
        for idname in ("pointanim.stack_add", "pointanim.stack_remove", "pointanim.stack_move"):
            self.assertIn(idname, operators)
        self.assertIn(("prop", "weight", 0.5), log)
        # keyed at this frame: the key button deletes it (Blender's keyframe decorator)
        self.assertIn(("operator", "pointanim.delete_weight_key", ""), log)
        labels = [e[1] for e in log if e[0] == "label"]
        self.assertIn("Weight keys (2)", labels)
        self.assertIn("1.25", labels)
        jumps = [e[2] for e in log if e[:2] == ("operator", "pointanim.jump_to_key")]
        self.assertEqual(jumps, ["10", "30"])  # fix's weight keys; fix has no keys
        self.assertIn("Mask: 0 vertices below 1", labels)
        self.assertIn("pointanim.mask_from_vertex_group", operators)
        self.assertIn("pointanim.mask_to_vertex_group", operators)
        self.assertNotIn("pointanim.delete_key", operators)
        bpy.context.scene.frame_set(20)
        log = draw_panel(bpy.context)
        self.assertIn(("prop", "weight", 0.875), log)
        self.assertIn(("operator", "pointanim.key_weight", ""), log)
        # A muted current layer says why edits are ignored.
        settings.stack_index = 2
        text = " ".join(e[1] for e in draw_panel(bpy.context) if e[0] == "label")
        self.assertIn("the current layer 'tweak' is muted", text)
        self.assertFits(bpy.context, "a muted current layer")
        settings.stack_index = 1
        self.assertFits(bpy.context, "three layers, two weight keys")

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
        text = " ".join(labels)
        self.assertIn("Showing the bake, not live edits", text)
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
        self.assertNotIn("Showing the bake,", labels)
        self.assertFalse(bpy.types.POINTANIM_OT_show_live.poll(bpy.context))
        reports.clear()
        self.addon.operators.POINTANIM_OT_replay_session.execute(fake, bpy.context)
        self.assertEqual([m for kinds, m in reports if kinds == {"WARNING"}], [])

    def layered(self, session=t.ARM_SESSION):
        source = t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        if session:
            bpy.ops.pointanim.replay_session(filepath=session)
        return source

    def moved_session(self, frames):
        """elbow_fix.json with its strokes on other frames: {old frame: new frame}."""
        with open(t.ARM_SESSION) as file:
            document = json.load(file)
        for event in document["events"]:
            if event["type"] == "frame":
                event["frame"] = frames[event["frame"]]
        path = t.work("moved_%s.json" % "_".join(map(str, frames.values())))
        with open(path, "w") as file:
            json.dump(document, file)
        return path

    def assertFits(self, context, what):
        cut = cut_texts(panel_layout(context))
        self.assertEqual(cut, [], f"{what}: cut at the sidebar's default width")

    def test_every_text_fits_the_default_sidebar(self):
        self.assertFits(bpy.context, "no mesh")
        source = t.import_gltf(t.ARM_SCENE)
        self.assertFits(bpy.context, "a mesh without layer")
        bpy.ops.pointanim.add_layer()
        self.assertFits(bpy.context, "no keys")
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        bpy.context.scene.frame_set(12)
        self.assertFits(bpy.context, "two keys, one current")
        bpy.ops.pointanim.bake_pc2(filepath=t.work("fits.pc2"), frame_start=0, frame_end=48)
        self.assertFits(bpy.context, "a bake shown")
        bpy.ops.pointanim.show_live()
        source.pointanim.onion_skin = True
        self.assertFits(bpy.context, "onion skin on")
        source.pointanim.relax_iterations = 3
        bpy.ops.pointanim.record_session(filepath=t.work("fits.json"))
        try:
            self.assertFits(bpy.context, "recording, with both warnings")
        finally:
            bpy.ops.pointanim.record_session()
        # The planted check: the old key rows did not fit (the "Frame… 1167 verti…").
        old_row = RecordingLayout([], "row")
        old_row.items = [("Frame 12", "KEYFRAME"), ("1167 vertices", "NONE"), ("", "X")]
        box = RecordingLayout([], "box")
        box.items = [old_row]
        self.assertEqual(len(cut_texts(box)), 2)

    def test_a_pose_layer(self):
        """Its drivers, radius and the pose now; each key with its pose (the angle of each
        driver from rest, as `pointanim info` prints it); all at the sidebar's width."""
        scene = os.path.join(t.OPTIONS.source, "sample_scenes", "arm_poses", "arm_poses.gltf")
        session = os.path.join(os.path.dirname(scene), "sessions", "elbow_pose_fix.json")
        source = t.import_gltf(scene)
        bpy.ops.pointanim.add_layer()
        labels = [e[1] for e in draw_panel(bpy.context) if e[0] == "label"]
        self.assertIn("Drive by Pose", panel_texts(bpy.context))
        self.assertIn("drivers are chosen before its first key", " ".join(labels))
        bend = next(a for a in bpy.data.actions if a.name.startswith("bend_"))
        armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
        armature.animation_data.action = bend
        bpy.ops.pointanim.replay_session(filepath=session)
        bpy.context.scene.frame_set(24)
        log = draw_panel(bpy.context)
        labels = [e[1] for e in log if e[0] == "label"]
        self.assertIn("Pose-driven by forearm", labels)
        self.assertIn("Pose now: 45.0\u00b0", labels)
        self.assertIn(("prop", "pose_radius", source.pointanim.pose_radius), log)
        self.assertAlmostEqual(source.pointanim.pose_radius, 0.6)
        self.assertIn("Pose", labels)  # the keys' header
        self.assertIn("90.0\u00b0", labels)  # the key made at frame 48
        jumps = [e[2] for e in log if e[:2] == ("operator", "pointanim.jump_to_key")]
        self.assertEqual(jumps, ["48"])
        self.assertIn("Change Drivers", panel_texts(bpy.context))
        self.assertFits(bpy.context, "a pose layer with a key")
        # Two drivers on a layer with a long name.
        bpy.ops.pointanim.stack_add(name="a longer name for a pose layer")
        bpy.ops.pointanim.set_drivers(bones="upper,forearm")
        self.assertFits(bpy.context, "a pose layer of two drivers, no keys")
        labels = [e[1] for e in draw_panel(bpy.context) if e[0] == "label"]
        self.assertIn("Pose now: 0.0\u00b0, 45.0\u00b0", labels)

    def test_buttons_stay_put_as_keys_are_added(self):
        def before_keys(context):
            """The panel's items down to the keys' box, as texts (what a click lands on)."""
            items = panel_layout(context).items
            texts = []
            for item in items:
                if isinstance(item, RecordingLayout) and item.kind == "box":
                    first = item.items[0]
                    if isinstance(first, RecordingLayout) and first.items[0][0].startswith("Keys"):
                        return texts
                texts.append(
                    [i[0] for i in item.items if isinstance(i, tuple)]
                    if isinstance(item, RecordingLayout)
                    else item[0]
                )
            raise AssertionError("no keys box")

        self.layered(session=None)
        empty = before_keys(bpy.context)
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        two = before_keys(bpy.context)
        bpy.ops.pointanim.replay_session(filepath=self.moved_session({48: 40, 12: 20}))
        source = self.addon.layers.source_of(bpy.context.active_object)
        self.assertEqual(len(self.addon.layers.runtime(source).layer.keys()), 4)
        four = before_keys(bpy.context)
        self.assertEqual(empty, two)
        self.assertEqual(two, four)
        self.assertIn(
            "Bake to PC2", [text for entry in two if isinstance(entry, list) for text in entry]
        )

    def test_record_warnings_are_readable_in_the_panel(self):
        source = self.layered()
        source.pointanim.relax_iterations = 3
        bpy.ops.pointanim.record_session(filepath=t.work("warned.json"))
        try:
            log = draw_panel(bpy.context)
        finally:
            bpy.ops.pointanim.record_session()
        text = " ".join(e[1] for e in log if e[0] == "label")
        self.assertIn("Recording to warned.json", text)
        self.assertIn("The layer already has 2 key(s): a session replays from an empty layer", text)
        self.assertIn("relax settings are not the defaults", text)
        self.assertEqual(len([e for e in log if e[0] == "label" and e[2] == "ERROR"]), 2)
        # A stack's weight keys and masks are not in a session either.
        bpy.ops.pointanim.stack_add(name="fix")
        bpy.ops.pointanim.key_weight(frame=3, value=0.5)
        state = self.addon.layers.runtime(source)
        state.layer.set_mask(np.zeros(state.vertex_count, np.float32))
        self.addon.layers.commit(source, state)
        bpy.ops.pointanim.record_session(filepath=t.work("warned2.json"))
        try:
            log = draw_panel(bpy.context)
            self.assertFits(bpy.context, "recording, with the stack's warning")
        finally:
            bpy.ops.pointanim.record_session()
        text = " ".join(e[1] for e in log if e[0] == "label")
        self.assertIn("The stack already has 1 weight key(s) and 1 masked layer(s)", text)
        self.assertEqual(len([e for e in log if e[0] == "label" and e[2] == "ERROR"]), 3)

    def test_replay_adds_to_the_keys_unless_asked_to_replace_them(self):
        source = self.layered(session=self.moved_session({48: 40, 12: 20}))
        layer = lambda: self.addon.layers.runtime(source).layer  # noqa: E731
        self.assertEqual([f for f, _ in layer().keys()], [20, 40])
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        self.assertEqual([f for f, _ in layer().keys()], [12, 20, 40, 48])
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION, reset=True)
        self.assertEqual([f for f, _ in layer().keys()], [12, 48])
        prop = bpy.ops.pointanim.replay_session.get_rna_type().properties["reset"]
        self.assertEqual((prop.name, prop.default), ("Replace Keys", False))

    def test_bake_default_path_follows_the_blend_and_the_scene_range(self):
        source = self.layered()
        scene = bpy.context.scene
        message = None
        try:
            bpy.ops.pointanim.bake_pc2()
        except RuntimeError as error:
            message = str(error)
        self.assertIn("save the .blend first", message or "")
        bpy.ops.wm.save_as_mainfile(filepath=t.work("shot 7.blend"))
        scene.frame_start, scene.frame_end = 3, 8
        self.assertEqual(bpy.ops.pointanim.bake_pc2(), {"FINISHED"})
        name = bpy.path.clean_name(source.name)
        expected = t.work(f"shot 7.{name}.3-8.pc2")
        self.assertTrue(os.path.isfile(expected), os.listdir(t.OPTIONS.work))
        start, xyz = t.read_pc2(expected)
        self.assertEqual((start, len(xyz)), (3, 6))
        self.assertEqual(
            self.addon.bake.default_path(source, 1, 250), t.work(f"shot 7.{name}.1-250.pc2")
        )

    def test_doc_url_and_manual_entries(self):
        import addon_utils
        from bl_operators.wm import WM_OT_doc_view_manual

        url = addon_utils.module_bl_info(self.addon)["doc_url"]
        self.assertTrue(url.startswith("file://"), url)
        self.assertTrue(os.path.isfile(url[len("file://") :]))
        self.assertTrue(url.endswith("blender.md"))
        parsed = addon_utils.addons_fake_modules.get("pointanim")
        if parsed is not None:  # what the Preferences' Documentation button reads
            self.assertEqual(parsed.bl_info["doc_url"], url)
        for rna_id in ("bpy.ops.pointanim.bake_pc2", "bpy.ops.pointanim.stroke"):
            self.assertEqual(WM_OT_doc_view_manual._lookup_rna_url(rna_id, verbose=False), url)

    def test_operators_have_redo_panels(self):
        for name in (
            "add_layer",
            "remove_layer",
            "delete_key",
            "bake_pc2",
            "replay_session",
            "transfer_layer",
            "stroke",
            "show_live",
        ):
            options = getattr(bpy.types, f"POINTANIM_OT_{name}").bl_options
            self.assertTrue({"REGISTER", "UNDO"} <= options, name)
        # The stroke's: the brush it was made with (changing one there redoes the stroke).
        log = []
        stroke = bpy.types.POINTANIM_OT_stroke
        fake = type(
            "FakeStroke",
            (),
            {
                "layout": RecordingLayout(log),
                "stroke": [1, 2, 3],
                "tool": "move",
                "radius": 0.2,
                "strength": 0.5,
                "falloff": "linear",
                "mode": "INVERT",
            },
        )()
        stroke.draw(fake, bpy.context)
        self.assertEqual(
            [e[1] for e in log if e[0] == "prop"],
            ["tool", "radius", "strength", "falloff", "mode"],
        )
        self.assertIn("3 points", " ".join(e[1] for e in log if e[0] == "label"))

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
        self.assertEqual([e[1] for e in log], ["tool", "radius", "strength", "falloff", "mirror"])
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
        self.assertIn("pointanim.sculpt_tool", list(idnames(cls._tools["POSE"])))


t.run()
