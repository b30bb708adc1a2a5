"""A small, independent reader of a glTF 2.0 scene's skin (Python 3 standard library only).

The property tests of the real characters (character_properties.py) need to know which vertices
a joint carries alone, to pick regions that move rigidly. This reads, from a .gltf (buffers as
data URIs or files beside it) or a .glb, the first mesh primitive's POSITION, JOINTS_0 and
WEIGHTS_0 accessors and the skin's joint names; it does not share code with src/io.
"""
import base64
import json
import os
import struct

COMPONENTS = {5120: ("b", 1), 5121: ("B", 1), 5122: ("h", 2), 5123: ("H", 2), 5125: ("I", 4),
              5126: ("f", 4)}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
NORMALIZERS = {5121: 255.0, 5123: 65535.0, 5120: 127.0, 5122: 32767.0}


def _load(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] == b"glTF":
        _, _, length = struct.unpack_from("<III", data, 0)
        offset, document, binary = 12, None, None
        while offset < length:
            chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
            chunk = data[offset + 8 : offset + 8 + chunk_length]
            if chunk_type == 0x4E4F534A:  # JSON
                document = json.loads(chunk)
            elif chunk_type == 0x004E4942:  # BIN
                binary = chunk
            offset += 8 + chunk_length
        buffers = [binary]
    else:
        document = json.loads(data)
        buffers = []
        for buffer in document["buffers"]:
            uri = buffer["uri"]
            if uri.startswith("data:"):
                buffers.append(base64.b64decode(uri.split(",", 1)[1]))
            else:
                with open(os.path.join(os.path.dirname(path), uri), "rb") as f:
                    buffers.append(f.read())
    return document, buffers


def _accessor(document, buffers, index):
    accessor = document["accessors"][index]
    view = document["bufferViews"][accessor["bufferView"]]
    code, size = COMPONENTS[accessor["componentType"]]
    width = WIDTHS[accessor["type"]]
    stride = view.get("byteStride") or size * width
    base = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
    data = buffers[view.get("buffer", 0)]
    scale = NORMALIZERS.get(accessor["componentType"]) if accessor.get("normalized") else None
    out = []
    for i in range(accessor["count"]):
        values = struct.unpack_from("<%d%s" % (width, code), data, base + i * stride)
        out.append(tuple(v / scale for v in values) if scale else values)
    return out


class Skin:
    """rest[v] = (x, y, z); influences[v] = [(joint name, weight), ...] (weights > 0)."""

    def __init__(self, path):
        document, buffers = _load(path)
        primitive = document["meshes"][0]["primitives"][0]
        attributes = primitive["attributes"]
        self.rest = _accessor(document, buffers, attributes["POSITION"])
        joints = _accessor(document, buffers, attributes["JOINTS_0"])
        weights = _accessor(document, buffers, attributes["WEIGHTS_0"])
        skin = document["skins"][0]
        self.joint_names = [document["nodes"][j].get("name", "node%d" % j) for j in skin["joints"]]
        self.influences = []
        for js, ws in zip(joints, weights):
            total = sum(ws)
            self.influences.append(
                [(self.joint_names[j], w / total) for j, w in zip(js, ws) if w > 0]
            )

    def weight(self, vertex, joint):
        return sum(w for name, w in self.influences[vertex] if name == joint)

    def carried_by(self, joint, at_least=0.999):
        """Vertices whose (normalised) weight on `joint` is at least `at_least`."""
        return [v for v in range(len(self.rest)) if self.weight(v, joint) >= at_least]
