# SPDX-License-Identifier: MIT
"""Sculpting in the 3D viewport: the stroke operator, the tool and its circle cursor.

A stroke is mouse press, drags and release in a 3D view region. ViewportStroke turns each
event into the picker calls of a click session (camera from the region's view and projection
matrices, region pixels mapped to session pixels, see camera.py) through the same Sculptor a
replay uses, and the operator returns FINISHED on release: one Blender undo step per stroke.
The operator also keeps the stroke's region pixels in its `stroke` property, so a script (or
Blender's redo) can run the same stroke again with execute().

Sculpt mode's habits: Ctrl held at the press inverts the tool (stroke_brush, INVERTED), Shift
smooths; F and Shift+F are Blender's radial control on the brush's radius and strength. The
tool exists in Object Mode and in Pose Mode, where a stroke sculpts the layered mesh under the
mouse (the armature stays active).
"""

import math

import bpy
import numpy as np
from bpy.props import CollectionProperty, EnumProperty, FloatProperty

from . import abi, bake, camera, layers, props, session

ERRORS = (abi.PluginError, layers.LayerError, session.SessionError, camera.ViewError)


def brush_settings(scene):
    brush = scene.pointanim_brush
    return (brush.tool, float(brush.radius), float(brush.strength), brush.falloff)


# What Ctrl (invert) makes of a tool, as in sculpt mode: (the tool the stroke runs, the factor
# of its strength). A negative strength reverses a tool (docs/picking.md): move goes against
# the mouse, inflate deflates, smooth sharpens. Mask and unmask swap, as sculpt mode's mask
# brush. Erase has no inverse (Ctrl leaves it as it is).
INVERTED = {
    "move": ("move", -1.0),
    "smooth": ("smooth", -1.0),
    "inflate": ("inflate", -1.0),
    "mask": ("unmask", 1.0),
    "unmask": ("mask", 1.0),
}
STROKE_MODES = (
    ("NORMAL", "Normal", "The brush as it is set"),
    ("INVERT", "Invert", "The tool's inverse (Ctrl held): move against, deflate, sharpen"),
    ("SMOOTH", "Smooth", "The Smooth tool with the brush's radius and strength (Shift held)"),
)


def stroke_brush(brush, mode):
    """The brush a stroke in `mode` runs with: what it does, and what a session records."""
    tool, radius, strength, falloff = brush
    if mode == "INVERT" and tool in INVERTED:
        inverse, factor = INVERTED[tool]
        return (inverse, radius, factor * strength, falloff)
    if mode == "SMOOTH":
        return ("smooth", radius, strength, falloff)
    return brush


def _behind(obj, region_3d):
    """How far an orthographic view's eye goes back along -f so that the layered mesh lies in
    front of it (a session's rays start at the eye; Blender also shows what is behind the
    view's origin): the output's bounding box plus its diagonal, rounded up to a power of two
    so that the eye, and the recorded `ortho_camera`, stay the same from stroke to stroke."""
    from mathutils import Vector

    output = obj.pointanim.output or obj
    corners = [output.matrix_world @ Vector(c) for c in output.bound_box]
    view_to_world = region_3d.view_matrix.inverted()
    eye = view_to_world.translation
    forward = -view_to_world.col[2].xyz.normalized()
    diagonal = (corners[6] - corners[0]).length
    needed = max((eye - c).dot(forward) for c in corners) + diagonal
    return 2.0 ** math.ceil(math.log2(needed)) if needed > 0 else 0.0


