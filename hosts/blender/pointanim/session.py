# SPDX-License-Identifier: MIT
"""Click sessions (click-session-v1): parsing, replay, recording, and the Sculptor that both
the viewport strokes and the replay drive.

Everything a stroke does goes through the same calls in the same order as in the reference
host: set the picker's mesh to the displayed and skinned positions of the current frame, set
camera and brush, press / drag / release, pa_layer_apply_stroke. A stroke made in the viewport
is therefore the stroke its recorded events describe, with the same numbers, and replays to the
same positions in any host.

Coordinates in a session are glTF's (Y up); frame f of a session is Blender's scene frame f
(the glTF importer puts time t at frame t * fps), see docs/blender.md.
"""

import json
import math
import os

import bpy

from . import abi, camera, layers
from . import pose as posing

FORMAT = "pointanim-session"
VERSION = 1
INTERPOLATION_NAMES = tuple(abi.INTERPOLATIONS)
INITIAL_FRAME = 0  # the frame strokes use before a session's first frame event


class SessionError(RuntimeError):
    """A malformed session or a failed event; the message names the file and event index."""


# ------------------------------------------------------------------ parsing


def _constant(name):
    """NaN and Infinity (not JSON, but common): parsed so the event check can name the event."""
    return float(name.replace("Infinity", "inf"))


def _number(value, where, field):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SessionError(f"{where}: '{field}' must be a number")
    if not math.isfinite(value):
        raise SessionError(f"{where}: '{field}' is not finite")
    return float(value)


def _integer(value, where, field):
    number = _number(value, where, field)
    if not number.is_integer():
        raise SessionError(f"{where}: '{field}' must be an integer")
    return int(number)


def _vector(value, where, field):
    if not isinstance(value, list) or len(value) != 3:
        raise SessionError(f"{where}: '{field}' must be an array of 3 numbers")
    return tuple(_number(v, where, f"{field}[{i}]") for i, v in enumerate(value))


# The fields each event may have besides "type" (layers-and-poses.md: unknown fields are
# errors); the plugin's table is names::event_fields in include/pointanim/names.hpp, and
# tests/plugin/names_agree.py checks that the two agree.
EVENT_FIELDS = {
    "camera": ("eye", "target", "up", "fov_y_deg"),
    "ortho_camera": ("eye", "target", "up", "height"),
    "frame": ("frame",),
    "tool": ("name", "radius", "strength", "falloff", "mirror"),
    "interpolation": ("mode",),
    "press": ("x", "y"),
    "drag": ("x", "y"),
    "release": ("x", "y"),
    "delete_key": ("frame",),
    "undo": (),
    "redo": (),
    "layer": ("name",),
    "weight": ("frame", "value"),
    "delete_weight": ("frame",),
    "mute": ("value",),
    "solo": ("value",),
    "drivers": ("joints",),
    "pose_radius": ("value",),
}


def _field(event, name, where):
    if name not in event:
        raise SessionError(f"{where}: '{event['type']}' needs '{name}'")
    return event[name]


def _check_finite_everywhere(value, where):
    """Numbers must be finite anywhere in an event, also in fields this host does not use."""
    if isinstance(value, float) and not math.isfinite(value):
        raise SessionError(f"{where}: a number is not finite")
    if isinstance(value, dict):
        for item in value.values():
            _check_finite_everywhere(item, where)
    elif isinstance(value, list):
        for item in value:
            _check_finite_everywhere(item, where)


