# SPDX-License-Identifier: MIT
"""Onion skin: ghosts of the displayed mesh a few frames before and after the current one,
drawn over the 3D view with Blender's `gpu` module (issue 18, item 8). Off by default; the
settings are the layered object's (`onion_skin`, `onion_count`, `onion_step`).

A ghost at frame g is what the output shows at g: pa_layer_evaluate(g, skinned(g)). Blender can
evaluate the source's deformers only at the scene's frame, so the skinned positions of other
frames are gathered by setting the scene to them and back, with the add-on's handlers
suspended (the output's mesh is never written, so what is shown, and the frame, are what they
were), outside any draw callback: in a timer after a frame change or a change of the
settings, or compute() from a script. Going back to the frame re-evaluates the animation,
which would drop a pose not keyed yet: the pose of the armatures deforming the source (each
bone's transform channels) is kept and put back.

The skinned frames are cached (those within twice the ghosts' reach of the current frame); an
edit of an Action marks them stale (they are gathered again at the next frame change). The
ghosts are evaluated again when what they depend on changes: the frame, the settings, the
layer's stored text (every edit, undo) or the cached frames; so strokes and undo show at once
and a bone dragged at the current frame costs nothing. While the animation plays only cached
frames are used (setting frames would stop the playback's pace); the frames played fill the
cache.

In a background Blender there is no GPU to draw with: no draw handler is added, the ghosts
can still be computed (the tests check their positions)."""

import bpy
import numpy as np

from . import abi, geometry, layers
from . import pose as posing

MAX_COUNT = 10  # ghosts on each side


class Ghosts:
    """The cache and the last ghosts of one layered object."""

    def __init__(self):
        self.skinned = {}  # frame -> skinned positions (world, glTF axes, float32 (n, 3))
        self.poses = {}  # frame -> (the stack's drivers, its pose there: layers.read_pose)
        self.frames = []  # [(frame, offset: -k before, +k after, Blender world positions)]
        self.version = 0  # of `frames`, for the draw handler's batches
        self.batch_key = None
        self.batches = []
        self.stale = False  # the animation changed: gather the skinned frames again
        self.key = None  # what `frames` were computed from (see compute)


_ghosts = {}  # uid -> Ghosts
_computing = False
draw_handle = None
draw_count = 0  # ghost sets drawn (tests: the drawing code ran to its end)


def ghost_frames(frame, count, step):
    """[(ghost frame, offset)]: count frames before then count after, step apart."""
    count = max(0, min(int(count), MAX_COUNT))
    step = max(1, int(step))
    before = [(frame - k * step, -k) for k in range(count, 0, -1)]
    after = [(frame + k * step, k) for k in range(1, count + 1)]
    return before + after


def enabled(obj):
    return layers.has_layer(obj) and obj.pointanim.onion_skin


def ghosts_of(obj):
    """The Ghosts of `obj` (created empty)."""
    return _ghosts.setdefault(obj.pointanim.uid, Ghosts())


def changed(obj):
    """The layer changed without a new stored text (a rebind after Edit Mode): the ghosts are
    evaluated again."""
    ghosts = _ghosts.get(obj.pointanim.uid)
    if ghosts is not None:
        ghosts.key = None


def mark_stale(scene):
    """The animation changed (an Action was edited, an undo): the cached skinned frames are
    gathered again the next time frame changes are allowed."""
    for ghosts in _ghosts.values():
        ghosts.stale = True


def _armatures(obj):
    return {m.object for m in obj.modifiers if m.type == "ARMATURE" and m.object is not None}


_CHANNELS = ("location", "rotation_quaternion", "rotation_euler", "rotation_axis_angle", "scale")


def _keep_poses(obj):
    """The pose (each bone's transform channels) of the armatures deforming `obj`."""
    return [
        (armature, [[tuple(getattr(bone, c)) for c in _CHANNELS] for bone in armature.pose.bones])
        for armature in _armatures(obj)
        if armature.pose is not None
    ]


def _restore_poses(kept):
    for armature, bones in kept:
        for bone, channels in zip(armature.pose.bones, bones):
            for name, value in zip(_CHANNELS, channels):
                if tuple(getattr(bone, name)) != value:
                    setattr(bone, name, value)