class ViewportStroke:
    """One stroke in a 3D view region; press/drag/release take region pixels (origin bottom
    left, as event.mouse_region_x/y)."""

    def __init__(self, context, obj, region=None, region_3d=None, brush=None):
        self.obj = obj
        region, region_3d = region or context.region, region_3d or context.region_data
        behind = 0.0
        if region_3d is not None and not region_3d.is_perspective:
            behind = _behind(obj, region_3d)
        self.view = camera.RegionView(region, region_3d, behind)
        self.sculptor = session.Sculptor(context, obj)
        self.brush = brush if brush is not None else brush_settings(context.scene)
        # The plugin's mirror plane for this stroke (None: off), from the scene's brush.
        self.mirror = props.MIRROR_PLANES[context.scene.pointanim_brush.mirror]
        self.frame = context.scene.frame_current
        recorder = session.recorder
        self.recorder = recorder if recorder is not None and recorder.matches(obj) else None
        if self.recorder is not None:
            if self.recorder.viewport is None:
                self.recorder.viewport = (self.view.width, self.view.height)
            self.viewport = self.recorder.viewport
        else:
            self.viewport = (self.view.width, self.view.height)
        self.points = []  # (event type, session x, session y), as recorded
        self.region_points = []  # (region x, region y)
        self.hit = None
        self.last = None

    def _add(self, kind, mx, my):
        x, y = self.view.session_pixel(mx, my, self.viewport)
        self.points.append((kind, x, y))
        self.region_points.append((float(mx), float(my)))
        self.last = (mx, my)
        return x, y

    def press(self, mx, my):
        """True when the stroke started (the ray hit the displayed mesh); InactiveLayer when
        the current layer is muted (or not solo while another is)."""
        layers.check_active(self.sculptor.state, "a stroke")
        self.sculptor.set_camera(self.view.camera, self.viewport)
        self.sculptor.set_brush(*self.brush)
        self.sculptor.set_mirror(self.mirror)
        x, y = self.view.session_pixel(mx, my, self.viewport)
        self.hit = self.sculptor.press(x, y)
        if self.hit is None:
            return False
        self._add("press", mx, my)
        return True

    def drag(self, mx, my):
        x, y = self._add("drag", mx, my)
        self.sculptor.drag(x, y, preview=True)

    def release(self, mx, my):
        x, y = self._add("release", mx, my)
        if not self.sculptor.release(x, y):
            self.sculptor.show_layer()
            raise layers.InactiveLayer(layers.inactive_message(self.sculptor.state, "a stroke"))
        self.sculptor.commit()
        if self.recorder is not None:
            self.recorder.stroke(
                self.obj, self.view.camera, self.frame, self.brush, self.points, self.mirror
            )

    def cancel(self):
        x, y = self.view.session_pixel(*(self.last or (0.0, 0.0)), self.viewport)
        self.sculptor.cancel(x, y)

    def handle(self, event):
        """Modal event handling: the operator's return set for `event`."""
        if event.type == "MOUSEMOVE":
            self.drag(event.mouse_region_x, event.mouse_region_y)
            cursor.update(event.mouse_region_x, event.mouse_region_y)
            return {"RUNNING_MODAL"}
        if event.type == "LEFTMOUSE" and event.value == "RELEASE":
            self.release(event.mouse_region_x, event.mouse_region_y)
            return {"FINISHED"}
        if event.type in {"ESC", "RIGHTMOUSE"} and event.value == "PRESS":
            self.cancel()
            return {"CANCELLED"}
        return {"RUNNING_MODAL"}


def _posing(context):
    """The armature in Pose Mode, if that is the mode."""
    obj = context.active_object
    return obj if context.mode == "POSE" and obj is not None and obj.type == "ARMATURE" else None


def _deformed_by(armature, scene):
    """The layered objects an Armature modifier of which uses `armature` (else all)."""
    objects = layers.layered_objects(scene)
    mine = [
        obj
        for obj in objects
        if any(m.type == "ARMATURE" and m.object == armature for m in obj.modifiers)
    ]
    return mine or objects


def object_under(context, mx, my, region=None, region_3d=None):
    """The layered object whose output Blender shows under region pixel (mx, my), or None."""
    from bpy_extras import view3d_utils

    region, region_3d = region or context.region, region_3d or context.region_data
    if region is None or region_3d is None:
        return None
    origin = view3d_utils.region_2d_to_origin_3d(region, region_3d, (mx, my))
    direction = view3d_utils.region_2d_to_vector_3d(region, region_3d, (mx, my))
    hit, _, _, _, obj, _ = context.scene.ray_cast(
        context.evaluated_depsgraph_get(), origin, direction
    )
    return layers.source_of(getattr(obj, "original", obj)) if hit else None


def _stroke_object(context, point=None):
    """The layered object a stroke edits: the active one (or the source of the active output);
    in Pose Mode the one under `point` (region pixels), or without a point the first the
    armature deforms (poll, the cursor's depth)."""
    armature = _posing(context)
    if armature is None:
        return layers.source_of(context.active_object)
    if point is not None:
        return object_under(context, *point)
    objects = _deformed_by(armature, context.scene)
    return objects[0] if objects else None