def _parse_event(raw, where):
    if not isinstance(raw, dict):
        raise SessionError(f"{where}: an event must be an object")
    if "type" not in raw or not isinstance(raw["type"], str):
        raise SessionError(f"{where}: an event needs a 'type' string")
    _check_finite_everywhere(raw, where)
    kind = raw["type"]
    if kind in EVENT_FIELDS:
        for name in raw:
            if name != "type" and name not in EVENT_FIELDS[kind]:
                allowed = " ".join(EVENT_FIELDS[kind])
                raise SessionError(
                    f"{where}: unknown field '{name}' in '{kind}' ("
                    + (f"its fields are {allowed}" if allowed else "it has no other fields")
                    + ")"
                )
    event = {"type": kind}
    if kind == "camera":
        event["eye"] = _vector(_field(raw, "eye", where), where, "eye")
        event["target"] = _vector(_field(raw, "target", where), where, "target")
        event["up"] = _vector(_field(raw, "up", where), where, "up")
        fov = _number(_field(raw, "fov_y_deg", where), where, "fov_y_deg")
        if not 0.0 < fov < 180.0:
            raise SessionError(f"{where}: 'fov_y_deg' must be between 0 and 180, not {fov}")
        event["fov_y_deg"] = fov
    elif kind == "ortho_camera":  # layers-and-poses.md, "Orthographic views"
        event["eye"] = _vector(_field(raw, "eye", where), where, "eye")
        event["target"] = _vector(_field(raw, "target", where), where, "target")
        event["up"] = _vector(_field(raw, "up", where), where, "up")
        event["height"] = _number(_field(raw, "height", where), where, "height")
        if not event["height"] > 0.0:
            raise SessionError(f"{where}: 'height' must be > 0, not {event['height']}")
    elif kind in ("frame", "delete_key", "delete_weight"):
        event["frame"] = _integer(_field(raw, "frame", where), where, "frame")
    elif kind == "layer":  # layers-and-poses.md, "New events"
        name = _field(raw, "name", where)
        if not isinstance(name, str) or not name:
            raise SessionError(f"{where}: 'name' must be a non-empty string, not {name!r}")
        event["name"] = name
    elif kind == "weight":
        event["frame"] = _integer(_field(raw, "frame", where), where, "frame")
        event["value"] = _number(_field(raw, "value", where), where, "value")
    elif kind in ("mute", "solo"):
        value = _field(raw, "value", where)
        if not isinstance(value, bool):
            raise SessionError(f"{where}: 'value' must be true or false, not {value!r}")
        event["value"] = value
    elif kind == "drivers":  # layers-and-poses.md, "Pose-driven layers"
        joints = _field(raw, "joints", where)
        if not isinstance(joints, list) or not joints:
            raise SessionError(
                f"{where}: 'joints' must be a non-empty list of joint names, not {joints!r}"
            )
        for index, joint in enumerate(joints):
            if not isinstance(joint, str) or not joint:
                raise SessionError(
                    f"{where}: 'joints' entry {index} must be a non-empty joint name, not "
                    f"{joint!r}"
                )
        event["joints"] = list(joints)
    elif kind == "pose_radius":
        event["value"] = _number(_field(raw, "value", where), where, "value")
        if not event["value"] > 0.0:
            raise SessionError(
                f"{where}: 'value' must be a radius > 0 (radians), not {event['value']}"
            )
    elif kind == "tool":
        name = _field(raw, "name", where)
        if name not in abi.TOOLS:
            raise SessionError(f"{where}: unknown tool '{name}' (one of {', '.join(abi.TOOLS)})")
        event["name"] = name
        event["radius"] = _number(_field(raw, "radius", where), where, "radius")
        if event["radius"] <= 0.0:
            raise SessionError(f"{where}: 'radius' must be > 0")
        event["strength"] = _number(raw.get("strength", 1.0), where, "strength")
        falloff = raw.get("falloff", abi.DEFAULT_FALLOFF)
        if falloff not in abi.FALLOFFS:
            raise SessionError(
                f"{where}: unknown falloff '{falloff}' (one of {', '.join(abi.FALLOFFS)})"
            )
        event["falloff"] = falloff
        mirror = raw.get("mirror")
        if mirror is not None and mirror not in abi.MIRRORS:
            raise SessionError(
                f"{where}: unknown mirror {mirror!r} (one of {', '.join(abi.MIRRORS)})"
            )
        event["mirror"] = mirror
    elif kind == "interpolation":
        mode = raw.get("mode", abi.DEFAULT_INTERPOLATION)
        if mode not in abi.INTERPOLATIONS:
            raise SessionError(
                f"{where}: unknown interpolation '{mode}' (one of {', '.join(abi.INTERPOLATIONS)})"
            )
        event["mode"] = mode
    elif kind in ("press", "drag", "release"):
        event["x"] = _number(_field(raw, "x", where), where, "x")
        event["y"] = _number(_field(raw, "y", where), where, "y")
    elif kind in ("undo", "redo"):
        pass
    else:
        raise SessionError(f"{where}: unknown event type '{kind}'")
    return event


