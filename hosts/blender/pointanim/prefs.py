# SPDX-License-Identifier: MIT
"""Add-on preferences: where libpointanim.so is."""

import os

import bpy
from bpy.props import StringProperty

LIBRARY_NAME = "libpointanim.so"


def default_plugin_path():
    """The plugin installed beside the add-on (the zip built by hosts/blender carries it)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), LIBRARY_NAME)


class PointAnimPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    plugin_path: StringProperty(
        name="Plugin",
        description=("Path of libpointanim.so; empty: the one installed beside the add-on"),
        subtype="FILE_PATH",
        default="",
    )

    def draw(self, context):
        from . import abi, layers

        layout = self.layout
        layout.prop(self, "plugin_path")
        path = layers.plugin_path()
        row = layout.row()
        try:
            lib = abi.load(path)
            row.label(text=f"Loaded plugin {lib.version()} from {lib.path}", icon="CHECKMARK")
        except abi.PluginError as error:
            row.label(text=str(error), icon="ERROR")
        layout.operator("pointanim.check_plugin")


def register():
    bpy.utils.register_class(PointAnimPreferences)


def unregister():
    bpy.utils.unregister_class(PointAnimPreferences)