def note_frame(obj, depsgraph, frame):
    """After a frame change: keeps the skinned positions of `frame` (the output was just
    computed from them) so that ghosts at that frame need no frame change of their own."""
    if _computing or not enabled(obj) or float(frame) != int(frame):
        return
    try:
        skinned = layers.skinned_gltf(obj, depsgraph)
        pose = _pose_of_frame(obj, depsgraph)
    except (abi.PluginError, layers.LayerError):
        return
    ghosts = ghosts_of(obj)
    ghosts.skinned[int(frame)] = skinned
    ghosts.poses[int(frame)] = pose


def _drivers(obj):
    state = layers.runtime(obj, verify=False)
    return tuple((index, tuple(names)) for index, names in posing.stack_drivers(state.layer))


def _pose_of_frame(obj, depsgraph):
    """(the stack's drivers, the pose of the frame `depsgraph` evaluated): what a pose layer
    needs besides the skinned positions to evaluate a ghost there."""
    state = layers.runtime(obj, verify=False)
    return _drivers(obj), layers.read_pose(obj, state, depsgraph)


def compute(context, obj, allow_frame_changes=True):
    """The ghosts of `obj` at the scene's frame: [(frame, offset, positions)] with Blender
    world positions (float32 (n, 3)), also kept for drawing. Skinned frames not cached are
    evaluated by setting the scene to them (and back) unless `allow_frame_changes` is off, in
    which case those ghosts are left out. Neither the frame nor the output changes."""
    global _computing
    scene = context.scene
    settings = obj.pointanim
    ghosts = ghosts_of(obj)
    frame, subframe = scene.frame_current, scene.frame_subframe
    wanted = ghost_frames(frame, settings.onion_count, settings.onion_step)
    if ghosts.stale and allow_frame_changes:
        ghosts.skinned.clear()
        ghosts.poses.clear()
        ghosts.stale = False
    drivers = _drivers(obj)
    missing = [
        g
        for g, _ in wanted
        if g not in ghosts.skinned or ghosts.poses.get(g, (None,))[0] != drivers
    ]
    if missing and allow_frame_changes and not _computing:
        _computing = True
        kept = _keep_poses(obj)
        try:
            with layers.suspended():
                for g in missing:
                    scene.frame_set(g)
                    depsgraph = context.evaluated_depsgraph_get()
                    ghosts.skinned[g] = layers.skinned_gltf(obj, depsgraph)
                    ghosts.poses[g] = _pose_of_frame(obj, depsgraph)
        finally:
            with layers.suspended():
                scene.frame_set(frame, subframe=subframe)
                _restore_poses(kept)
                context.view_layer.update()
            _computing = False
    # Only the frames near this one are kept (a playback would otherwise cache every frame).
    reach = max(1, settings.onion_count) * max(1, settings.onion_step)
    for g in [g for g in ghosts.skinned if abs(g - frame) > 2 * reach]:
        del ghosts.skinned[g]
        ghosts.poses.pop(g, None)
    state = layers.runtime(obj, verify=False)
    # The ghosts depend on the frame, the settings, the layer (its stored text, replaced by
    # every edit) and the cached skinned frames: a pose edit at this frame, which fires
    # depsgraph updates all along, changes none of them and costs no evaluation.
    key = (
        frame,
        tuple(wanted),
        state.snapshot,
        tuple(id(ghosts.skinned.get(g)) for g, _ in wanted),
    )
    if key == ghosts.key:
        return ghosts.frames
    result = []
    for g, offset in wanted:
        skinned = ghosts.skinned.get(g)
        ghost_drivers, rotations = ghosts.poses.get(g, (None, None))
        if skinned is None or ghost_drivers != drivers:
            continue
        if rotations is not None:
            state.layer.set_pose(rotations)  # the next evaluation of the frame gives its own
        displayed = state.layer.evaluate(g, skinned)
        result.append((g, offset, geometry.to_blender(displayed)))
    ghosts.frames = result
    ghosts.key = key
    ghosts.version += 1
    return result


def _playing(context):
    """Whether a window plays the animation (a timer's context has no screen of its own)."""
    window_manager = getattr(context, "window_manager", None)
    if window_manager is None:
        return False
    return any(
        window.screen is not None and window.screen.is_animation_playing
        for window in window_manager.windows
    )


_gather = False  # the pending refresh may set frames (after a frame or settings change)