def parse_session(text, source):
    """{'width', 'height', 'events'} of a session document; SessionError names `source` and
    the event index for anything the format does not allow."""
    try:
        document = json.loads(text, parse_constant=_constant)
    except ValueError as error:
        raise SessionError(f"{source}: not valid JSON: {error}") from None
    if not isinstance(document, dict):
        raise SessionError(f"{source}: a session is a JSON object")
    if document.get("format") != FORMAT:
        raise SessionError(f"{source}: 'format' must be '{FORMAT}', not {document.get('format')!r}")
    version = document.get("version")
    if isinstance(version, bool) or version != VERSION:
        raise SessionError(f"{source}: unsupported session version {version!r} (this reads 1)")
    viewport = document.get("viewport")
    if not isinstance(viewport, dict):
        raise SessionError(f"{source}: 'viewport' with width and height is required")
    size = []
    for name in ("width", "height"):
        value = viewport.get(name)
        if isinstance(value, bool) or not isinstance(value, int) or value <= 0:
            raise SessionError(f"{source}: viewport '{name}' must be a positive integer")
        size.append(value)
    raw_events = document.get("events")
    if not isinstance(raw_events, list):
        raise SessionError(f"{source}: 'events' must be an array")
    events = []
    have_camera = have_tool = in_stroke = False
    for index, raw in enumerate(raw_events):
        where = f"{source}: event {index}"
        event = _parse_event(raw, where)
        kind = event["type"]
        if in_stroke and kind not in ("press", "drag", "release"):
            # as the reference host: a stroke's frame, brush and layer are those of its press
            raise SessionError(f"{where}: '{kind}' inside a stroke (release it first)")
        if kind in ("camera", "ortho_camera"):
            have_camera = True
        elif kind == "tool":
            have_tool = True
        elif kind == "press":
            if not have_camera:
                raise SessionError(f"{where}: 'press' before any 'camera' event")
            if not have_tool:
                raise SessionError(f"{where}: 'press' before any 'tool' event")
            if in_stroke:
                raise SessionError(f"{where}: 'press' inside a stroke (no 'release' before it)")
            in_stroke = True
        elif kind in ("drag", "release"):
            if not in_stroke:
                raise SessionError(f"{where}: '{kind}' without a 'press'")
            in_stroke = kind == "drag"
        events.append(event)
    if in_stroke:
        raise SessionError(f"{source}: the session ends inside a stroke (no 'release')")
    return {"width": size[0], "height": size[1], "events": events}


def load_session(path):
    try:
        with open(path, "r", encoding="utf-8") as file:
            text = file.read()
    except OSError as error:
        raise SessionError(f"{path}: cannot be read: {error.strerror}") from None
    return parse_session(text, path)


# ------------------------------------------------------------------ the sculptor


