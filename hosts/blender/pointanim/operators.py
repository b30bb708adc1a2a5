# SPDX-License-Identifier: MIT
"""The add-on's operators (also the headless scripting interface, see docs/blender.md).

Every operator acts on the active object's layer (the active object, or the source of the
active output object). Problems are reported in Blender's report (an ERROR report; a script
calling the operator gets a RuntimeError with that message), never as a traceback.
"""

import os

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import abi, bake, camera, gltf_export, layers, session
from . import pose as posing

ERRORS = (abi.PluginError, layers.LayerError, session.SessionError, camera.ViewError)


def _reported(function):
    """Wraps execute(): known problems become an ERROR report and CANCELLED."""

    def wrapper(self, context):
        try:
            return function(self, context)
        except ERRORS as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}

    wrapper.__name__ = function.__name__
    wrapper.__doc__ = function.__doc__
    return wrapper


def _layered(context):
    obj = layers.source_of(context.active_object)
    if obj is None:
        raise layers.LayerError(
            "the active object has no Point Animation layer (Add Point Animation Layer first)"
        )
    return obj


def _has_layer(context):
    return layers.source_of(context.active_object) is not None


class POINTANIM_OT_add_layer(bpy.types.Operator):
    """Add a Point Animation layer to the active mesh, bound to its rest shape; its result is
    shown on an output object, after all the mesh's modifiers"""

    bl_idname = "pointanim.add_layer"
    bl_label = "Add Point Animation Layer"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "MESH" and not _has_layer(context)

    @_reported
    def execute(self, context):
        obj = context.active_object
        output = layers.add_layer(context, obj)
        self.report({"INFO"}, f"Point Animation layer on '{obj.name}', shown on '{output.name}'")
        return {"FINISHED"}


class POINTANIM_OT_remove_layer(bpy.types.Operator):
    """Remove the Point Animation layer, its keys and its output object"""

    bl_idname = "pointanim.remove_layer"
    bl_label = "Remove Point Animation Layer"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        layers.remove_layer(context, _layered(context))
        return {"FINISHED"}


class POINTANIM_OT_jump_to_key(bpy.types.Operator):
    """Go to the frame of this key"""

    bl_idname = "pointanim.jump_to_key"
    bl_label = "Jump to Key"
    bl_options = {"REGISTER"}

    frame: IntProperty(name="Frame")

    def execute(self, context):
        context.scene.frame_set(self.frame)
        return {"FINISHED"}


class POINTANIM_OT_jump_to_neighbour_key(bpy.types.Operator):
    """Go to the current layer's previous or next key (the timeline's Up/Down arrows stop at
    every layer's keys and the current layer's weight keys, with the output object selected)"""

    bl_idname = "pointanim.jump_to_neighbour_key"
    bl_label = "Jump to Layer Key"
    bl_options = {"REGISTER"}

    next: BoolProperty(name="Next", description="The next key (off: the previous)", default=True)

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        frames = [frame for frame, _ in layers.runtime(_layered(context)).layer.keys()]
        current = context.scene.frame_current
        candidates = [f for f in frames if (f > current if self.next else f < current)]
        if not candidates:
            self.report({"INFO"}, f"no layer key {'after' if self.next else 'before'} {current}")
            return {"CANCELLED"}
        context.scene.frame_set(min(candidates) if self.next else max(candidates))
        return {"FINISHED"}


class POINTANIM_OT_delete_key(bpy.types.Operator):
    """Delete the key at this frame"""

    bl_idname = "pointanim.delete_key"
    bl_label = "Delete Key"
    bl_options = {"REGISTER", "UNDO"}

    frame: IntProperty(name="Frame")

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        obj = _layered(context)
        state = layers.runtime(obj)
        layers.check_active(state, "a key deletion")
        try:
            state.layer.delete_key(self.frame)
        except abi.PluginError as error:
            if error.status == abi.ERROR_NOT_FOUND:
                raise layers.LayerError(f"there is no key at frame {self.frame}") from None
            raise
        layers.commit(obj, state)
        session.recorder_note_delete_key(obj, self.frame)
        return {"FINISHED"}


# ------------------------------------------------------------------ the layer stack


def _stack_changed(obj, state):
    layers.commit(obj, state)
    session.recorder_note_setting(obj)


