# SPDX-License-Identifier: MIT
"""The Point Animation panel in the 3D view's sidebar (N): keys, interpolation, relax,
bake and sessions."""

import bpy

from . import abi, bake, layers, session
from . import pose as posing


# Pixels of text per label line in a box beside an icon, at the sidebar's default width
# (220 pixels at resolution scale 1, less its tabs, the panel's and the box's margins, the
# icon and the text's margin); test_ui_draw checks every label against that width.
WRAP = 220 - 20 - 28 - 12 - 20 - 10

rows_drawn = 0  # the layer list's rows drawn (tests: a real window drew the list)


class POINTANIM_UL_stack(bpy.types.UIList):
    """The layer stack, top layer first (as layers are listed in painting and sculpting
    tools; the stack's index 0 is its bottom): name (double-click renames), mute, solo."""

    bl_idname = "POINTANIM_UL_stack"

    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index):
        global rows_drawn
        rows_drawn += 1
        row = layout.row(align=True)
        row.active = item.active  # a layer that does not show is drawn greyed out
        row.prop(item, "name", text="", emboss=False, icon="MOD_DISPLACE")
        row.prop(item, "mute", text="", emboss=False, icon="HIDE_ON" if item.mute else "HIDE_OFF")
        row.prop(item, "solo", text="", emboss=False, icon="SOLO_ON" if item.solo else "SOLO_OFF")

    def filter_items(self, context, data, propname):
        """Top first; the list's search field filters by name as Blender's lists do."""
        items = getattr(data, propname)
        pattern = getattr(self, "filter_name", "")
        flags = []
        if pattern:
            flags = bpy.types.UI_UL_list.filter_items_by_name(
                pattern, self.bitflag_filter_item, items, "name"
            )
        count = len(items)
        return flags, [count - 1 - index for index in range(count)]