class Sculptor:
    """Session semantics on one layered object at the scene's frames: what a replay does event
    by event, and what a viewport stroke does in the same order."""

    def __init__(self, context, obj):
        self.context = context
        self.scene = context.scene
        self.obj = obj
        self.state = layers.runtime(obj)
        self.picker = self.state.ensure_picker()
        self.stroke = None  # (frame, skinned, displayed) while a stroke is in progress

    def set_camera(self, session_camera, viewport):
        """A camera.SessionCamera (perspective) or camera.OrthoSessionCamera."""
        session_camera.apply(self.picker, viewport)

    def set_brush(self, tool, radius, strength, falloff):
        self.picker.set_brush(tool, radius, strength, falloff)

    def set_mirror(self, axis):
        """The plugin's mirror plane for later strokes ("x", "y", "z"; None: off)."""
        self.state.layer.set_mirror(axis)

    def set_frame(self, frame):
        self.scene.frame_set(int(frame))

    def set_interpolation(self, mode):
        self.state.layer.set_interpolation(mode)

    def select_layer(self, name):
        """The `layer` event: makes `name` current, created empty on top when new."""
        layer = self.state.layer
        index = layer.stack_find(name)
        if index is None:
            layer.stack_add(name)
        else:
            layer.stack_select(index)

    def set_drivers(self, joints):
        """The `drivers` event: the current layer becomes pose-driven by these bones of the
        source's armature (the reference host checks them against the skin's joints)."""
        set_drivers(self.obj, self.state, self.state.layer.stack_current(), joints)

    def set_pose_radius(self, radius):
        self.state.layer.stack_set_pose_radius(self.state.layer.stack_current(), radius)

    def press(self, x, y):
        """Starts a stroke at session pixel (x, y); the SurfacePoint, or None on a miss. The
        pick sees the displayed stack; erase moves toward the stack without the current layer
        (for one layer: the skinned mesh), so that it scales the current layer's offset, as
        in the reference host (src/host/replay.cpp)."""
        frame = self.scene.frame_current
        skinned, displayed = layers.evaluate(
            self.obj, self.context.evaluated_depsgraph_get(), frame
        )
        base = self.state.layer.evaluate_without_current(frame, skinned)
        self.picker.set_mesh(displayed, base)
        point = self.picker.press(x, y)
        # The pose of the press's frame, given again at the release: a stroke on a pose
        # layer edits the key of that pose, whatever was evaluated in between.
        rotations = layers.read_pose(self.obj, self.state, self.context.evaluated_depsgraph_get())
        self.stroke = (frame, skinned, displayed, rotations) if point is not None else None
        return point

    def drag(self, x, y, preview=False):
        self.picker.drag(x, y)
        if preview:
            self._show_result()

    def release(self, x, y):
        """Ends the stroke and commits its result into the current layer at the stroke's frame
        (a key; the mask for the mask tools). False when the current layer is not active
        (muted, or not solo while another is): nothing changed, as in the reference host."""
        frame, skinned, _, rotations = self.stroke
        self.stroke = None
        self.picker.release(x, y)
        try:
            if rotations is not None:
                self.state.layer.set_pose(rotations)
            self.state.layer.apply_stroke(self.picker, frame, skinned)
        except abi.PluginError as error:
            if error.status != abi.ERROR_INACTIVE_LAYER:
                raise
            return False
        return True

    def cancel(self, x, y):
        """Ends the stroke without committing it; the output shows the layer again."""
        if self.stroke is not None:
            self.picker.release(x, y)
            self.stroke = None
        self.show_layer()

    def _show_result(self):
        _, _, displayed, _ = self.stroke
        vertices, positions = self.picker.result()
        preview = displayed.copy()
        if len(vertices):
            preview[vertices] = positions
        layers.write_output(self.obj, preview)

    def show_layer(self):
        layers.update_output(
            self.obj, self.context.evaluated_depsgraph_get(), layers.current_frame(self.scene)
        )

    def commit(self):
        """Stores the layer (the undo step's text) and shows it."""
        layers.commit(self.obj, self.state)


def set_drivers(obj, state, index, joints):
    """Makes layer `index` of `obj`'s stack pose-driven by `joints`, bones of the armature
    of its Armature modifier; SessionError when one is not a bone there or the layer has keys
    (drivers come before a layer's first key; the plugin refuses them after)."""
    layer = state.layer
    name = layer.stack_name(index)
    armature = posing.armature_of(obj)
    if armature is None:
        raise SessionError(
            f"layer '{name}' cannot be pose-driven: '{obj.name}' has no Armature modifier with "
            "an armature to read the pose from"
        )
    bones = posing.bone_names(obj)
    for joint in joints:
        if joint not in bones:
            raise SessionError(
                f"'{joint}' is not a bone of the armature '{armature.name}' (bones: "
                f"{', '.join(bones) or 'none'})"
            )
    keys = layer.stack_info(index)[0]
    if keys:
        raise SessionError(
            f"layer '{name}' has {keys} key{'s' if keys != 1 else ''}: its drivers must be chosen "
            "before its first key (delete the keys, or add a new layer for the pose)"
        )
    layer.stack_set_drivers(index, list(joints))


