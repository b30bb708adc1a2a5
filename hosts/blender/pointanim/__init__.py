# SPDX-License-Identifier: MIT
"""Point Animation for Blender: sculpt corrections on an animated (skinned) character at any
frame; each edit becomes a key, keys are spline-interpolated, and the offsets ride on the
deformed surface after every other deformer.

The method lives in libpointanim.so (the plugin); this add-on is a host that calls its C ABI
through ctypes, exactly as the reference host `pointanim` does. See docs/blender.md.
"""

bl_info = {
    "name": "Point Animation",
    "author": "Point Animation contributors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Point Animation; View3D > Toolbar > Point Animation",
    "description": "Sculpt per-frame corrections on animated meshes, after skinning",
    "doc_url": "",  # filled in by register() (_set_doc_url)
    "category": "Animation",
}

if "bpy" in locals():  # reloading the add-on (F3 > Reload Scripts)
    import importlib

    for _module in (
        abi,
        compat,
        geometry,
        camera,
        layers,
        pose,
        props,
        session,
        bake,
        onion,
        sculpt,
        operators,
        ui,
        prefs,
        handlers,
    ):  # noqa: F821
        importlib.reload(_module)
else:
    from . import (
        abi,
        compat,
        geometry,
        camera,
        layers,
        pose,
        props,
        session,
        bake,
        onion,
        sculpt,
        operators,
        ui,
        prefs,
        handlers,
    )

import os  # noqa: E402

import bpy  # noqa: E402  (after the reload check above)

# Handlers come before the viewport parts: a frame change must show the layer wherever the
# add-on is enabled (a background render too), whatever else that Blender lacks.
_modules = (compat, props, prefs, operators, handlers, onion, sculpt, ui)

# The glTF importer calls the hooks of this class on every import while the add-on is enabled:
# it keeps the bones' glTF frames, which pose layers read poses in (pose.py).
glTF2ImportUserExtension = pose.GltfImportExtension


def documentation_path():
    """docs/blender.md: packaged beside the add-on in the zip, or the repository's copy when
    the add-on runs from hosts/blender; "" when neither is there."""
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (
        os.path.join(here, "blender.md"),
        os.path.join(here, os.pardir, os.pardir, os.pardir, "docs", "blender.md"),
    ):
        if os.path.isfile(candidate):
            return os.path.normpath(candidate)
    return ""


def documentation_url():
    path = documentation_path()
    return "file://" + path if path else ""


def _manual_map():
    """Right-click > Online Manual on the add-on's operators and properties opens its guide."""
    return documentation_url(), (("bpy.ops.pointanim.*", ""), ("bpy.types.pointanim*", ""))


def _set_doc_url():
    """bl_info must be a literal (Blender parses it without importing the add-on), so the
    guide's place, known only once installed, is filled in here, for the Preferences'
    Documentation button too (it reads the parsed copy)."""
    import addon_utils

    url = documentation_url()
    bl_info["doc_url"] = url
    parsed = addon_utils.addons_fake_modules.get(__name__)
    if parsed is not None and isinstance(getattr(parsed, "bl_info", None), dict):
        parsed.bl_info["doc_url"] = url


def register():
    for module in _modules:
        module.register()
    _set_doc_url()
    if documentation_url():
        bpy.utils.register_manual_map(_manual_map)


def unregister():
    if _manual_map in bpy.utils._manual_map:
        bpy.utils.unregister_manual_map(_manual_map)
    for module in reversed(_modules):
        module.unregister()
    layers.drop_all()
