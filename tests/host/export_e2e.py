#!/usr/bin/env python3
"""End-to-end tests of `pointanim export` (docs/export.md): the exported .glb played back by an
independent glTF player (gltf_playback.py, our own reading of the glTF 2.0 specification, sparse
accessors included) against `pointanim bake` of the same stack, frame by frame; the round trip
of the scene; and the bad-input cases.

usage: export_e2e.py --exe PATH/pointanim --source-dir REPO CASE

Standard library only (the Khronos validator runs in gltf_validator_e2e.py).
"""
import base64
import json
import math
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf_playback  # noqa: E402
import host_e2e  # noqa: E402  (session helpers: camera, move strokes)
import e2e_harness  # noqa: E402
from e2e_harness import check, read, repo, tmp, write_json  # noqa: E402

CASES, case = e2e_harness.case_table()


def pointanim(*argv, expect=0):
    # Exports of the real characters run longer than the host's other commands.
    return e2e_harness.pointanim(*argv, expect=expect, timeout=900)


def scene_info(scene):
    return json.loads(pointanim("info", scene, "--json").stdout)


def stack_of(scene, session, name):
    """Replays a session file and returns the stack file it saved."""
    keys = tmp(name + ".layer.json")
    pointanim("replay", scene, session, "--keys", keys)
    return keys


def export(scene, stack, name, *extra):
    out = tmp(name + ".glb")
    done = pointanim("export", scene, stack, "--gltf", out, "--json", *extra)
    report = json.loads(done.stdout)
    check(
        report["gltf"] == out and os.path.getsize(out) == report["file_bytes"],
        "the report names the file and its size: %s" % report,
    )
    return out, report


def bake_frames(scene, stack, animation, name):
    """bake's positions per frame (PC2) for one animation's default range."""
    out = tmp("%s_bake_%d.pc2" % (name, animation))
    pointanim("bake", scene, stack, "--animation", animation, "--pc2", out)
    return read_frames(out)


def read_frames(path):
    """A PC2's frames: frames[f][v] = (x, y, z)."""
    return host_e2e.parse_pc2(read(path))[4]


def frame_positions(frames, f):
    return frames[f]