def replay(context, obj, path, reset=True):
    """Replays the session at `path` on `obj`'s layer. With `reset` the layer starts as the
    reference host's does: no keys, no history, default interpolation; it keeps its relax
    settings (a session has none: use the defaults for portable sessions). Returns (events
    replayed, strokes ignored: their press hit nothing or their layer was not active). The
    scene's frame is restored afterwards."""
    if recorder is not None:
        raise SessionError("stop recording the session before replaying one")
    session = load_session(path)
    if reset:
        layers.reset_runtime(obj)
    sculptor = Sculptor(context, obj)
    scene = context.scene
    start_frame = scene.frame_current
    viewport = (session["width"], session["height"])
    missed = 0
    skipping = False

    def inactive(index, what):
        print(
            f"Point Animation: {path}: event {index}: {what} on layer "
            f"'{layers.current_layer_name(sculptor.state)}', which is not active (muted, or "
            "not solo while another layer is); ignored"
        )

    with layers.suspended():
        sculptor.set_frame(INITIAL_FRAME)
        try:
            for index, event in enumerate(session["events"]):
                try:
                    kind = event["type"]
                    if kind == "camera":
                        sculptor.set_camera(
                            camera.SessionCamera(
                                event["eye"], event["target"], event["up"], event["fov_y_deg"]
                            ),
                            viewport,
                        )
                    elif kind == "ortho_camera":
                        sculptor.set_camera(
                            camera.OrthoSessionCamera(
                                event["eye"], event["target"], event["up"], event["height"]
                            ),
                            viewport,
                        )
                    elif kind == "frame":
                        sculptor.set_frame(event["frame"])
                    elif kind == "tool":
                        sculptor.set_brush(
                            event["name"], event["radius"], event["strength"], event["falloff"]
                        )
                        sculptor.set_mirror(event["mirror"])
                    elif kind == "interpolation":
                        sculptor.set_interpolation(event["mode"])
                    elif kind == "press":
                        skipping = sculptor.press(event["x"], event["y"]) is None
                        if skipping:
                            missed += 1
                            print(
                                f"Point Animation: {path}: event {index}: the press hits "
                                "nothing; the stroke is ignored"
                            )
                    elif kind == "drag":
                        if not skipping:
                            sculptor.drag(event["x"], event["y"])
                    elif kind == "release":
                        if not skipping and not sculptor.release(event["x"], event["y"]):
                            missed += 1
                            inactive(index, "stroke")
                        skipping = False
                    elif kind in ("delete_key", "delete_weight", "weight"):
                        layer = sculptor.state.layer
                        try:
                            if kind == "delete_key":
                                layer.delete_key(event["frame"])
                            elif kind == "delete_weight":
                                layer.delete_weight_key(event["frame"])
                            else:
                                layer.set_weight_key(event["frame"], event["value"])
                        except abi.PluginError as error:
                            if error.status == abi.ERROR_INACTIVE_LAYER:
                                inactive(index, kind.replace("_", " "))
                            elif error.status == abi.ERROR_NOT_FOUND and kind != "weight":
                                what = "key" if kind == "delete_key" else "weight key"
                                raise SessionError(
                                    f"{path}: event {index} ({kind}): no {what} at frame "
                                    f"{event['frame']} on layer "
                                    f"'{layers.current_layer_name(sculptor.state)}'"
                                ) from None
                            else:
                                raise
                    elif kind == "layer":
                        sculptor.select_layer(event["name"])
                    elif kind == "drivers":
                        try:
                            sculptor.set_drivers(event["joints"])
                        except SessionError as error:
                            raise SessionError(f"{path}: event {index} (drivers): {error}")
                    elif kind == "pose_radius":
                        sculptor.set_pose_radius(event["value"])
                    elif kind in ("mute", "solo"):
                        layer = sculptor.state.layer
                        setter = layer.stack_set_mute if kind == "mute" else layer.stack_set_solo
                        setter(layer.stack_current(), event["value"])
                    elif kind in ("undo", "redo"):
                        try:
                            getattr(sculptor.state.layer, kind)()
                        except abi.PluginError as error:
                            if error.status != abi.ERROR_NOT_FOUND:
                                raise
                            print(
                                f"Point Animation: {path}: event {index}: nothing to {kind}; "
                                "ignored"
                            )
                except abi.PluginError as error:
                    raise SessionError(
                        f"{path}: event {index} ({event['type']}): {error}"
                    ) from None
        except BaseException:
            layers.discard_runtime(obj)  # back to the stored layer: a failed replay changes nothing
            raise
        finally:
            scene.frame_set(start_frame)
    sculptor.commit()
    return len(session["events"]), missed