def refresh(scene=None):
    """Recomputes the ghosts of every object with onion skin on and redraws the 3D views;
    returns None (a timer that runs once)."""
    global _gather
    gather, _gather = _gather, False
    context = bpy.context
    scene = scene or context.scene
    if scene is None:
        return None
    changed = False
    for obj in layers.layered_objects(scene):
        if not enabled(obj):
            if obj.pointanim.uid in _ghosts and _ghosts[obj.pointanim.uid].frames:
                _ghosts[obj.pointanim.uid].frames = []
                changed = True
            continue
        try:
            compute(context, obj, allow_frame_changes=gather and not _playing(context))
        except Exception as error:  # never break the frame change for a ghost
            print(f"Point Animation: onion skin of '{obj.name}': {error}")
            continue
        changed = True
    if changed:
        _redraw(context)
    return None


def _redraw(context):
    window_manager = getattr(context, "window_manager", None)
    if window_manager is None:
        return
    for window in window_manager.windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def request(gather=False):
    """After a frame change or a settings change (`gather`: frames may be set to fill the
    cache), or an edit (the cached frames only): the ghosts are recomputed once the event
    loop runs, never inside a frame change or a draw callback. Nothing in a background
    Blender, where nothing draws them (scripts call compute())."""
    global _gather
    if bpy.app.background or _computing:
        return
    _gather = _gather or gather
    if not bpy.app.timers.is_registered(refresh):
        bpy.app.timers.register(refresh, first_interval=0.0)


def any_enabled(scene):
    return scene is not None and any(enabled(obj) for obj in layers.layered_objects(scene))


# ------------------------------------------------------------------ drawing

# Colours of the ghosts before and after the current frame (as Blender's own onion skins:
# earlier frames red, later ones green); the nearest ghost is the most opaque.
BEFORE_COLOUR = (1.0, 0.35, 0.25)
AFTER_COLOUR = (0.3, 0.85, 0.35)


def _edges(obj):
    output = obj.pointanim.output
    mesh = output.data
    edges = np.empty(len(mesh.edges) * 2, dtype=np.int32)
    mesh.edges.foreach_get("vertices", edges)
    return edges.reshape(-1, 2)


def draw_ghosts():
    """The draw handler (POST_VIEW of every 3D view): the ghosts' edges, blended over the
    scene. Batches are made here, the first time a set of ghosts is drawn."""
    global draw_count
    context = bpy.context
    scene = context.scene
    if scene is None:
        return
    import gpu
    from gpu_extras.batch import batch_for_shader

    shader = gpu.shader.from_builtin("3D_UNIFORM_COLOR")
    drew = False
    for obj in layers.layered_objects(scene):
        ghosts = _ghosts.get(obj.pointanim.uid)
        if not enabled(obj) or ghosts is None or not ghosts.frames:
            continue
        output = obj.pointanim.output
        if output is None or not output.visible_get():
            continue
        key = (ghosts.version, len(output.data.edges))
        if ghosts.batch_key != key:
            edges = _edges(obj)
            ghosts.batches = [
                (offset, batch_for_shader(shader, "LINES", {"pos": positions}, indices=edges))
                for _, offset, positions in ghosts.frames
                if len(positions) == len(output.data.vertices)
            ]
            ghosts.batch_key = key
        count = max(1, obj.pointanim.onion_count)
        gpu.state.blend_set("ALPHA")
        shader.bind()
        for offset, batch in ghosts.batches:
            colour = BEFORE_COLOUR if offset < 0 else AFTER_COLOUR
            alpha = 0.6 * (1.0 - (abs(offset) - 1) / (count + 1))
            shader.uniform_float("color", (*colour, alpha))
            batch.draw(shader)
        gpu.state.blend_set("NONE")
        drew = True
    if drew:
        draw_count += 1


def clear():
    """A file was loaded: every cached ghost belongs to the old one."""
    _ghosts.clear()


def can_draw():
    """Whether this Blender has a GPU to draw with (not a background one)."""
    return not bpy.app.background


def register():
    global draw_handle
    if can_draw() and draw_handle is None:
        draw_handle = bpy.types.SpaceView3D.draw_handler_add(draw_ghosts, (), "WINDOW", "POST_VIEW")


def unregister():
    global draw_handle
    if draw_handle is not None:
        bpy.types.SpaceView3D.draw_handler_remove(draw_handle, "WINDOW")
        draw_handle = None
    if bpy.app.timers.is_registered(refresh):
        bpy.app.timers.unregister(refresh)
    _ghosts.clear()
