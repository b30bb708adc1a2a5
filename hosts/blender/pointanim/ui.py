# SPDX-License-Identifier: MIT
"""The Point Animation panel in the 3D view's sidebar (N): keys, interpolation, relax,
bake and sessions."""

import bpy

from . import abi, bake, layers, session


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
            layout.operator("pointanim.remove_layer", icon="X")
            return
        output = obj.pointanim.output
        layout.label(text=f"{obj.name} \u2192 {output.name if output else '(no output)'}")
        if layers.error_of(obj):
            self._error(layout, layers.error_of(obj))
        cache = bake.shown_cache(obj)
        if cache is not None:
            box = layout.box()
            box.alert = True
            box.label(text="Showing the bake, not live edits", icon="FILE_CACHE")
            for line in _wrap(f"{bake.describe_cache(cache)}, {bake.shown_where(cache)}", 40):
                box.label(text=line, icon="BLANK1")
            box.operator("pointanim.show_live", icon="LOOP_BACK")

        settings = obj.pointanim
        layout.prop(settings, "interpolation")
        column = layout.column(align=True)
        column.prop(settings, "relax_iterations")
        column.prop(settings, "relax_strength")

        keys = state.layer.keys()
        box = layout.box()
        box.label(text=f"Keys ({len(keys)})")
        current = context.scene.frame_current
        for frame, vertices in keys:
            row = box.row(align=True)
            jump = row.operator(
                "pointanim.jump_to_key",
                text=f"Frame {frame}",
                icon="KEYFRAME_HLT" if frame == current else "KEYFRAME",
                depress=frame == current,
            )
            jump.frame = frame
            row.label(text=f"{vertices} vertices")
            row.operator("pointanim.delete_key", text="", icon="X").frame = frame
        if not keys:
            box.label(text="Sculpt with the Point Animation tool to add a key")

        layout.operator("pointanim.bake_pc2", icon="EXPORT")
        row = layout.row(align=True)
        if session.recorder is not None:
            row.operator("pointanim.record_session", text="Stop Recording", icon="PAUSE")
        else:
            row.operator("pointanim.record_session", text="Record Session", icon="REC")
        row.operator("pointanim.replay_session", icon="PLAY")
        layout.operator("pointanim.remove_layer", icon="X")

    @staticmethod
    def _error(layout, message):
        box = layout.box()
        box.alert = True
        for index, line in enumerate(_wrap(message, 48)):
            box.label(text=line, icon="ERROR" if index == 0 else "BLANK1")


def _wrap(text, width):
    lines, line = [], ""
    for word in text.split():
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    if line:
        lines.append(line)
    return lines


classes = (VIEW3D_PT_pointanim,)


register, unregister = bpy.utils.register_classes_factory(classes)
