# SPDX-License-Identifier: MIT
"""Layers on Blender objects: where they are stored, their runtime handles, and the output.

Storage (what survives save, reopen and undo): the layer file that pa_layer_save_memory
writes (docs/layer-file.md), kept in a Text datablock that the source object points to
(`object.pointanim.layer_text`). That text is the single source of truth: Blender's undo
restores it together with everything else, and the runtime layer is reloaded from it whenever
it differs (after undo, redo, file load).

Runtime (never saved): one pa_layer (and a pa_picker for strokes) per source object, created
from the source mesh's topology and bound to its rest coordinates, in a module dictionary
keyed by a uid stored on the object (bpy references cannot be kept: undo invalidates them).

Output: the plugin's result is shown on an output object, a copy of the source mesh that the
add-on rewrites after every frame change and every change of the source's deformation:
    output positions = Blender world of pa_layer_evaluate(frame, skinned world in glTF axes)
The source object (with its Armature or other modifiers) is hidden but still evaluated, so
the layer always comes after every other deformer.

Coordinates given to the plugin (docs/blender.md explains why):
- rest: the source mesh's own vertex coordinates (object space, as glTF POSITION is), glTF axes;
- skinned, displayed, camera: Blender world coordinates converted to glTF axes.
"""

import uuid

import bpy
import numpy as np

from . import abi, geometry, pose, rig

TEXT_PREFIX = ".pointanim "

_runtimes = {}  # uid -> Runtime
_suspended = 0  # > 0 while a bake or replay drives frames itself


class LayerError(RuntimeError):
    """A problem with a layered object that the user must fix (reported, not a traceback)."""


class InactiveLayer(LayerError):
    """An edit on a muted layer (or one not solo while another is): ignored with a warning."""


def current_layer_name(state):
    layer = state.layer
    return layer.stack_name(layer.stack_current())


def inactive_message(state, what="this edit"):
    """Why an edit on the current layer would be ignored, or "" when the layer is active."""
    layer = state.layer
    index = layer.stack_current()
    mute, solo, active = layer.stack_flags(index)
    if active:
        return ""
    why = "muted" if mute else "not solo while another layer is"
    return (
        f"the current layer '{layer.stack_name(index)}' is {why}: {what} is ignored "
        "(unmute it, or solo it)"
    )


def check_active(state, what="this edit"):
    """Raises InactiveLayer when the current layer is not active."""
    message = inactive_message(state, what)
    if message:
        raise InactiveLayer(message)


def addon_preferences():
    addon = bpy.context.preferences.addons.get(__package__)
    return addon.preferences if addon is not None else None


def plugin_path():
    """The configured plugin path, or the libpointanim.so installed beside the add-on."""
    from . import prefs

    preferences = addon_preferences()
    configured = preferences.plugin_path if preferences is not None else ""
    return bpy.path.abspath(configured) if configured else prefs.default_plugin_path()


def library():
    """The loaded plugin; PluginError with a message that says where to fix the path."""
    path = plugin_path()
    try:
        return abi.load(path)
    except abi.PluginError as error:
        raise abi.PluginError(
            f"Point Animation: {error}. Set the path of libpointanim.so in "
            "Edit > Preferences > Add-ons > Point Animation."
        ) from None


class Runtime:
    """The plugin handles of one layered source object."""

    def __init__(self, lib, mesh):
        self.lib = lib
        self.vertex_count = len(mesh.vertices)
        sizes, corners = geometry.polygon_topology(mesh)
        if len(sizes) == 0:
            raise LayerError(f"mesh '{mesh.name}' has no polygons")
        if int(sizes.min()) < 3:
            raise LayerError(f"mesh '{mesh.name}' has a polygon with fewer than 3 corners")
        self.sizes, self.corners = sizes, corners
        self.signature = geometry.topology_signature(self.vertex_count, sizes, corners)
        self.layer = abi.Layer(lib, self.vertex_count, sizes, corners)
        self.layer.set_weld_keys(geometry.weld_keys(mesh))
        self.layer.set_skin_hint(*geometry.skin_hint(mesh))
        self.layer.bind(geometry.to_gltf(geometry.vertex_positions(mesh)))
        self.picker = None
        self.snapshot = None  # the stored text the layer currently holds
        self.error = ""  # last evaluation problem, shown in the panel
        # Per-frame buffers (update_output reuses them; strokes and bakes get their own).
        self.read_buffer = np.empty(self.vertex_count * 3, dtype=np.float32)
        self.skinned = np.empty((self.vertex_count, 3), dtype=np.float32)
        self.displayed = np.empty((self.vertex_count, 3), dtype=np.float32)
        self.write_buffer = np.empty((self.vertex_count, 3), dtype=np.float32)
        # The source skinned by the plugin (rig.py) while its deformation allows: the plan, and
        # why not when it does not (shown in the panel).
        self.rig_plan = None
        self.rig_refusal = ""
        # What sync_viewport_route last made of the output's modifiers (None: not yet).
        self.viewport_route = None

    def ensure_picker(self):
        if self.picker is None:
            self.picker = abi.Picker(self.lib, self.vertex_count, self.sizes, self.corners)
        return self.picker

    def close(self):
        for handle in (self.picker, self.layer):
            if handle is not None:
                handle.close()
        self.picker = self.layer = None


# ------------------------------------------------------------------ objects and settings


def has_layer(obj):
    return obj is not None and obj.type == "MESH" and bool(obj.pointanim.uid)


def source_of(obj):
    """The layered source object for `obj` (itself, or the source of an output object)."""
    if obj is None or obj.type != "MESH":
        return None
    settings = obj.pointanim
    if settings.source is not None and has_layer(settings.source):
        return settings.source
    return obj if has_layer(obj) else None


