# SPDX-License-Identifier: MIT
"""Blender properties: per-object layer settings and the scene's brush (tool settings).

Interpolation and relax settings belong to the layer (they are in its stored file), so their
properties read and write the runtime layer through the C ABI instead of keeping a second
copy that could disagree with it after an undo.
"""

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from . import abi

# The names and values are the binding's (abi.py, checked against pointanim.h and
# include/pointanim/names.hpp by tests/plugin/names_agree.py); here only their words, in menu order.
_INTERPOLATION_TEXT = {
    "catmull-rom": ("Catmull-Rom", "Smooth spline through the keys (default)"),
    "linear": ("Linear", "Straight lines between keys"),
    "step": ("Step", "Hold each key until the next"),
}
_TOOL_TEXT = {
    "move": ("Move", "Grab the surface and move it in the view plane", "BRUSH_GRAB"),
    "smooth": ("Smooth", "Move vertices towards the mean of their neighbours", "BRUSH_SMOOTH"),
    "inflate": ("Inflate", "Push vertices along their normals", "BRUSH_INFLATE"),
    "erase": ("Erase", "Scale the layer's offsets towards none", "BRUSH_DISPLACEMENT_ERASER"),
    "mask": ("Mask", "Paint the current layer's mask towards 0 (the layer fades there)", "BRUSH_MASK"),
    "unmask": ("Unmask", "Paint the current layer's mask back towards 1", "MOD_MASK"),
}
_FALLOFF_TEXT = {
    "smooth": ("Smooth", "1 - 3t^2 + 2t^3"),
    "linear": ("Linear", "1 - t"),
    "constant": ("Constant", "1"),
    "sphere": ("Sphere", "sqrt(1 - t^2)"),
}


def _items(text, names, with_value=False):
    """Enum items for `names` (the binding's name -> value dict), worded by `text`; a name of
    one without the other is an error at import, not a menu that silently lacks an entry."""
    if set(text) != set(names):
        raise RuntimeError(f"menu words {sorted(text)} do not match the binding's {sorted(names)}")
    if with_value:
        return [(name, *words, names[name]) for name, words in text.items()]
    return [(name, *words) for name, words in text.items()]


INTERPOLATION_ITEMS = _items(_INTERPOLATION_TEXT, abi.INTERPOLATIONS)
TOOL_ITEMS = _items(_TOOL_TEXT, abi.TOOLS, with_value=True)
FALLOFF_ITEMS = _items(_FALLOFF_TEXT, abi.FALLOFFS)


def _layer_state(settings):
    from . import layers

    obj = settings.id_data
    if not layers.has_layer(obj):
        return None
    try:
        return layers.runtime(obj, verify=False)
    except (abi.PluginError, layers.LayerError):
        return None


def _get_interpolation(self):
    state = _layer_state(self)
    if state is None:
        return 0
    names = [item[0] for item in INTERPOLATION_ITEMS]
    return names.index(state.layer.interpolation())


def _set_interpolation(self, value):
    from . import layers, session

    state = _layer_state(self)
    if state is None:
        return
    mode = INTERPOLATION_ITEMS[value][0]
    if state.layer.interpolation() == mode:
        return
    state.layer.set_interpolation(mode)
    layers.commit(self.id_data, state)
    session.recorder_note_interpolation(self.id_data, mode)


def _get_relax_iterations(self):
    state = _layer_state(self)
    return state.layer.relax()[0] if state is not None else 0


def _change_relax(self, iterations=None, strength=None):
    """Sets one of the layer's two relax settings (the plugin takes both at once)."""
    from . import layers

    state = _layer_state(self)
    if state is None:
        return
    old_iterations, old_strength = state.layer.relax()
    state.layer.set_relax(
        old_iterations if iterations is None else iterations,
        old_strength if strength is None else strength,
    )
    layers.commit(self.id_data, state)


def _set_relax_iterations(self, value):
    _change_relax(self, iterations=value)


def _onion_changed(self, context):
    from . import onion

    onion.request(gather=True)


def _get_relax_strength(self):
    state = _layer_state(self)
    return state.layer.relax()[1] if state is not None else 0.0


def _set_relax_strength(self, value):
    _change_relax(self, strength=value)