class POINTANIM_OT_stroke(bpy.types.Operator):
    """Sculpt the Point Animation layer at the current frame (press, drag, release)"""

    bl_idname = "pointanim.stroke"
    bl_label = "Point Animation Stroke"
    bl_options = {"REGISTER", "UNDO", "BLOCKING"}

    stroke: CollectionProperty(
        type=props.PointAnimStrokePoint,
        name="Stroke",
        description="Region pixels of the stroke: press, drags, release",
        options={"SKIP_SAVE"},
    )
    # The brush the stroke was made with (the scene's when it starts): Blender's redo panel
    # (Adjust Last Operation) shows them, and changing one there redoes the stroke with it.
    tool: EnumProperty(name="Tool", items=props.TOOL_ITEMS, options={"SKIP_SAVE"})
    radius: FloatProperty(
        name="Radius",
        min=1e-6,
        soft_max=10.0,
        subtype="DISTANCE",
        unit="LENGTH",
        options={"SKIP_SAVE"},
    )
    strength: FloatProperty(name="Strength", min=0.0, soft_max=1.0, options={"SKIP_SAVE"})
    falloff: EnumProperty(name="Falloff", items=props.FALLOFF_ITEMS, options={"SKIP_SAVE"})
    mode: EnumProperty(
        name="Mode",
        description="Normal, inverted (Ctrl held at the press) or smoothing (Shift held)",
        items=STROKE_MODES,
        options={"SKIP_SAVE"},
    )

    @classmethod
    def poll(cls, context):
        return (
            context.area is not None
            and context.area.type == "VIEW_3D"
            and _stroke_object(context) is not None
        )

    def _brush(self, context):
        """The brush of the operator's properties where they are set, else the scene's, in
        the operator's mode (inverted, smoothing)."""
        scene_brush = brush_settings(context.scene)
        names = ("tool", "radius", "strength", "falloff")
        brush = tuple(
            getattr(self, name) if self.properties.is_property_set(name) else value
            for name, value in zip(names, scene_brush)
        )
        return stroke_brush(brush, getattr(self, "mode", "NORMAL"))

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "tool")
        layout.prop(self, "radius")
        layout.prop(self, "strength")
        layout.prop(self, "falloff")
        layout.prop(self, "mode")
        layout.label(text=f"{len(self.stroke)} points, frame {context.scene.frame_current}")

    def invoke(self, context, event):
        self.tool, self.radius, self.strength, self.falloff = brush_settings(context.scene)
        mouse = (event.mouse_region_x, event.mouse_region_y)
        obj = _stroke_object(context, mouse)
        if obj is None:  # Pose Mode, no layered mesh under the mouse: Blender's click
            return {"CANCELLED", "PASS_THROUGH"}
        try:
            self._stroke = ViewportStroke(context, obj, brush=self._brush(context))
            hit = self._stroke.press(*mouse)
        except layers.InactiveLayer as error:
            self.report({"WARNING"}, str(error))
            return {"CANCELLED"}
        except ERRORS as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        if not hit:  # off the mesh: no stroke, no undo step
            return {"CANCELLED"}
        cursor.begin(self._stroke)
        context.window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        try:
            result = self._stroke.handle(event)
        except ERRORS as error:
            self.report({"ERROR"}, str(error))
            self._stroke.cancel()
            result = {"CANCELLED"}
        if result & {"FINISHED", "CANCELLED"}:
            cursor.end()
            if "FINISHED" in result:
                self._warn_if_bake_shown()
                self.stroke.clear()
                for x, y in self._stroke.region_points:
                    point = self.stroke.add()
                    point.x, point.y = x, y
        if context.area is not None:
            context.area.tag_redraw()
        return result

    def execute(self, context):
        """The stroke of the `stroke` property: first point press, last release, drags
        between (in the region of the context)."""
        points = [(p.x, p.y) for p in self.stroke]
        if len(points) < 2:
            self.report({"ERROR"}, "a stroke needs at least a press and a release point")
            return {"CANCELLED"}
        obj = _stroke_object(context, points[0])
        if obj is None:
            self.report({"WARNING"}, "no layered mesh under the stroke's start; nothing changed")
            return {"CANCELLED"}
        try:
            stroke = ViewportStroke(context, obj, brush=self._brush(context))
            if not stroke.press(*points[0]):
                self.report({"WARNING"}, "the stroke starts off the mesh; nothing changed")
                return {"CANCELLED"}
            for point in points[1:-1]:
                stroke.drag(*point)
            stroke.release(*points[-1])
        except layers.InactiveLayer as error:
            self.report({"WARNING"}, str(error))
            return {"CANCELLED"}
        except ERRORS as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        self._warn_if_bake_shown(stroke.obj)
        return {"FINISHED"}

    def _warn_if_bake_shown(self, obj=None):
        message = bake.live_edit_warning(obj or self._stroke.obj, "this stroke")
        if message:
            self.report({"WARNING"}, message)