def layered_objects(scene):
    return [obj for obj in scene.objects if has_layer(obj)]


def stored_text(obj):
    text = obj.pointanim.layer_text
    return text.as_string() if text is not None else ""


def _store(obj, runtime):
    data = runtime.layer.save_memory()
    try:
        content = data.decode("utf-8")
    except UnicodeDecodeError:
        raise LayerError("the plugin's layer file is not UTF-8 text; it cannot be kept in a Text")
    text = obj.pointanim.layer_text
    if text is None:
        text = bpy.data.texts.new(TEXT_PREFIX + obj.name)
        text.use_fake_user = True
        obj.pointanim.layer_text = text
    text.from_string(content)
    runtime.snapshot = content
    sync_stack_items(obj, runtime)
    show_keys(obj, runtime)


def sync_stack_items(obj, state):
    """Gives the layer list's collection (`pointanim.stack`) one item per layer of the stack;
    the items hold nothing themselves (their values are the stack's, props.py). Not from a
    draw() (Blender forbids writing data there): after every store, and after undo and load."""
    items = obj.pointanim.stack
    count = state.layer.stack_count()
    while len(items) < count:
        items.add()
    while len(items) > count:
        items.remove(len(items) - 1)


KEYS_PREFIX = "pointanim key: "  # + the layer's name: the custom property of its keys
WEIGHT_PREFIX = "pointanim weight: "  # + the current layer's name: its weight keys
LEGACY_KEYS_PROPERTY = "pointanim key"  # one curve of the current layer's keys (before stacks)
_MAX_NAME_BYTES = 63  # Blender's longest custom property and channel group names (UTF-8)

# The weight curve's interpolation for the layer's (Blender's Bezier with automatic handles
# is its nearest to Catmull-Rom; the weight itself is the layer's, shown in the panel).
_WEIGHT_INTERPOLATION = {"step": "CONSTANT", "linear": "LINEAR", "catmull-rom": "BEZIER"}


def _fit(text, limit=_MAX_NAME_BYTES):
    """`text` cut to `limit` bytes of UTF-8 without splitting a character."""
    data = text.encode("utf-8")
    if len(data) <= limit:
        return text
    return data[:limit].decode("utf-8", errors="ignore")


def _names_fitted(prefix, names):
    """One custom property name per layer name: prefix + name, cut to Blender's limit; a name
    that two cut names would share gets the layer's number (bottom first, from 1)."""
    result, taken = [], set()
    for number, name in enumerate(names, start=1):
        fitted = _fit(prefix + name)
        if fitted in taken:
            suffix = f" ~{number}"
            fitted = _fit(prefix + name, _MAX_NAME_BYTES - len(suffix)) + suffix
        taken.add(fitted)
        result.append(fitted)
    return result


def _path(name):
    return f'["{bpy.utils.escape_identifier(name)}"]'


def _ours(path):
    return path.startswith('["pointanim key') or path.startswith('["pointanim weight')


def wanted_key_curves(layer):
    """What the timeline shows of a stack: [(channel group, custom property, [(frame, value)],
    interpolation)], top layer first as the layer list: each layer's keys (value: the key's
    vertex count, constant), then after the current layer's keys its weight keys (values: the
    weights). Every layer's keys are read by making it current in turn (not an edit)."""
    names = layer.stack_names()
    current = layer.stack_current()
    key_names = _names_fitted(KEYS_PREFIX, names)
    groups = _names_fitted("", names)
    per_layer = []
    try:
        for index in range(len(names)):
            layer.stack_select(index)
            per_layer.append([(float(f), float(count)) for f, count in layer.keys()])
    finally:
        layer.stack_select(current)
    weights = [(float(f), float(value)) for f, value in layer.weight_keys()]
    wanted = []
    for index in reversed(range(len(names))):
        wanted.append((groups[index], key_names[index], per_layer[index], "CONSTANT"))
        if index == current and weights:
            weight_name = _names_fitted(WEIGHT_PREFIX, names)[index]
            interpolation = _WEIGHT_INTERPOLATION.get(layer.interpolation(), "LINEAR")
            wanted.append((groups[index], weight_name, weights, interpolation))
    return [entry for entry in wanted if entry[2]]


def _action(obj):
    output = obj.pointanim.output
    animation = output.animation_data if output is not None else None
    return animation.action if animation is not None else None


def key_curves(obj):
    """The F-Curves that show the stack in the timeline, in the action's order (top layer
    first): [(channel group name, custom property name, FCurve)]."""
    action = _action(obj)
    if action is None:
        return []
    return [
        (
            curve.group.name if curve.group else "",
            bpy.utils.unescape_identifier(curve.data_path[2:-2]),
            curve,
        )
        for curve in action.fcurves
        if _ours(curve.data_path)
    ]


def key_curve(obj, layer_name=None):
    """The F-Curve of a layer's keys (default: the current layer's), or None."""
    layer = runtime(obj, verify=False).layer
    names = layer.stack_names()
    if layer_name is None:
        layer_name = names[layer.stack_current()]
    if layer_name not in names:
        return None
    wanted = _names_fitted(KEYS_PREFIX, names)[names.index(layer_name)]
    return next((c for _, name, c in key_curves(obj) if name == wanted), None)


def weight_curve(obj):
    """The F-Curve of the current layer's weight keys, or None."""
    return next((c for _, n, c in key_curves(obj) if n.startswith(WEIGHT_PREFIX)), None)