class PointAnimObjectSettings(bpy.types.PropertyGroup):
    onion_skin: BoolProperty(
        name="Onion Skin",
        description="Draw ghosts of the displayed mesh at frames before (red) and after "
        "(green) the current one",
        default=False,
        update=_onion_changed,
    )
    onion_count: IntProperty(
        name="Ghosts",
        description="Ghosts before and after the current frame (each)",
        default=2,
        min=1,
        max=10,
        update=_onion_changed,
    )
    onion_step: IntProperty(
        name="Step",
        description="Frames between the ghosts",
        default=2,
        min=1,
        soft_max=24,
        update=_onion_changed,
    )
    uid: StringProperty(
        name="Layer id", description="Identifies the layer's runtime data; empty: no layer"
    )
    layer_text: PointerProperty(
        type=bpy.types.Text, name="Layer file", description="The stored layer (its file)"
    )
    output: PointerProperty(
        type=bpy.types.Object, name="Output", description="The object that shows the result"
    )
    source: PointerProperty(
        type=bpy.types.Object,
        name="Source",
        description="On an output object: the layered object it shows",
    )
    rest_mesh: PointerProperty(
        type=bpy.types.Mesh,
        name="Rest mesh",
        description="A copy of the mesh the layer was made on (to transfer it after edits)",
    )
    source_auto_smooth: BoolProperty(
        name="Source auto smooth before",
        description="The source mesh's Auto Smooth, off while it is hidden under a layer",
    )
    source_auto_smooth_kept: BoolProperty(
        name="Source auto smooth kept", description="source_auto_smooth holds the user's value"
    )
    source_hide_render: BoolProperty(
        name="Source hidden in renders before", description="Restored when the layer is removed"
    )
    interpolation: EnumProperty(
        name="Interpolation",
        description="How the layer interpolates between keys",
        items=INTERPOLATION_ITEMS,
        get=_get_interpolation,
        set=_set_interpolation,
    )
    relax_iterations: IntProperty(
        name="Relax Iterations",
        description="Smoothing passes over the private copy the tangent frames are built on",
        min=0,
        soft_max=50,
        get=_get_relax_iterations,
        set=_set_relax_iterations,
    )
    relax_strength: FloatProperty(
        name="Relax Strength",
        description="How far each relax pass moves a vertex towards its neighbours",
        min=0.0,
        max=1.0,
        get=_get_relax_strength,
        set=_set_relax_strength,
    )


def _get_radius_zoom(self):
    """Pixels per world unit at the brush's depth in the 3D view of the context (1 where
    there is none): wm.radial_control's zoom_path, so that F shows and sets the world radius
    as the circle cursor draws it."""
    from . import sculpt

    scale = sculpt.pixels_per_unit(bpy.context) or 1.0
    return (scale, scale)


class PointAnimBrush(bpy.types.PropertyGroup):
    tool: EnumProperty(name="Tool", items=TOOL_ITEMS, default="move")
    radius: FloatProperty(
        name="Radius",
        description="Brush radius in world units (the circle shows it at the surface)",
        default=0.25,
        min=1e-6,
        soft_max=10.0,
        subtype="DISTANCE",
        unit="LENGTH",
    )
    strength: FloatProperty(
        name="Strength",
        description="Weight at the brush centre (Ctrl held at the press inverts the tool)",
        default=1.0,
        min=0.0,
        soft_max=1.0,
        subtype="FACTOR",  # the radial control (Shift+F) shows a factor as a ring
    )
    falloff: EnumProperty(name="Falloff", items=FALLOFF_ITEMS, default="smooth")
    radius_zoom: FloatVectorProperty(
        name="Radius Zoom",
        description="Pixels per world unit at the brush in the view (for the radial control)",
        size=2,
        get=_get_radius_zoom,
    )


class PointAnimStrokePoint(bpy.types.PropertyGroup):
    """A stroke sample in region pixels (origin bottom-left, like event.mouse_region_x/y)."""

    x: FloatProperty(name="X")
    y: FloatProperty(name="Y")


classes = (PointAnimObjectSettings, PointAnimBrush, PointAnimStrokePoint)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Object.pointanim = PointerProperty(type=PointAnimObjectSettings)
    bpy.types.Scene.pointanim_brush = PointerProperty(type=PointAnimBrush)


def unregister():
    del bpy.types.Scene.pointanim_brush
    del bpy.types.Object.pointanim
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
