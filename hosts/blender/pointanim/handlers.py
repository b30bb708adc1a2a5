# SPDX-License-Identifier: MIT
"""Application handlers that keep every output object showing its layer.

- frame_change_post: every frame change (scrubbing, playback, frame_set, renders) evaluates
  the layers of the scene after the depsgraph has evaluated the frame, so the skinned input
  is the frame's.
- depsgraph_update_post: a change of a source's deformation without a frame change (posing a
  bone, editing a modifier) re-evaluates that source. Writing an output tags only the output,
  which is not a source, so this does not feed back.
- undo_post / redo_post: Blender restored the stored layer texts; the runtime layers reload
  from them (and a recording notes the undo or redo).
- load_post: runtime layers of the previous file are dropped; the new file's load lazily.
All handlers are persistent (they survive loading files) and never raise.
"""

import traceback

import bpy
from bpy.app.handlers import persistent

from . import layers, onion, rig, sculpt, session


def _guarded(function):
    def wrapper(*args):
        try:
            function(*args)
        except Exception:  # a handler must never break Blender's frame change or undo
            print("Point Animation: unexpected error in a handler:")
            traceback.print_exc()

    wrapper.__name__ = function.__name__
    return persistent(wrapper)


def _scene_and_depsgraph(args):
    scene = args[0] if args and isinstance(args[0], bpy.types.Scene) else bpy.context.scene
    depsgraph = args[1] if len(args) > 1 and isinstance(args[1], bpy.types.Depsgraph) else None
    return scene, depsgraph


@_guarded
def on_frame_change_post(*args):
    scene, depsgraph = _scene_and_depsgraph(args)
    depsgraph = depsgraph or bpy.context.evaluated_depsgraph_get()
    layers.update_all(scene, depsgraph, in_place=True)
    if not layers.is_suspended() and onion.any_enabled(scene):
        for obj in layers.layered_objects(scene):
            onion.note_frame(obj, depsgraph, layers.current_frame(scene))
        onion.request(gather=True)


@_guarded
def on_depsgraph_update_post(*args):
    if layers.is_suspended():
        return
    scene, depsgraph = _scene_and_depsgraph(args)
    if depsgraph is None:
        return
    changed, edited_meshes, posed = [], set(), set()
    for update in depsgraph.updates:
        original = getattr(update.id, "original", None)
        if isinstance(original, bpy.types.Mesh):
            edited_meshes.add(original.name)  # its data changed (e.g. leaving Edit Mode)
        elif (
            isinstance(original, bpy.types.Object)
            and layers.has_layer(original)
            and (update.is_updated_geometry or update.is_updated_transform)
        ):
            changed.append(original)
        if (
            isinstance(original, bpy.types.Object)
            and original.type == "ARMATURE"
            and (update.is_updated_geometry or update.is_updated_transform)
        ):
            posed.add(original.name)
    # A source the plugin skins is not in the depsgraph: a pose change (a bone moved by hand)
    # reaches it only through its armature, and a change that hands it back to Blender (shown,
    # Edit Mode, a new modifier) through no update of its own.
    for obj in layers.layered_objects(scene):
        if obj not in changed and layers.skinned_by_armature(obj) is not None:
            if layers.skinned_by_armature(obj) in posed or rig.refusal(obj):
                changed.append(obj)
    frame = layers.current_frame(scene)
    for obj in changed:
        if obj.data.name in edited_meshes:  # the rest mesh itself: check its topology
            layers.verify(obj)
            onion.changed(obj)
        layers.update_output(obj, depsgraph, frame)
    if onion.any_enabled(scene):
        if any(isinstance(u.id, bpy.types.Action) for u in depsgraph.updates):
            onion.mark_stale(scene)  # an animation edit: other frames changed
        onion.request()


@_guarded
def on_undo_post(*args):
    scene, _ = _scene_and_depsgraph(args)
    layers.update_all(scene, bpy.context.evaluated_depsgraph_get(), verify=True)
    session.recorder_note_undo_redo(scene)
    onion.mark_stale(scene)
    onion.request(gather=True)


@_guarded
def on_load_post(*args):
    layers.drop_all()
    if session.recorder is not None:
        print(
            f"Point Animation: a file was loaded; the recording goes to {session.recorder.filepath}"
        )
        session.stop_recording()
    scene = bpy.context.scene
    onion.clear()
    sculpt.clear_masks()
    if scene is not None:
        layers.update_all(scene, bpy.context.evaluated_depsgraph_get(), verify=True)
        onion.request(gather=True)


_HANDLERS = (
    (bpy.app.handlers.frame_change_post, on_frame_change_post),
    (bpy.app.handlers.depsgraph_update_post, on_depsgraph_update_post),
    (bpy.app.handlers.undo_post, on_undo_post),
    (bpy.app.handlers.redo_post, on_undo_post),
    (bpy.app.handlers.load_post, on_load_post),
)


def register():
    for handlers, function in _HANDLERS:
        for existing in list(handlers):
            if getattr(existing, "__name__", "") == function.__name__ and (
                getattr(existing, "__module__", "") == function.__module__
            ):
                handlers.remove(existing)
        handlers.append(function)


def unregister():
    for handlers, function in _HANDLERS:
        if function in handlers:
            handlers.remove(function)