def _rounded(points):
    """Points as Blender keeps them (float32), to compare what is shown with what is wanted."""
    return [tuple(float(v) for v in np.float32(point)) for point in points]


def _shown(curves):
    return [
        (
            group,
            name,
            _rounded([tuple(point.co) for point in curve.keyframe_points]),
            curve.keyframe_points[0].interpolation if len(curve.keyframe_points) else "",
        )
        for group, name, curve in curves
    ]


def show_keys(obj, state):
    """Mirrors the stack's keys as keyframes of custom properties of the output object, where
    animators look for keys: the timeline and the dope sheet show one channel group per layer
    (named as the layer, top first) holding the F-Curve of its keys (`pointanim key: <layer>`,
    the key's vertex count, constant) and, for the current layer, the F-Curve of its weight
    keys (`pointanim weight: <layer>`, the weights). Blender's own Up/Down arrow jumps
    (screen.keyframe_jump) stop at all of them. The curves and groups are locked: keys are
    edited with the tool and the panel, not by moving these keyframes. They are rewritten with
    every stored change of the stack (keys, weight keys, add, rename, remove, reorder, the
    current layer), so they are part of the same undo step, and saved with the .blend; a
    file made before stacks (one `pointanim key` curve) is brought up to date on load."""
    output = obj.pointanim.output
    if output is None:
        return
    wanted = wanted_key_curves(state.layer)
    action = _action(obj)
    if action is not None:
        current = key_curves(obj)
        if _shown(current) == [(g, n, _rounded(p), i) for g, n, p, i in wanted]:
            return
        groups = {curve.group for _, _, curve in current if curve.group is not None}
        for _, _, curve in current:
            action.fcurves.remove(curve)
        for group in groups:
            if len(group.channels) == 0:
                action.groups.remove(group)
    for name in list(output.keys()):
        if name.startswith(LEGACY_KEYS_PROPERTY) or name.startswith(WEIGHT_PREFIX):
            del output[name]
    if not wanted:
        return
    animation = output.animation_data or output.animation_data_create()
    if animation.action is None:
        animation.action = bpy.data.actions.new(f"{output.name} keys")
    action = animation.action
    for group_name, name, points, interpolation in wanted:
        output[name] = points[0][1]
        group = action.groups.get(group_name) or action.groups.new(group_name)
        curve = action.fcurves.new(_path(name), action_group=group.name)
        curve.keyframe_points.add(len(points))
        curve.keyframe_points.foreach_set("co", [value for point in points for value in point])
        for point in curve.keyframe_points:
            point.interpolation = interpolation
            point.handle_left_type = point.handle_right_type = "AUTO_CLAMPED"
        curve.update()
        curve.lock = True
        group.lock = True


def runtime(obj, verify=True):
    """The Runtime of a layered source object, created or reloaded from the stored text when
    needed. verify=False (per frame) skips the topology and text comparisons and only checks
    the vertex count; undo, redo and file load call update_all(verify=True)."""
    settings = obj.pointanim
    current = _runtimes.get(settings.uid)
    mesh = obj.data
    if current is not None and not verify and current.vertex_count == len(mesh.vertices):
        return current
    lib = library()
    if current is not None and current.lib is lib and current.vertex_count == len(mesh.vertices):
        sizes, corners = geometry.polygon_topology(mesh)
        if geometry.topology_signature(len(mesh.vertices), sizes, corners) != current.signature:
            current = _drop(settings.uid)
    elif current is not None:
        current = _drop(settings.uid)
    if current is None:
        if topology_changed(obj):
            rest = settings.rest_mesh
            raise LayerError(
                f"the mesh of '{obj.name}' changed topology since its layer was made "
                f"({len(rest.vertices)} vertices, {len(rest.polygons)} polygons then; "
                f"{len(mesh.vertices)} and {len(mesh.polygons)} now): Transfer Layer maps "
                "the keys onto the edited mesh"
            )
        current = Runtime(lib, mesh)
        _runtimes[settings.uid] = current
    content = stored_text(obj)
    if content != current.snapshot:
        if content:
            try:
                current.layer.load_memory(content.encode("utf-8"))
            except abi.PluginError as error:
                _drop(settings.uid)  # no half-loaded layer for the per-frame path to show
                raise LayerError(
                    f"the layer stored in text '{settings.layer_text.name}' of object "
                    f"'{obj.name}' cannot be loaded: {error}"
                ) from None
        current.snapshot = content
    return current


def topology_changed(obj):
    """Whether the source mesh's topology differs from the one its layer was made on."""
    rest = obj.pointanim.rest_mesh
    if rest is None:
        return False
    if len(rest.vertices) != len(obj.data.vertices) or len(rest.loops) != len(obj.data.loops):
        return True
    then = geometry.polygon_topology(rest)
    now = geometry.polygon_topology(obj.data)
    return not (np.array_equal(then[0], now[0]) and np.array_equal(then[1], now[1]))


def _keep_rest_copy(obj):
    """Keeps a copy of the source mesh as the layer's rest mesh (replacing the previous)."""
    settings = obj.pointanim
    old = settings.rest_mesh
    copy = obj.data.copy()
    copy.name = ".pointanim rest " + obj.name
    copy.use_fake_user = True
    settings.rest_mesh = copy
    if old is not None:
        old.use_fake_user = False
        if old.users == 0:
            bpy.data.meshes.remove(old)


RENDER_INPUT_MODIFIER = "Point Animation Render Input"
RENDER_INPUT_GROUP = ".pointanim render input"