def largest_distance(a, b, skip=()):
    worst, where = 0.0, 0
    for v, (p, q) in enumerate(zip(a, b)):
        if v in skip:
            continue
        d = ((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2) ** 0.5
        if d > worst:
            worst, where = d, v
    return worst, where


def stack_document(stack):
    with open(stack, encoding="utf-8") as f:
        return json.load(f)


def shown_layers(document):
    """The layers bake shows: not muted, and solo when any layer is."""
    layers = [layer for layer in document["layers"] if not layer.get("mute")]
    solo = [layer for layer in layers if layer.get("solo")]
    return solo or layers


def key_frames(stack):
    """The frames of the time layers' keys (a pose key's frame only names it)."""
    return {
        key["frame"]
        for layer in stack_document(stack)["layers"]
        if layer.get("driver", "time") == "time"
        for key in layer["keys"]
    }


def quaternion_product(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]


def rotation_angle(a, b):
    """The angle of the rotation between unit quaternions a and b (q and -q alike), as
    4 atan2(|a - b|, |a + b|) with b on a's side: 2 acos(|a . b|) without its loss of digits
    near 0 (docs/poses.md)."""
    if sum(x * y for x, y in zip(a, b)) < 0.0:
        b = [-x for x in b]
    difference = math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
    total = math.sqrt(sum((x + y) ** 2 for x, y in zip(a, b)))
    return 4.0 * math.atan2(difference, total)


def pose_key_frames(player, stack, animation, frame_count, fps=24.0):
    """The frames of `animation` whose pose is within 1e-4 rad of a key pose of a shown pose
    layer: the pose per driver is q_rest^-1 q, q the joint's rotation then as the player samples
    it and q_rest its rotation in the file, two poses sqrt(sum of squared angles) apart
    (docs/poses.md). Found here from the file, independently of the exporter."""
    names = {node.get("name"): i for i, node in enumerate(player.nodes)}
    channels = player.channels(animation)
    out = set()
    for layer in shown_layers(stack_document(stack)):
        if layer.get("driver") != "pose" or not layer["keys"]:
            continue
        nodes = [names[joint] for joint in layer["drivers"]]
        rests = [player.nodes[n].get("rotation", [0.0, 0.0, 0.0, 1.0]) for n in nodes]
        inverse_rests = [[-x, -y, -z, w] for x, y, z, w in (gltf_playback.unit(r) for r in rests)]
        for f in range(frame_count):
            pose = [
                quaternion_product(inverse, player.local_trs(channels, n, f / fps)["rotation"])
                for n, inverse in zip(nodes, inverse_rests)
            ]
            for key in layer["keys"]:
                distance = math.sqrt(
                    sum(rotation_angle(p, q) ** 2 for p, q in zip(pose, key["pose"]))
                )
                if distance <= 1e-4:
                    out.add(f)
    return out


def check_playback(scene, stack, name, glb, report, animations, fps=24.0):
    """Plays `glb` at every frame of each animation and compares with bake: within the reported
    tolerance and, at key frames (a time key's frame, a frame at a pose key's pose), within 1e-5
    of the size (plus the float32 rounding of both sides, 1e-7 of the size), at every vertex
    whose blended skin matrix is not near-singular at that frame (the player finds those
    itself; there no pre-skin delta can reach every offset, and the export reports them). Returns the player and the largest distances seen (regular
    vertices, key frames, near-singular vertices); the player also keeps, per animation, the
    key frames it held to 1e-5 (`key_frames`), the vertices it found near-singular at some
    frame (`singular_seen`) and those of them further than the tolerance (`singular_over`)."""
    player = gltf_playback.Player(read(glb))
    # Players such as Blender clamp weights to [0, 1]: the new targets' weights stay inside.
    first = report["existing_targets"]
    for animation in animations:
        channel = player.channels(animation).get((player.node, "weights"))
        check(channel is not None, "%s: animation %d has no weights channel" % (name, animation))
        width = len(player.targets)
        ours = [
            w
            for k in range(len(channel[0]))
            for w in channel[1][k * width + first : (k + 1) * width]
        ]
        check(
            all(0.0 <= w <= 1.0 for w in ours),
            "%s: animation %d has weights outside [0, 1]: "
            "%g .. %g" % (name, animation, min(ours), max(ours)),
        )
    time_keyed = key_frames(stack)
    size = report["size"]
    slack = 1e-7 * size
    worst = worst_key = worst_singular = 0.0
    player.key_frames, player.singular_seen, player.singular_over = {}, set(), set()
    for animation in animations:
        baked = bake_frames(scene, stack, animation, name)
        keyed = time_keyed | pose_key_frames(player, stack, animation, len(baked), fps)
        player.key_frames[animation] = keyed
        for f in range(len(baked)):
            played = player.positions(animation, f / fps)
            singular = player.singular_vertices(animation, f / fps)
            d, v = largest_distance(played, baked[f], singular)
            check(
                d <= report["tolerance"] + slack,
                "%s animation %d frame %d vertex %d: playback is %.3g from bake (tolerance %.3g)"
                % (name, animation, f, v, d, report["tolerance"]),
            )
            if f in keyed:
                check(
                    d <= 1e-5 * size + slack,
                    "%s animation %d key frame %d vertex %d: %.3g from bake (bound %.3g)"
                    % (name, animation, f, v, d, 1e-5 * size),
                )
                worst_key = max(worst_key, d)
            worst = max(worst, d)
            player.singular_seen |= singular
            for v in singular:
                error = largest_distance([played[v]], [baked[f][v]])[0]
                worst_singular = max(worst_singular, error)
                if error > report["tolerance"]:
                    player.singular_over.add(v)
    # The player and the exporter measure the same thing: they agree on the largest errors.
    check(
        worst <= report["max_regular_error"] + slack,
        "%s: playback error %.3g but export reported %.3g"
        % (name, worst, report["max_regular_error"]),
    )
    check(
        worst_singular <= report["max_error"] + slack,
        "%s: playback error %.3g at near-singular vertices but export reported %.3g"
        % (name, worst_singular, report["max_error"]),
    )
    if worst_singular > 0.0:
        check(report["singular_vertices"] > 0, "near-singular vertices not reported")
    return player, worst, worst_key


# Property values that glTF 2.0 defines as the defaults: a writer may leave them out.
DEFAULTS = {
    "texCoord": 0,
    "baseColorFactor": [1, 1, 1, 1],
    "metallicFactor": 1,
    "roughnessFactor": 1,
    "emissiveFactor": [0, 0, 0],
    "alphaMode": "OPAQUE",
    "alphaCutoff": 0.5,
    "doubleSided": False,
    "scale": 1,
    "strength": 1,
}


def without_defaults(value):
    if isinstance(value, dict):
        return {
            k: without_defaults(v)
            for k, v in value.items()
            if not (k in DEFAULTS and v == DEFAULTS[k])
        }
    if isinstance(value, list):
        return [without_defaults(v) for v in value]
    return value


def check_scene_kept(scene_path, glb):
    """Every node, mesh, skin, material, texture and animation of the input is in the output,
    with the input's properties and channels (the new weights channels come on top)."""
    data = read(scene_path)
    if data[:4] == b"glTF":
        before, _ = gltf_playback.parse_glb(data)
    else:
        before = json.loads(data)
    after, _ = gltf_playback.parse_glb(read(glb))
    for what in (
        "nodes",
        "meshes",
        "skins",
        "materials",
        "textures",
        "images",
        "samplers",
        "animations",
        "scenes",
    ):
        check(
            len(before.get(what, [])) == len(after.get(what, [])),
            "%s: %d in, %d out" % (what, len(before.get(what, [])), len(after.get(what, []))),
        )
    for a, b in zip(before["nodes"], after["nodes"]):
        for key in (
            "name",
            "mesh",
            "skin",
            "children",
            "translation",
            "rotation",
            "scale",
            "matrix",
        ):
            check(a.get(key) == b.get(key), "node %s: %s changed" % (a.get("name"), key))
    for a, b in zip(before.get("materials", []), after.get("materials", [])):
        check(
            without_defaults(a) == without_defaults(b),
            "material %s changed:\n%s\n%s" % (a.get("name"), a, b),
        )
    for i, (a, b) in enumerate(zip(before.get("animations", []), after.get("animations", []))):
        kept = [c for c in b["channels"] if c["target"]["path"] != "weights"]
        check(
            [c["target"] for c in a["channels"]] == [c["target"] for c in kept],
            "animation %d: its channels changed" % i,
        )
        check(
            any(c["target"]["path"] == "weights" for c in b["channels"]),
            "animation %d has no weights channel" % i,
        )
    for i, image in enumerate(after.get("images", [])):
        check("bufferView" in image and "uri" not in image, "image %d is not embedded" % i)


def singular_note(notes):
    """The note on near-singular skin matrices: (its text, the count it gives, the vertices it
    lists)."""
    found = [note for note in notes if "near-singular" in note]
    check(len(found) == 1, "one note on near-singular vertices expected: %s" % notes)
    note = found[0]
    listed = note.rsplit(": ", 1)[1].split(", ")
    return note, int(note.split()[0]), {int(v) for v in listed if v != "..."}


def check_report(report):
    for key in (
        "targets",
        "key_targets",
        "residual_targets",
        "sparse_targets",
        "max_error",
        "max_key_frame_error",
        "tolerance",
        "size",
        "file_bytes",
        "frames",
        "clips",
    ):
        check(key in report, "the JSON report has no %s" % key)
    check(
        report["targets"] == report["key_targets"] + report["residual_targets"],
        "targets = key targets + residual targets",
    )
    check(
        report["max_regular_error"] <= report["tolerance"],
        "max_regular_error over the tolerance: %s" % report,
    )
    check(report["max_error"] >= report["max_regular_error"], "max_error is over every vertex")
    check(
        report["max_key_frame_error"] <= report["key_frame_tolerance"],
        "key frame error over its bound: %s" % report,
    )


# ---------------------------------------------------------------- cases


def print_summary(label, report, worst, worst_key, scene):
    """One line per exported character: what the export made and what the playback found."""
    print(
        "%s: %d targets (%d key, %d residual, %d sparse), reported error %.3g, playback %.3g "
        "(key frames %.3g), tolerance %.3g, %d bytes (input %d)"
        % (
            label,
            report["targets"],
            report["key_targets"],
            report["residual_targets"],
            report["sparse_targets"],
            report["max_error"],
            worst,
            worst_key,
            report["tolerance"],
            report["file_bytes"],
            os.path.getsize(scene),
        )
    )


@case
def arm_matches_bake():
    """The arm's elbow fix: one target per key, sparse (the fix touches the elbow only), and
    playback equals bake at every frame of the clip."""
    scene = repo("sample_scenes", "arm", "arm.gltf")
    stack = stack_of(scene, repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), "arm")
    glb, report = export(scene, stack, "arm")
    check_report(report)
    check(report["key_targets"] == 2, "two keys, two key targets: %s" % report)
    check(report["sparse_targets"] >= 1, "the elbow fix is stored sparse: %s" % report)
    check(
        abs(report["tolerance"] - 1e-3 * report["size"]) <= 1e-12 * report["size"],
        "default tolerance is 1e-3 of the size",
    )
    player, worst, worst_key = check_playback(
        scene, stack, "arm", glb, report, range(len(scene_info(scene)["animations"]))
    )
    check(player.sparse_targets, "no sparse accessor in the file")
    check_scene_kept(scene, glb)
    # bend180 folds the elbow fully: those vertices are reported, by count, list and place, and
    # they are the ones the player finds near-singular: every vertex the tolerance cannot hold
    # is listed, and every listed vertex is near-singular at some frame.
    check(
        report["singular_vertices"] > 0 and report["singular_samples"] > 0,
        "the folded elbow is not reported: %s" % report,
    )
    note, count, listed = singular_note(report["notes"])
    check(
        count == report["singular_vertices"] == len(listed),
        "the note lists %d of %d vertices: %r" % (len(listed), report["singular_vertices"], note),
    )
    check(
        player.singular_over and player.singular_over <= listed,
        "vertices over the tolerance at a near-singular frame %s, reported %s"
        % (sorted(player.singular_over), sorted(listed)),
    )
    check(
        listed <= player.singular_seen,
        "reported as near-singular but regular at every "
        "frame: %s" % sorted(listed - player.singular_seen),
    )
    check(
        report["worst"]["animation"] == 1 and report["worst"]["vertex"] in listed,
        "the worst place is a near-singular vertex of bend180: %s" % report,
    )
    text = pointanim("export", scene, stack, "--gltf", tmp("arm_text.glb"))
    check(
        text.stdout.startswith("exported %d morph targets" % report["targets"]),
        "summary line: %r" % text.stdout,
    )
    check(
        note in text.stderr,
        "the text output does not list the vertices %r: %r" % (note, text.stderr),
    )
    at = report["worst"]
    place = (
        "at vertex %d, frame %d of animation %d (%d vertex-frames with a near-singular skin "
        "matrix)" % (at["vertex"], at["frame"], at["animation"], report["singular_samples"])
    )
    check(
        "largest error" in text.stderr and place in text.stderr,
        "the text output does not give the worst place %r: %r" % (place, text.stderr),
    )
    print(
        "arm: %d targets (%d residual, %d sparse), playback error %.3g (key frames %.3g), "
        "%d bytes"
        % (
            report["targets"],
            report["residual_targets"],
            report["sparse_targets"],
            worst,
            worst_key,
            report["file_bytes"],
        )
    )