# ------------------------------------------------------------------ recording

recorder = None  # the Recorder while a session is being recorded


FIRST_LAYER = "Layer 1"  # the one layer of a new stack, where a replay starts
# (mute, solo, interpolation, drivers, pose radius): a new layer's; a time layer has no drivers
# and no radius (None).
_NEW_LAYER = (False, False, abi.DEFAULT_INTERPOLATION, (), None)
_NEW_POSE_RADIUS = 0.5  # a layer's radius once it is pose-driven (pointanim.h)


def stack_settings(layer):
    """(names bottom to top, the current layer's name, {name: (mute, solo, interpolation,
    drivers, pose radius)}) of a runtime stack. Interpolation is the current layer's in the
    ABI: each layer is selected in turn to read it, and the current one selected again
    (selection is a setting, no undo step, and the stored text is unchanged)."""
    current = layer.stack_current()
    names = layer.stack_names()
    settings = {}
    try:
        for index, name in enumerate(names):
            mute, solo, _ = layer.stack_flags(index)
            layer.stack_select(index)
            drivers = tuple(layer.stack_drivers(index))
            radius = layer.stack_pose_radius(index) if drivers else None
            settings[name] = (mute, solo, layer.interpolation(), drivers, radius)
    finally:
        layer.stack_select(current)
    return names, names[current], settings