def _render_input_group():
    """A geometry node group that passes its geometry through and takes an object it does not
    use: a modifier with it makes the depsgraph evaluate that object for the modified one."""
    tree = bpy.data.node_groups.get(RENDER_INPUT_GROUP)
    if tree is not None and tree.bl_idname == "GeometryNodeTree":
        return tree
    tree = bpy.data.node_groups.new(RENDER_INPUT_GROUP, "GeometryNodeTree")
    tree.inputs.new("NodeSocketGeometry", "Geometry")
    tree.inputs.new("NodeSocketObject", "Source")
    tree.outputs.new("NodeSocketGeometry", "Geometry")
    group_input = tree.nodes.new("NodeGroupInput")
    group_output = tree.nodes.new("NodeGroupOutput")
    group_output.location = (300.0, 0.0)
    tree.links.new(group_input.outputs[0], group_output.inputs[0])
    return tree


def ensure_render_input(obj, target=None):
    """Renders evaluate a depsgraph of their own, which leaves out objects hidden in renders,
    as the source is: then the frame handler would read the source's rest mesh. A render-only
    pass-through modifier on the output that takes an object makes the render's depsgraph
    evaluate that object before the output: the source where Blender skins it (skinned, with
    its render settings), its armature where the plugin does (sync_viewport_route), which needs
    only the pose. `target` None keeps either and otherwise takes the source. Viewports do not
    run the modifier (show_viewport off), but they follow its dependency: on the source, whose
    skin changes every frame, it has Blender evaluate the output twice per frame change."""
    output = obj.pointanim.output
    if output is None or output.type != "MESH":
        return None
    modifier = output.modifiers.get(RENDER_INPUT_MODIFIER)
    if modifier is None or modifier.type != "NODES":
        modifier = output.modifiers.new(RENDER_INPUT_MODIFIER, "NODES")
        if modifier is None:
            return None
    if modifier.node_group is None or modifier.node_group.name != RENDER_INPUT_GROUP:
        modifier.node_group = _render_input_group()
    identifier = modifier.node_group.inputs["Source"].identifier
    current = modifier.get(identifier)
    if target is None:
        armature = obj.modifiers[0].object if len(obj.modifiers) > 0 else None
        target = current if current is not None and current in (obj, armature) else obj
    if current != target:
        modifier[identifier] = target
        # An ID property's write rebuilds no dependency; this RNA write does.
        modifier.node_group = modifier.node_group
    if modifier.show_viewport:
        modifier.show_viewport = False
    if not modifier.show_render:
        modifier.show_render = True
    if modifier.show_in_editmode:
        modifier.show_in_editmode = False
    return modifier


def sync_viewport_route(obj, state):
    """Where the plugin skins the source, the output depends on the armature only (the render
    input takes it) and its refresh modifier is on, so that the frame handler refreshes it in
    place (write_output); where Blender skins it, the render input takes the source again and
    the refresh modifier is off (with the output evaluated after the source every frame, a
    modifier there would make that evaluation dear). Changes only what differs."""
    output = obj.pointanim.output
    if output is None or output.type != "MESH":
        return
    plugin_skins = state is not None and state.rig_plan is not None and not state.rig_refusal
    armature = obj.modifiers[0].object if plugin_skins else None
    route = (output.as_pointer(), armature.as_pointer() if armature is not None else None)
    if state is not None and state.viewport_route == route:
        return  # (every frame: the modifiers' settings are read only when the route changes)
    ensure_render_input(obj, armature if armature is not None else obj)
    refresh = output.modifiers.get(REFRESH_MODIFIER)
    wanted = armature is not None
    if refresh is not None and refresh.type == "HOOK" and refresh.show_viewport != wanted:
        refresh.show_viewport = wanted
    if state is not None:
        state.viewport_route = route


REFRESH_MODIFIER = "Point Animation Refresh"
REFRESH_HELPER = ".pointanim refresh"


def _refresh_helper():
    """The empty that every output's refresh modifier hooks to, made once per file. It is in no
    collection: the modifiers alone bring it into the depsgraphs that evaluate an output."""
    helper = bpy.data.objects.get(REFRESH_HELPER)
    if helper is None or helper.type != "EMPTY" or helper.library is not None:
        helper = bpy.data.objects.new(REFRESH_HELPER, None)
    # A modifier's object is no user of it: without a fake user the file would not keep it.
    helper.use_fake_user = True
    return helper


def _drop_unused_refresh_helper():
    helper = bpy.data.objects.get(REFRESH_HELPER)
    if helper is None:
        return
    for obj in bpy.data.objects:
        modifier = obj.modifiers.get(REFRESH_MODIFIER) if obj.type == "MESH" else None
        if modifier is not None and modifier.type == "HOOK" and modifier.object == helper:
            return
    bpy.data.objects.remove(helper)


def ensure_refresh_modifier(obj):
    """The frame handler's in-place route (write_output) needs a cheap way to have Blender
    re-evaluate the output from the depsgraph's copy of its mesh: a Hook modifier of strength 0
    (it moves nothing) on the refresh helper, so that a tag of the helper's transform re-evaluates
    every output in the viewport, without the copy of the whole mesh that a tag of the mesh
    costs. Off in renders, which take the other route."""
    output = obj.pointanim.output
    if output is None or output.type != "MESH":
        return None
    modifier = output.modifiers.get(REFRESH_MODIFIER)
    if modifier is None or modifier.type != "HOOK":
        if modifier is not None:
            output.modifiers.remove(modifier)
        modifier = output.modifiers.new(REFRESH_MODIFIER, "HOOK")
        if modifier is None:
            return None
    helper = _refresh_helper()
    if modifier.object != helper:
        modifier.object = helper
    if modifier.strength != 0.0:
        modifier.strength = 0.0
    if modifier.vertex_group:
        modifier.vertex_group = ""
    if modifier.show_render:
        modifier.show_render = False
    if modifier.show_in_editmode:
        modifier.show_in_editmode = False
    # (On where the plugin skins the source: sync_viewport_route.)
    return modifier


