# SPDX-License-Identifier: MIT
"""Bake to PC2: the displayed mesh of a frame range, and a Mesh Cache modifier that plays it.

PC2 (POINTCACHE2): 12-byte signature "POINTCACHE2\\0", int32 version 1, int32 point count,
float32 start frame, float32 sample rate 1.0, int32 sample count, then float32 x, y, z per
point per sample, little-endian. Here: Blender world coordinates, the source mesh's vertex
order, one sample per frame, start frame = the first baked frame.
"""

import struct

import bpy
import numpy as np

from . import geometry, layers, session

CACHE_MODIFIER_NAME = "Point Animation Cache"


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