class POINTANIM_OT_stack_add(bpy.types.Operator):
    """Add an empty layer on top of the stack and make it the current layer"""

    bl_idname = "pointanim.stack_add"
    bl_label = "Add Layer to Stack"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Name", description="Empty: Layer N", options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        from . import props

        obj = _layered(context)
        state = layers.runtime(obj)
        names = state.layer.stack_names()
        wanted = self.name
        if not wanted:
            number = len(names) + 1
            while f"Layer {number}" in names:
                number += 1
            wanted = f"Layer {number}"
        state.layer.stack_add(props.unique_layer_name(names, wanted))
        _stack_changed(obj, state)
        return {"FINISHED"}


class POINTANIM_OT_stack_remove(bpy.types.Operator):
    """Remove the current layer from the stack, with its keys, weight keys and mask"""

    bl_idname = "pointanim.stack_remove"
    bl_label = "Remove Layer from Stack"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        obj = layers.source_of(context.active_object)
        return obj is not None and len(obj.pointanim.stack) > 1

    @_reported
    def execute(self, context):
        obj = _layered(context)
        state = layers.runtime(obj)
        if state.layer.stack_count() < 2:
            raise layers.LayerError(
                "the stack keeps at least one layer (Remove Point Animation removes it all)"
            )
        state.layer.stack_remove(state.layer.stack_current())
        _stack_changed(obj, state)
        return {"FINISHED"}


class POINTANIM_OT_stack_move(bpy.types.Operator):
    """Move the current layer up (towards the top of the stack) or down"""

    bl_idname = "pointanim.stack_move"
    bl_label = "Move Layer"
    bl_options = {"REGISTER", "UNDO"}

    direction: EnumProperty(
        name="Direction",
        items=(
            ("UP", "Up", "Towards the top of the stack"),
            ("DOWN", "Down", "Towards the bottom"),
        ),
    )

    @classmethod
    def poll(cls, context):
        obj = layers.source_of(context.active_object)
        return obj is not None and len(obj.pointanim.stack) > 1

    @_reported
    def execute(self, context):
        obj = _layered(context)
        state = layers.runtime(obj)
        current = state.layer.stack_current()
        target = current + (1 if self.direction == "UP" else -1)
        if not 0 <= target < state.layer.stack_count():
            return {"CANCELLED"}
        state.layer.stack_move(current, target)
        _stack_changed(obj, state)
        return {"FINISHED"}


def _weight_edit(obj, state, what, edit):
    """Runs a weight key edit on the current layer; a muted layer is a LayerError (reported)."""
    layers.check_active(state, what)
    edit()
    layers.commit(obj, state)


class PointAnimDriverChoice(bpy.types.PropertyGroup):
    """One bone of the armature in the driver dialog (its name is the item's name)."""

    use: BoolProperty(name="Use", description="Drive the layer by this bone's rotation")


class POINTANIM_OT_set_drivers(bpy.types.Operator):
    """Make the current layer pose-driven: its keys are placed at poses of these bones of the
    armature (their rotations relative to rest) instead of at frames, so a fix made at a pose
    comes back in every action that reaches it. Chosen before the layer's first key"""

    bl_idname = "pointanim.set_drivers"
    bl_label = "Drive Layer by Pose"
    bl_options = {"REGISTER", "UNDO"}

    bones: StringProperty(
        name="Bones",
        description="The driver bones, comma separated (the dialog lists the armature's bones "
        "to tick instead)",
        options={"SKIP_SAVE"},
    )
    choices: bpy.props.CollectionProperty(type=PointAnimDriverChoice, options={"SKIP_SAVE"})

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    def invoke(self, context, event):
        """A dialog with a check box per bone: the layer's drivers ticked, else the bones
        selected in Pose Mode."""
        obj = layers.source_of(context.active_object)
        if obj is None:
            return self.execute(context)
        armature = posing.armature_of(obj)
        try:
            state = layers.runtime(obj)
        except ERRORS as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        if armature is None:
            return self.execute(context)  # reports why
        chosen = set(state.layer.stack_drivers(state.layer.stack_current()))
        if not chosen:
            chosen = {bone.name for bone in armature.data.bones if bone.select}
        self.choices.clear()
        for name in posing.bone_names(obj):
            item = self.choices.add()
            item.name = name
            item.use = name in chosen
        return context.window_manager.invoke_props_dialog(self)

    def draw(self, context):
        column = self.layout.column(align=True)
        column.label(text="Driver bones:")
        for item in self.choices:
            column.prop(item, "use", text=item.name)

    @_reported
    def execute(self, context):
        obj = _layered(context)
        state = layers.runtime(obj)
        if len(self.choices):
            names = [item.name for item in self.choices if item.use]
        else:
            names = [name.strip() for name in self.bones.split(",") if name.strip()]
        if not names:
            raise layers.LayerError("choose at least one driver bone")
        index = state.layer.stack_current()
        session.set_drivers(obj, state, index, names)
        _stack_changed(obj, state)
        self.report(
            {"INFO"}, f"layer '{state.layer.stack_name(index)}' is driven by {', '.join(names)}"
        )
        return {"FINISHED"}