def _new_output_mesh(obj):
    mesh = obj.data.copy()
    mesh.name = obj.data.name + ".pointanim"
    if obj.pointanim.source_auto_smooth_kept:
        mesh.use_auto_smooth = obj.pointanim.source_auto_smooth  # the user's shading
    return mesh


def _give_output_mesh(output, mesh):
    """Makes `mesh` (a copy of the source's) the output's, without the skin's vertex groups:
    the output has no Armature modifier, so they show nothing, and Blender copies every weight
    with each of the output's evaluations (measured: 3 ms per frame on the 100k arm, 0.2 ms on
    CesiumMan; docs/performance.md). Mask from Vertex Group finds them on the source."""
    if output.data != mesh:
        output.data = mesh
    output.vertex_groups.clear()
    if output.data.shape_keys is not None:  # the source's keys: the output shows the result
        output.shape_key_clear()


def quiet_source(obj):
    """The hidden source is evaluated every frame only for its skinned positions: its Auto Smooth
    (split normals, which Blender computes with every evaluation of a mesh that has it, custom
    normals from a glTF import included) is turned off while the layer exists, and the user's
    value kept for the output and for Remove Layer. The output keeps the user's shading; the
    source no longer computes normals nobody sees (docs/performance.md, "Blender add-on")."""
    settings = obj.pointanim
    if not settings.source_auto_smooth_kept:
        settings.source_auto_smooth = obj.data.use_auto_smooth
        settings.source_auto_smooth_kept = True
    if obj.data.use_auto_smooth:
        obj.data.use_auto_smooth = False


def _restore_source(obj):
    settings = obj.pointanim
    if settings.source_auto_smooth_kept:
        obj.data.use_auto_smooth = settings.source_auto_smooth
        settings.source_auto_smooth_kept = False


def _transfer_stack(old, new, old_rest, new_rest, tolerance):
    """Every layer of `old`'s stack onto `new` (a new one-layer stack): pa_layer_transfer maps
    the current layer's keys (and interpolation), so each layer is made current in turn in
    both; names, weight keys, mute and solo are copied. A mask belongs to the old vertices and
    has no mapping in the ABI: masked layers are returned by name (their mask is reset to 1).
    Returns (the last TransferReport, unmatched vertex indices, masked layer names)."""
    source, target = old.layer, new.layer
    current = source.stack_current()
    masked = []
    report = unmatched = None
    for index, name in enumerate(source.stack_names()):
        source.stack_select(index)
        if index == 0:
            target.stack_rename(0, name)
        else:
            target.stack_add(name)
        report, unmatched = target.transfer_from(source, old_rest, new_rest, tolerance)
        for frame, value in source.weight_keys():
            target.set_weight_key(frame, value)
        mute, solo, _ = source.stack_flags(index)
        target.stack_set_mute(index, mute)
        target.stack_set_solo(index, solo)
        if source.stack_info(index)[2]:
            masked.append(name)
    source.stack_select(current)
    target.stack_select(current)
    return report, unmatched, masked


def transfer(context, obj, tolerance=-1.0):
    """Maps the stack, made on the stored rest mesh, onto the source's edited mesh
    (pa_layer_transfer, layer by layer), gives the output object the new topology, and keeps
    the new rest mesh. Returns (TransferReport, unmatched vertex indices, names of the layers
    whose mask was reset)."""
    settings = obj.pointanim
    rest = settings.rest_mesh
    if rest is None:
        raise LayerError(f"the layer of '{obj.name}' keeps no rest mesh to transfer from")
    if not topology_changed(obj):
        raise LayerError(f"the mesh of '{obj.name}' has the layer's topology: nothing to transfer")
    if obj.mode != "OBJECT":
        raise LayerError("switch to Object Mode to transfer the layer")
    lib = library()
    old = Runtime(lib, rest)
    try:
        content = stored_text(obj)
        if content:
            old.layer.load_memory(content.encode("utf-8"))
        new = Runtime(lib, obj.data)
        try:
            report, unmatched, masked = _transfer_stack(
                old,
                new,
                geometry.to_gltf(geometry.vertex_positions(rest)),
                geometry.to_gltf(geometry.vertex_positions(obj.data)),
                tolerance,
            )
        except abi.PluginError as error:
            new.close()
            raise LayerError(f"the layer of '{obj.name}' cannot be transferred: {error}") from None
    finally:
        old.close()
    _drop(settings.uid)
    _load_errors.pop(settings.uid, None)
    _runtimes[settings.uid] = new
    _store(obj, new)
    _keep_rest_copy(obj)
    output = settings.output
    if output is not None:
        previous = output.data
        _give_output_mesh(output, _new_output_mesh(obj))
        if previous.users == 0:
            bpy.data.meshes.remove(previous)
    update_output(obj, context.evaluated_depsgraph_get(), current_frame(context.scene))
    return report, unmatched, masked


def _drop(uid):
    old = _runtimes.pop(uid, None)
    if old is not None:
        old.close()
    return None


def drop_all():
    for uid in list(_runtimes):
        _drop(uid)


def commit(obj, state):
    """Stores the layer after an edit (one undo step holds the new text) and refreshes the
    output for the current frame."""
    _store(obj, state)
    update_output(obj, bpy.context.evaluated_depsgraph_get(), current_frame(bpy.context.scene))


# ------------------------------------------------------------------ evaluation


