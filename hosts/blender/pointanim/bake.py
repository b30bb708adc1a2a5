# SPDX-License-Identifier: MIT
"""Bake to PC2: the displayed mesh of a frame range, and a Mesh Cache modifier that plays it.

PC2 (POINTCACHE2): 12-byte signature "POINTCACHE2\\0", int32 version 1, int32 point count,
float32 start frame, float32 sample rate 1.0, int32 sample count, then float32 x, y, z per
point per sample, little-endian. Here: Blender world coordinates, the source mesh's vertex
order, one sample per frame, start frame = the first baked frame.
"""

import os
import struct

import bpy
import numpy as np

from . import geometry, layers, session

CACHE_MODIFIER_NAME = "Point Animation Cache"


def default_path(obj, frame_start, frame_end):
    """Where a bake goes unless told: beside the .blend, named after it, the object and the
    frame range ("shot.Body.1-250.pc2"); "untitled..." in the current folder for an unsaved
    file (the file browser lets the user move it)."""
    blend = bpy.data.filepath
    stem = os.path.splitext(os.path.basename(blend))[0] if blend else "untitled"
    folder = os.path.dirname(blend) if blend else os.getcwd()
    name = bpy.path.clean_name(obj.name) if obj is not None else "layer"
    return os.path.join(folder, f"{stem}.{name}.{frame_start}-{frame_end}.pc2")


def pc2_bytes(samples, start_frame):
    """samples: float32 (sample count, point count, 3)."""
    data = np.ascontiguousarray(samples, dtype="<f4")
    count, points, _ = data.shape
    header = b"POINTCACHE2\0" + struct.pack("<iiffi", 1, points, float(start_frame), 1.0, count)
    return header + data.tobytes()


def read_pc2(path):
    """(start frame, float32 (samples, points, 3)) of a PC2 file; for tests and checks."""
    with open(path, "rb") as file:
        data = file.read()
    if len(data) < 32 or data[:12] != b"POINTCACHE2\0":
        raise ValueError(f"{path}: not a PC2 file")
    version, points, start, rate, samples = struct.unpack("<iiffi", data[12:32])
    if version != 1 or len(data) != 32 + samples * points * 12:
        raise ValueError(f"{path}: bad PC2 header or size")
    xyz = np.frombuffer(data, dtype="<f4", offset=32).reshape(samples, points, 3)
    return start, xyz.astype(np.float32)


def bake(context, obj, filepath, frame_start, frame_end):
    """Writes the PC2 of frames frame_start..frame_end (inclusive) of `obj`'s layer and sets
    up the output object's Mesh Cache modifier to play it. Returns the modifier."""
    if frame_end < frame_start:
        raise layers.LayerError(f"the frame range {frame_start}..{frame_end} is empty")
    scene = context.scene
    state = layers.runtime(obj)
    current = scene.frame_current
    samples = np.empty((frame_end - frame_start + 1, state.vertex_count, 3), dtype=np.float32)
    with layers.suspended():
        try:
            for index, frame in enumerate(range(frame_start, frame_end + 1)):
                scene.frame_set(frame)
                _, displayed = layers.evaluate(obj, context.evaluated_depsgraph_get(), frame)
                samples[index] = geometry.to_blender(displayed)
        finally:
            scene.frame_set(current)
    session.write_bytes_atomic(filepath, pc2_bytes(samples, frame_start))
    return attach_cache(obj, filepath, frame_start)


def shown_cache(obj):
    """The bake's Mesh Cache modifier on `obj`'s output when it shows (in the viewport or in
    renders), else None: while it shows, what is seen there is the bake, not the layer."""
    output = obj.pointanim.output
    if output is None:
        return None
    modifier = output.modifiers.get(CACHE_MODIFIER_NAME)
    if modifier is None or modifier.type != "MESH_CACHE":
        return None
    return modifier if (modifier.show_viewport or modifier.show_render) else None


def cache_frames(modifier):
    """(first, last) scene frames the cache of `modifier` holds, or None when its file cannot be
    read (only its 32-byte header is)."""
    try:
        with open(bpy.path.abspath(modifier.filepath), "rb") as file:
            header = file.read(32)
    except OSError:
        return None
    if len(header) < 32 or header[:12] != b"POINTCACHE2\0":
        return None
    _, _, start, rate, samples = struct.unpack("<iiffi", header[12:32])
    first = modifier.frame_start
    last = first + (samples - 1) * (rate if rate > 0 else 1.0) / max(modifier.frame_scale, 1e-9)
    return round(first), round(last)


def shown_where(modifier):
    if modifier.show_viewport and modifier.show_render:
        return "in the viewport and in renders"
    return "in the viewport only" if modifier.show_viewport else "in renders only"


def describe_cache(modifier):
    """'file.pc2, frames A-B' of a bake's Mesh Cache modifier."""
    name = bpy.path.basename(modifier.filepath) or "(no file)"
    frames = cache_frames(modifier)
    span = f"frames {frames[0]}\u2013{frames[1]}" if frames else "the file cannot be read"
    return f"{name}, {span}"


def live_edit_warning(obj, what):
    """The warning for an edit (`what`: "this stroke", "the replay") made while a bake shows:
    it changed the layer, not what is seen; "" when the layer shows."""
    modifier = shown_cache(obj)
    if modifier is None:
        return ""
    return (
        f"{what} changed the layer, but the bake ({describe_cache(modifier)}) is shown "
        f"{shown_where(modifier)}: press Back to Live in the Point Animation panel to see it"
    )


def show_live(obj):
    """Turns the bake's Mesh Cache modifier off in the viewport and in renders (it and its
    file stay): the output shows the layer again. Returns whether a bake was shown."""
    modifier = shown_cache(obj)
    if modifier is None:
        return False
    modifier.show_viewport = modifier.show_render = False
    bpy.context.view_layer.update()
    return True


def attach_cache(obj, filepath, frame_start):
    """A Mesh Cache modifier on the output object that shows sample (frame - frame_start) at
    scene frame `frame`; PC2 positions are world positions, and the output object sits at the
    world origin, so no axis or transform conversion is needed."""
    output = obj.pointanim.output
    if output is None:
        raise layers.LayerError(f"'{obj.name}' has no output object to play the cache on")
    modifier = output.modifiers.get(CACHE_MODIFIER_NAME)
    if modifier is None or modifier.type != "MESH_CACHE":
        modifier = output.modifiers.new(CACHE_MODIFIER_NAME, "MESH_CACHE")
    modifier.cache_format = "PC2"
    modifier.filepath = filepath
    modifier.time_mode = "FRAME"
    modifier.play_mode = "SCENE"
    modifier.frame_start = float(frame_start)
    modifier.frame_scale = 1.0
    modifier.deform_mode = "OVERWRITE"
    modifier.interpolation = "LINEAR"
    modifier.forward_axis = "POS_Y"
    modifier.up_axis = "POS_Z"
    modifier.flip_axis = set()
    modifier.factor = 1.0
    modifier.show_viewport = modifier.show_render = True
    if not np.array_equal(geometry.matrix_array(output.matrix_world), np.eye(4)):
        print(
            f"Point Animation: '{output.name}' is not at the world origin; the Mesh Cache "
            "modifier plays world positions in its object space"
        )
    bpy.context.view_layer.update()
    return modifier
