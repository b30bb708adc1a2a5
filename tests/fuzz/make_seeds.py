#!/usr/bin/env python3
"""Writes the hand-made seeds of the fuzz corpora: the shapes of input that readers get wrong.

usage: tests/fuzz/make_seeds.py [--check]

Each seed is a small, named variant of a valid input (SimpleSkin.glb of corpus/gltf, the grid
layer of corpus/layer, a quad of corpus/mesh, the elbow fix of corpus/session): buffers cut
short, strides below, past or off the element size, counts past every limit, offsets past
their buffers, indices past what they index, NaN and infinities inside binary data, numbers
far beyond float range. They are committed (each a few KB at most; the ctest fuzz_corpus.<target>
replays them in every build), and the fuzzers mutate them further in CI. The real sample scenes
and sessions are seeds too, read from sample_scenes/ and tests/sessions/ where they live
(tests/fuzz/CMakeLists.txt, scripts/ci-sanitizers.sh). With --check nothing is written: the
committed seeds must be what this script writes. Standard library only.
"""
import argparse
import base64
import copy
import json
import math
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")

# ---------------------------------------------------------------- glTF


def read_glb(path):
    with open(path, "rb") as f:
        data = f.read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and length == len(data), path
    json_length, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == 0x4E4F534A
    document = json.loads(data[20 : 20 + json_length])
    offset = 20 + json_length
    bin_length, bin_type = struct.unpack_from("<II", data, offset)
    assert bin_type == 0x004E4942
    return document, bytearray(data[offset + 8 : offset + 8 + bin_length])


def one_buffer(document, binary):
    """The same scene with every buffer (the GLB's BIN and data URIs) in the BIN chunk, so that
    the mutations below edit one byte array."""
    document = copy.deepcopy(document)
    merged, starts = bytearray(), []
    for index, buffer in enumerate(document["buffers"]):
        merged.extend(b"\0" * (-len(merged) % 4))
        starts.append(len(merged))
        data = binary if index == 0 and "uri" not in buffer else base64.b64decode(
            buffer["uri"].split(",", 1)[1])
        merged.extend(data[: buffer["byteLength"]])
    for view in document["bufferViews"]:
        view["byteOffset"] = starts[view.get("buffer", 0)] + view.get("byteOffset", 0)
        view["buffer"] = 0
    document["buffers"] = [{"byteLength": len(merged)}]
    return document, merged


def glb(document, binary, bin_chunk_length=None):
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary = bytes(binary) + b"\0" * (-len(binary) % 4)
    chunk = len(binary) if bin_chunk_length is None else bin_chunk_length
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    body += struct.pack("<II", chunk, 0x004E4942) + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def accessor_of(document, attribute):
    primitive = document["meshes"][0]["primitives"][0]
    index = primitive["attributes"][attribute] if attribute != "indices" else primitive["indices"]
    return document["accessors"][index]


def element_offset(document, accessor, element):
    view = document["bufferViews"][accessor["bufferView"]]
    sizes = {5121: 1, 5123: 2, 5125: 4, 5126: 4}
    widths = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}
    stride = view.get("byteStride") or sizes[accessor["componentType"]] * widths[accessor["type"]]
    return view.get("byteOffset", 0) + accessor.get("byteOffset", 0) + element * stride