class POINTANIM_OT_key_weight(bpy.types.Operator):
    """Key the current layer's weight at this frame (the weight shown: its interpolated value,
    1 without weight keys)"""

    bl_idname = "pointanim.key_weight"
    bl_label = "Key Weight at This Frame"
    bl_options = {"REGISTER", "UNDO"}

    frame: IntProperty(name="Frame", description="Default: the current frame")
    value: FloatProperty(name="Weight", description="Default: the weight at that frame")

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        obj = _layered(context)
        state = layers.runtime(obj)
        given = self.properties.is_property_set
        frame = self.frame if given("frame") else context.scene.frame_current
        value = self.value if given("value") else state.layer.weight_at(frame)
        _weight_edit(obj, state, "a weight key", lambda: state.layer.set_weight_key(frame, value))
        session.recorder_note_weight(obj, frame, value)
        return {"FINISHED"}


class POINTANIM_OT_delete_weight_key(bpy.types.Operator):
    """Delete the current layer's weight key at this frame"""

    bl_idname = "pointanim.delete_weight_key"
    bl_label = "Delete Weight Key"
    bl_options = {"REGISTER", "UNDO"}

    frame: IntProperty(name="Frame", description="Default: the current frame")

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        obj = _layered(context)
        state = layers.runtime(obj)
        frame = (
            self.frame if self.properties.is_property_set("frame") else context.scene.frame_current
        )

        def delete():
            try:
                state.layer.delete_weight_key(frame)
            except abi.PluginError as error:
                if error.status == abi.ERROR_NOT_FOUND:
                    raise layers.LayerError(f"there is no weight key at frame {frame}") from None
                raise

        _weight_edit(obj, state, "a weight key deletion", delete)
        session.recorder_note_delete_weight(obj, frame)
        return {"FINISHED"}


def _group_owners(context):
    """Where Mask from Vertex Group looks for a group: the active object, then the layered
    source (the output carries no copy of the skin's groups, layers._give_output_mesh)."""
    active = context.active_object
    source = layers.source_of(active)
    owners = [active] if active is not None else []
    if source is not None and source is not active:
        owners.append(source)
    return owners


class POINTANIM_OT_mask_from_vertex_group(bpy.types.Operator):
    """Set the current layer's mask to a vertex group's weights (vertices outside the group:
    0): the layer shows where the group is"""

    bl_idname = "pointanim.mask_from_vertex_group"
    bl_label = "Mask from Vertex Group"
    bl_options = {"REGISTER", "UNDO"}

    group: StringProperty(
        name="Vertex Group",
        description="A vertex group of the active object, or else of the layered source (the "
        "skin's groups); default: the active group",
    )

    @classmethod
    def poll(cls, context):
        return _has_layer(context) and any(len(o.vertex_groups) > 0 for o in _group_owners(context))

    @_reported
    def execute(self, context):
        obj = _layered(context)
        owners = _group_owners(context)
        name = self.group or next(
            (o.vertex_groups.active.name for o in owners if o.vertex_groups.active), ""
        )
        owner = next((o for o in owners if o.vertex_groups.get(name) is not None), None)
        if owner is None:
            names = " nor ".join(f"'{o.name}'" for o in owners)
            raise layers.LayerError(
                f"neither {names} has a vertex group '{name}'"
                if len(owners) > 1
                else f"{names} has no vertex group '{name}'"
            )
        group = owner.vertex_groups[name]
        state = layers.runtime(obj)
        if len(owner.data.vertices) != state.vertex_count:
            raise layers.LayerError(
                f"'{owner.name}' has {len(owner.data.vertices)} vertices, the layer "
                f"{state.vertex_count}"
            )
        mask = np.zeros(state.vertex_count, dtype=np.float32)
        for vertex in owner.data.vertices:
            for element in vertex.groups:
                if element.group == group.index:
                    mask[vertex.index] = element.weight
        state.layer.set_mask(np.clip(mask, 0.0, 1.0))
        layers.commit(obj, state)
        session.recorder_note_undescribable(obj, "a mask from a vertex group")
        self.report({"INFO"}, f"mask of layer '{layers.current_layer_name(state)}' from '{name}'")
        return {"FINISHED"}