@case
def tighter_tolerance_adds_targets():
    """A tolerance 100 times tighter needs at least as many targets and holds too."""
    scene = repo("sample_scenes", "arm", "arm.gltf")
    stack = stack_of(scene, repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), "arm")
    _, loose = export(scene, stack, "loose")
    glb, tight = export(scene, stack, "tight", "--tolerance", loose["tolerance"] / 100)
    check(abs(tight["tolerance"] - loose["tolerance"] / 100) < 1e-15, "the tolerance is used")
    check(
        tight["targets"] >= loose["targets"],
        "tighter: %d < %d targets" % (tight["targets"], loose["targets"]),
    )
    check_report(tight)
    check_playback(scene, stack, "tight", glb, tight, [0])


def two_layer_session():
    """The arm's elbow fix plus a step-interpolated layer "lift" whose weight rises 0 -> 1 -> 0.5,
    with two strokes: a session file (also exported by gltf_validator_e2e.py)."""
    with open(repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), encoding="utf-8") as f:
        events = json.load(f)["events"]
    events += [
        {"type": "layer", "name": "lift"},
        {"type": "interpolation", "mode": "step"},
        {"type": "weight", "frame": 0, "value": 0.0},
        {"type": "weight", "frame": 24, "value": 1.0},
        {"type": "weight", "frame": 40, "value": 0.5},
    ]
    events += host_e2e.move_stroke(20, [0.5, 0.0, 0.25], [0.0, 0.04, 0.0], radius=0.2)
    events += host_e2e.move_stroke(36, [0.5, 0.0, 0.25], [0.0, -0.03, 0.0], radius=0.2)
    return write_json("two_layers.json", host_e2e.session(events))