def current_frame(scene):
    return scene.frame_current + scene.frame_subframe


_TO_GLTF = np.eye(4)
_TO_GLTF[:3, :3] = geometry.BLENDER_TO_GLTF
_TO_BLENDER = np.eye(4)
_TO_BLENDER[:3, :3] = geometry.GLTF_TO_BLENDER


def skinned_gltf(obj, depsgraph, state=None):
    """The source's skinned positions (after all its modifiers) in world space, glTF axes;
    into `state`'s per-frame buffer when given (valid until the next frame), else a new array.
    Skinned by the plugin where rig.refusal() allows (the source then stays out of the
    viewport's depsgraph), else read from the source's evaluated mesh."""
    known = _runtimes.get(obj.pointanim.uid)
    if known is not None:
        out = state.skinned if state is not None else np.empty((known.vertex_count, 3), np.float32)
        skinned = _skinned_by_plugin(obj, depsgraph, known, out)
        if skinned is not None:
            return skinned
    if (
        known is not None
        and depsgraph.mode == "VIEWPORT"
        and obj.hide_viewport
        and not obj.pointanim.source_hide_viewport
    ):
        # The plugin skinned it until now, so this depsgraph holds only a stale copy (the rest
        # shape); Blender evaluates it again from the next update, which a timer asks for.
        obj.hide_viewport = False
        if not bpy.app.timers.is_registered(_refresh_outputs):
            bpy.app.timers.register(_refresh_outputs, first_interval=0.0)
        raise LayerError(
            f"'{obj.name}' is skinned by Blender again ({known.rig_refusal}): updating the output"
        )
    evaluated = obj.evaluated_get(depsgraph)
    if not evaluated.is_evaluated:  # not in this depsgraph: its mesh is the rest shape
        raise LayerError(
            f"'{obj.name}' is not evaluated in this {depsgraph.mode.lower()} depsgraph "
            f"(the modifier '{RENDER_INPUT_MODIFIER}' of its output makes renders evaluate it)"
        )
    mesh = evaluated.data
    expected = known.vertex_count if known is not None else len(obj.data.vertices)
    vertices = mesh.vertices
    if len(vertices) != expected:
        raise LayerError(
            f"the modifiers of '{obj.name}' change its vertex count ({expected} at rest, "
            f"{len(vertices)} evaluated): put topology-changing modifiers (Subdivision, "
            "...) on the output object instead"
        )
    if state is not None:
        raw, out = state.read_buffer, state.skinned
    else:
        raw = np.empty(expected * 3, dtype=np.float32)
        out = np.empty((expected, 3), dtype=np.float32)
    vertices.foreach_get("co", raw)
    to_world = _TO_GLTF @ geometry.matrix_array(evaluated.matrix_world)
    if known is not None:
        return known.lib.transform_points(raw.reshape(-1, 3), to_world, out)
    rotation, translation = geometry.affine_float32(to_world)
    return geometry.transform_into(raw.reshape(-1, 3), rotation, translation, out)


def _skinned_by_plugin(obj, depsgraph, state, out):
    """The source skinned by pa_skin_linear into `out`, or None where Blender must evaluate it
    (rig.refusal(), an armature not evaluated here). In the viewport the source is
    kept out of the depsgraph while the plugin skins it, and let back in when it no longer can
    (its user's own hide_viewport is kept in source_hide_viewport)."""
    viewport = depsgraph.mode == "VIEWPORT"
    reason = rig.refusal(obj)
    if not reason and (state.rig_plan is None or state.rig_plan.key != rig.key(obj)):
        state.rig_plan = rig.Plan(obj)
    if reason:
        state.rig_plan, state.rig_refusal = None, reason
        return None
    skinned = state.rig_plan.skin(state.lib, obj, depsgraph, out)
    if skinned is None:
        state.rig_refusal = "the armature is not evaluated"
        return None
    state.rig_refusal = ""
    if viewport and not obj.hide_viewport:
        obj.hide_viewport = True
    return skinned


def skinned_by_armature(obj):
    """The name of the armature whose pose the plugin skins `obj` by, or None."""
    state = _runtimes.get(obj.pointanim.uid)
    if state is None or state.rig_plan is None or not obj.modifiers:
        return None
    armature = obj.modifiers[0].object
    return armature.name if armature is not None else None


def _refresh_outputs():
    """A timer: outputs updated with a new depsgraph (after the source was let back in)."""
    context = bpy.context
    if context.scene is not None:
        update_all(context.scene, context.evaluated_depsgraph_get())
    return None


# Whether the frame handler may refresh outputs in place (_in_place_mesh); the tests and the bench
# turn it off to compare with the route that tags the output mesh.
refresh_in_place = True


def _in_place_mesh(output, depsgraph, count):
    """The depsgraph's own copy of the output's mesh, when a frame change may write the positions
    there and have Blender re-evaluate the output from it, or None. Tagging the output's mesh (the
    other route) makes Blender copy the whole mesh into the depsgraph again before evaluating
    it: 15 ms per frame on a 100k-vertex mesh, more than the rest of the frame
    (docs/performance.md). Here the output is re-evaluated through its refresh modifier instead
    (refresh_in_place_outputs), which every viewport depsgraph holding the output follows: so
    only where this depsgraph is the one that shows it (one view layer, one scene), in Object
    Mode, without shape keys, with the refresh modifier in place."""
    if not refresh_in_place or depsgraph is None or depsgraph.mode != "VIEWPORT":
        return None
    if output.mode != "OBJECT" or output.data.shape_keys is not None:
        return None
    scene = depsgraph.scene
    if len(scene.view_layers) != 1 or len(output.users_scene) != 1:
        return None
    modifier = output.modifiers.get(REFRESH_MODIFIER)
    if (
        modifier is None
        or modifier.type != "HOOK"
        or not modifier.show_viewport
        or modifier.strength != 0.0
        or modifier.object is None
        or modifier.object.name != REFRESH_HELPER
    ):
        return None
    mesh = output.data.evaluated_get(depsgraph)
    if not mesh.is_evaluated or len(mesh.vertices) != count:
        return None
    return mesh