# ------------------------------------------------------------------ the circle cursor


class _Cursor:
    """Where to draw the brush circle: the last mouse position in a region, and the depth the
    world radius is measured at (the stroke's hit, else the layered object's centre)."""

    def __init__(self):
        self.region = None
        self.position = None
        self.stroke = None
        self.handle = None
        self.draw_count = 0  # circles drawn (for tests: the drawing code ran to its end)

    def update(self, x, y, region=None):
        self.position = (x, y)
        if region is not None:
            self.region = region.as_pointer()

    def begin(self, stroke):
        self.stroke = stroke

    def end(self):
        self.stroke = None


cursor = _Cursor()


def _tool_active(context):
    try:
        tool = context.workspace.tools.from_space_view3d_mode(context.mode, create=False)
    except (AttributeError, TypeError):
        return False
    return tool is not None and tool.idname == POINTANIM_TL_sculpt.bl_idname


def pixels_per_unit(context):
    """Region pixels per world unit where the brush is measured in the region of `context`
    (the depth of the stroke's hit, else of the layered object's centre); None without a 3D
    view region or a layered object. The circle cursor and the radial control (F, as the
    brush's `radius_zoom`) draw the world radius with it."""
    region, region_3d = context.region, context.region_data
    if region is None or region_3d is None or not hasattr(region_3d, "view_matrix"):
        return None
    obj = _stroke_object(context)
    if obj is None:
        return None
    from bpy_extras import view3d_utils
    from mathutils import Vector

    if cursor.stroke is not None and cursor.stroke.hit is not None:
        from . import geometry

        centre = Vector(geometry.vector_to_blender(cursor.stroke.hit.position))
    else:
        output = obj.pointanim.output or obj
        corners = [output.matrix_world @ Vector(c) for c in output.bound_box]
        centre = sum(corners, Vector()) / 8.0
    right = region_3d.view_matrix.inverted().col[0].xyz.normalized()
    a = view3d_utils.location_3d_to_region_2d(region, region_3d, centre)
    b = view3d_utils.location_3d_to_region_2d(region, region_3d, centre + right)
    if a is None or b is None:
        return None
    return (b - a).length


def _draw_cursor():
    context = bpy.context
    region, region_3d = context.region, context.region_data
    if cursor.position is None or region is None or region_3d is None:
        return
    if region.as_pointer() != cursor.region or not _tool_active(context):
        return
    scale = pixels_per_unit(context)
    if scale is None:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader

    pixels = scale * context.scene.pointanim_brush.radius
    x, y = cursor.position
    segments = 48
    circle = [
        (
            x + pixels * math.cos(2 * math.pi * i / segments),
            y + pixels * math.sin(2 * math.pi * i / segments),
        )
        for i in range(segments)
    ]
    shader = gpu.shader.from_builtin("2D_UNIFORM_COLOR")
    batch = batch_for_shader(shader, "LINE_LOOP", {"pos": circle})
    shader.bind()
    shader.uniform_float("color", (1.0, 1.0, 1.0, 0.8))
    batch.draw(shader)
    cursor.draw_count += 1


class POINTANIM_OT_brush_cursor(bpy.types.Operator):
    """Moves the Point Animation brush circle with the mouse"""

    bl_idname = "pointanim.brush_cursor"
    bl_label = "Point Animation Brush Cursor"
    bl_options = {"INTERNAL"}

    def invoke(self, context, event):
        cursor.update(event.mouse_region_x, event.mouse_region_y, context.region)
        if context.area is not None:
            context.area.tag_redraw()
        return {"PASS_THROUGH"}