class Recorder:
    """Collects the events of the viewport edits on one layered object.

    The stack (layers-and-poses.md): `model` is what the replay's stack will be, {name:
    (mute, solo, interpolation)} and its current layer; before every recorded edit and after
    every change of a setting (the layer list's selection, mute, solo, a new layer,
    interpolation) `_sync` writes the `layer`, `mute`, `solo` and `interpolation` events that
    bring it to the Blender stack's. Reordering needs no event (the layers add up); a layer
    removed is muted in the replay; a renamed or removed layer that the session edited, and a
    mask set from a vertex group, cannot be described: they are warned about (`diverged`).

    Blender's undo is the user's undo: when it restores a layer state this recording made, it
    becomes an `undo` (or `redo`) event if it reverted an edit (stroke, key deletion, weight
    key), or the setting events that restore the settings if it reverted a setting change
    (sessions cannot undo those). `history` holds the stored layer text after each recorded
    change to recognise them.
    """

    def __init__(self, filepath, obj):
        self.filepath = filepath
        self.uid = obj.pointanim.uid
        self.object_name = obj.name
        self.events = []
        self.viewport = None
        self.last_camera = None
        self.last_frame = None
        self.last_brush = None
        self.history = [layers.stored_text(obj)]
        self.kinds = [None]
        self.cursor = 0
        self.diverged = False
        self.warnings = []  # shown in the panel while recording (reports are cut short)
        self.model = {FIRST_LAYER: _NEW_LAYER}
        self.model_current = FIRST_LAYER
        self.edited = set()  # layers the session has edited
        state = layers.runtime(obj)
        self._sync(state, select_current=True)
        if not self.events or self.events[-1]["type"] != "interpolation":
            # as before stacks: the session states the current layer's interpolation first
            self.events.append({"type": "interpolation", "mode": state.layer.interpolation()})
        self.relax = state.layer.relax()
        infos = [state.layer.stack_info(index) for index in range(state.layer.stack_count())]
        self.key_count = sum(info[0] for info in infos)
        self.weight_key_count = sum(info[1] for info in infos)
        self.masked_layers = sum(1 for info in infos if info[2])

    def matches(self, obj):
        return obj is not None and obj.pointanim.uid == self.uid

    def _warn(self, message):
        if message not in self.warnings:
            self.warnings.append(message)
            print(f"Point Animation: recording: {message}")
        self.diverged = True

    def _select(self, name):
        if self.model_current != name:
            self.events.append({"type": "layer", "name": name})
        self.model.setdefault(name, _NEW_LAYER)
        self.model_current = name

    def _sync(self, state, select_current=False):
        """Writes the events that make the replay's stack settings the Blender stack's; with
        `select_current` (before an edit) its current layer too (a selection alone changes
        nothing the replay shows, so it waits for the next edit)."""
        names, current, settings = stack_settings(state.layer)
        for name in list(self.model):
            if name in settings:
                continue
            if name in self.edited:
                self._warn(
                    f"the layer '{name}' was renamed or removed during the recording: the "
                    "session goes on without it (a session cannot rename or remove layers)"
                )
            if self.model[name][:2] != (True, False):  # gone: it shows nothing in the replay
                self._select(name)
                if not self.model[name][0]:
                    self.events.append({"type": "mute", "value": True})
                if self.model[name][1]:
                    self.events.append({"type": "solo", "value": False})
                self.model[name] = (True, False, *self.model[name][2:])
        for name in names:
            want = settings[name]
            have = self.model.get(name)
            if have == want or (have is None and want == _NEW_LAYER):
                continue
            self._select(name)
            have = self.model[name]
            for field, kind in ((0, "mute"), (1, "solo")):
                if have[field] != want[field]:
                    self.events.append({"type": kind, "value": want[field]})
            if have[2] != want[2]:
                self.events.append({"type": "interpolation", "mode": want[2]})
            have_radius = have[4]
            if have[3] != want[3]:
                if want[3]:  # drivers are set before the layer's first key, here as there
                    self.events.append({"type": "drivers", "joints": list(want[3])})
                    have_radius = _NEW_POSE_RADIUS
                else:
                    self._warn(
                        f"the layer '{name}' is time-driven again (removed and added?): a "
                        "session cannot make a pose layer time-driven"
                    )
            if want[4] is not None and want[4] != have_radius:
                self.events.append({"type": "pose_radius", "value": float(want[4])})
            self.model[name] = want
        if select_current:
            self._select(current)

    def _edit(self, obj, kind):
        del self.history[self.cursor + 1 :]
        del self.kinds[self.cursor + 1 :]
        self.history.append(layers.stored_text(obj))
        self.kinds.append(kind)
        self.cursor += 1

    def _before_edit(self, obj):
        state = layers.runtime(obj)
        self._sync(state, select_current=True)
        self.edited.add(self.model_current)

    def stroke(self, obj, session_camera, frame, brush, points, mirror=None):
        """A committed stroke: points are [(type, x, y)] in session pixels; `mirror` the
        plugin's mirror plane it was made with (None: off)."""
        self._before_edit(obj)
        key = session_camera.key()
        if key != self.last_camera:
            self.events.append(session_camera.event())
            self.last_camera = key
        if frame != self.last_frame:
            self.events.append({"type": "frame", "frame": int(frame)})
            self.last_frame = frame
        if (brush, mirror) != self.last_brush:
            tool, radius, strength, falloff = brush
            event = {
                "type": "tool",
                "name": tool,
                "radius": radius,
                "strength": strength,
                "falloff": falloff,
            }
            if mirror is not None:
                event["mirror"] = mirror
            self.events.append(event)
            self.last_brush = (brush, mirror)
        for kind, x, y in points:
            self.events.append({"type": kind, "x": float(x), "y": float(y)})
        self._edit(obj, "edit")

    def delete_key(self, obj, frame):
        self._before_edit(obj)
        self.events.append({"type": "delete_key", "frame": int(frame)})
        self._edit(obj, "edit")

    def weight(self, obj, frame, value):
        self._before_edit(obj)
        self.events.append({"type": "weight", "frame": int(frame), "value": float(value)})
        self._edit(obj, "edit")

    def delete_weight(self, obj, frame):
        self._before_edit(obj)
        self.events.append({"type": "delete_weight", "frame": int(frame)})
        self._edit(obj, "edit")

    def setting(self, obj):
        """After a change of the stack's settings (selection, mute, solo, interpolation, a
        layer added, removed, renamed or moved)."""
        self._sync(layers.runtime(obj))
        self._edit(obj, "setting")

    def interpolation(self, obj, mode):
        self.setting(obj)

    def undescribable(self, obj, what):
        """An edit that no session event describes (a mask from a vertex group)."""
        self._warn(f"{what} cannot be recorded in a session: other hosts will not have it")
        self._edit(obj, "undescribable")

    def undo_or_redo(self, obj):
        """Called after Blender's undo or redo changed the stored text of the object. One
        Blender step may hold several recorded changes (dragging the weight field keys the
        weight at every step of the drag): the nearest recorded state with that text, before
        or after, is the one restored, and each change between is undone or redone."""
        content = layers.stored_text(obj)
        if content == self.history[self.cursor]:
            return
        back = [j for j in range(self.cursor - 1, -1, -1) if self.history[j] == content]
        ahead = [j for j in range(self.cursor + 1, len(self.history)) if self.history[j] == content]
        if back:
            for index in range(self.cursor, back[0], -1):
                self._restored(obj, self.kinds[index], "undo")
            self.cursor = back[0]
        elif ahead:
            for index in range(self.cursor + 1, ahead[0] + 1):
                self._restored(obj, self.kinds[index], "redo")
            self.cursor = ahead[0]
        else:
            self.diverged = True
            print(
                "Point Animation: the layer changed in a way the recorded session cannot "
                "describe (an undo past the start of the recording?)"
            )

    def _restored(self, obj, kind, direction):
        if kind == "edit":
            self.events.append({"type": direction})
        elif kind == "setting":
            self._sync(layers.runtime(obj))
        elif direction == "redo":  # its undo needed no event: the session never had it
            self._warn("a redo of an edit that the session does not have")

    def document(self):
        width, height = self.viewport if self.viewport is not None else (1920, 1080)
        scene = bpy.context.scene
        return {
            "format": FORMAT,
            "version": VERSION,
            "viewport": {"width": int(width), "height": int(height)},
            "recorded_by": {
                "host": "blender",
                "blender": bpy.app.version_string,
                "object": self.object_name,
                "fps": scene.render.fps / scene.render.fps_base,
            },
            "events": self.events,
        }

    def write(self):
        write_text_atomic(self.filepath, json.dumps(self.document(), indent=1) + "\n")


