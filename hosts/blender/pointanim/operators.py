# SPDX-License-Identifier: MIT
"""The add-on's operators (also the headless scripting interface, see docs/blender.md).

Every operator acts on the active object's layer (the active object, or the source of the
active output object). Problems are reported in Blender's report (an ERROR report; a script
calling the operator gets a RuntimeError with that message), never as a traceback.
"""

import os

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import abi, bake, camera, layers, session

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
    """Go to the layer's previous or next key (the timeline's Up/Down arrows stop at the
    layer's keys too, with the output object selected)"""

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
        report, unmatched = layers.transfer(context, obj, self.tolerance)
        self.report(
            {"WARNING"} if len(unmatched) else {"INFO"},
            f"transferred {report.keys} key(s) onto {report.vertex_count} vertices: "
            f"{report.matched} matched (largest distance {report.max_distance:.3g}), "
            f"{report.unmatched} unmatched (tolerance {report.tolerance:.3g})",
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
    POINTANIM_OT_bake_pc2,
    POINTANIM_OT_show_live,
    POINTANIM_OT_replay_session,
    POINTANIM_OT_record_session,
    POINTANIM_OT_transfer_layer,
    POINTANIM_OT_check_plugin,
)


register, unregister = bpy.utils.register_classes_factory(classes)