# ------------------------------------------------------------------ the mask display

# The current layer's mask over the displayed mesh (issue 14), as Sculpt Mode shows its mask:
# darkened where the mask is below 1 (the layer fades there), nothing where it is 1. A shade
# of MASK_TINT blended with alpha MASK_ALPHA x (1 - mask), per vertex, smooth across faces
# (Blender blends in linear colour: 0.85 over a mid grey shows about half as bright).
MASK_TINT = (0.02, 0.02, 0.06)
MASK_ALPHA = 0.85
MASK_TOOLS = ("mask", "unmask")


class MaskShade:
    """What the mask display draws for one layered object: the current layer's mask as the
    plugin holds it (`values`, float32 (n,)), its colours (float32 (n, 4)), the output mesh's
    positions (object space, float32 (n, 3), the displayed mesh the add-on writes) and its
    polygons as triangles (uint32 (t, 3), fans). `version` changes with any of them."""

    def __init__(self):
        self.signature = None
        self.triangles = None
        self.values = None
        self.colours = None
        self.positions = None
        self.version = 0
        self.batch = None
        self.batch_version = -1


_mask_shades = {}  # uid -> MaskShade
mask_draw_handle = None
mask_draw_count = 0  # masks drawn (tests: the drawing code ran to its end)


def mask_colours(values):
    """RGBA per vertex for mask values: MASK_TINT with alpha MASK_ALPHA x (1 - mask)."""
    values = np.clip(np.asarray(values, dtype=np.float32), 0.0, 1.0)
    colours = np.empty((len(values), 4), dtype=np.float32)
    colours[:, :3] = MASK_TINT
    colours[:, 3] = MASK_ALPHA * (1.0 - values)
    return colours


def fan_triangles(sizes, corners):
    """The polygons (sizes, flat corner vertex indices) as triangle fans, uint32 (t, 3)."""
    sizes = np.asarray(sizes, dtype=np.int64)
    corners = np.asarray(corners, dtype=np.int64)
    starts = np.cumsum(sizes) - sizes
    counts = sizes - 2
    polygon = np.repeat(np.arange(len(sizes)), counts)
    first = np.repeat(np.cumsum(counts) - counts, counts)
    step = np.arange(int(counts.sum())) - first
    base = starts[polygon]
    triangles = np.stack(
        [corners[base], corners[base + step + 1], corners[base + step + 2]], axis=1
    )
    return triangles.astype(np.uint32)


def mask_auto(context, obj):
    """Whether the mask shows by itself: the Point Animation tool is active with the Mask or
    Unmask tool and `obj` is what it sculpts (the active layered object, in Pose Mode the
    layered objects the armature deforms), as Sculpt Mode shows the mask it paints."""
    scene = getattr(context, "scene", None)
    if scene is None or scene.pointanim_brush.tool not in MASK_TOOLS:
        return False
    if not _tool_active(context):
        return False
    armature = _posing(context)
    if armature is None:
        return layers.source_of(context.active_object) == obj
    return obj in _deformed_by(armature, scene)


def mask_shown(context, obj):
    """Whether the mask display shows `obj`'s current layer's mask: its Show Mask toggle (off
    by default), or by itself while a mask tool is active (mask_auto)."""
    if not layers.has_layer(obj):
        return False
    return bool(obj.pointanim.show_mask) or mask_auto(context, obj)


