"""An independent glTF 2.0 player for the export tests: our own reading of the specification, in
plain Python (standard library only), sharing no code with the project's C++.

It reads a .glb (header, JSON chunk, BIN chunk), decodes accessors (byteStride, normalized
integers, sparse substitution, accessors without a bufferView as zeros), samples node animations
(LINEAR with slerp for rotations, STEP, CUBICSPLINE) and morph weights, and plays the first
skinned mesh: world = sum_j w_j (joint world x inverse bind) (rest + sum_t weight_t delta_t),
primitives merged in order, exactly as glTF 2.0 sections 3.7.2 (morph targets) and 3.7.3 (skins)
describe it.
"""
import json
import math
import struct

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
FORMATS = {
    5120: ("b", 1),
    5121: ("B", 1),
    5122: ("h", 2),
    5123: ("H", 2),
    5125: ("I", 4),
    5126: ("f", 4),
}
NORMALIZE = {
    5120: lambda x: max(x / 127.0, -1.0),
    5121: lambda x: x / 255.0,
    5122: lambda x: max(x / 32767.0, -1.0),
    5123: lambda x: x / 65535.0,
}


class GlbError(Exception):
    pass


def parse_glb(data):
    """(document, bin chunk bytes) of a .glb; GlbError when the container is malformed."""
    if len(data) < 12 or data[:4] != b"glTF":
        raise GlbError("not a GLB: magic %r" % data[:4])
    version, length = struct.unpack_from("<II", data, 4)
    if version != 2 or length != len(data):
        raise GlbError("GLB version %d, length %d for %d bytes" % (version, length, len(data)))
    offset, document, binary = 12, None, b""
    while offset < length:
        chunk_length, chunk_type = struct.unpack_from("<II", data, offset)
        if chunk_length % 4 != 0:
            raise GlbError("chunk at %d is not 4-byte aligned" % offset)
        body = data[offset + 8 : offset + 8 + chunk_length]
        if chunk_type == 0x4E4F534A:
            document = json.loads(body.decode("utf-8"))
        elif chunk_type == 0x004E4942:
            binary = body
        offset += 8 + chunk_length
    if document is None:
        raise GlbError("no JSON chunk")
    return document, binary


class Gltf:
    def __init__(self, data):
        self.doc, self.bin = parse_glb(data)
        self.cache = {}

    def view_bytes(self, index):
        view = self.doc["bufferViews"][index]
        buffer = view["buffer"]
        if buffer != 0 or "uri" in self.doc["buffers"][0]:
            raise GlbError("buffer view %d is not in the BIN chunk" % index)
        start = view.get("byteOffset", 0)
        return self.bin, start, view.get("byteStride", 0), view["byteLength"]

    def read_elements(self, view_index, byte_offset, count, component_type, width, normalized):
        data, start, stride, length = self.view_bytes(view_index)
        code, size = FORMATS[component_type]
        element = size * width
        stride = stride or element
        out = []
        for i in range(count):
            at = start + byte_offset + i * stride
            if at + element > start + length:
                raise GlbError("accessor runs past buffer view %d" % view_index)
            values = struct.unpack_from("<%d%s" % (width, code), data, at)
            if normalized:
                values = tuple(NORMALIZE[component_type](v) for v in values)
            out.append(values)
        return out

    def accessor(self, index):
        """A list of tuples, sparse substitution applied."""
        if index in self.cache:
            return self.cache[index]
        a = self.doc["accessors"][index]
        width = COMPONENTS[a["type"]]
        count = a["count"]
        normalized = a.get("normalized", False)
        if "bufferView" in a:
            values = self.read_elements(
                a["bufferView"],
                a.get("byteOffset", 0),
                count,
                a["componentType"],
                width,
                normalized,
            )
        else:
            values = [(0.0,) * width for _ in range(count)]
        sparse = a.get("sparse")
        if sparse:
            indices = self.read_elements(
                sparse["indices"]["bufferView"],
                sparse["indices"].get("byteOffset", 0),
                sparse["count"],
                sparse["indices"]["componentType"],
                1,
                False,
            )
            replaced = self.read_elements(
                sparse["values"]["bufferView"],
                sparse["values"].get("byteOffset", 0),
                sparse["count"],
                a["componentType"],
                width,
                normalized,
            )
            previous = -1
            for (i,), v in zip(indices, replaced):
                if i <= previous or i >= count:
                    raise GlbError(
                        "accessor %d: sparse index %d out of order or range" % (index, i)
                    )
                previous = i
                values[i] = v
        self.cache[index] = values
        return values


# ---------------------------------------------------------------- math (column-major 4x4 lists)


def mat_mul(a, b):
    out = [0.0] * 16
    for c in range(4):
        for r in range(4):
            out[c * 4 + r] = sum(a[k * 4 + r] * b[c * 4 + k] for k in range(4))
    return out