MASK_GROUP_PREFIX = "Mask "


class POINTANIM_OT_mask_to_vertex_group(bpy.types.Operator):
    """Write the current layer's mask to a vertex group of the active object ("Mask <layer>",
    replaced if it exists) and make it the active group: Weight Paint shows it"""

    bl_idname = "pointanim.mask_to_vertex_group"
    bl_label = "Mask to Vertex Group"
    bl_options = {"REGISTER", "UNDO"}

    group: StringProperty(name="Vertex Group", description="Default: Mask <layer name>")

    @classmethod
    def poll(cls, context):
        return _has_layer(context) and context.active_object is not None

    @_reported
    def execute(self, context):
        obj = _layered(context)
        active = context.active_object
        state = layers.runtime(obj)
        if len(active.data.vertices) != state.vertex_count:
            raise layers.LayerError(
                f"'{active.name}' has {len(active.data.vertices)} vertices, the layer "
                f"{state.vertex_count}"
            )
        name = self.group or MASK_GROUP_PREFIX + layers.current_layer_name(state)
        group = active.vertex_groups.get(name) or active.vertex_groups.new(name=name)
        group.remove(list(range(state.vertex_count)))
        mask = state.layer.mask()
        for value in np.unique(mask):
            group.add(np.flatnonzero(mask == value).tolist(), float(value), "REPLACE")
        active.vertex_groups.active_index = group.index
        self.report({"INFO"}, f"mask of layer '{layers.current_layer_name(state)}' in '{name}'")
        return {"FINISHED"}


class POINTANIM_OT_bake_pc2(bpy.types.Operator, ExportHelper):
    """Write the displayed mesh of a frame range to a PC2 point cache (Blender world
    coordinates, one sample per frame) and play it with a Mesh Cache modifier"""

    bl_idname = "pointanim.bake_pc2"
    bl_label = "Bake to PC2"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".pc2"
    filter_glob: StringProperty(default="*.pc2", options={"HIDDEN"})
    frame_start: IntProperty(
        name="Start Frame", description="First frame, the cache's start (default: the scene's)"
    )
    frame_end: IntProperty(
        name="End Frame", description="Last frame, included (default: the scene's)"
    )
    use_scene_range: BoolProperty(
        name="Scene Frame Range",
        description="Bake the scene's frame range (ignores Start and End Frame)",
        default=False,
        options={"SKIP_SAVE"},
    )

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    def invoke(self, context, event):
        if not self.properties.is_property_set("frame_start"):
            self.frame_start = context.scene.frame_start
        if not self.properties.is_property_set("frame_end"):
            self.frame_end = context.scene.frame_end
        if not self.filepath:
            obj = layers.source_of(context.active_object)
            self.filepath = bake.default_path(obj, self.frame_start, self.frame_end)
        return ExportHelper.invoke(self, context, event)

    @_reported
    def execute(self, context):
        scene, given = context.scene, self.properties.is_property_set
        start = self.frame_start if given("frame_start") else scene.frame_start
        end = self.frame_end if given("frame_end") else scene.frame_end
        if self.use_scene_range:
            start, end = scene.frame_start, scene.frame_end
        obj = _layered(context)
        if not self.filepath:
            if not bpy.data.filepath:
                raise layers.LayerError("bake_pc2 needs a filepath (or save the .blend first)")
            self.filepath = bake.default_path(obj, start, end)
        path = bpy.path.abspath(self.filepath)
        bake.bake(context, obj, path, start, end)
        self.report({"INFO"}, f"baked frames {start}..{end} to {path}")
        return {"FINISHED"}