def mask_shade(obj):
    """The MaskShade of a layered object, brought up to date with its current layer's mask
    and its output mesh (no GPU needed: a background Blender computes it too); None without
    an output of the layer's vertex count or a loadable layer."""
    output = obj.pointanim.output
    if output is None or output.type != "MESH":
        return None
    try:
        state = layers.runtime(obj, verify=False)
    except (abi.PluginError, layers.LayerError):
        return None
    mesh = output.data
    if len(mesh.vertices) != state.vertex_count:
        return None
    shade = _mask_shades.setdefault(obj.pointanim.uid, MaskShade())
    changed = False
    if shade.signature != state.signature:
        shade.triangles = fan_triangles(state.sizes, state.corners)
        shade.signature = state.signature
        changed = True
    values = state.layer.mask()
    if shade.values is None or not np.array_equal(values, shade.values):
        shade.values = values
        shade.colours = mask_colours(values)
        changed = True
    positions = np.empty(state.vertex_count * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", positions)
    positions = positions.reshape(-1, 3)
    if shade.positions is None or not np.array_equal(positions, shade.positions):
        shade.positions = positions
        changed = True
    if changed:
        shade.version += 1
    return shade


# How far the mask is drawn in front of its mesh: a fraction of its distance to the eye (of
# the view's distance in orthographic views), enough to win the depth test against the mesh
# itself (Blender draws it at the same depth, within float rounding) and too little to show
# through what is in front of it.
MASK_DEPTH_BIAS = 0.002


def _towards_eye(projection, region_3d):
    """An eye-space matrix that brings what is drawn towards the eye by MASK_DEPTH_BIAS of
    its distance (perspective: a scale about the eye, which leaves where it shows on screen
    unchanged) or of the view's distance (orthographic: a shift along the view)."""
    from mathutils import Matrix

    if projection[3][3] > 0.5:  # orthographic
        distance = getattr(region_3d, "view_distance", 10.0)
        return Matrix.Translation((0.0, 0.0, MASK_DEPTH_BIAS * distance))
    return Matrix.Diagonal((1.0 - MASK_DEPTH_BIAS,) * 3 + (1.0,))


def draw_masks():
    """The draw handler (POST_VIEW of every 3D view): each shown mask over its output, depth
    tested against the scene, blended. A batch is made when the mask or the mesh changed."""
    global mask_draw_count
    context = bpy.context
    scene = context.scene
    overlay = getattr(context.space_data, "overlay", None)
    if scene is None or (overlay is not None and not overlay.show_overlays):
        return  # Viewport Overlays off hides the mask, as it hides Sculpt Mode's
    objects = [obj for obj in layers.layered_objects(scene) if mask_shown(context, obj)]
    if not objects:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader

    shader = gpu.shader.from_builtin("3D_SMOOTH_COLOR")
    drew = False
    for obj in objects:
        output = obj.pointanim.output
        if output is None or not output.visible_get():
            continue
        try:
            shade = mask_shade(obj)
        except abi.PluginError:  # the panel reports a layer that fails; no traceback per redraw
            continue
        if shade is None or not (shade.values < 1.0).any():
            continue
        if shade.batch_version != shade.version:
            shade.batch = batch_for_shader(
                shader,
                "TRIS",
                {"pos": shade.positions, "color": shade.colours},
                indices=shade.triangles,
            )
            shade.batch_version = shade.version
        towards_eye = _towards_eye(gpu.matrix.get_projection_matrix(), context.region_data)
        kept = (gpu.state.blend_get(), gpu.state.depth_test_get(), gpu.state.depth_mask_get())
        with gpu.matrix.push_pop():
            gpu.matrix.load_matrix(towards_eye @ gpu.matrix.get_model_view_matrix())
            gpu.matrix.multiply_matrix(output.matrix_world)
            gpu.state.blend_set("ALPHA")
            gpu.state.depth_test_set("LESS_EQUAL")
            gpu.state.depth_mask_set(False)
            shader.bind()
            shade.batch.draw(shader)
        gpu.state.blend_set(kept[0])
        gpu.state.depth_test_set(kept[1])
        gpu.state.depth_mask_set(kept[2])
        drew = True
    if drew:
        mask_draw_count += 1


def redraw_views(context=None):
    """Tags every 3D view for a redraw (nothing in a background Blender)."""
    window_manager = getattr(context or bpy.context, "window_manager", None)
    if window_manager is None or bpy.app.background:
        return
    for window in window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def clear_masks():
    """A file was loaded: the shades belong to the old one."""
    _mask_shades.clear()


def _radial_control(prop, **paths):
    """Keymap properties of wm.radial_control on the scene brush's `prop`, as sculpt mode's
    F / Shift+F on its brush."""
    path = "scene.pointanim_brush."
    items = [("data_path_primary", path + prop)]
    items += [(name, path + value) for name, value in paths.items()]
    return {"properties": items}


class POINTANIM_TL_sculpt(bpy.types.WorkSpaceTool):
    bl_space_type = "VIEW_3D"
    bl_context_mode = "OBJECT"
    bl_idname = "pointanim.sculpt_tool"
    bl_label = "Point Animation"
    bl_description = (
        "Sculpt the Point Animation layer of the selected character at the current frame: "
        "each stroke edits (or creates) the key of this frame. Ctrl inverts the tool, Shift "
        "smooths; F / Shift+F set radius and strength"
    )
    bl_icon = "brush.sculpt.grab"
    bl_widget = None
    bl_keymap = (
        ("pointanim.stroke", {"type": "LEFTMOUSE", "value": "PRESS"}, None),
        (
            "pointanim.stroke",
            {"type": "LEFTMOUSE", "value": "PRESS", "ctrl": True},
            {"properties": [("mode", "INVERT")]},
        ),
        (
            "pointanim.stroke",
            {"type": "LEFTMOUSE", "value": "PRESS", "shift": True},
            {"properties": [("mode", "SMOOTH")]},
        ),
        (
            "wm.radial_control",
            {"type": "F", "value": "PRESS"},
            _radial_control("radius", zoom_path="radius_zoom"),
        ),
        (
            "wm.radial_control",
            {"type": "F", "value": "PRESS", "shift": True},
            _radial_control("strength"),
        ),
        ("pointanim.brush_cursor", {"type": "MOUSEMOVE", "value": "ANY"}, None),
    )

    def draw_settings(context, layout, tool):
        brush = context.scene.pointanim_brush
        layout.prop(brush, "tool", text="")
        layout.prop(brush, "radius")
        layout.prop(brush, "strength")
        layout.prop(brush, "falloff", text="")
        layout.prop(brush, "mirror")


class POINTANIM_TL_sculpt_pose(POINTANIM_TL_sculpt):
    """The same tool in Pose Mode: a stroke sculpts the layered mesh under the mouse."""

    bl_context_mode = "POSE"


TOOLS = (POINTANIM_TL_sculpt, POINTANIM_TL_sculpt_pose)
classes = (POINTANIM_OT_stroke, POINTANIM_OT_brush_cursor)

_tool_registered = False


def keyconfigs_ready():
    """Whether Blender has the key configurations a tool's keymap is made in. A background
    Blender that enables the add-on from the user's preferences (a render farm's
    `blender -b file.blend --render-frame N`) registers add-ons before it has any: there the
    tool cannot exist (nobody clicks), but everything else must be registered."""
    window_manager = getattr(bpy.context, "window_manager", None)
    if window_manager is None:
        return False
    keyconfigs = window_manager.keyconfigs
    return keyconfigs.default is not None and keyconfigs.addon is not None


def tool_registered():
    return _tool_registered


def register_tool():
    """Registers the toolbar tool when there are key configurations; True when it is."""
    global _tool_registered
    if not _tool_registered and keyconfigs_ready():
        for tool in TOOLS:
            bpy.utils.register_tool(tool, separator=True)
        _tool_registered = True
    return _tool_registered


def _register_tool_later():
    """A window that had no key configurations yet when the add-on registered: try again
    once the event loop runs (None ends the timer)."""
    return None if register_tool() else 0.5


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    if not register_tool() and not bpy.app.background:
        bpy.app.timers.register(_register_tool_later, first_interval=0.1)
    global mask_draw_handle
    if not bpy.app.background:
        cursor.handle = bpy.types.SpaceView3D.draw_handler_add(
            _draw_cursor, (), "WINDOW", "POST_PIXEL"
        )
        mask_draw_handle = bpy.types.SpaceView3D.draw_handler_add(
            draw_masks, (), "WINDOW", "POST_VIEW"
        )


def unregister():
    global _tool_registered, mask_draw_handle
    if cursor.handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(cursor.handle, "WINDOW")
        cursor.handle = None
    if mask_draw_handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(mask_draw_handle, "WINDOW")
        mask_draw_handle = None
    _mask_shades.clear()
    if bpy.app.timers.is_registered(_register_tool_later):
        bpy.app.timers.unregister(_register_tool_later)
    if _tool_registered:
        for tool in reversed(TOOLS):
            bpy.utils.unregister_tool(tool)
        _tool_registered = False
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