def trs_matrix(t, q, s):
    x, y, z, w = q
    xx, yy, zz, xy, xz, yz, wx, wy, wz = (
        x * x,
        y * y,
        z * z,
        x * y,
        x * z,
        y * z,
        w * x,
        w * y,
        w * z,
    )
    r = [
        1 - 2 * (yy + zz),
        2 * (xy + wz),
        2 * (xz - wy),
        2 * (xy - wz),
        1 - 2 * (xx + zz),
        2 * (yz + wx),
        2 * (xz + wy),
        2 * (yz - wx),
        1 - 2 * (xx + yy),
    ]
    return [
        r[0] * s[0],
        r[1] * s[0],
        r[2] * s[0],
        0.0,
        r[3] * s[1],
        r[4] * s[1],
        r[5] * s[1],
        0.0,
        r[6] * s[2],
        r[7] * s[2],
        r[8] * s[2],
        0.0,
        t[0],
        t[1],
        t[2],
        1.0,
    ]


def unit(q):
    n = math.sqrt(sum(x * x for x in q))
    return [x / n for x in q]


def slerp(a, b, s):
    # Stored rotations are unit quaternions up to their float rounding (or a file's quantising):
    # normalised before the arc is measured, as the glTF spec's rotations are meant.
    a, b = unit(a), unit(b)
    d = sum(x * y for x, y in zip(a, b))
    if d < 0:
        b, d = [-x for x in b], -d
    theta = math.acos(min(d, 1.0))
    if theta < 1e-9:
        out = [x + s * (y - x) for x, y in zip(a, b)]
    else:
        sa, sb = math.sin((1 - s) * theta), math.sin(s * theta)
        out = [(sa * x + sb * y) / math.sin(theta) for x, y in zip(a, b)]
    n = math.sqrt(sum(x * x for x in out))
    return [x / n for x in out]


def sample(times, values, interpolation, width, t, rotation=False):
    """A sampler's value at time t (clamped), `values` a flat list of floats."""
    cubic = interpolation == "CUBICSPLINE"
    stride = 3 * width if cubic else width
    off = width if cubic else 0

    def key(k):
        return list(values[k * stride + off : k * stride + off + width])

    if t <= times[0] or len(times) == 1:
        return key(0)
    if t >= times[-1]:
        return key(len(times) - 1)
    k = 0
    while times[k + 1] <= t:
        k += 1
    t0, t1 = times[k], times[k + 1]
    s = (t - t0) / (t1 - t0)
    if interpolation == "STEP":
        return key(k)
    if cubic:
        dt = t1 - t0
        b = values[k * stride + 2 * width : k * stride + 3 * width]
        a = values[(k + 1) * stride : (k + 1) * stride + width]
        s2, s3 = s * s, s * s * s
        out = [
            (2 * s3 - 3 * s2 + 1) * p0
            + (s3 - 2 * s2 + s) * dt * m0
            + (-2 * s3 + 3 * s2) * p1
            + (s3 - s2) * dt * m1
            for p0, m0, p1, m1 in zip(key(k), b, key(k + 1), a)
        ]
        if rotation:
            n = math.sqrt(sum(x * x for x in out))
            out = [x / n for x in out]
        return out
    if rotation:
        return slerp(key(k), key(k + 1), s)
    return [(1 - s) * x + s * y for x, y in zip(key(k), key(k + 1))]