def refresh_in_place_outputs():
    """Has Blender re-evaluate every output whose depsgraph copy write_output wrote in place: one
    tag of the refresh helper's transform, which their refresh modifiers follow (the output's
    modifiers run again on the new positions, then its normals, bounds and the viewport's
    batches)."""
    helper = bpy.data.objects.get(REFRESH_HELPER)
    if helper is not None:
        helper.update_tag(refresh={"OBJECT"})


def write_output(obj, displayed_gltf, depsgraph=None):
    """Writes displayed positions (world, glTF axes) into the output object's mesh. With the
    frame handler's viewport `depsgraph`, where _in_place_mesh allows it, also into that
    depsgraph's copy of the mesh, and returns True: the caller then calls
    refresh_in_place_outputs() once for all outputs. Otherwise the mesh is tagged for Blender
    to copy and evaluate again, and the result is False."""
    output = obj.pointanim.output
    if output is None or output.type != "MESH":
        return False
    mesh = output.data
    count = len(displayed_gltf)
    if len(mesh.vertices) != count:
        raise LayerError(
            f"the output object '{output.name}' no longer has the vertex count of '{obj.name}'"
        )
    state = _runtimes.get(obj.pointanim.uid)
    if state is not None and state.vertex_count == count:
        out = state.write_buffer
    else:
        out = np.empty((count, 3), dtype=np.float32)
    matrix = geometry.matrix_array(output.matrix_world)
    to_local = np.linalg.inv(matrix) @ _TO_BLENDER
    displayed = np.asarray(displayed_gltf, dtype=np.float32)
    if state is not None:
        state.lib.transform_points(displayed, to_local, out)  # (numpy's matmul: 0.8 ms per 100k)
    else:
        rotation, translation = geometry.affine_float32(to_local)
        geometry.transform_into(displayed, rotation, translation, out)
    flat = out.reshape(-1)
    # The original always: what Blender copies again after an edit of the output, an undo or a
    # file save must be this frame's shape.
    mesh.vertices.foreach_set("co", flat)
    evaluated = _in_place_mesh(output, depsgraph, count)
    if evaluated is None:
        mesh.update()
        return False
    evaluated.vertices.foreach_set("co", flat)
    evaluated.update()  # its normals are out of date; the viewport is told to redraw
    return True


def read_pose(obj, state, depsgraph=None):
    """The pose of the stack's pose layers read from the source's armature now (pose.py):
    (pose_size, 4) x, y, z, w, or None for a stack without pose layers."""
    try:
        return pose.current_pose(obj, state.layer, depsgraph)
    except pose.PoseError as error:
        raise LayerError(str(error)) from None


def apply_pose(obj, state, depsgraph=None):
    """Gives the stack the armature's pose now, which every later evaluation and edit reads
    (pa_layer_set_pose). Returns the pose (None for a stack without pose layers)."""
    rotations = read_pose(obj, state, depsgraph)
    if rotations is not None:
        state.layer.set_pose(rotations)
    return rotations


def evaluate(obj, depsgraph, frame, reuse=False):
    """(skinned, displayed) at `frame`, both world glTF axes (float32 (n, 3)); with `reuse`
    they are the runtime's per-frame buffers (valid until the next frame). Pose layers show
    the armature's pose as `depsgraph` evaluated it (apply_pose)."""
    state = runtime(obj, verify=False)
    apply_pose(obj, state, depsgraph)
    if reuse:
        skinned = skinned_gltf(obj, depsgraph, state)
        return skinned, state.layer.evaluate(frame, skinned, out=state.displayed)
    skinned = skinned_gltf(obj, depsgraph)
    return skinned, state.layer.evaluate(frame, skinned)


def update_output(obj, depsgraph, frame, in_place=False):
    """Re-evaluates one layered object into its output; problems are kept for the panel and
    printed once, never raised (this runs in handlers). With `in_place` (the frame handler) the
    output may be written in place (write_output): True means it was, and the caller must then
    call refresh_in_place_outputs()."""
    state = _runtimes.get(obj.pointanim.uid)
    try:
        try:
            _, displayed = evaluate(obj, depsgraph, frame, reuse=True)
        finally:  # (also when the source was just handed back to Blender: a LayerError)
            if depsgraph is not None and depsgraph.mode == "VIEWPORT":
                sync_viewport_route(obj, _runtimes.get(obj.pointanim.uid))
        written_in_place = write_output(obj, displayed, depsgraph if in_place else None)
        if state is None:
            state = _runtimes.get(obj.pointanim.uid)
        if state is not None:
            state.error = ""
        return written_in_place
    except (abi.PluginError, LayerError) as error:
        message = str(error)
        if state is None or state.error != message:
            print(f"Point Animation: '{obj.name}': {message}")
        if state is not None:
            state.error = message
        else:
            _load_errors[obj.pointanim.uid] = message
        return False


_load_errors = {}  # uid -> message, for objects whose runtime could not even be created


def error_of(obj):
    state = _runtimes.get(obj.pointanim.uid)
    if state is not None:
        return state.error
    return _load_errors.get(obj.pointanim.uid, "")