@case
def stack_with_weights_and_step_layer():
    """Two layers: the elbow fix and a step-interpolated layer whose weight rises 0 -> 1 -> 0.5;
    the weight curves and the step basis play back as bake shows them."""
    scene = repo("sample_scenes", "arm", "arm.gltf")
    session = two_layer_session()
    stack = stack_of(scene, session, "two_layers")
    glb, report = export(scene, stack, "two_layers")
    check_report(report)
    check(report["key_targets"] == 4, "four keys in two layers: %s" % report)
    check_playback(scene, stack, "two_layers", glb, report, [0])


@case
def cesium_man_matches_bake():
    """A real character: CesiumMan's recorded walk fix."""
    scene = repo("sample_scenes", "CesiumMan", "CesiumMan.glb")
    stack = stack_of(scene, repo("sample_scenes", "CesiumMan", "sessions", "walk.json"), "cesium")
    glb, report = export(scene, stack, "cesium")
    check_report(report)
    _, worst, worst_key = check_playback(scene, stack, "cesium", glb, report, [0])
    check_scene_kept(scene, glb)
    print_summary("CesiumMan", report, worst, worst_key, scene)


@case
def fox_every_clip_matches_bake():
    """The Fox's three clips share the targets; each gets its own weights channel. Every other
    frame is played (the player is pure Python) and every key frame."""
    scene = repo("sample_scenes", "Fox", "Fox.glb")
    stack = stack_of(scene, repo("sample_scenes", "Fox", "sessions", "walk.json"), "fox")
    glb, report = export(scene, stack, "fox")
    check_report(report)
    check(report["clips"] == 3, "three clips: %s" % report)
    _, worst, worst_key = check_playback(scene, stack, "fox", glb, report, [0, 1, 2])
    check_scene_kept(scene, glb)
    print_summary("Fox", report, worst, worst_key, scene)


