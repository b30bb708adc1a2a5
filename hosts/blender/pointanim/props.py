# SPDX-License-Identifier: MIT
"""Blender properties: per-object layer settings and the scene's brush (tool settings).

Interpolation and relax settings belong to the layer (they are in its stored file), so their
properties read and write the runtime layer through the C ABI instead of keeping a second
copy that could disagree with it after an undo.
"""

import math

import bpy
from bpy.props import (
    BoolProperty,
    CollectionProperty,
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
    "mask": (
        "Mask",
        "Paint the current layer's mask towards 0 (the layer fades there)",
        "BRUSH_MASK",
    ),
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

# Blender's local axes and the plugin's (glTF) rest plane each mirrors across: the add-on binds
# the layer to glTF-oriented rest positions (geometry.to_gltf: x, z, -y).
MIRROR_ITEMS = [
    ("NONE", "Off", "Strokes are not mirrored"),
    ("X", "X", "Mirror across the object's local YZ plane"),
    ("Y", "Y", "Mirror across the object's local XZ plane"),
    ("Z", "Z", "Mirror across the object's local XY plane"),
]
MIRROR_PLANES = {"NONE": None, "X": "x", "Y": "z", "Z": "y"}


def _layer_state(settings):
    from . import layers

    obj = settings.id_data
    if not layers.has_layer(obj):
        return None
    try:
        return layers.runtime(obj, verify=False)
    except (abi.PluginError, layers.LayerError):
        return None


def _stack_index(item):
    """The stack index of a PointAnimStackLayer item (its place in `pointanim.stack`)."""
    path = item.path_from_id()  # 'pointanim.stack[2]'
    return int(path[path.rindex("[") + 1 : -1])


def _item_layer(item):
    """(source object, Runtime, stack index) of a layer list item; None when the stack has no
    such layer (the list is a step behind) or the layer cannot be loaded."""
    obj = item.id_data
    state = _layer_state(obj.pointanim)
    if state is None:
        return None
    index = _stack_index(item)
    if not 0 <= index < state.layer.stack_count():
        return None
    return obj, state, index


def _changed_setting(obj, state):
    """Stores a changed stack setting (one undo step) and tells a recording."""
    from . import layers, session

    layers.commit(obj, state)
    session.recorder_note_setting(obj)


def unique_layer_name(names, wanted):
    """`wanted`, or Blender's habit for a taken name: `wanted.001`, `.002`, ..."""
    if wanted not in names:
        return wanted
    base = wanted
    if len(wanted) > 4 and wanted[-4] == "." and wanted[-3:].isdigit():
        base = wanted[:-4]
    number = 1
    while f"{base}.{number:03d}" in names:
        number += 1
    return f"{base}.{number:03d}"


def _get_layer_name(self):
    found = _item_layer(self)
    return found[1].layer.stack_name(found[2]) if found else ""


def _set_layer_name(self, value):
    found = _item_layer(self)
    if found is None or not value:
        return
    obj, state, index = found
    names = state.layer.stack_names()
    if names[index] == value:
        return
    others = names[:index] + names[index + 1 :]
    state.layer.stack_rename(index, unique_layer_name(others, value))
    _changed_setting(obj, state)


def _flag_getter(field):
    def get(self):
        found = _item_layer(self)
        return found[1].layer.stack_flags(found[2])[field] if found else False

    return get


def _flag_setter(field):
    def set_flag(self, value):
        found = _item_layer(self)
        if found is None:
            return
        obj, state, index = found
        if state.layer.stack_flags(index)[field] == bool(value):
            return
        setter = state.layer.stack_set_mute if field == 0 else state.layer.stack_set_solo
        setter(index, bool(value))
        _changed_setting(obj, state)

    return set_flag


def _get_active(self):
    found = _item_layer(self)
    return found[1].layer.stack_flags(found[2])[2] if found else False


class PointAnimStackLayer(bpy.types.PropertyGroup):
    """One layer of the stack in the layer list. The values are the stored stack's, read and
    written through the ABI (the list holds one item per layer, bottom first, and nothing
    else: the stack file in the layer text stays the one source of truth)."""

    name: StringProperty(
        name="Name",
        description="The layer's name (unique in the stack; sessions name layers by it)",
        get=_get_layer_name,
        set=_set_layer_name,
    )
    mute: BoolProperty(
        name="Mute",
        description="Hide this layer's offsets (a stroke on a muted layer is ignored)",
        get=_flag_getter(0),
        set=_flag_setter(0),
    )
    solo: BoolProperty(
        name="Solo",
        description="While any layer is solo, only the solo layers show",
        get=_flag_getter(1),
        set=_flag_setter(1),
    )
    active: BoolProperty(
        name="Shown",
        description="Whether the layer shows (not muted, and solo when any layer is)",
        get=_get_active,
    )


def _get_stack_index(self):
    state = _layer_state(self)
    return state.layer.stack_current() if state is not None else 0


def _set_stack_index(self, value):
    state = _layer_state(self)
    if state is None or not 0 <= value < state.layer.stack_count():
        return
    if state.layer.stack_current() == value:
        return
    state.layer.stack_select(value)
    _changed_setting(self.id_data, state)


def _get_weight(self):
    state = _layer_state(self)
    if state is None:
        return 1.0
    from . import layers

    return state.layer.weight_at(layers.current_frame(bpy.context.scene))


def _set_weight(self, value):
    from . import layers, session

    state = _layer_state(self)
    if state is None or layers.inactive_message(state):
        return  # the panel shows the field disabled then
    frame = bpy.context.scene.frame_current
    state.layer.set_weight_key(frame, value)
    layers.commit(self.id_data, state)
    session.recorder_note_weight(self.id_data, frame, value)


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


DEFAULT_POSE_RADIUS = 0.5  # a new pose layer's (pointanim.h), radians
MIN_POSE_RADIUS = 1e-4  # the plugin takes any radius > 0; this keeps the field's drag sane


def _pose_layer(settings):
    """(Runtime, current layer index) when the current layer is pose-driven, else None."""
    state = _layer_state(settings)
    if state is None:
        return None
    index = state.layer.stack_current()
    return (state, index) if state.layer.stack_drivers(index) else None


def _get_pose_radius(self):
    found = _pose_layer(self)
    return found[0].layer.stack_pose_radius(found[1]) if found else DEFAULT_POSE_RADIUS


def _set_pose_radius(self, value):
    found = _pose_layer(self)
    if found is None:
        return  # a time layer has no radius (the panel shows none)
    state, index = found
    if not math.isfinite(value):
        return
    value = max(value, MIN_POSE_RADIUS)  # Blender leaves a setter's minimum to the setter
    if state.layer.stack_pose_radius(index) == value:
        return
    state.layer.stack_set_pose_radius(index, value)
    _changed_setting(self.id_data, state)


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


def _show_mask_changed(self, context):
    from . import sculpt

    sculpt.redraw_views(context)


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
    show_mask: BoolProperty(
        name="Show Mask",
        description="Darken the displayed mesh where the current layer's mask is below 1 (it "
        "shows by itself while the Point Animation tool paints with Mask or Unmask)",
        default=False,
        update=_show_mask_changed,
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
    source_hide_viewport: BoolProperty(
        name="Source disabled in viewports before",
        description="Restored when the layer is removed (while the plugin skins the source it "
        "is kept out of the viewport's evaluation)",
    )
    stack: CollectionProperty(
        type=PointAnimStackLayer,
        name="Layers",
        description="The layers of the stack, bottom first (the layer list shows the top first)",
    )
    stack_index: IntProperty(
        name="Current Layer",
        description="The layer strokes, key deletions and weight keys act on",
        get=_get_stack_index,
        set=_set_stack_index,
    )
    weight: FloatProperty(
        name="Weight",
        description="The current layer's weight at this frame (its weight keys interpolated; 1 "
        "without any). Changing it keys the weight at this frame",
        soft_min=0.0,
        soft_max=1.0,
        step=5,
        get=_get_weight,
        set=_set_weight,
    )
    interpolation: EnumProperty(
        name="Interpolation",
        description="How the current layer interpolates between its keys and its weight keys",
        items=INTERPOLATION_ITEMS,
        get=_get_interpolation,
        set=_set_interpolation,
    )
    pose_radius: FloatProperty(
        name="Pose Radius",
        description="How far from a key's pose its fix reaches (the RBF radius of the current "
        "pose layer: at this angle a lone key shows 37% of itself, at twice it 2%)",
        subtype="ANGLE",
        unit="ROTATION",
        min=MIN_POSE_RADIUS,
        soft_max=math.pi,
        step=100,
        get=_get_pose_radius,
        set=_set_pose_radius,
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
    mirror: EnumProperty(
        name="Mirror",
        description="Mirror strokes across a plane of the object's own (rest) space",
        items=MIRROR_ITEMS,
        default="NONE",
    )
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


classes = (PointAnimStackLayer, PointAnimObjectSettings, PointAnimBrush, PointAnimStrokePoint)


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