class POINTANIM_OT_export_gltf(bpy.types.Operator, ExportHelper):
    """Write the character as glTF with the layer stack as morph targets and weights animation
    that any glTF viewer plays (the plugin's export): the glTF file the mesh was imported from,
    or without one what Blender's glTF exporter writes of the mesh, its armature and action"""

    bl_idname = "pointanim.export_gltf"
    bl_label = "Export glTF with Point Animation"
    bl_options = {"REGISTER"}

    filename_ext = ".glb"
    filter_glob: StringProperty(default="*.glb", options={"HIDDEN"})
    source_path: StringProperty(
        name="Source glTF",
        description=(
            "The .gltf or .glb the mesh was imported from (its vertices are the layer's); "
            "empty: Blender's glTF exporter writes the mesh, its armature and action"
        ),
        subtype="FILE_PATH",
    )
    tolerance: FloatProperty(
        name="Tolerance",
        description=(
            "Largest distance to the layer's result at any frame "
            "(negative: 1e-3 of the mesh's bounding-box diagonal)"
        ),
        default=-1.0,
        subtype="DISTANCE",
    )

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        obj = _layered(context)
        source = bpy.path.abspath(self.source_path)
        path = bpy.path.abspath(self.filepath)
        report, notes = gltf_export.export_gltf(context, obj, source, path, self.tolerance)
        for note in notes:
            self.report({"WARNING"}, note)
        self.report(
            {"INFO"},
            f"exported {report.key_targets + report.residual_targets} morph targets over "
            f"{report.clips} clip(s), largest error {report.max_regular_error:.3g} "
            f"(tolerance {report.tolerance:.3g}), {report.file_bytes} bytes to {path}",
        )
        return {"FINISHED"}


class POINTANIM_OT_show_live(bpy.types.Operator):
    """Stop showing the bake (turn its Mesh Cache modifier off in the viewport and in renders;
    the modifier and its file stay): the output shows the layer and its live edits again"""

    bl_idname = "pointanim.show_live"
    bl_label = "Back to Live"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        obj = layers.source_of(context.active_object)
        return obj is not None and bake.shown_cache(obj) is not None

    @_reported
    def execute(self, context):
        obj = _layered(context)
        if not bake.show_live(obj):
            raise layers.LayerError(f"no bake is shown on the output of '{obj.name}'")
        layers.update_output(
            obj, context.evaluated_depsgraph_get(), layers.current_frame(context.scene)
        )
        self.report({"INFO"}, "the output shows the live layer again")
        return {"FINISHED"}


class POINTANIM_OT_replay_session(bpy.types.Operator, ImportHelper):
    """Replay a recorded click session on the layer: its strokes are added to the layer's keys
    (Replace Keys: start from an empty layer, as the reference host does); one undo step"""

    bl_idname = "pointanim.replay_session"
    bl_label = "Replay Session"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})
    reset: BoolProperty(
        name="Replace Keys",
        description=(
            "Start from an empty layer, as the reference host does (the layer's keys are "
            "replaced); off: the session's strokes are added to the keys the layer has"
        ),
        default=False,
    )

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        path = bpy.path.abspath(self.filepath)
        obj = _layered(context)
        count, missed = session.replay(context, obj, path, reset=self.reset)
        hidden = bake.live_edit_warning(obj, "the replay")
        if hidden:
            self.report({"WARNING"}, hidden)
        if missed:
            self.report(
                {"WARNING"},
                f"{missed} stroke(s) of {path} were ignored (they hit nothing, or their layer "
                "was not active)",
            )
        else:
            self.report({"INFO"}, f"replayed {count} events of {path}")
        return {"FINISHED"}