@case
def chosen_clip_only():
    """--animation Walk exports one clip: only it gets a weights channel over our targets."""
    scene = repo("sample_scenes", "Fox", "Fox.glb")
    stack = stack_of(scene, repo("sample_scenes", "Fox", "sessions", "walk.json"), "fox")
    glb, report = export(scene, stack, "fox_walk", "--animation", "Walk")
    check(report["clips"] == 1, "one clip: %s" % report)
    document, _ = gltf_playback.parse_glb(read(glb))
    with_weights = [
        i
        for i, a in enumerate(document["animations"])
        if any(c["target"]["path"] == "weights" for c in a["channels"])
    ]
    check(with_weights == [1], "weights channels in animations %s, expected [1]" % with_weights)
    check_playback(scene, stack, "fox_walk", glb, report, [1])


def arm_with_morph_target():
    """arm.gltf with one morph target of its own (a bulge along +Z at the elbow), default weight
    0.25 and a LINEAR weights channel in bend90 rising to 1 at 1 s."""
    with open(repo("sample_scenes", "arm", "arm.gltf"), encoding="utf-8") as f:
        document = json.load(f)
    count = document["accessors"][document["meshes"][0]["primitives"][0]["attributes"]["POSITION"]][
        "count"
    ]
    deltas = []
    for v in range(count):
        ring = v // 24
        deltas += [0.0, 0.0, 0.02 if 18 <= ring <= 22 else 0.0]
    times, weights = [0.0, 1.0, 2.0], [0.0, 1.0, 0.5]
    blob = (
        struct.pack("<%df" % len(deltas), *deltas)
        + struct.pack("<3f", *times)
        + struct.pack("<3f", *weights)
    )
    document["buffers"].append(
        {
            "byteLength": len(blob),
            "uri": "data:application/octet-stream;"
            "base64," + base64.b64encode(blob).decode("ascii"),
        }
    )
    b = len(document["buffers"]) - 1
    views = document["bufferViews"]
    views += [
        {"buffer": b, "byteOffset": 0, "byteLength": 12 * count},
        {"buffer": b, "byteOffset": 12 * count, "byteLength": 12},
        {"buffer": b, "byteOffset": 12 * count + 12, "byteLength": 12},
    ]
    accessors = document["accessors"]
    accessors += [
        {
            "bufferView": len(views) - 3,
            "componentType": 5126,
            "count": count,
            "type": "VEC3",
            "min": [0.0, 0.0, 0.0],
            "max": [0.0, 0.0, 0.02],
        },
        {
            "bufferView": len(views) - 2,
            "componentType": 5126,
            "count": 3,
            "type": "SCALAR",
            "min": [0.0],
            "max": [2.0],
        },
        {"bufferView": len(views) - 1, "componentType": 5126, "count": 3, "type": "SCALAR"},
    ]
    n = len(accessors)
    document["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": n - 3}]
    document["meshes"][0]["weights"] = [0.25]
    document["meshes"][0]["extras"] = {"targetNames": ["bulge"]}
    animation = document["animations"][0]
    animation["samplers"].append({"input": n - 2, "output": n - 1, "interpolation": "LINEAR"})
    animation["channels"].append(
        {"sampler": len(animation["samplers"]) - 1, "target": {"node": 0, "path": "weights"}}
    )
    return write_json("arm_morph.gltf", document), times, weights


@case
def existing_morph_targets_are_kept():
    """A mesh that already has a morph target keeps it first, with its name, its default weight
    and its weights at the channel's key times; the export's own part plays back as bake's
    offsets (bake ignores morph targets: the difference of the two playbacks is compared)."""
    scene, times, weights = arm_with_morph_target()
    stack = stack_of(scene, repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), "armm")
    glb, report = export(scene, stack, "arm_morph")
    check(report["existing_targets"] == 1, "one existing target: %s" % report)
    after = gltf_playback.Player(read(glb))
    check(len(after.targets) == 1 + report["targets"], "target count")
    names = after.mesh["extras"]["targetNames"]
    check(names[0] == "bulge" and len(names) == len(after.targets), "target names: %s" % names)
    check(
        after.mesh["weights"][0] == 0.25 and all(w == 0 for w in after.mesh["weights"][1:]),
        "default weights: %s" % after.mesh["weights"],
    )
    channels = after.channels(0)
    for t, w in zip(times, weights):
        check(
            abs(after.morph_weights(channels, t)[0] - w) < 1e-7,
            "the old weight at %g s is kept" % t,
        )
    check(abs(after.morph_weights(channels, 0.5)[0] - 0.5) < 1e-6, "old weight stays linear")
    before = gltf_playback.Player(read(glb_of_input(scene)))
    check(before.targets[0] == after.targets[0], "the old target data changed")
    baked = bake_frames(scene, stack, 0, "armm")
    empty = write_json("empty_session.json", host_e2e.session([]))
    pointanim("replay", scene, empty, "--pc2", tmp("armm_skinned.pc2"))
    skinned = read_frames(tmp("armm_skinned.pc2"))
    for f in range(0, len(baked), 4):
        played_after = after.positions(0, f / 24.0)
        played_before = before.positions(0, f / 24.0)
        b, s = frame_positions(baked, f), frame_positions(skinned, f)
        ours = [tuple(x - y for x, y in zip(p, q)) for p, q in zip(played_after, played_before)]
        offsets = [tuple(x - y for x, y in zip(p, q)) for p, q in zip(b, s)]
        d, v = largest_distance(ours, offsets, after.singular_vertices(0, f / 24.0))
        check(
            d <= report["tolerance"] + 1e-7 * report["size"],
            "frame %d vertex %d: the exported part is %.3g from bake" % (f, v, d),
        )


