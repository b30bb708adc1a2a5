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
    "doc_url": "",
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
        props,
        session,
        bake,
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
        props,
        session,
        bake,
        sculpt,
        operators,
        ui,
        prefs,
        handlers,
    )

import bpy  # noqa: E402  (after the reload check above)

# Handlers come before the viewport parts: a frame change must show the layer wherever the
# add-on is enabled (a background render too), whatever else that Blender lacks.
_modules = (compat, props, prefs, operators, handlers, sculpt, ui)


def register():
    for module in _modules:
        module.register()


def unregister():
    for module in reversed(_modules):
        module.unregister()
    layers.drop_all()