class Player:
    """Plays the first skinned mesh node of a .glb."""

    def __init__(self, data):
        self.g = Gltf(data)
        doc = self.g.doc
        self.nodes = doc["nodes"]
        self.node = next(i for i, n in enumerate(self.nodes) if "mesh" in n and "skin" in n)
        self.mesh = doc["meshes"][self.nodes[self.node]["mesh"]]
        self.skin = doc["skins"][self.nodes[self.node]["skin"]]
        self.parent = {}
        for i, n in enumerate(self.nodes):
            for c in n.get("children", []):
                self.parent[c] = i
        self.rest, self.joints, self.weights, self.targets = [], [], [], []
        target_count = len(self.mesh["primitives"][0].get("targets", []))
        self.targets = [[] for _ in range(target_count)]
        for p in self.mesh["primitives"]:
            if "JOINTS_1" in p["attributes"]:
                raise GlbError("more than 4 influences: not played by this player")
            if len(p.get("targets", [])) != target_count:
                raise GlbError("primitives with different numbers of morph targets")
            self.rest += self.g.accessor(p["attributes"]["POSITION"])
            self.joints += self.g.accessor(p["attributes"]["JOINTS_0"])
            self.weights += self.g.accessor(p["attributes"]["WEIGHTS_0"])
            for t, target in enumerate(p.get("targets", [])):
                self.targets[t] += self.g.accessor(target["POSITION"])
        self.vertex_count = len(self.rest)
        self.inverse_bind = [list(m) for m in self.g.accessor(self.skin["inverseBindMatrices"])]
        self.sparse_targets = {
            t
            for t in range(target_count)
            if any(
                "sparse" in doc["accessors"][p["targets"][t]["POSITION"]]
                for p in self.mesh["primitives"]
            )
        }

    def channels(self, animation):
        out = {}
        for ch in self.g.doc["animations"][animation]["channels"]:
            sampler = self.g.doc["animations"][animation]["samplers"][ch["sampler"]]
            times = [t for (t,) in self.g.accessor(sampler["input"])]
            values = [x for v in self.g.accessor(sampler["output"]) for x in v]
            out[(ch["target"]["node"], ch["target"]["path"])] = (
                times,
                values,
                sampler.get("interpolation", "LINEAR"),
            )
        return out

    def local_trs(self, channels, i, t):
        """Node i's translation, rotation (x, y, z, w) and scale at time t: sampled where a
        channel drives them, else the node's own (glTF's defaults when absent)."""
        n = self.nodes[i]
        trs = {
            "translation": n.get("translation", [0, 0, 0]),
            "rotation": n.get("rotation", [0, 0, 0, 1]),
            "scale": n.get("scale", [1, 1, 1]),
        }
        for path, width in (("translation", 3), ("rotation", 4), ("scale", 3)):
            if (i, path) in channels:
                times, values, interpolation = channels[(i, path)]
                trs[path] = sample(times, values, interpolation, width, t, path == "rotation")
        trs["rotation"] = unit(trs["rotation"])
        return trs

    def world_matrices(self, channels, t):
        local = []
        for i, n in enumerate(self.nodes):
            if "matrix" in n:
                local.append(list(n["matrix"]))
                continue
            trs = self.local_trs(channels, i, t)
            local.append(trs_matrix(trs["translation"], trs["rotation"], trs["scale"]))
        world = [None] * len(self.nodes)

        def resolve(i):
            if world[i] is None:
                world[i] = (
                    local[i] if i not in self.parent else mat_mul(resolve(self.parent[i]), local[i])
                )
            return world[i]

        for i in range(len(self.nodes)):
            resolve(i)
        return world

    def morph_weights(self, channels, t):
        count = len(self.targets)
        key = (self.node, "weights")
        if key in channels:
            times, values, interpolation = channels[key]
            if len(values) != len(times) * count * (3 if interpolation == "CUBICSPLINE" else 1):
                raise GlbError("the weights channel does not cover every target")
            return sample(times, values, interpolation, count, t)
        return list(self.nodes[self.node].get("weights", self.mesh.get("weights", [0.0] * count)))

    def joint_matrices(self, channels, t):
        world = self.world_matrices(channels, t)
        return [mat_mul(world[j], self.inverse_bind[k]) for k, j in enumerate(self.skin["joints"])]

    def singular_vertices(self, animation, t, ratio=1e-6):
        """Vertices whose blended skin matrix (its linear part A) is near-singular at time t:
        |det A| < ratio * (|A|_F / sqrt 3)^3, where no pre-skin delta reaches every post-skin
        offset."""
        joint_matrix = self.joint_matrices(self.channels(animation), t)
        out = set()
        for v in range(self.vertex_count):
            a = [0.0] * 9
            for j, w in zip(self.joints[v], self.weights[v]):
                if w:
                    m = joint_matrix[int(j)]
                    for c in range(3):
                        for r in range(3):
                            a[c * 3 + r] += w * m[c * 4 + r]
            det = (
                a[0] * (a[4] * a[8] - a[7] * a[5])
                - a[3] * (a[1] * a[8] - a[7] * a[2])
                + a[6] * (a[1] * a[5] - a[4] * a[2])
            )
            scale = math.sqrt(sum(x * x for x in a) / 3.0)
            if abs(det) <= ratio * scale**3:
                out.add(v)
        return out

    def positions(self, animation, t):
        """World positions of every vertex at time t of animation (index)."""
        channels = self.channels(animation)
        joint_matrix = self.joint_matrices(channels, t)
        weights = self.morph_weights(channels, t)
        shape = [list(p) for p in self.rest]
        for w, target in zip(weights, self.targets):
            if w == 0.0:
                continue
            for v, d in enumerate(target):
                if d != (0.0, 0.0, 0.0):
                    shape[v][0] += w * d[0]
                    shape[v][1] += w * d[1]
                    shape[v][2] += w * d[2]
        out = []
        for v in range(self.vertex_count):
            x, y, z = shape[v]
            px = py = pz = 0.0
            # As viewers do: the weights as stored, not renormalised.
            for j, w in zip(self.joints[v], self.weights[v]):
                if w == 0.0:
                    continue
                m = joint_matrix[int(j)]
                px += w * (m[0] * x + m[4] * y + m[8] * z + m[12])
                py += w * (m[1] * x + m[5] * y + m[9] * z + m[13])
                pz += w * (m[2] * x + m[6] * y + m[10] * z + m[14])
            out.append((px, py, pz))
        return out