def glb_of_input(scene):
    """The .gltf input as a .glb (so that the same player reads both): an export with an empty
    stack would add targets, so this packs the JSON and its single data-URI-free buffers."""
    with open(scene, encoding="utf-8") as f:
        document = json.load(f)
    blob = b""
    starts = []
    for buffer in document["buffers"]:
        while len(blob) % 4:
            blob += b"\0"
        starts.append(len(blob))
        blob += base64.b64decode(buffer["uri"].split(",", 1)[1])
    for view in document["bufferViews"]:
        view["byteOffset"] = view.get("byteOffset", 0) + starts[view["buffer"]]
        view["buffer"] = 0
    while len(blob) % 4:
        blob += b"\0"
    document["buffers"] = [{"byteLength": len(blob)}]
    text = json.dumps(document).encode("utf-8")
    while len(text) % 4:
        text += b" "
    data = (
        struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(blob))
        + struct.pack("<II", len(text), 0x4E4F534A)
        + text
        + struct.pack("<II", len(blob), 0x004E4942)
        + blob
    )
    path = tmp("input.glb")
    with open(path, "wb") as f:
        f.write(data)
    return path


def arm_in_two_primitives():
    """arm.gltf with its triangles split into two primitives (the first half of the triangles
    and the rest), each with its own vertices (the ones on the cut are duplicated): the scene's
    vertices are the two primitives' in order, so targets must be cut per primitive."""
    source = repo("sample_scenes", "arm", "arm.gltf")
    g = gltf_playback.Gltf(read(glb_of_input(source)))
    document = json.loads(json.dumps(g.doc))
    primitive = document["meshes"][0]["primitives"][0]
    attributes = {name: g.accessor(index) for name, index in primitive["attributes"].items()}
    triangles = [i for (i,) in g.accessor(primitive["indices"])]
    half = (len(triangles) // 3 // 2) * 3
    blob = b""
    views, accessors, primitives = [], [], []
    for part in (triangles[:half], triangles[half:]):
        used = sorted(set(part))
        local = {v: i for i, v in enumerate(used)}
        new_attributes = {}
        for name, values in attributes.items():
            kind = {
                "POSITION": ("<3f", "VEC3", 5126),
                "JOINTS_0": ("<4H", "VEC4", 5123),
                "WEIGHTS_0": ("<4f", "VEC4", 5126),
            }[name]
            data = b"".join(struct.pack(kind[0], *values[v]) for v in used)
            accessor = {
                "bufferView": len(views),
                "componentType": kind[2],
                "count": len(used),
                "type": kind[1],
            }
            if name == "POSITION":
                accessor["min"] = [min(values[v][c] for v in used) for c in range(3)]
                accessor["max"] = [max(values[v][c] for v in used) for c in range(3)]
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
            blob += data
            new_attributes[name] = len(document["accessors"]) + len(accessors)
            accessors.append(accessor)
        data = b"".join(struct.pack("<H", local[v]) for v in part)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob += data + b"\0" * (-len(data) % 4)
        accessors.append(
            {
                "bufferView": len(views) - 1,
                "componentType": 5123,
                "count": len(part),
                "type": "SCALAR",
            }
        )
        primitives.append(
            {
                "attributes": new_attributes,
                "indices": len(document["accessors"]) + len(accessors) - 1,
                "mode": 4,
            }
        )
    # The original data stays in buffer 0 (skin, animations); the new data is buffer 1.
    with open(source, encoding="utf-8") as f:
        original = json.load(f)
    original["bufferViews"] += [dict(v, buffer=len(original["buffers"])) for v in views]
    base = len(original["bufferViews"]) - len(views)
    for accessor in accessors:
        accessor["bufferView"] += base
    original["accessors"] += accessors
    original["meshes"][0]["primitives"] = primitives
    original["buffers"].append(
        {
            "byteLength": len(blob),
            "uri": "data:application/octet-stream;"
            "base64," + base64.b64encode(blob).decode("ascii"),
        }
    )
    return write_json("arm_two_primitives.gltf", original)


@case
def two_primitives_match_bake():
    """A mesh of two primitives: each gets every target (its own vertices' part, sparse or
    empty) and the playback of the merged mesh equals bake."""
    scene = arm_in_two_primitives()
    stack = stack_of(scene, repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), "two_p")
    glb, report = export(scene, stack, "two_primitives")
    check_report(report)
    player, _, _ = check_playback(scene, stack, "two_primitives", glb, report, [0])
    primitives = player.mesh["primitives"]
    check(len(primitives) == 2, "two primitives")
    check(
        all(len(p["targets"]) == report["targets"] for p in primitives),
        "every primitive has every target",
    )