def update_all(scene, depsgraph, verify=False, in_place=False):
    """Every layered object's output at the scene's frame; `in_place` (the frame handler) lets
    write_output refresh outputs in place."""
    if _suspended:
        return
    frame = current_frame(scene)
    written_in_place = False
    for obj in layered_objects(scene):
        if verify:
            ensure_render_input(obj)  # files saved before the add-on made them
            ensure_refresh_modifier(obj)
            quiet_source(obj)
            try:
                state = runtime(obj, verify=True)
                state.viewport_route = None  # (undo may have brought older modifiers back)
                sync_stack_items(obj, state)
                show_keys(obj, state)  # a file made before stacks: its one curve replaced
            except (abi.PluginError, LayerError) as error:
                if _load_errors.get(obj.pointanim.uid) != str(error):
                    print(f"Point Animation: '{obj.name}': {error}")
                _load_errors[obj.pointanim.uid] = str(error)
                continue
        written_in_place |= update_output(obj, depsgraph, frame, in_place=in_place)
    if written_in_place:
        refresh_in_place_outputs()


def verify(obj):
    """After the source mesh's own data changed (Edit Mode): a changed topology drops the
    runtime layer, so that evaluation reports it instead of using the old adjacency; moved rest
    positions rebind the layer (its keys stay) and update the kept rest copy."""
    if topology_changed(obj):
        _drop(obj.pointanim.uid)
        return
    state = _runtimes.get(obj.pointanim.uid)
    if state is not None:
        state.rig_plan = None  # it holds the rest positions
    rest = geometry.vertex_positions(obj.data)
    copy = obj.pointanim.rest_mesh
    if copy is not None and np.array_equal(geometry.vertex_positions(copy), rest):
        return
    if copy is not None:
        geometry.set_vertex_positions(copy, rest)
    if state is not None:
        try:
            state.layer.bind(geometry.to_gltf(rest))
        except abi.PluginError as error:
            _drop(obj.pointanim.uid)
            _load_errors[obj.pointanim.uid] = str(error)


def is_suspended():
    return _suspended > 0


class suspended:
    """Context manager: handlers leave the outputs alone while a bake or replay sets frames."""

    def __enter__(self):
        global _suspended
        _suspended += 1

    def __exit__(self, *exc):
        global _suspended
        _suspended -= 1


# ------------------------------------------------------------------ creating and removing


def add_layer(context, obj):
    """Binds a new layer to `obj`'s rest mesh and creates its output object."""
    if obj is None or obj.type != "MESH":
        raise LayerError("select a mesh object to add a Point Animation layer to")
    if obj.pointanim.source is not None:
        raise LayerError(f"'{obj.name}' is the output of a Point Animation layer")
    if has_layer(obj):
        raise LayerError(f"'{obj.name}' already has a Point Animation layer")
    if obj.mode != "OBJECT":
        raise LayerError("switch to Object Mode to add a Point Animation layer")
    lib = library()
    skinned_gltf(obj, context.evaluated_depsgraph_get())  # refuses a stack that adds vertices
    state = Runtime(lib, obj.data)
    uid = uuid.uuid4().hex
    obj.pointanim.uid = uid
    _runtimes[uid] = state

    mesh = _new_output_mesh(obj)
    output = bpy.data.objects.new(obj.name + ".pointanim", mesh)
    _give_output_mesh(output, mesh)
    output.pointanim.source = obj
    collections = obj.users_collection or (context.scene.collection,)
    for collection in collections:
        collection.objects.link(output)
    obj.pointanim.output = output
    ensure_render_input(obj)
    ensure_refresh_modifier(obj)
    _store(obj, state)
    _keep_rest_copy(obj)

    quiet_source(obj)  # after the output's mesh was copied with the user's shading
    obj.pointanim.source_hide_render = obj.hide_render
    obj.pointanim.source_hide_viewport = obj.hide_viewport
    obj.hide_render = True
    obj.hide_set(True)
    output.select_set(True)
    context.view_layer.objects.active = output
    update_output(obj, context.evaluated_depsgraph_get(), current_frame(context.scene))
    return output


def remove_layer(context, obj):
    """Deletes the layer, its text and output object, and shows the source again."""
    settings = obj.pointanim
    _drop(settings.uid)
    _load_errors.pop(settings.uid, None)
    output, text, rest = settings.output, settings.layer_text, settings.rest_mesh
    settings.output = None
    settings.layer_text = None
    settings.rest_mesh = None
    settings.uid = ""
    if rest is not None:
        bpy.data.meshes.remove(rest)
    if output is not None:
        mesh = output.data
        bpy.data.objects.remove(output)
        if mesh is not None and mesh.users == 0:
            bpy.data.meshes.remove(mesh)
    if text is not None:
        bpy.data.texts.remove(text)
    _drop_unused_refresh_helper()
    obj.hide_render = settings.source_hide_render
    obj.hide_viewport = settings.source_hide_viewport
    _restore_source(obj)
    obj.hide_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj


def reset_runtime(obj):
    """Replaces the object's layer by a new empty one (no keys, no history, default
    interpolation) that keeps the relax settings. The stored text is rewritten by the next
    commit."""
    old = runtime(obj)
    relax = old.layer.relax()
    fresh = Runtime(old.lib, obj.data)
    fresh.layer.set_relax(*relax)
    _drop(obj.pointanim.uid)
    fresh.snapshot = stored_text(obj)  # the text is replaced when the replay commits
    _runtimes[obj.pointanim.uid] = fresh
    return fresh


def discard_runtime(obj):
    """Forgets the runtime layer; the next use reloads it from the stored text."""
    _drop(obj.pointanim.uid)