class POINTANIM_OT_record_session(bpy.types.Operator, ExportHelper):
    """Start recording the viewport strokes as a click session; run again to stop and write
    the file"""

    bl_idname = "pointanim.record_session"
    bl_label = "Record Session"
    bl_options = {"REGISTER"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json", options={"HIDDEN"})

    @classmethod
    def poll(cls, context):
        return session.recorder is not None or _has_layer(context)

    def invoke(self, context, event):
        if session.recorder is not None:  # stopping: no file browser
            return self.execute(context)
        return ExportHelper.invoke(self, context, event)

    @_reported
    def execute(self, context):
        path = bpy.path.abspath(self.filepath) if self.filepath else ""
        if session.recorder is not None:
            finished = session.stop_recording(path or None)
            self.report({"INFO"}, f"wrote {len(finished.events)} events to {finished.filepath}")
            if finished.diverged:
                self.report(
                    {"WARNING"},
                    "the layer changed during the recording in a way a session cannot describe",
                )
            return {"FINISHED"}
        if not path:
            raise session.SessionError("record_session needs a filepath to start recording")
        directory = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(directory):
            raise session.SessionError(f"{path}: the folder does not exist")
        obj = _layered(context)
        started = session.start_recording(obj, path)
        if started.key_count:
            started.warnings.append(
                f"The layer already has {started.key_count} key(s): a session replays from an "
                "empty layer, so other hosts will not have them."
            )
        if started.weight_key_count or started.masked_layers:
            started.warnings.append(
                f"The stack already has {started.weight_key_count} weight key(s) and "
                f"{started.masked_layers} masked layer(s): other hosts will not have them."
            )
        iterations, strength = started.relax
        defaults = _default_relax()
        if defaults is not None and (iterations, strength) != defaults:
            started.warnings.append(
                "The layer's relax settings are not the defaults; sessions do not carry them."
            )
        for warning in started.warnings:
            self.report({"WARNING"}, warning)
        self.report({"INFO"}, f"recording strokes on '{obj.name}' to {path}")
        return {"FINISHED"}


def _default_relax():
    """The relax settings of a new layer, asked of the plugin (one-triangle layer)."""
    try:
        lib = layers.library()
        layer = abi.Layer(lib, 3, [3], [0, 1, 2])
    except abi.PluginError:
        return None
    try:
        return layer.relax()
    finally:
        layer.close()


class POINTANIM_OT_transfer_layer(bpy.types.Operator):
    """Map the layer's keys onto the edited mesh (after its topology changed): each new vertex
    takes the offsets interpolated at its closest point on the mesh the layer was made on"""

    bl_idname = "pointanim.transfer_layer"
    bl_label = "Transfer Layer to Edited Mesh"
    bl_options = {"REGISTER", "UNDO"}

    tolerance: FloatProperty(
        name="Tolerance",
        description=(
            "New vertices farther than this from the old surface get no offset "
            "(negative: 1% of the old mesh's bounding-box diagonal)"
        ),
        default=-1.0,
        subtype="DISTANCE",
    )

    @classmethod
    def poll(cls, context):
        return _has_layer(context)

    @_reported
    def execute(self, context):
        obj = _layered(context)
        report, unmatched, masked = layers.transfer(context, obj, self.tolerance)
        count = len(obj.pointanim.stack)
        self.report(
            {"WARNING"} if len(unmatched) else {"INFO"},
            f"transferred {count} layer(s) onto {report.vertex_count} vertices: "
            f"{report.matched} matched (largest distance {report.max_distance:.3g}), "
            f"{report.unmatched} unmatched (tolerance {report.tolerance:.3g})",
        )
        if masked:
            self.report(
                {"WARNING"},
                f"the masks of {', '.join(masked)} were reset to 1: a mask is per vertex and "
                "is not transferred (Mask to Vertex Group before editing keeps it)",
            )
        return {"FINISHED"}


class POINTANIM_OT_check_plugin(bpy.types.Operator):
    """Load the plugin library of the preferences and show its version"""

    bl_idname = "pointanim.check_plugin"
    bl_label = "Check Plugin"
    bl_options = {"REGISTER", "INTERNAL"}

    @_reported
    def execute(self, context):
        lib = layers.library()
        self.report({"INFO"}, f"Point Animation plugin {lib.version()} at {lib.path}")
        return {"FINISHED"}


classes = (
    POINTANIM_OT_add_layer,
    POINTANIM_OT_remove_layer,
    POINTANIM_OT_jump_to_key,
    POINTANIM_OT_jump_to_neighbour_key,
    POINTANIM_OT_delete_key,
    POINTANIM_OT_stack_add,
    POINTANIM_OT_stack_remove,
    POINTANIM_OT_stack_move,
    PointAnimDriverChoice,
    POINTANIM_OT_set_drivers,
    POINTANIM_OT_key_weight,
    POINTANIM_OT_delete_weight_key,
    POINTANIM_OT_mask_from_vertex_group,
    POINTANIM_OT_mask_to_vertex_group,
    POINTANIM_OT_bake_pc2,
    POINTANIM_OT_export_gltf,
    POINTANIM_OT_show_live,
    POINTANIM_OT_replay_session,
    POINTANIM_OT_record_session,
    POINTANIM_OT_transfer_layer,
    POINTANIM_OT_check_plugin,
)


register, unregister = bpy.utils.register_classes_factory(classes)