@case
def blender_reexport_and_simple_skin_match_bake():
    """The RiggedSimple model as Blender's glTF exporter writes it, and Khronos' SimpleSkin (a
    .gltf with a data-URI buffer): played back against bake."""
    for folder, name, session in (
        ("RiggedSimple_blender_reexport", "RiggedSimple.glb", "bend"),
        ("SimpleSkin", "SimpleSkin.gltf", "strip"),
    ):
        scene = repo("sample_scenes", folder, name)
        stack = stack_of(
            scene, repo("sample_scenes", folder, "sessions", session + ".json"), folder
        )
        glb, report = export(scene, stack, folder)
        check_report(report)
        check_playback(
            scene, stack, folder, glb, report, range(len(scene_info(scene)["animations"]))
        )
        check_scene_kept(scene, glb)
        print(
            "%s: %d targets (%d key, %d residual), error %.3g of %.3g, %d bytes"
            % (
                name,
                report["targets"],
                report["key_targets"],
                report["residual_targets"],
                report["max_regular_error"],
                report["tolerance"],
                report["file_bytes"],
            )
        )


def arm_poses():
    return repo("sample_scenes", "arm_poses", "arm_poses.gltf")


def pose_stack(name, extra_events=()):
    """The arm_poses session's stack (docs/poses.md, "One fix, two clips"): the elbow fix keyed
    in clip bend at frame 48 (elbow at 90 degrees) on a layer driven by the forearm, plus
    `extra_events`."""
    with open(
        repo("sample_scenes", "arm_poses", "sessions", "elbow_pose_fix.json"), encoding="utf-8"
    ) as f:
        events = json.load(f)["events"] + list(extra_events)
    keys = tmp(name + ".stack.json")
    pointanim(
        "replay",
        arm_poses(),
        write_json(name + ".session.json", host_e2e.session(events)),
        "--animation",
        "bend",
        "--keys",
        keys,
    )
    return keys


def check_pose_key_frames(player, expected):
    """The frames the playback held to 1e-5, per animation, are `expected`: the time keys'
    frames and the frames where the clip reaches the pose key's 90 degrees (bend at 48, unbend
    at 0, hold at every frame)."""
    for animation, frames in expected.items():
        check(
            player.key_frames[animation] == frames,
            "animation %d: frames at the key pose %s, expected %s"
            % (animation, sorted(player.key_frames[animation]), sorted(frames)),
        )


@case
def pose_layer_matches_bake():
    """A pose layer keyed in one clip: a target for its key, weighted by the RBF at each frame's
    pose, plays back as bake shows it in every clip, the clips that reach the key's pose (unbend
    at frame 0, hold throughout) to 1e-5 of the size there."""
    scene = arm_poses()
    stack = pose_stack("pose")
    glb, report = export(scene, stack, "pose")
    check_report(report)
    check(
        report["clips"] == 3 and report["key_targets"] == 1,
        "three clips, one pose key: %s" % report,
    )
    check(report["weights_interpolation"] == "LINEAR", "pose weights are LINEAR: %s" % report)
    player, worst, worst_key = check_playback(scene, stack, "pose", glb, report, [0, 1, 2])
    check_pose_key_frames(player, {0: {48}, 1: {0}, 2: set(range(49))})
    check_scene_kept(scene, glb)
    # The fix shows in unbend and hold, which it was not keyed in: the weights follow the pose.
    for animation in (1, 2):
        channel = player.channels(animation)[(player.node, "weights")]
        check(
            max(channel[1]) > 0.5,
            "animation %d does not weight the pose key: %s" % (animation, max(channel[1])),
        )
    print(
        "arm_poses: %d targets (%d key, %d residual, %d negated copies), playback error %.3g "
        "(tolerance %.3g), at the key pose %.3g (bound %.3g), %d bytes"
        % (
            report["targets"],
            report["key_targets"],
            report["residual_targets"],
            report["negated_copies"],
            worst,
            report["tolerance"],
            worst_key,
            report["key_frame_tolerance"],
            report["file_bytes"],
        )
    )


@case
def pose_layer_other_clip_only():
    """--animation hold, a clip the key was not made in: the elbow is at the key's pose at every
    frame while the arm turns, so every frame is held to 1e-5 of the size; and unbend alone."""
    scene = arm_poses()
    stack = pose_stack("pose")
    for clip, animation, at_key in (("hold", 2, set(range(49))), ("unbend", 1, {0})):
        glb, report = export(scene, stack, "pose_" + clip, "--animation", clip)
        check_report(report)
        check(report["clips"] == 1, "one clip: %s" % report)
        player, worst, worst_key = check_playback(
            scene, stack, "pose_" + clip, glb, report, [animation]
        )
        check_pose_key_frames(player, {animation: at_key})
        print(
            "arm_poses, %s only: %d targets (%d residual), error %.3g, at the key pose %.3g"
            % (clip, report["targets"], report["residual_targets"], worst, worst_key)
        )