def write_text_atomic(path, text):
    """Writes the file whole or not at all: a temporary file beside it, then a rename."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path, data):
    directory = os.path.dirname(os.path.abspath(path))
    temporary = os.path.join(directory, f".{os.path.basename(path)}.{os.getpid()}.tmp")
    try:
        with open(temporary, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
        os.replace(temporary, path)
    except OSError as error:
        try:
            os.remove(temporary)
        except OSError:
            pass
        raise SessionError(f"{path}: cannot be written: {error.strerror}") from None


def start_recording(obj, filepath):
    global recorder
    if recorder is not None:
        raise SessionError(f"already recording to {recorder.filepath}")
    recorder = Recorder(filepath, obj)
    return recorder


def stop_recording(filepath=None):
    """Writes the recorded session; returns the Recorder."""
    global recorder
    if recorder is None:
        raise SessionError("no session is being recorded")
    finished = recorder
    if filepath:
        finished.filepath = filepath
    finished.write()
    recorder = None
    return finished


def recorder_note_interpolation(obj, mode):
    if recorder is not None and recorder.matches(obj):
        recorder.interpolation(obj, mode)


def recorder_note_delete_key(obj, frame):
    if recorder is not None and recorder.matches(obj):
        recorder.delete_key(obj, frame)


def recorder_note_weight(obj, frame, value):
    if recorder is not None and recorder.matches(obj):
        recorder.weight(obj, frame, value)


def recorder_note_delete_weight(obj, frame):
    if recorder is not None and recorder.matches(obj):
        recorder.delete_weight(obj, frame)


def recorder_note_setting(obj):
    if recorder is not None and recorder.matches(obj):
        recorder.setting(obj)


def recorder_note_undescribable(obj, what):
    if recorder is not None and recorder.matches(obj):
        recorder.undescribable(obj, what)


def recorder_note_undo_redo(scene):
    if recorder is None:
        return
    for obj in layers.layered_objects(scene):
        if recorder.matches(obj):
            recorder.undo_or_redo(obj)