class VIEW3D_PT_pointanim(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Point Animation"
    bl_label = "Point Animation"

    def draw(self, context):
        layout = self.layout
        obj = layers.source_of(context.active_object)
        if obj is None:
            active = context.active_object
            if active is not None and active.type == "MESH":
                layout.operator("pointanim.add_layer", icon="ADD")
            else:
                layout.label(text="Select a mesh object", icon="INFO")
            return
        try:
            state = layers.runtime(obj, verify=False)
        except (abi.PluginError, layers.LayerError) as error:
            self._error(layout, str(error))
            if layers.topology_changed(obj):
                layout.operator("pointanim.transfer_layer", icon="MOD_DATA_TRANSFER")
            layout.operator("pointanim.remove_layer", text="Remove Layer", icon="X")
            return
        output = obj.pointanim.output
        shown_on = output.name if output else "(no output)"
        for line in _wrap(f"{obj.name} \u2192 {shown_on}", WRAP + 20 + 12):
            layout.label(text=line)
        if layers.error_of(obj):
            self._error(layout, layers.error_of(obj))
        cache = bake.shown_cache(obj)
        if cache is not None:
            box = layout.box()
            box.alert = True
            box.label(text="Showing the bake,", icon="FILE_CACHE")
            text = f"not live edits: {bake.describe_cache(cache)}, {bake.shown_where(cache)}"
            for line in _wrap(text, WRAP):
                box.label(text=line, icon="BLANK1")
            box.operator("pointanim.show_live", icon="LOOP_BACK")

        settings = obj.pointanim
        # Settings first, then the actions, then the keys: the buttons stay where they are
        # however many keys are added below them. Labels sit above their values (not beside
        # them), so the default sidebar width shows every word.
        self._stack(layout, settings, state, context.scene.frame_current)
        column = layout.column(align=True)
        column.label(text="Interpolation")
        column.prop(settings, "interpolation", text="")
        column = layout.column(align=True)
        column.label(text="Relax")
        column.prop(settings, "relax_iterations", text="Iterations")
        column.prop(settings, "relax_strength", text="Strength")
        column = layout.column(align=True)
        column.prop(settings, "onion_skin")
        if settings.onion_skin:
            column.prop(settings, "onion_count")
            column.prop(settings, "onion_step")

        column = layout.column(align=True)
        column.operator("pointanim.bake_pc2", icon="EXPORT")
        column.operator("pointanim.export_gltf", text="Export glTF", icon="EXPORT")
        if session.recorder is not None:
            column.operator("pointanim.record_session", text="Stop Recording", icon="PAUSE")
        else:
            column.operator("pointanim.record_session", text="Record Session", icon="REC")
        column.operator("pointanim.replay_session", icon="PLAY")
        if session.recorder is not None:
            self._recording(layout, session.recorder)

        keys = state.layer.keys()
        drivers = state.layer.stack_drivers(state.layer.stack_current())
        box = layout.box()
        row = box.row()
        row.label(text=f"Keys ({len(keys)})")
        step = row.row(align=True)
        step.operator("pointanim.jump_to_neighbour_key", text="", icon="PREV_KEYFRAME").next = False
        step.operator("pointanim.jump_to_neighbour_key", text="", icon="NEXT_KEYFRAME").next = True
        current = context.scene.frame_current
        if keys:
            header = box.row()
            header.label(text="Frame")
            header.label(text="Pose" if drivers else "Vertices")
            header.label(text="", icon="BLANK1")
        for index, (frame, vertices) in enumerate(keys):
            if not drivers:
                _key_row(box, frame, current, str(vertices), "pointanim.delete_key")
                continue
            # A pose key: named by the frame that made it, shown with its pose (the angle of
            # each driver's rotation from rest, in the drivers' order, as `pointanim info`).
            angles = pose_text(state.layer.key_pose(index))
            fits = _text_width(angles) <= KEY_TEXT
            _key_row(box, frame, current, angles if fits else "", "pointanim.delete_key")
            if not fits:
                for line in _wrap(angles, WRAP):
                    box.label(text=line, icon="BLANK1")
        if not keys:
            for line in _wrap("Sculpt with the Point Animation tool to add a key", WRAP):
                box.label(text=line)
        self._weight_keys(layout, state, current)
        layout.operator("pointanim.remove_layer", text="Remove Point Animation", icon="X")

    @staticmethod
    def _stack(layout, settings, state, frame):
        """The layer list with its buttons, and the current layer's weight at this frame."""
        row = layout.row()
        row.template_list(
            "POINTANIM_UL_stack", "", settings, "stack", settings, "stack_index", rows=3
        )
        buttons = row.column(align=True)
        buttons.operator("pointanim.stack_add", text="", icon="ADD")
        buttons.operator("pointanim.stack_remove", text="", icon="REMOVE")
        buttons.separator()
        buttons.operator("pointanim.stack_move", text="", icon="TRIA_UP").direction = "UP"
        buttons.operator("pointanim.stack_move", text="", icon="TRIA_DOWN").direction = "DOWN"
        VIEW3D_PT_pointanim._driver(layout, settings, state)
        message = layers.inactive_message(state, "editing it")
        if message:
            box = layout.box()
            for index, line in enumerate(_wrap(message, WRAP)):
                box.label(text=line, icon="HIDE_ON" if index == 0 else "BLANK1")
        column = layout.column(align=True)
        column.enabled = not message
        column.label(text="Weight")
        row = column.row(align=True)
        row.prop(settings, "weight", text="")
        keyed = any(f == frame for f, _ in state.layer.weight_keys())
        if keyed:
            row.operator("pointanim.delete_weight_key", text="", icon="KEYFRAME_HLT").frame = frame
        else:
            row.operator("pointanim.key_weight", text="", icon="KEYFRAME").frame = frame
        masked = state.layer.stack_info(state.layer.stack_current())[2]
        column = layout.column(align=True)
        column.label(text=f"Mask: {masked} vertices below 1")
        column.prop(settings, "show_mask", icon="MOD_MASK")
        column.operator("pointanim.mask_from_vertex_group", icon="GROUP_VERTEX")
        column.operator("pointanim.mask_to_vertex_group", icon="GROUP_VERTEX")

    @staticmethod
    def _driver(layout, settings, state):
        """What drives the current layer: time (with the button that makes it pose-driven
        while it has no keys), or its driver bones, radius and the pose now."""
        obj = settings.id_data
        layer = state.layer
        index = layer.stack_current()
        drivers = layer.stack_drivers(index)
        keyed = layer.stack_info(index)[0] > 0
        column = layout.column(align=True)
        if drivers:
            for line in _wrap(f"Pose-driven by {', '.join(drivers)}", WRAP + 20 + 12):
                column.label(text=line)
            column.prop(settings, "pose_radius", text="Radius")
            try:
                now = layers.read_pose(obj, state)
            except layers.LayerError as error:
                VIEW3D_PT_pointanim._error(layout, str(error))
            else:
                offset = sum(len(d) for i, d in posing.stack_drivers(layer) if i < index)
                angles = pose_text(now[offset : offset + len(drivers)])
                for line in _wrap(f"Pose now: {angles}", WRAP + 20 + 12):
                    column.label(text=line)
        else:
            text = "Keys at frames. A pose layer's drivers are chosen before its first key"
            for line in _wrap(text, WRAP + 20 + 12):
                column.label(text=line)
        if posing.armature_of(obj) is None:
            for line in _wrap("Pose layers need an Armature modifier with an armature", WRAP):
                column.label(text=line, icon="INFO" if line.startswith("Pose") else "BLANK1")
            return
        row = column.row(align=True)
        row.enabled = not keyed  # the plugin refuses drivers once the layer has keys
        text = "Change Drivers" if drivers else "Drive by Pose"
        row.operator("pointanim.set_drivers", text=text, icon="BONE_DATA")

    @staticmethod
    def _weight_keys(layout, state, current):
        weights = state.layer.weight_keys()
        box = layout.box()
        box.label(text=f"Weight keys ({len(weights)})")
        for frame, value in weights:
            _key_row(box, frame, current, f"{value:.3g}", "pointanim.delete_weight_key")
        if not weights:
            for line in _wrap("Without weight keys the layer's weight is 1", WRAP):
                box.label(text=line)

    @staticmethod
    def _recording(layout, recorder):
        box = layout.box()
        lines = _wrap(f"Recording to {bpy.path.basename(recorder.filepath)}", WRAP)
        for index, line in enumerate(lines):
            box.label(text=line, icon="REC" if index == 0 else "BLANK1")
        for warning in recorder.warnings:
            for index, line in enumerate(_wrap(warning, WRAP)):
                box.label(text=line, icon="ERROR" if index == 0 else "BLANK1")

    @staticmethod
    def _error(layout, message):
        box = layout.box()
        box.alert = True
        for index, line in enumerate(_wrap(message, WRAP)):
            box.label(text=line, icon="ERROR" if index == 0 else "BLANK1")


KEY_TEXT = 80  # pixels a key row's text gets beside its frame button and delete button


def pose_text(rotations_xyzw):
    """A pose as its angles from rest, one per driver: "90.0°, 12.5°"."""
    return ", ".join(f"{posing.degrees(r):.1f}\u00b0" for r in rotations_xyzw)


def _text_width(text):
    """Pixels of `text` in the UI's widget font at resolution scale 1."""
    try:
        import blf

        blf.size(0, 11)
        return blf.dimensions(0, text)[0]
    except Exception:  # no font: a conservative average width
        return 6.5 * len(text)


def _key_row(box, frame, current, text, delete_operator):
    """One key's row in a key list: the frame as a button that jumps there (pressed at the
    current frame), `text`, and the `delete_operator` button for that frame."""
    row = box.row(align=True)
    jump = row.operator(
        "pointanim.jump_to_key",
        text=str(frame),
        icon="KEYFRAME_HLT" if frame == current else "KEYFRAME",
        depress=frame == current,
    )
    jump.frame = frame
    row.label(text=text)
    row.operator(delete_operator, text="", icon="X").frame = frame


def _wrap(text, width):
    """`text` in lines of at most `width` pixels (a word longer than that gets its own line)."""
    lines, line = [], ""
    for word in text.split():
        candidate = f"{line} {word}" if line else word
        if line and _text_width(candidate) > width:
            lines.append(line)
            line = word
        else:
            line = candidate
    if line:
        lines.append(line)
    return lines


classes = (POINTANIM_UL_stack, VIEW3D_PT_pointanim)


register, unregister = bpy.utils.register_classes_factory(classes)