@case
def pose_and_time_layers():
    """A time layer over the pose layer (a lift keyed at frames 20 and 36 of bend): both kinds
    of key targets in one file, every clip against bake."""
    scene = arm_poses()
    lift = [{"type": "layer", "name": "lift"}]
    lift += host_e2e.move_stroke(20, [0.5, 0.0, 0.25], [0.0, 0.04, 0.0], radius=0.2)
    lift += host_e2e.move_stroke(36, [0.5, 0.0, 0.25], [0.0, -0.03, 0.0], radius=0.2)
    stack = pose_stack("pose_time", lift)
    glb, report = export(scene, stack, "pose_time")
    check_report(report)
    check(report["key_targets"] == 3, "one pose key and two time keys: %s" % report)
    player, worst, worst_key = check_playback(scene, stack, "pose_time", glb, report, [0, 1, 2])
    check_pose_key_frames(player, {0: {20, 36, 48}, 1: {0, 20, 36}, 2: set(range(49))})
    print(
        "arm_poses, pose and time layers: %d targets (%d key, %d residual), error %.3g, at "
        "key frames %.3g"
        % (report["targets"], report["key_targets"], report["residual_targets"], worst, worst_key)
    )


def expect_bad_input(argv, output, *needles):
    """exit 2, one error line naming each needle, and `output` not written."""
    if os.path.exists(output):
        os.remove(output)
    done = pointanim(*argv, expect=2)
    lines = [line for line in done.stderr.splitlines() if line.strip()]
    check(
        len(lines) >= 1 and lines[0].startswith("pointanim: error: "),
        "%s: expected one error message, got %r" % (argv, done.stderr),
    )
    for needle in needles:
        check(needle in lines[0], "%s: the message %r does not name %r" % (argv, lines[0], needle))
    check(not os.path.exists(output), "%s: wrote %s" % (argv, output))
    leftovers = [
        n
        for n in os.listdir(os.path.dirname(output))
        if n.startswith(os.path.basename(output)) and n != os.path.basename(output)
    ]
    check(not leftovers, "temporary files left: %s" % leftovers)


@case
def bad_input():
    arm = repo("sample_scenes", "arm", "arm.gltf")
    stack = stack_of(arm, repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), "arm")
    out = tmp("bad.glb")
    base = ["export", arm, stack, "--gltf", out]
    expect_bad_input(base + ["--animation", "nosuchclip"], out, "nosuchclip", "bend90")
    expect_bad_input(base + ["--animation", "7"], out, "7")
    for value in ("0", "-1", "nan", "inf"):
        expect_bad_input(base + ["--tolerance", value], out, "--tolerance")
    expect_bad_input(base + ["--fps", "0"], out, "--fps")
    simple = repo("sample_scenes", "SimpleSkin", "SimpleSkin.gltf")
    expect_bad_input(["export", simple, stack, "--gltf", out], out, stack)
    expect_bad_input(["export", tmp("missing.glb"), stack, "--gltf", out], out, "missing.glb")
    expect_bad_input(["export", arm, tmp("missing.json"), "--gltf", out], out, "missing.json")
    expect_bad_input(base[:-1] + [tmp("no/such/dir/x.glb")], out, "--gltf", "does not exist")
    # A static OBJ has no skin to carry morph targets.
    obj = tmp("grid.obj")
    with open(obj, "w", encoding="utf-8") as f:
        f.write("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    grid_stack = tmp("grid.layer.json")
    pointanim(
        "replay", obj, write_json("grid_empty.json", host_e2e.session([])), "--keys", grid_stack
    )
    expect_bad_input(["export", obj, grid_stack, "--gltf", out], out, "grid.obj")
    # A pose layer driven by a joint the scene's skin does not have cannot be posed.
    wrist = stack_document(pose_stack("pose"))
    wrist["layers"][1]["drivers"] = ["wrist"]
    wrist_stack = write_json("pose_wrist.json", host_e2e.with_checksum(wrist))
    expect_bad_input(
        ["export", arm_poses(), wrist_stack, "--gltf", out],
        out,
        "layer 'elbow corrective' is driven by 'wrist'",
        "arm_poses.gltf",
        "forearm",
    )
    # A failed export leaves an existing file as it was.
    with open(out, "wb") as f:
        f.write(b"keep me")
    pointanim(*(base + ["--tolerance", "0"]), expect=2)
    check(read(out) == b"keep me", "a failed export changed the existing output")


def main():
    return e2e_harness.main(CASES, "pa_export_", __doc__)


if __name__ == "__main__":
    sys.exit(main())