def gltf_seeds():
    document, binary = one_buffer(*read_glb(os.path.join(CORPUS, "gltf", "SimpleSkin.glb")))
    seeds = {"hidden_none_one_buffer.glb": glb(document, binary)}  # the valid base

    def variant(name, mutate, **options):
        d, b = copy.deepcopy(document), bytearray(binary)
        result = mutate(d, b)
        seeds[name] = result if isinstance(result, bytes) else glb(d, b, **options)

    def view_of(d, attribute):
        return d["bufferViews"][accessor_of(d, attribute)["bufferView"]]

    # Buffers cut short: the file ends inside the BIN chunk; the BIN chunk is shorter than the
    # buffer's byteLength; a view reaches past its buffer.
    variant("hidden_file_cut_in_bin.glb", lambda d, b: glb(d, b)[: 20 + 700])
    variant("hidden_bin_chunk_short.glb", lambda d, b: b.__delitem__(slice(len(b) // 2, None)))
    variant("hidden_view_past_buffer.glb",
            lambda d, b: view_of(d, "POSITION").update(byteLength=4096))
    # Strides: below the element size, not a multiple of 4, above glTF's 252, and one that
    # makes the last element run past its view.
    for name, stride in (("below_element", 4), ("not_multiple_of_4", 14), ("above_252", 256),
                         ("past_view", 16)):
        variant("hidden_stride_%s.glb" % name,
                lambda d, b, s=stride: view_of(d, "POSITION").update(byteStride=s))
    # Counts past every limit: 2^31 (the loader's limit), 2^32 - 1, beyond 64 bits, negative,
    # zero, and more joints than the skin has.
    counts = (("2pow31", "POSITION", 2**31), ("uint32_max", "indices", 2**32 - 1),
              ("beyond_64_bits", "WEIGHTS_0", 10**20), ("negative", "JOINTS_0", -1),
              ("zero", "POSITION", 0))
    for name, attribute, count in counts:
        variant("hidden_count_%s.glb" % name,
                lambda d, b, a=attribute, c=count: accessor_of(d, a).update(count=c))
    variant("hidden_offset_past_buffer.glb",
            lambda d, b: accessor_of(d, "POSITION").update(byteOffset=2**31 - 4))
    # Indices past what they index: a triangle index past the vertices, a joint past the skin.
    variant("hidden_index_past_vertices.glb",
            lambda d, b: struct.pack_into(
                "<H", b, element_offset(d, accessor_of(d, "indices"), 3), 60000))
    variant("hidden_joint_past_skin.glb",
            lambda d, b: struct.pack_into(
                "<H", b, element_offset(d, accessor_of(d, "JOINTS_0"), 4), 7))
    # Non-finite numbers inside the binary data.
    for name, attribute, value in (("position_nan", "POSITION", math.nan),
                                   ("position_inf", "POSITION", math.inf),
                                   ("weight_nan", "WEIGHTS_0", math.nan)):
        variant("hidden_%s.glb" % name,
                lambda d, b, a=attribute, v=value: struct.pack_into(
                    "<f", b, element_offset(d, accessor_of(d, a), 2), v))

    def inverse_bind(d, b, value):
        skin = d["skins"][0]
        matrices = d["accessors"][skin["inverseBindMatrices"]]
        struct.pack_into("<f", b, element_offset(d, matrices, 1), value)

    variant("hidden_inverse_bind_nan.glb", lambda d, b: inverse_bind(d, b, math.nan))
    # Finite everywhere, but far beyond what float positions can hold once multiplied out.
    variant("hidden_inverse_bind_huge.glb", lambda d, b: inverse_bind(d, b, 3e38))
    variant("hidden_node_scale_huge.glb",
            lambda d, b: [n.update(scale=[1e30, 1e30, 1e30]) for n in d["nodes"][1:]])

    def animation_time(d, b, value):
        sampler = d["animations"][0]["samplers"][0]
        struct.pack_into("<f", b, element_offset(d, d["accessors"][sampler["input"]], 3), value)

    variant("hidden_animation_time_nan.glb", lambda d, b: animation_time(d, b, math.nan))
    variant("hidden_animation_time_backwards.glb", lambda d, b: animation_time(d, b, -1.0))
    variant("hidden_animation_output_short.glb",
            lambda d, b: d["accessors"][d["animations"][0]["samplers"][0]["output"]].update(
                count=3))

    def sparse(d, b, index):
        # One sparse value (a position) at `index`, in two new views at the buffer's end.
        start = len(b)
        b.extend(struct.pack("<HH", index, 0) + struct.pack("<3f", 0.5, 0.5, 0.5))
        d["buffers"][0]["byteLength"] = len(b)
        d["bufferViews"] += [{"buffer": 0, "byteOffset": start, "byteLength": 2},
                             {"buffer": 0, "byteOffset": start + 4, "byteLength": 12}]
        views = len(d["bufferViews"])
        accessor_of(d, "POSITION")["sparse"] = {
            "count": 1, "indices": {"bufferView": views - 2, "componentType": 5123},
            "values": {"bufferView": views - 1}}

    variant("hidden_sparse_valid.glb", lambda d, b: sparse(d, b, 3))
    variant("hidden_sparse_index_past_count.glb", lambda d, b: sparse(d, b, 999))
    return seeds


# ---------------------------------------------------------------- OBJ and PLY (corpus/mesh)
# The first byte picks the reader (fuzz_mesh.cpp): odd is PLY, even is OBJ.


def mesh_seeds():
    obj, ply = b"\0", b"\1"
    header = (b"ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
              b"property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
              b"end_header\n")
    quad = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
    face = struct.pack("<B4i", 4, 0, 1, 2, 3)
    return {
        # Counts: a header announcing 2^31 vertices (and 2^31 - 1) over a few bytes of data.
        "hidden_ply_count_2pow31.seed": ply + header % (b"binary_little_endian", 2**31, 1) + quad,
        "hidden_ply_count_int_max.seed": ply + header % (b"ascii", 2**31 - 1, 1) + b"0 0 0\n",
        # Buffers cut short: binary data ending inside a vertex, inside a face list.
        "hidden_ply_cut_in_vertex.seed": ply + header % (b"binary_little_endian", 4, 1) + quad[:30],
        "hidden_ply_cut_in_face.seed": ply + header % (b"binary_little_endian", 4, 1) + quad
        + face[:9],
        # A face list longer than its data, and indices past the vertices or negative.
        "hidden_ply_list_255.seed": ply + header % (b"binary_big_endian", 4, 1)
        + struct.pack(">12f", 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0)
        + struct.pack(">B3i", 255, 0, 1, 2),
        "hidden_ply_index_past.seed": ply + header % (b"ascii", 3, 1)
        + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
        "hidden_ply_index_negative.seed": ply + header % (b"ascii", 3, 1)
        + b"0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
        "hidden_ply_float_overflow.seed": ply + header % (b"ascii", 3, 1)
        + b"0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n",
        "hidden_obj_index_huge.seed": obj + b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n",
        "hidden_obj_index_relative_past.seed": obj + b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n",
        "hidden_obj_nan.seed": obj + b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
        "hidden_obj_huge_number.seed": obj + b"v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n",
        "hidden_obj_two_corners.seed": obj + b"v 0 0 0\nv 1 0 0\nf 1 2\n",
    }


# ---------------------------------------------------------------- sessions (corpus/session)


def session_seeds():
    camera = {"type": "camera", "eye": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0],
              "fov_y_deg": 40}
    tool = {"type": "tool", "name": "move", "radius": 0.2}

    def document(events, viewport=None):
        return json.dumps({"format": "pointanim-session", "version": 1,
                           "viewport": viewport or {"width": 960, "height": 540},
                           "events": events}).encode()

    nested = {"type": "camera"}
    for _ in range(40):
        nested = {"x": nested}
    return {
        "hidden_viewport_huge.json": document([camera], {"width": 10**12, "height": 2**31}),
        "hidden_viewport_fractional.json": document([camera], {"width": 960.5, "height": 540}),
        "hidden_frame_huge.json": document([camera, {"type": "frame", "frame": 2**63}]),
        "hidden_pixel_beyond_float.json": document(
            [camera, tool, {"type": "press", "x": 1e300, "y": 1},
             {"type": "release", "x": 1, "y": 1}]),
        "hidden_radius_beyond_float.json": document([camera, dict(tool, radius=1e39)]),
        "hidden_number_beyond_double.json": document([camera]).replace(
            b'"fov_y_deg": 40', b'"fov_y_deg": 1e999'),
        "hidden_nesting_deep.json": document([nested]),
        "hidden_cut_short.json": document([camera, tool])[:70],
        # Pose-driven layers: a valid pair, then a radius beyond a double and a joint not a string.
        "hidden_pose_events.json": document(
            [camera, {"type": "layer", "name": "p"},
             {"type": "drivers", "joints": ["upper", "forearm"]},
             {"type": "pose_radius", "value": 0.6}]),
        "hidden_pose_radius_beyond_double.json": document(
            [camera, {"type": "pose_radius", "value": 1}]).replace(b'"value": 1', b'"value": 1e999'),
        "hidden_drivers_not_names.json": document(
            [camera, {"type": "drivers", "joints": [["upper"]]}]),
    }


# ---------------------------------------------------------------- layer files (corpus/layer)


def layer_seeds():
    with open(os.path.join(CORPUS, "layer", "docs_example.json")) as f:
        example = json.load(f)

    def variant(mutate):
        d = copy.deepcopy(example)
        mutate(d)
        return json.dumps(d, indent=1).encode()

    def key(d, **changes):
        d["keys"][0].update(changes)

    return {
        "hidden_vertex_past_count.json": variant(lambda d: key(d, vertices=[5, 12])),
        "hidden_vertex_beyond_32_bits.json": variant(lambda d: key(d, vertices=[5, 2**32 + 5])),
        "hidden_frame_beyond_32_bits.json": variant(lambda d: key(d, frame=2**31)),
        "hidden_offsets_fewer_than_vertices.json": variant(
            lambda d: key(d, offsets=[[0.0, 0.0, 0.1]])),
        "hidden_offset_two_components.json": variant(
            lambda d: key(d, offsets=[[0.0, 0.1], [0.0, 0.0, 0.5]])),
        "hidden_offset_beyond_float.json": variant(
            lambda d: key(d, offsets=[[0.0, 0.0, 1e39], [0.0, 0.0, 0.5]])),
        "hidden_vertex_count_huge.json": variant(lambda d: d.update(vertex_count=2**40)),
        "hidden_relax_iterations_huge.json": variant(
            lambda d: d.update(relax={"iterations": 2**31, "strength": 0.5})),
        "hidden_frames_unordered.json": variant(lambda d: d["keys"].reverse()),
        "hidden_cut_short.json": json.dumps(example).encode()[:200],
        **stack_seeds(),
    }


def stack_seeds():
    """Variants of the stack file of docs/layer-file.md (version 3): each breaks one rule."""
    with open(os.path.join(CORPUS, "layer", "docs_stack_example.json")) as f:
        example = json.load(f)

    def variant(mutate):
        d = copy.deepcopy(example)
        mutate(d)
        return json.dumps(d, indent=1).encode()

    def layer(d, index, **changes):
        d["layers"][index].update(changes)

    def pose_layer(d):
        layer(d, 1, driver="pose", drivers=["elbow"], pose_radius=0.5)
        for k in d["layers"][1]["keys"]:
            k["pose"] = [[0.0, 0.0, 0.7071068, 0.7071068]]

    return {
        "hidden_stack_no_layer.json": variant(lambda d: d.update(layers=[])),
        "hidden_stack_same_name_twice.json": variant(lambda d: layer(d, 1, name="Layer 1")),
        "hidden_stack_empty_name.json": variant(lambda d: layer(d, 0, name="")),
        "hidden_stack_current_past_layers.json": variant(lambda d: d.update(current=2)),
        "hidden_stack_mask_above_one.json": variant(
            lambda d: layer(d, 1, mask={"values": [1.5], "vertices": [5]})),
        "hidden_stack_mask_vertex_past_count.json": variant(
            lambda d: layer(d, 1, mask={"values": [0.5], "vertices": [12]})),
        "hidden_stack_weights_unordered.json": variant(
            lambda d: layer(d, 1, weights=[[30, 1.0], [0, 0.0]])),
        "hidden_stack_weight_beyond_double.json": variant(lambda d: None).replace(
            b"1.0\n    ]", b"1e999\n    ]"),
        "hidden_stack_mute_not_bool.json": variant(lambda d: layer(d, 0, mute=1)),
        "hidden_stack_pose_driver.json": variant(lambda d: layer(d, 1, driver="pose")),
        # A pose layer (docs/layer-file.md): drivers, radius and a pose per key; then each broken.
        "hidden_stack_pose_layer.json": variant(lambda d: pose_layer(d)),
        "hidden_stack_pose_key_without_pose.json": variant(
            lambda d: (pose_layer(d), d["layers"][1]["keys"][0].pop("pose"))),
        "hidden_stack_pose_not_unit.json": variant(
            lambda d: (pose_layer(d), d["layers"][1]["keys"][0].update(pose=[[0, 0, 0, 3]]))),
        "hidden_stack_pose_radius_zero.json": variant(
            lambda d: (pose_layer(d), layer(d, 1, pose_radius=0))),
        "hidden_stack_pose_drivers_twice.json": variant(
            lambda d: (pose_layer(d), layer(d, 1, drivers=["elbow", "elbow"]))),
        "hidden_stack_many_layers.json": variant(
            lambda d: d.update(layers=[dict(d["layers"][1], name="l%d" % i) for i in range(40)])),
    }


# Seeds that break their target's promise today: they are kept out of the corpora (the fuzz
# stage would stop at once) in known/<target>/, where the ctest fuzz_known.<target>.<name>
# requires the target to still fail on them, so that a fix moves them into the corpus.
KNOWN = {
    # (empty: the accessor count checked against its view before allocation and the overflow of
    # huge node transforms refused by skinning moved both glTF seeds into the corpus)
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    wanted = {}
    for folder, seeds in (("gltf", gltf_seeds()), ("mesh", mesh_seeds()),
                          ("session", session_seeds()), ("layer", layer_seeds())):
        wanted.update({os.path.join(folder, name): data for name, data in seeds.items()})
    readme = ["# Fuzz inputs that break their target's promise today", "",
              "Written by tests/fuzz/make_seeds.py; each is replayed by the ctest",
              "`fuzz_known.<target>.<name>`, which passes while the target still fails on it",
              "and fails once it does not: then move the input into ../corpus/<target>/ (in",
              "make_seeds.py: delete it from KNOWN).", ""]
    files = {}
    for relative, data in wanted.items():
        folder, name = os.path.split(relative)
        if (folder, name) in KNOWN:
            files[os.path.join("..", "known", relative)] = data
            readme += ["- `%s/%s`: %s." % (folder, name, KNOWN[(folder, name)]), ""]
        else:
            files[relative] = data
    files[os.path.join("..", "known", "README.md")] = "\n".join(readme).encode()
    stale = []
    for relative, data in sorted(files.items()):
        path = os.path.normpath(os.path.join(CORPUS, relative))
        if args.check:
            if not os.path.exists(path) or open(path, "rb").read() != data:
                stale.append(relative)
        else:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "wb") as f:
                f.write(data)
    if stale:
        print("seeds not what tests/fuzz/make_seeds.py writes: %s" % stale)
        return 1
    print("%d seeds %s" % (len(files), "as written" if args.check else "written"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
