#!/usr/bin/env python3
"""End-to-end tests of the reference host `pointanim` (src/host) with the real plugin.

usage: host_e2e.py --exe PATH/pointanim --source-dir REPO --fake-plugin-dir DIR CASE

Every CASE runs the built executable as a user would (subprocess, no shell) and checks exit
status, stderr, and the bytes of what it wrote. Registered one ctest per case by
tests/host/CMakeLists.txt. Needs only the Python 3 standard library.
"""
import base64
import glob
import json
import math
import os
import re
import resource
import shutil
import signal
import struct
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import e2e_harness  # noqa: E402
from e2e_harness import (
    Failure,
    PromiseBroken,
    check,
    pointanim,
    read,
    repo,  # noqa: E402
    tmp,
    write_json,
)

CASES, case = e2e_harness.case_table()

ARM = None
ELBOW_FIX = None


# ---------------------------------------------------------------- caches (our own readers)


def check_finite(values, what):
    """Every reader of positions here refuses NaN and infinities: a check phrased `worst < tol`
    over `max(...)` skips a NaN that is not first (max keeps the first of incomparable values),
    so a NaN would pass or fail by accident of the phrasing."""
    for index, value in enumerate(values):
        check(
            math.isfinite(value),
            "%s: coordinate %d (vertex %d) is %r" % (what, index, index // 3, value),
        )


def parse_pc2(data):
    """Returns (points, start_frame, sample_rate, samples, frames) with frames[s][p] = (x, y, z);
    a non-finite coordinate fails."""
    check(len(data) >= 32, "PC2 shorter than its 32-byte header")
    check(data[:12] == b"POINTCACHE2\0", "PC2 signature is %r" % data[:12])
    version, points, start, rate, samples = struct.unpack("<iiffi", data[12:32])
    check(version == 1, "PC2 version %d" % version)
    check(
        len(data) == 32 + 12 * points * samples,
        "PC2 size %d, header says %d points x %d samples" % (len(data), points, samples),
    )
    values = struct.unpack("<%df" % (3 * points * samples), data[32:])
    check_finite(values, "PC2")
    frames = [
        [values[3 * (s * points + p) : 3 * (s * points + p) + 3] for p in range(points)]
        for s in range(samples)
    ]
    return points, start, rate, samples, frames


def parse_mdd(data):
    """Returns (frames, points, times, positions) with positions[f][p] = (x, y, z)."""
    check(len(data) >= 8, "MDD shorter than its 8-byte header")
    frames, points = struct.unpack(">ii", data[:8])
    check(
        len(data) == 8 + 4 * frames + 12 * points * frames,
        "MDD size %d, header says %d frames x %d points" % (len(data), frames, points),
    )
    times = struct.unpack(">%df" % frames, data[8 : 8 + 4 * frames])
    values = struct.unpack(">%df" % (3 * points * frames), data[8 + 4 * frames :])
    check_finite(values, "MDD")
    check_finite(times, "MDD times")
    positions = [
        [values[3 * (f * points + p) : 3 * (f * points + p) + 3] for p in range(points)]
        for f in range(frames)
    ]
    return frames, points, times, positions


def distance(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


def check_close(got, want, tolerance, what):
    check(all(math.isfinite(x) for x in got), "%s: got %s, not finite" % (what, list(got)))
    check(
        distance(got, want) <= tolerance,
        "%s: got %s, want %s (tolerance %g)" % (what, [round(x, 6) for x in got], want, tolerance),
    )


def as_float32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


# ---------------------------------------------------------------- sessions

CAMERA = {
    "type": "camera",
    "eye": [1.0, 0.35, 4.0],
    "target": [1.0, 0.35, 0.0],
    "up": [0.0, 1.0, 0.0],
    "fov_y_deg": 40.0,
}
VIEWPORT = {"width": 960, "height": 540}


def session(events, **top):
    document = {
        "format": "pointanim-session",
        "version": 1,
        "viewport": dict(VIEWPORT),
        "events": events,
    }
    document.update(top)
    return document


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalize(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def camera_basis(camera):
    """f, r, u of click-session-v1 "Camera and rays"."""
    f = normalize(sub(camera["target"], camera["eye"]))
    r = normalize(cross(f, camera["up"]))
    return f, r, cross(r, f)


def pixel_of(world, camera=CAMERA, viewport=VIEWPORT):
    """Inverse of the spec's ray formula: the pixel whose ray passes through `world`."""
    f, r, u = camera_basis(camera)
    d = sub(world, camera["eye"])
    t = math.tan(math.radians(camera["fov_y_deg"]) / 2)
    aspect = viewport["width"] / viewport["height"]
    sx, sy = dot(d, r) / dot(d, f), dot(d, u) / dot(d, f)
    return ((sx / (t * aspect) + 1) * viewport["width"] / 2, (1 - sy / t) * viewport["height"] / 2)


def move_stroke(frame, grab, delta, radius=0.25, falloff="smooth"):
    """A move stroke at `frame` from world point `grab` by the world vector `delta` (in the
    camera plane of CAMERA, which looks down -Z)."""
    end = [g + d for g, d in zip(grab, delta)]
    middle = [g + d / 2 for g, d in zip(grab, delta)]
    px, py = pixel_of(grab)
    mx, my = pixel_of(middle)
    ex, ey = pixel_of(end)
    return [
        {"type": "frame", "frame": frame},
        {"type": "tool", "name": "move", "radius": radius, "strength": 1.0, "falloff": falloff},
        {"type": "press", "x": px, "y": py},
        {"type": "drag", "x": mx, "y": my},
        {"type": "release", "x": ex, "y": ey},
    ]


# Arm vertices (tools/make_arm_scene.cpp): ring i at x = 0.05 i, segment j at angle 15 j degrees
# from +Y towards +Z; index 24 i + j.
def arm_vertex(ring, segment):
    return 24 * ring + segment


ARM_VERTICES = 41 * 24 + 2
ARM_TRIANGLES = 40 * 24 * 2 + 2 * 24
# The front of the upper arm at x = 0.5 (ring 10, segment 6: +Z), which bend90 never moves.
ARM_FRONT = [0.5, 0.0, 0.25]


def replay(scene, session_path, *extra, expect=0):
    return pointanim("replay", scene, session_path, *extra, expect=expect)


def replay_pc2(scene, session_document, name, *extra):
    """Replays a session document and returns the parsed PC2."""
    path = write_json(name + ".json", session_document)
    out = tmp(name + ".pc2")
    replay(scene, path, "--pc2", out, *extra)
    return parse_pc2(read(out))


def no_events_pc2(*extra):
    return replay_pc2(
        ARM, session([CAMERA]), "no_events" + "_".join(extra).replace("-", ""), *extra
    )


# ---------------------------------------------------------------- the worked example


@case
def spec_example():
    """The spec's worked example through the real host and plugin, to 1e-4."""
    folder = repo("tests", "data", "spec_example")
    with open(os.path.join(folder, "arm_rigid_three_keys.expected.json")) as f:
        expected = json.load(f)
    with open(os.path.join(folder, expected["scene"])) as f:
        gltf = json.load(f)
    vertex_count = gltf["accessors"][gltf["meshes"][0]["primitives"][0]["attributes"]["POSITION"]][
        "count"
    ]
    out = tmp("example.pc2")
    pointanim(
        "replay",
        os.path.join(folder, expected["scene"]),
        os.path.join(folder, expected["session"]),
        "--pc2",
        out,
    )
    points, start, rate, samples, frames = parse_pc2(read(out))
    check(
        points == vertex_count, "PC2 has %d points, the scene %d vertices" % (points, vertex_count)
    )
    check(start == 0.0 and rate == 1.0, "start %g rate %g" % (start, rate))
    check(samples == 49, "%d samples, the spec says 49 frames" % samples)
    worst = 0.0
    for name, vertex in expected["vertices"].items():
        for frame, want in vertex["frames"].items():
            got = frames[int(frame)][vertex["index"]]
            worst = max(worst, distance(got, want))
            check_close(
                got, want, 1e-4, "%s (vertex %d), frame %s" % (name, vertex["index"], frame)
            )
    print("worked example: max error %.2e" % worst)


# ---------------------------------------------------------------- determinism and bake


def replay_all_outputs(prefix):
    outputs = {
        "pc2": tmp(prefix + ".pc2"),
        "mdd": tmp(prefix + ".mdd"),
        "keys": tmp(prefix + ".layer.json"),
    }
    obj_dir = tmp(prefix + "_obj")
    replay(
        ARM,
        ELBOW_FIX,
        "--pc2",
        outputs["pc2"],
        "--mdd",
        outputs["mdd"],
        "--keys",
        outputs["keys"],
        "--obj-dir",
        obj_dir,
        "--frames",
        "40:48",
    )
    result = {k: read(v) for k, v in outputs.items()}
    for name in sorted(os.listdir(obj_dir)):
        result["obj/" + name] = read(os.path.join(obj_dir, name))
    # Byte-identical NaN is still NaN: the caches must also be finite.
    parse_pc2(result["pc2"])
    parse_mdd(result["mdd"])
    return result


@case
def replay_is_deterministic():
    """Two replays of the same session write byte-identical PC2, MDD, layer and OBJ files, and
    a run on one CPU writes the same PC2."""
    first = replay_all_outputs("first")
    second = replay_all_outputs("second")
    check(
        sorted(first) == sorted(second),
        "different file sets: %s / %s" % (sorted(first), sorted(second)),
    )
    check(
        len([k for k in first if k.startswith("obj/")]) == 9, "expected 9 OBJ files (frames 40..48)"
    )
    for name in first:
        check(first[name] == second[name], "%s differs between two identical runs" % name)
    # One CPU (oneTBB follows the affinity mask: one worker) against all of them.
    pc2 = tmp("one_cpu.pc2")
    argv = [
        "taskset",
        "-c",
        "0",
        e2e_harness.ARGS.exe,
        "replay",
        ARM,
        ELBOW_FIX,
        "--pc2",
        pc2,
        "--frames",
        "40:48",
    ]
    single = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    check(single.returncode == 0, "taskset run failed: %s" % single.stderr)
    check(read(pc2) == first["pc2"], "the PC2 differs when the run is restricted to one CPU")


@case
def bake_matches_replay():
    """bake of the saved layer gives the replay's PC2 and MDD byte for byte (default range)."""
    pc2, mdd, keys = tmp("replayed.pc2"), tmp("replayed.mdd"), tmp("replayed.layer.json")
    replay(ARM, ELBOW_FIX, "--pc2", pc2, "--mdd", mdd, "--keys", keys)
    with open(keys) as f:
        json.load(f)  # the layer file is JSON
    baked_pc2, baked_mdd = tmp("baked.pc2"), tmp("baked.mdd")
    pointanim("bake", ARM, keys, "--pc2", baked_pc2, "--mdd", baked_mdd)
    parse_pc2(read(pc2))  # equal bytes of NaN would be equal too: both must be finite
    parse_mdd(read(mdd))
    check(read(pc2) == read(baked_pc2), "bake PC2 differs from replay PC2")
    check(read(mdd) == read(baked_mdd), "bake MDD differs from replay MDD")
    # The same with a range and another rate (the strokes then meet other poses: other keys).
    keys30 = tmp("replayed30.layer.json")
    pointanim(
        "replay", ARM, ELBOW_FIX, "--pc2", pc2, "--frames", "10:30", "--fps", "30", "--keys", keys30
    )
    pointanim("bake", ARM, keys30, "--pc2", baked_pc2, "--frames", "10:30", "--fps", "30")
    parse_pc2(read(pc2))
    check(
        read(pc2) == read(baked_pc2), "bake PC2 differs from replay PC2 at --fps 30 --frames 10:30"
    )
    check(read(keys30) != read(keys), "the layer saved at 30 fps equals the one at 24 fps")


def read_obj_positions(path):
    with open(path) as f:
        vs = [tuple(float(x) for x in l.split()[1:4]) for l in f if l.startswith("v ")]
    check_finite([c for v in vs for c in v], path)
    return vs


@case
def bake_animation_and_obj_dir():
    """bake with valid --animation and --obj-dir (bad_options only tries refused ones): an
    empty layer baked on bend180 shows the hand-computed pose (the tip folded back to
    (0, -0.25, 0) at frame 48), in the PC2 and in one OBJ per frame; a layer keyed on bend180
    bakes on bend180 to the replay's PC2 byte for byte and to OBJs with the same positions, and
    on another animation to something else. Planted (src/host, reverted): bake skinning the
    default animation, or not writing --obj-dir, fails here."""
    empty = tmp("empty.layer.json")
    replay(ARM, write_json("empty_session.json", session([CAMERA])), "--keys", empty)
    pc2, objs = tmp("bent_empty.pc2"), tmp("bent_empty_obj")
    pointanim(
        "bake",
        ARM,
        empty,
        "--animation",
        "bend180",
        "--pc2",
        pc2,
        "--obj-dir",
        objs,
        "--frames",
        "46:48",
    )
    _, start, _, samples, frames = parse_pc2(read(pc2))
    check((start, samples) == (46.0, 3), "PC2 start %g, %d samples" % (start, samples))
    tip = arm_vertex(40, 0)
    check_close(frames[2][tip], [0.0, -0.25, 0.0], 1e-5, "bend180 tip at frame 48 (bake)")
    check(os.path.isdir(objs), "bake --obj-dir wrote no folder")
    check(
        sorted(os.listdir(objs)) == ["frame_0046.obj", "frame_0047.obj", "frame_0048.obj"],
        "OBJ files %s" % sorted(os.listdir(objs)),
    )
    check_close(
        read_obj_positions(os.path.join(objs, "frame_0048.obj"))[tip],
        [0.0, -0.25, 0.0],
        1e-5,
        "bend180 tip at frame 48 (OBJ)",
    )
    # A layer keyed while replaying on bend180.
    keys, replayed = tmp("bent.layer.json"), tmp("bent_replayed.pc2")
    replay(ARM, ELBOW_FIX, "--animation", "1", "--keys", keys, "--pc2", replayed)
    baked, baked_objs = tmp("bent_baked.pc2"), tmp("bent_baked_obj")
    pointanim("bake", ARM, keys, "--animation", "bend180", "--pc2", baked, "--obj-dir", baked_objs)
    check(read(baked) == read(replayed), "bake --animation bend180 differs from the replay")
    _, _, _, samples, frames = parse_pc2(read(baked))
    check(os.path.isdir(baked_objs), "bake --obj-dir wrote no folder")
    check(
        samples == 49 and len(os.listdir(baked_objs)) == 49,
        "%d samples, %d OBJ files" % (samples, len(os.listdir(baked_objs))),
    )
    for f in (0, 30, 48):
        positions = read_obj_positions(os.path.join(baked_objs, "frame_%04d.obj" % f))
        worst = max(distance(a, b) for a, b in zip(positions, frames[f]))
        check(worst < 1e-5, "frame %d: the OBJ differs from the PC2 by %g" % (f, worst))
    other = tmp("bent_on_turn.pc2")
    pointanim("bake", ARM, keys, "--animation", "turn", "--pc2", other)
    check(read(other) != read(baked), "--animation turn bakes the same as bend180")


# ---------------------------------------------------------------- cache formats


@case
def cache_formats():
    """PC2 and MDD headers and sizes per the CLI spec; both hold the same positions."""
    pc2, mdd = tmp("range.pc2"), tmp("range.mdd")
    replay(ARM, ELBOW_FIX, "--pc2", pc2, "--mdd", mdd, "--frames", "3:10", "--fps", "30")
    data = read(pc2)
    check(len(data) == 32 + 12 * ARM_VERTICES * 8, "PC2 size %d" % len(data))
    points, start, rate, samples, frames = parse_pc2(data)
    check(
        (points, start, rate, samples) == (ARM_VERTICES, 3.0, 1.0, 8),
        "PC2 header (points, start, rate, samples) = %s" % ((points, start, rate, samples),),
    )
    mdd_data = read(mdd)
    check(len(mdd_data) == 8 + 4 * 8 + 12 * ARM_VERTICES * 8, "MDD size %d" % len(mdd_data))
    count, mdd_points, times, positions = parse_mdd(mdd_data)
    check((count, mdd_points) == (8, ARM_VERTICES), "MDD header %s" % ((count, mdd_points),))
    for i, t in enumerate(times):
        check(
            t == as_float32((3 + i) / 30.0),
            "MDD time of frame %d is %r, want %r" % (3 + i, t, (3 + i) / 30),
        )
    check(positions == frames, "MDD positions differ from the PC2 positions")
    # Frames at --fps 30 are the animation at f / 30 s: frame 10 at 30 fps is frame 8 at 24 fps.
    _, _, _, _, at24 = no_events_pc2("--frames", "8:8")
    _, _, _, _, at30 = no_events_pc2("--frames", "10:10", "--fps", "30")
    check(at24[0] == at30[0], "frame 10 at 30 fps differs from frame 8 at 24 fps")


@case
def obj_dir():
    """--obj-dir writes frame_NNNN.obj per frame with the scene's faces and the PC2's positions."""
    pc2, folder = tmp("objs.pc2"), tmp("objs")
    replay(ARM, ELBOW_FIX, "--pc2", pc2, "--obj-dir", folder, "--frames", "47:48")
    check(
        sorted(os.listdir(folder)) == ["frame_0047.obj", "frame_0048.obj"],
        "OBJ files: %s" % sorted(os.listdir(folder)),
    )
    _, _, _, _, frames = parse_pc2(read(pc2))
    for i, name in enumerate(["frame_0047.obj", "frame_0048.obj"]):
        with open(os.path.join(folder, name)) as f:
            lines = f.read().splitlines()
        vs = [tuple(float(x) for x in l.split()[1:4]) for l in lines if l.startswith("v ")]
        check_finite([c for v in vs for c in v], name)
        fs = [l for l in lines if l.startswith("f ")]
        check(
            len(vs) == ARM_VERTICES and len(fs) == ARM_TRIANGLES,
            "%s: %d vertices, %d faces" % (name, len(vs), len(fs)),
        )
        worst = max(distance(a, b) for a, b in zip(vs, frames[i]))
        check(worst < 1e-5, "%s: positions differ from the PC2 by %g" % (name, worst))


# ---------------------------------------------------------------- skinning through the host


@case
def no_events_is_skinned():
    """A session without strokes writes the skinned mesh: hand-computed arm poses."""
    tip, elbow_top = arm_vertex(40, 0), arm_vertex(20, 0)  # rest (2, 0.25, 0) and (1, 0.25, 0)
    _, _, _, samples, frames = no_events_pc2()
    check(samples == 49, "bend90 at 24 fps has frames 0..48, got %d samples" % samples)
    check_close(frames[0][tip], [2.0, 0.25, 0.0], 1e-6, "tip at rest")
    check_close(frames[48][tip], [0.75, 1.0, 0.0], 1e-5, "tip with the elbow at 90 degrees")
    c = math.sqrt(0.5)
    check_close(frames[24][tip], [1 + c - 0.25 * c, c + 0.25 * c, 0.0], 1e-5, "tip at 45 degrees")
    # Weight 1/2 at x = 1: the average of (1, 0.25, 0) and its 90-degree turn (0.75, 0, 0).
    check_close(frames[48][elbow_top], [0.875, 0.125, 0.0], 1e-5, "elbow vertex at 90 degrees")
    _, _, _, _, bent = no_events_pc2("--animation", "bend180")
    check_close(bent[48][tip], [0.0, -0.25, 0.0], 1e-5, "tip with the elbow at 180 degrees")
    _, _, _, _, by_index = no_events_pc2("--animation", "1")
    check(bent == by_index, "--animation bend180 and --animation 1 differ")
    _, _, _, _, turned = no_events_pc2("--animation", "turn")
    # Forearm 30 degrees about +Z at the elbow, then the whole arm 180 degrees about +Y.
    s, k = math.sin(math.radians(30)), math.cos(math.radians(30))
    check_close(turned[48][tip], [-(1 + k - 0.25 * s), s + 0.25 * k, 0.0], 1e-5, "tip of turn")


@case
def mirror_replay():
    """The sample session with "mirror": "z" on its tool events: at frame 48 (a pose symmetric
    across z = 0) every vertex shows its own offset plus the reflection of its partner's
    (docs/picking.md, "Mirror"), to 5 % of the largest offset (the frames of the two sides are not
    exact mirror images: the fold guard's clusters follow the vertex order; measured 2.2 %); the
    unmirrored session moves nothing there. Exact under a rigid pose: tests/deformer."""
    with open(ELBOW_FIX) as f:
        original = json.load(f)
    document = json.loads(json.dumps(original))
    for event in document["events"]:
        if event["type"] == "tool":
            event["mirror"] = "z"
    _, _, _, _, plain = replay_pc2(ARM, original, "mirror_plain")
    _, _, _, _, mirrored = replay_pc2(ARM, document, "mirror_z")
    _, _, _, _, skinned = no_events_pc2()
    rest = skinned[0]

    def offset(frames, v):
        return [frames[48][v][i] - skinned[48][v][i] for i in range(3)]

    def partner(v):
        x, y, z = rest[v]
        return min(
            range(len(rest)),
            key=lambda u: (rest[u][0] - x) ** 2 + (rest[u][1] - y) ** 2 + (rest[u][2] + z) ** 2,
        )

    largest = max(math.sqrt(sum(c * c for c in offset(plain, v))) for v in range(len(rest)))
    check(largest > 1e-3, "the sample session moves nothing at frame 48")
    worst, moved_far_side = 0.0, 0
    for v in range(len(rest)):
        a, p = offset(plain, v), offset(plain, partner(v))
        # A vertex on the plane (its own partner) takes the mean of its offset and its reflection.
        want = [a[0] + p[0], a[1] + p[1], a[2] - p[2]] if partner(v) != v else [a[0], a[1], 0.0]
        got = offset(mirrored, v)
        worst = max(worst, math.sqrt(sum((g - w) ** 2 for g, w in zip(got, want))))
        moved_far_side += (
            1
            if rest[v][2] < -1e-6
            and max(abs(c) for c in a) < 1e-7
            and max(abs(c) for c in got) > 0.1 * largest
            else 0
        )
    check(
        worst <= 0.05 * largest,
        "mirrored offsets off by %.3g (largest offset %.3g)" % (worst, largest),
    )
    check(moved_far_side > 0, "the mirror moved nothing on the far side")
    bad = write_json(
        "mirror_bad.json",
        session([CAMERA, {"type": "tool", "name": "move", "radius": 0.1, "mirror": "w"}]),
    )
    out = tmp("mirror_bad.pc2")
    expect_bad_input(["replay", ARM, bad, "--pc2", out], [out], "event 1 (tool)", '"mirror"')


# ---------------------------------------------------------------- the sample session


@case
def elbow_fix_sample():
    """The sample session: frames 0..12 are untouched, the grabbed vertex is pulled 0.1 at frame
    48 and half of that at frame 30 (catmull-rom between two keys with zero end tangents)."""
    _, _, _, _, skinned = no_events_pc2()
    out = tmp("elbow.pc2")
    run = replay(ARM, ELBOW_FIX, "--pc2", out)
    check(run.stderr == "", "unexpected stderr: %s" % run.stderr)
    check("2 strokes" in run.stdout and "2 keys" in run.stdout, "summary: %s" % run.stdout)
    _, _, _, _, frames = parse_pc2(read(out))

    def largest_change(f):
        return max(distance(a, b) for a, b in zip(frames[f], skinned[f]))

    # Erased to no offset (up to rounding of the world-space round trip of the erase).
    for f in range(0, 13):
        check(
            largest_change(f) < 1e-6,
            "frame %d differs from the skinned mesh by %g" % (f, largest_change(f)),
        )
    grabbed = arm_vertex(20, 9)
    moved = [a - b for a, b in zip(frames[48][grabbed], skinned[48][grabbed])]
    check_close(
        moved,
        [0.1 * math.sqrt(0.5), -0.1 * math.sqrt(0.5), 0.0],
        2e-4,
        "displacement of the grabbed vertex at frame 48",
    )
    half = distance(frames[30][grabbed], skinned[30][grabbed])
    check(abs(half - 0.05) < 2e-4, "displacement at frame 30 is %g, want 0.05" % half)
    changed = [f for f in range(49) if largest_change(f) >= 1e-6]
    check(changed == list(range(13, 49)), "frames changed by the layer: %s" % changed)


@case
def miss_warns_and_ignores():
    """A press that misses warns with the event index and ignores its drag and release."""
    sky = {"type": "tool", "name": "move", "radius": 0.2}
    document = session(
        [
            CAMERA,
            sky,
            {"type": "frame", "frame": 48},
            {"type": "press", "x": 2.0, "y": 2.0},
            {"type": "drag", "x": 50.0, "y": 2.0},
            {"type": "release", "x": 90.0, "y": 2.0},
        ]
    )
    path = write_json("miss.json", document)
    out = tmp("miss.pc2")
    run = replay(ARM, path, "--pc2", out)
    check(
        "miss.json: event 3 (press): ray hits nothing; stroke ignored" in run.stderr,
        "missing warning: %s" % run.stderr,
    )
    check(parse_pc2(read(out))[4] == no_events_pc2()[4], "a missed stroke changed the output")
    quiet = replay(ARM, path, "--pc2", out, "--quiet")
    check(
        quiet.stderr == "" and quiet.stdout == "",
        "--quiet still prints: %r %r" % (quiet.stdout, quiet.stderr),
    )


def stroke_events():
    return move_stroke(48, [0.5, 0.0, 0.25], [0.0, 0.1, 0.0], radius=0.2)


@case
def undo_redo_and_delete():
    """undo returns to the state before the stroke, redo to after it; deleting the only key
    gives the skinned mesh; undo/redo with nothing to do warn."""
    base = no_events_pc2()[4]
    stroked = replay_pc2(ARM, session([CAMERA] + stroke_events()), "stroke")[4]
    check(stroked != base, "the stroke changed nothing")
    undone = replay_pc2(ARM, session([CAMERA] + stroke_events() + [{"type": "undo"}]), "undo")[4]
    check(undone == base, "undo did not restore the skinned mesh")
    redone = replay_pc2(
        ARM, session([CAMERA] + stroke_events() + [{"type": "undo"}, {"type": "redo"}]), "redo"
    )[4]
    check(redone == stroked, "redo did not restore the stroke")
    deleted = replay_pc2(
        ARM, session([CAMERA] + stroke_events() + [{"type": "delete_key", "frame": 48}]), "delete"
    )[4]
    check(deleted == base, "delete_key of the only key did not restore the skinned mesh")
    path = write_json("nothing.json", session([CAMERA, {"type": "undo"}, {"type": "redo"}]))
    run = replay(ARM, path)
    check(
        "nothing.json: event 1 (undo): nothing to undo" in run.stderr,
        "undo warning: %s" % run.stderr,
    )
    check(
        "nothing.json: event 2 (redo): nothing to redo" in run.stderr,
        "redo warning: %s" % run.stderr,
    )


def stack_session():
    """Layer 1 keyed by a stroke at frame 48; layer 'fix' above it with weight keys 0 at frame 0
    and 1 at 48, moved at 48 too, then muted."""
    return session(
        [CAMERA]
        + stroke_events()
        + [
            {"type": "layer", "name": "fix"},
            {"type": "weight", "frame": 0, "value": 0.0},
            {"type": "weight", "frame": 48, "value": 1.0},
        ]
        + move_stroke(48, [0.9, 0.0, 0.25], [0.0, -0.05, 0.0], radius=0.15)
        + [{"type": "mute", "value": True}]
    )


@case
def stack_keys_bake_and_info():
    """--keys writes the stack (version 3, two layers with their weight keys and flags); bake
    of it gives the replay's frames byte for byte; info SCENE STACK lists the layers; a version 1
    layer file bakes as a one-layer stack; render --layer refuses an unknown name."""
    path = write_json("stack.json", stack_session())
    pc2, keys = tmp("stack.pc2"), tmp("stack.layer.json")
    run = replay(ARM, path, "--pc2", pc2, "--keys", keys)
    check("2 keys in 2 layers" in run.stdout, "summary: %s" % run.stdout)
    with open(keys) as f:
        stack = json.load(f)
    check(
        stack["version"] == 3 and [l["name"] for l in stack["layers"]] == ["Layer 1", "fix"],
        "stack file: %s" % stack.get("layers"),
    )
    check(
        stack["layers"][1]["weights"] == [[0, 0.0], [48, 1.0]] and stack["layers"][1]["mute"],
        "layer fix: %s" % stack["layers"][1],
    )
    baked = tmp("stack_baked.pc2")
    pointanim("bake", ARM, keys, "--pc2", baked)
    check(read(baked) == read(pc2), "bake of the stack differs from the replay")
    info = json.loads(pointanim("info", ARM, keys, "--json").stdout)
    check(
        [(l["name"], l["keys"], l["weight_keys"], l["mute"], l["active"]) for l in info["layers"]]
        == [("Layer 1", 1, 0, False, True), ("fix", 1, 2, True, False)],
        "info layers: %s" % info["layers"],
    )
    text = pointanim("info", ARM, keys).stdout
    check("stack" in text and "fix" in text and "muted" in text, "info text:\n%s" % text)
    # A version 1 layer file (the spec example's era) still bakes, as a one-layer stack.
    v1 = {k: v for k, v in stack.items() if k not in ("layers", "current", "frames", "checksum")}
    v1.update(version=1, interpolation="catmull-rom", keys=stack["layers"][0]["keys"])
    canonical = json.dumps(v1, sort_keys=True, separators=(",", ":"))
    digest = 0xCBF29CE484222325
    for byte in canonical.encode():
        digest = ((digest ^ byte) * 0x100000001B3) % (1 << 64)
    v1["checksum"] = "%016x" % digest
    v1_path = write_json("v1.layer.json", v1)
    info = json.loads(pointanim("info", ARM, v1_path, "--json").stdout)
    check([l["name"] for l in info["layers"]] == ["Layer 1"], "v1 info: %s" % info["layers"])
    pointanim("bake", ARM, v1_path, "--pc2", tmp("v1.pc2"))
    # --layer: one layer's heat; an unknown name is bad input naming the layers there are.
    expect_bad_input(
        [
            "render",
            ARM,
            keys,
            "--frame",
            "48",
            "--heat",
            "--layer",
            "nope",
            "--out",
            tmp("heat.png"),
        ],
        [tmp("heat.png")],
        "--layer nope",
        "'Layer 1', 'fix'",
    )
    pointanim(
        "render",
        ARM,
        keys,
        "--frame",
        "48",
        "--heat",
        "--layer",
        "Layer 1",
        "--out",
        tmp("heat.png"),
        "--width",
        "96",
        "--height",
        "54",
    )
    check(os.path.exists(tmp("heat.png")), "no heat picture")


def write_grid_obj(name):
    """A 7 x 7 vertex quad grid in the plane z = 0, spacing 0.1, from (0.5, 0.05): vertex 24, the
    centre, is at (0.8, 0.35, 0). Returns its path."""
    lines = []
    for j in range(7):
        for i in range(7):
            lines.append("v %g %g 0" % (0.5 + i * 0.1, 0.05 + j * 0.1))
    for j in range(6):
        for i in range(6):
            a = 1 + j * 7 + i
            lines.append("f %d %d %d %d" % (a, a + 1, a + 8, a + 7))
    scene = tmp(name)
    with open(scene, "w") as f:
        f.write("\n".join(lines) + "\n")
    return scene


@case
def static_obj_scene():
    """An OBJ quad grid is a static scene: one frame (0..0) of the rest pose, and a stroke on it
    moves the grabbed vertex by the drag."""
    scene = write_grid_obj("grid.obj")
    info = json.loads(pointanim("info", scene, "--json").stdout)
    check(
        (info["vertices"], info["triangles"], info["polygons"], info["joints"], info["animations"])
        == (49, 72, 36, 0, []),
        "info of the grid: %s" % info,
    )
    rest = replay_pc2(scene, session([CAMERA]), "grid_none")
    check(rest[3] == 1, "a static scene has one frame, got %d" % rest[3])
    check_close(rest[4][0][24], [0.8, 0.35, 0.0], 1e-6, "centre vertex at rest")
    grab = [0.8, 0.35, 0.0]  # vertex 24, the centre
    moved = replay_pc2(
        scene, session([CAMERA] + move_stroke(0, grab, [0.05, 0.0, 0.0], radius=0.15)), "grid_move"
    )
    check_close(moved[4][0][24], [0.85, 0.35, 0.0], 1e-4, "centre vertex after the stroke")
    check_close(moved[4][0][0], [0.5, 0.05, 0.0], 1e-6, "corner vertex outside the brush")


def ortho_pixel_and_ray(camera, viewport, world=None, pixel=None):
    """The spec's orthographic camera (layers-and-poses "Orthographic views"), computed here
    independently of src/camera: the pixel of a world point, or the ray (origin, direction) of
    a pixel."""
    f, r, u = camera_basis(camera)
    half = camera["height"] / 2
    aspect = viewport["width"] / viewport["height"]
    if world is not None:
        d = sub(world, camera["eye"])
        return (
            (dot(d, r) / (half * aspect) + 1) * viewport["width"] / 2,
            (1 - dot(d, u) / half) * viewport["height"] / 2,
        )
    sx = (2 * pixel[0] / viewport["width"] - 1) * half * aspect
    sy = (1 - 2 * pixel[1] / viewport["height"]) * half
    return [e + sx * a + sy * b for e, a, b in zip(camera["eye"], r, u)], f


@case
def ortho_camera_replay():
    """A session with an oblique ortho_camera on a static grid: the press pixel computed with the
    spec's orthographic formula (here, in Python) grabs the centre vertex, and the release moves
    it to where the release pixel's ray meets the plane through it perpendicular to f. A
    perspective reading of the same camera would press elsewhere (it is checked that it does)."""
    scene = write_grid_obj("ortho_grid.obj")
    camera = {
        "type": "ortho_camera",
        "eye": [1.85, -0.8, 3.0],
        "target": [0.65, 0.3, 0.0],
        "up": [0.0, 0.0, 1.0],
        "height": 1.5,
    }
    grab = [0.8, 0.35, 0.0]  # vertex 24, the centre
    press = ortho_pixel_and_ray(camera, VIEWPORT, world=grab)
    release = (press[0] + 37.0, press[1] - 21.5)
    # Vertex 24 alone is in the brush (the grid spacing is 0.1) and gets weight 1 (constant).
    events = [
        camera,
        {"type": "frame", "frame": 0},
        {"type": "tool", "name": "move", "radius": 0.05, "falloff": "constant"},
        {"type": "press", "x": press[0], "y": press[1]},
        {"type": "release", "x": release[0], "y": release[1]},
    ]
    moved = replay_pc2(scene, session(events), "ortho_move")
    origin, f = ortho_pixel_and_ray(camera, VIEWPORT, pixel=release)
    along = sum((g - o) * d for g, o, d in zip(grab, origin, f))
    want = [o + along * d for o, d in zip(origin, f)]
    check(distance(want, grab) > 0.1, "the test stroke should move the vertex visibly")
    check_close(moved[4][0][24], want, 1e-4, "centre vertex after the ortho stroke")
    check_close(moved[4][0][0], [0.5, 0.05, 0.0], 1e-6, "corner vertex outside the brush")
    # Read as a perspective camera, the same pixel does not grab the centre vertex.
    perspective = dict(camera, type="camera", fov_y_deg=40.0)
    del perspective["height"]
    wrong_pixel = pixel_of(grab, perspective)
    check(
        distance(list(wrong_pixel) + [0], list(press) + [0]) > 20,
        "ortho and perspective pixels of the grab point should differ: %s %s"
        % (press, wrong_pixel),
    )


@case
def degenerate_mesh_is_reported():
    """Degenerate geometry is not bad input: a mesh with an isolated vertex and a zero-area
    triangle replays (exit 0, finite output), and the fallback frames are reported on stderr;
    --quiet hides the report."""
    lines = [
        "v 0 0 0",
        "v 1 0 0",
        "v 0 1 0",
        "v 1 1 0",
        "v 2 2 2",  # vertex 5 is isolated
        "v 3 0 0",
        "v 3 0 0",
        "v 3 0 0",  # a triangle of three coincident vertices
        "f 1 2 4 3",
        "f 6 7 8",
    ]
    scene = tmp("degenerate.obj")
    with open(scene, "w") as f:
        f.write("\n".join(lines) + "\n")
    path = write_json("degenerate_none.json", session([CAMERA]))
    out = tmp("degenerate.pc2")
    run = replay(scene, path, "--pc2", out)
    check(
        "vertices use a fallback tangent frame" in run.stderr,
        "fallback report missing: %s" % run.stderr,
    )
    cache = parse_pc2(read(out))
    check(all(math.isfinite(c) for p in cache[4][0] for c in p), "non-finite output")
    quiet = replay(scene, path, "--pc2", out, "--quiet")
    check("fallback" not in quiet.stderr, "--quiet still reports: %s" % quiet.stderr)


@case
def oversized_output_is_refused_up_front():
    """A range whose positions would exceed the in-memory output limit (4 GiB) is exit 2 at
    once, with no output file and a message naming the scene and the way out (--frames)."""
    out = tmp("huge.pc2")
    path = write_json("huge_none.json", session([CAMERA]))
    run = replay(ARM, path, "--pc2", out, "--frames", "0:999999", expect=2)
    check("MiB of output" in run.stderr and "--frames" in run.stderr, "message: %s" % run.stderr)
    check("arm.gltf" in run.stderr, "the message names the scene: %s" % run.stderr)
    check(not os.path.exists(out), "an output file was written")


# ---------------------------------------------------------------- bad input


def expect_bad_input(argv, outputs, *needles):
    """Runs pointanim and requires exit 2, one error line on stderr containing every needle, and
    that none of `outputs` exists afterwards."""
    for path in outputs:
        if os.path.isdir(path):
            shutil.rmtree(path)
        elif os.path.exists(path):
            os.remove(path)
    run = pointanim(*argv, expect=2)
    errors = [l for l in run.stderr.splitlines() if "error" in l]
    check(len(errors) == 1, "expected one error line\n%s" % run.describe())
    for needle in needles:
        check(needle in errors[0], "error message lacks %r\n%s" % (needle, run.describe()))
    for path in outputs:
        check(not os.path.exists(path), "%s exists after a failed run" % path)
    return run


BAD_SESSIONS = {
    # name: (document or raw text, needles in the message)
    "not_json": ('{"format": "pointanim-session", ', []),
    "wrong_format": (dict(session([]), format="something-else"), []),
    "wrong_version": (dict(session([]), version=2), []),
    "no_viewport": ({"format": "pointanim-session", "version": 1, "events": []}, []),
    "zero_width": (dict(session([]), viewport={"width": 0, "height": 10}), []),
    "events_not_array": (dict(session([]), events={}), []),
    "unknown_event_type": (session([CAMERA, {"type": "teleport"}]), ["event 1"]),
    "infinite_number": (
        '{"format": "pointanim-session", "version": 1, "viewport": {"width": 9, '
        '"height": 9}, "events": [{"type": "camera", "eye": [0, 0, 1e999], '
        '"target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40}]}',
        ["event 0"],
    ),
    "fov_out_of_range": (session([dict(CAMERA, fov_y_deg=180.0)]), ["event 0"]),
    "ortho_height_not_positive": (
        session(
            [
                {
                    "type": "ortho_camera",
                    "eye": [0, 0, 4],
                    "target": [0, 0, 0],
                    "up": [0, 1, 0],
                    "height": 0,
                }
            ]
        ),
        ["event 0 (ortho_camera)", '"height"'],
    ),
    "ortho_without_height": (
        session([{"type": "ortho_camera", "eye": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0]}]),
        ["event 0 (ortho_camera)", 'missing "height"'],
    ),
    "ortho_up_along_view": (
        session(
            [
                CAMERA,
                {
                    "type": "ortho_camera",
                    "eye": [0, 0, 4],
                    "target": [0, 0, 0],
                    "up": [0, 0, 2],
                    "height": 1,
                },
            ]
        ),
        ["event 1 (ortho_camera)", "parallel"],
    ),
    "radius_not_positive": (
        session([CAMERA, {"type": "tool", "name": "move", "radius": 0.0}]),
        ["event 1"],
    ),
    "unknown_tool": (
        session([CAMERA, {"type": "tool", "name": "chisel", "radius": 0.1}]),
        ["event 1"],
    ),
    "unknown_falloff": (
        session([CAMERA, {"type": "tool", "name": "move", "radius": 0.1, "falloff": "cubic"}]),
        ["event 1"],
    ),
    "unknown_interpolation": (
        session([CAMERA, {"type": "interpolation", "mode": "bezier"}]),
        ["event 1"],
    ),
    "fractional_frame": (session([CAMERA, {"type": "frame", "frame": 2.5}]), ["event 1"]),
    "press_without_y": (
        session(
            [CAMERA, {"type": "tool", "name": "move", "radius": 0.1}, {"type": "press", "x": 1.0}]
        ),
        ["event 2"],
    ),
    "press_before_camera": (
        session(
            [
                {"type": "tool", "name": "move", "radius": 0.1},
                {"type": "press", "x": 1.0, "y": 1.0},
                {"type": "release", "x": 1.0, "y": 1.0},
            ]
        ),
        ["event 1"],
    ),
    "press_before_tool": (
        session(
            [CAMERA, {"type": "press", "x": 1.0, "y": 1.0}, {"type": "release", "x": 1.0, "y": 1.0}]
        ),
        ["event 1"],
    ),
    "press_inside_stroke": (
        session(
            [
                CAMERA,
                {"type": "tool", "name": "move", "radius": 0.1},
                {"type": "press", "x": 1.0, "y": 1.0},
                {"type": "press", "x": 2.0, "y": 1.0},
                {"type": "release", "x": 1.0, "y": 1.0},
            ]
        ),
        ["event 3"],
    ),
    "drag_without_press": (session([CAMERA, {"type": "drag", "x": 1.0, "y": 1.0}]), ["event 1"]),
    "release_without_press": (
        session([CAMERA, {"type": "release", "x": 1.0, "y": 1.0}]),
        ["event 1"],
    ),
    "ends_inside_stroke": (
        session(
            [
                CAMERA,
                {"type": "tool", "name": "move", "radius": 0.1},
                {"type": "press", "x": 1.0, "y": 1.0},
            ]
        ),
        ["event 2"],
    ),
    "delete_missing_key": (session([CAMERA, {"type": "delete_key", "frame": 5}]), ["event 1"]),
    # the layer-stack events (layers-and-poses.md "New events")
    "layer_name_empty": (
        session([CAMERA, {"type": "layer", "name": ""}]),
        ["event 1 (layer)", "must not be empty"],
    ),
    "layer_name_not_string": (
        session([CAMERA, {"type": "layer", "name": 7}]),
        ["event 1 (layer)", '"name" must be a string'],
    ),
    "layer_without_name": (session([CAMERA, {"type": "layer"}]), ["event 1 (layer)", "missing"]),
    "weight_not_finite": (
        '{"format": "pointanim-session", "version": 1, "viewport": {"width": 9, '
        '"height": 9}, "events": [{"type": "weight", "frame": 3, '
        '"value": -1e999}]}',
        ["event 0"],
    ),
    "weight_not_number": (
        session([CAMERA, {"type": "weight", "frame": 3, "value": "half"}]),
        ["event 1 (weight)", '"value" must be a number'],
    ),
    "weight_fractional_frame": (
        session([CAMERA, {"type": "weight", "frame": 3.5, "value": 1}]),
        ["event 1 (weight)", '"frame"'],
    ),
    "delete_missing_weight": (
        session(
            [
                CAMERA,
                {"type": "layer", "name": "fix"},
                {"type": "weight", "frame": 4, "value": 0.5},
                {"type": "delete_weight", "frame": 5},
            ]
        ),
        ["event 3 (delete_weight)", "no weight key at frame 5 on layer 'fix'"],
    ),
    "mute_not_bool": (
        session([CAMERA, {"type": "mute", "value": 1}]),
        ["event 1 (mute)", "true or false"],
    ),
    "solo_not_bool": (
        session([CAMERA, {"type": "solo", "value": "yes"}]),
        ["event 1 (solo)", "true or false"],
    ),
    "solo_without_value": (session([CAMERA, {"type": "solo"}]), ["event 1 (solo)", "missing"]),
    "mask_radius_not_positive": (
        session([CAMERA, {"type": "tool", "name": "mask", "radius": -0.1}]),
        ["event 1 (tool)", '"radius" must be > 0'],
    ),
    "unmask_radius_not_number": (
        session([CAMERA, {"type": "tool", "name": "unmask", "radius": None}]),
        ["event 1 (tool)", "radius"],
    ),
    "drivers_unknown_joint": (
        session(
            [
                CAMERA,
                {"type": "layer", "name": "p"},
                {"type": "drivers", "joints": ["forearm", "wrist"]},
            ]
        ),
        ["event 2 (drivers)", "'wrist' is not a joint", "upper, forearm"],
    ),
    "drivers_empty": (
        session([CAMERA, {"type": "drivers", "joints": []}]),
        ["event 1 (drivers)", "non-empty list"],
    ),
    "drivers_not_names": (
        session([CAMERA, {"type": "drivers", "joints": ["upper", 3]}]),
        ["event 1 (drivers)", "entry 1"],
    ),
    "drivers_on_a_keyed_layer": (
        session(
            [CAMERA]
            + move_stroke(48, [1.0, 0.35, 0.25], [0.0, 0.05, 0.0])
            + [{"type": "drivers", "joints": ["forearm"]}]
        ),
        ["event 6 (drivers)", "the layer has 1 keys"],
    ),
    "pose_radius_not_positive": (
        session(
            [
                CAMERA,
                {"type": "drivers", "joints": ["forearm"]},
                {"type": "pose_radius", "value": 0},
            ]
        ),
        ["event 2 (pose_radius)", "> 0"],
    ),
    "pose_radius_on_a_time_layer": (
        session([CAMERA, {"type": "pose_radius", "value": 0.5}]),
        ["event 1 (pose_radius)", "time-driven"],
    ),
}


def vertex_offsets(displayed, skinned):
    return [distance(d, s) for d, s in zip(displayed, skinned)]


def with_checksum(document):
    """A stack document edited by a test, with the checksum of its canonical JSON (FNV-1a 64 of
    the document without it, sorted keys, no spaces: docs/layer-file.md) made again."""
    document = dict(document)
    document.pop("checksum", None)
    canonical = json.dumps(document, sort_keys=True, separators=(",", ":"))
    digest = 0xCBF29CE484222325
    for byte in canonical.encode():
        digest = ((digest ^ byte) * 0x100000001B3) % (1 << 64)
    document["checksum"] = "%016x" % digest
    return document


@case
def pose_layer_corrects_other_clips():
    """The elbow fix keyed on a pose layer in clip "bend" at frame 48 (elbow at 90 degrees)
    comes back, baked on "unbend", where the elbow is at 90 again (frame 0) and fades to nothing
    at rest (frame 48); in "hold" (elbow at 90 while the arm turns) it is there at every frame.
    info lists the key's pose."""
    scene = repo("sample_scenes", "arm_poses", "arm_poses.gltf")
    fix = repo("sample_scenes", "arm_poses", "sessions", "elbow_pose_fix.json")
    keys, replayed = tmp("pose.stack.json"), tmp("pose_bend.pc2")
    replay(scene, fix, "--animation", "bend", "--keys", keys, "--pc2", replayed)
    skinned = {}
    for clip in ("bend", "unbend", "hold"):
        skinned[clip] = replay_pc2(
            scene, session([CAMERA]), "pose_skinned_" + clip, "--animation", clip
        )[4]
    bend = parse_pc2(read(replayed))[4]
    at_key = vertex_offsets(bend[48], skinned["bend"][48])
    pulled = max(range(len(at_key)), key=lambda v: at_key[v])
    check(
        abs(at_key[pulled] - 0.1) < 0.02,
        "the pull at the key is %g, not about 0.1" % at_key[pulled],
    )
    check(
        max(vertex_offsets(bend[0], skinned["bend"][0])) < 1e-5,
        "bend frame 0 (rest) shows the fix: %g" % max(vertex_offsets(bend[0], skinned["bend"][0])),
    )

    baked = {}
    for clip in ("unbend", "hold"):
        out = tmp("pose_baked_%s.pc2" % clip)
        pointanim("bake", scene, keys, "--animation", clip, "--pc2", out)
        baked[clip] = parse_pc2(read(out))[4]
    # unbend frame 0 is bend frame 48's pose and skin: the same displayed mesh.
    for v in range(len(at_key)):
        check_close(baked["unbend"][0][v], bend[48][v], 1e-5, "unbend frame 0, vertex %d" % v)
    unbend = [vertex_offsets(baked["unbend"][f], skinned["unbend"][f])[pulled] for f in range(49)]
    check(unbend[48] < 1e-5, "unbend frame 48 (rest) still shows %g" % unbend[48])
    check(
        0.0 < unbend[24] < 0.9 * unbend[0],
        "unbend frame 24 shows %g of %g" % (unbend[24], unbend[0]),
    )
    check(
        all(a >= b - 1e-6 for a, b in zip(unbend, unbend[1:])),
        "the fix does not fade monotonically as the elbow straightens: %s" % unbend,
    )
    for f in range(49):
        got = vertex_offsets(baked["hold"][f], skinned["hold"][f])[pulled]
        check(
            abs(got - at_key[pulled]) < 1e-4,
            "hold frame %d shows %g, the key %g" % (f, got, at_key[pulled]),
        )

    text = pointanim("info", scene, keys).stdout
    check(
        "pose-driven by forearm, radius 0.6 rad" in text
        and "key made at frame 48: forearm 90.0 deg" in text,
        "info text:\n%s" % text,
    )
    info = json.loads(pointanim("info", scene, keys, "--json").stdout)
    layer = info["layers"][1]
    check(
        layer["driver"] == "pose"
        and layer["drivers"] == ["forearm"]
        and layer["pose_radius"] == 0.6
        and len(layer["pose_keys"]) == 1
        and layer["pose_keys"][0]["frame"] == 48
        and abs(layer["pose_keys"][0]["degrees"][0] - 90.0) < 1e-3,
        "info json: %s" % layer,
    )
    # A scene without the driver joint cannot pose the stack: exit 2 naming the joint.
    with open(keys, encoding="utf-8") as f:
        other = json.load(f)
    other["layers"][1]["drivers"] = ["wrist"]
    run = pointanim(
        "bake",
        scene,
        write_json("pose_wrist.json", with_checksum(other)),
        "--pc2",
        tmp("pose_wrist.pc2"),
        expect=2,
    )
    check("driven by 'wrist', which is not a joint" in run.stderr, run.describe())
    check(not os.path.exists(tmp("pose_wrist.pc2")), "a refused bake wrote its output")


@case
def bad_sessions():
    """Every kind of malformed session: exit 2, one message naming the file (and the event
    index), and no output at all."""
    outputs = [tmp("bad.pc2"), tmp("bad.mdd"), tmp("bad.layer.json"), tmp("bad_obj")]
    for name, (document, needles) in BAD_SESSIONS.items():
        path = tmp("bad_%s.json" % name)
        with open(path, "w") as f:
            f.write(document if isinstance(document, str) else json.dumps(document))
        argv = [
            "replay",
            ARM,
            path,
            "--pc2",
            outputs[0],
            "--mdd",
            outputs[1],
            "--keys",
            outputs[2],
            "--obj-dir",
            outputs[3],
        ]
        try:
            expect_bad_input(argv, outputs, os.path.basename(path), *needles)
        except Failure as failure:
            raise Failure("session %s: %s" % (name, failure))
    expect_bad_input(
        ["replay", ARM, tmp("no_such_session.json"), "--pc2", outputs[0]],
        outputs,
        "no_such_session.json",
    )


def gltf_with(mutate, name):
    """A copy of the arm with `mutate(document, buffer_bytes)` applied; returns its path."""
    with open(ARM) as f:
        document = json.load(f)
    prefix = "data:application/octet-stream;base64,"
    buffer = bytearray(base64.b64decode(document["buffers"][0]["uri"][len(prefix) :]))
    mutate(document, buffer)
    document["buffers"][0]["uri"] = prefix + base64.b64encode(bytes(buffer)).decode()
    document["buffers"][0]["byteLength"] = len(buffer)
    return write_json(name, document)


def index_view(document):
    primitive = document["meshes"][0]["primitives"][0]
    return document["bufferViews"][document["accessors"][primitive["indices"]]["bufferView"]]


@case
def bad_scenes():
    """Malformed scenes: exit 2, one message naming the scene file, no output."""
    outputs = [tmp("scene.pc2")]
    empty_session = write_json("camera_only.json", session([CAMERA]))
    not_json = tmp("broken.gltf")
    with open(not_json, "w") as f:
        f.write('{"asset": {"version": "2.0"}, "meshes": [')
    truncated = tmp("truncated.glb")
    with open(truncated, "wb") as f:
        f.write(b"glTF\x02\x00\x00\x00\xff\xff\x00\x00")

    def index_past_vertices(document, buffer):
        offset = index_view(document).get("byteOffset", 0)
        struct.pack_into("<H", buffer, offset, ARM_VERTICES + 5)

    def accessor_past_buffer(document, buffer):
        document["accessors"][0]["count"] = 10**6

    scenes = [
        not_json,
        truncated,
        tmp("missing.gltf"),
        gltf_with(index_past_vertices, "index_past_vertices.gltf"),
        gltf_with(accessor_past_buffer, "accessor_past_buffer.gltf"),
    ]
    for scene in scenes:
        for argv in (["replay", scene, empty_session, "--pc2", outputs[0]], ["info", scene]):
            try:
                expect_bad_input(argv, outputs, os.path.basename(scene))
            except Failure as failure:
                raise Failure("scene %s: %s" % (os.path.basename(scene), failure))


@case
def keys_of_another_topology():
    """bake refuses a layer saved on another mesh (exit 2, message names the keys file) and a
    malformed layer file."""
    keys = tmp("arm.layer.json")
    replay(ARM, ELBOW_FIX, "--keys", keys)
    outputs = [tmp("other.pc2")]
    simple_skin = repo("sample_scenes", "SimpleSkin", "SimpleSkin.gltf")
    if os.path.exists(simple_skin):
        expect_bad_input(
            ["bake", simple_skin, keys, "--pc2", outputs[0]], outputs, "arm.layer.json"
        )

    # Same vertex count, one triangle's corners rotated: another topology.
    def rotate_first_triangle(document, buffer):
        offset = index_view(document).get("byteOffset", 0)
        a, b, c = struct.unpack_from("<3H", buffer, offset)
        struct.pack_into("<3H", buffer, offset, b, c, a)

    rotated = gltf_with(rotate_first_triangle, "arm_rotated_triangle.gltf")
    expect_bad_input(["bake", rotated, keys, "--pc2", outputs[0]], outputs, "arm.layer.json")
    malformed = tmp("malformed.layer.json")
    with open(malformed, "w") as f:
        f.write('{"format": ')
    expect_bad_input(["bake", ARM, malformed, "--pc2", outputs[0]], outputs, "malformed.layer.json")
    expect_bad_input(
        ["bake", ARM, tmp("absent.layer.json"), "--pc2", outputs[0]], outputs, "absent.layer.json"
    )


@case
def plugin_problems():
    """A missing plugin, a library without the ABI and one of another ABI version: exit 2 with a
    message naming the library, and no output."""
    outputs = [tmp("plugin.pc2")]
    argv = ["replay", ARM, ELBOW_FIX, "--pc2", outputs[0]]
    missing = tmp("nowhere/libpointanim.so")
    expect_bad_input(["--plugin", missing] + argv, outputs, missing)
    incomplete = os.path.join(e2e_harness.ARGS.fake_plugin_dir, "libpa_fake_plugin_incomplete.so")
    expect_bad_input(["--plugin", incomplete] + argv, outputs, incomplete, "pa_version_string")
    other_abi = os.path.join(e2e_harness.ARGS.fake_plugin_dir, "libpa_fake_plugin_abi999.so")
    expect_bad_input(["--plugin", other_abi] + argv, outputs, other_abi, "999")
    expect_bad_input(
        ["bake", ARM, tmp("whatever.json"), "--plugin", missing, "--pc2", outputs[0]],
        outputs,
        missing,
    )
    # A copied executable without the plugin beside it.
    lonely = tmp("lonely")
    os.makedirs(lonely, exist_ok=True)
    shutil.copy(e2e_harness.ARGS.exe, os.path.join(lonely, "pointanim"))
    run = subprocess.run([os.path.join(lonely, "pointanim")] + argv, capture_output=True, text=True)
    check(
        run.returncode == 2 and os.path.join(lonely, "libpointanim.so") in run.stderr,
        "copied executable without the plugin: exit %d, %s" % (run.returncode, run.stderr),
    )
    check(not os.path.exists(outputs[0]), "output written without a plugin")


@case
def bad_options():
    """Bad option values and unknown commands: exit 2, one message, no output."""
    out = tmp("options.pc2")
    for extra, needle in (
        (["--fps", "0"], "--fps"),
        (["--fps", "-3"], "--fps"),
        (["--fps", "nan"], "--fps"),
        (["--fps", "inf"], "--fps"),
        (["--fps", "abc"], "--fps"),
        (["--frames", "5:2"], "--frames"),
        (["--frames", "1-4"], "--frames"),
        (["--frames", "a:b"], "--frames"),
        (["--animation", "7"], "7"),
        (["--animation", "nosuch"], "nosuch"),
        (["--pc2", tmp("no/such/folder/x.pc2")], "no/such/folder"),
        (["--mdd", e2e_harness.ARGS.tmp], "--mdd"),
        (["--keys", tmp("no/such/folder/x.json")], "--keys"),
    ):
        expect_bad_input(
            ["replay", ARM, ELBOW_FIX, "--pc2", out] + extra
            if extra[0] != "--pc2"
            else ["replay", ARM, ELBOW_FIX] + extra,
            [out],
            needle,
        )
    expect_bad_input(["frobnicate", ARM], [], "frobnicate")
    expect_bad_input(["replay", ARM], [], "session")
    expect_bad_input([], [], "command")
    expect_bad_input(["info", ARM, "--bogus"], [], "--bogus")


@case
def failed_run_keeps_existing_output():
    """A failed run never truncates or replaces an existing output file."""
    keep = {"pc2": tmp("keep.pc2"), "mdd": tmp("keep.mdd"), "keys": tmp("keep.layer.json")}
    for name, path in keep.items():
        with open(path, "w") as f:
            f.write("precious %s\n" % name)
    bad = tmp("bad_for_keep.json")
    with open(bad, "w") as f:
        json.dump(session([CAMERA, {"type": "drag", "x": 1, "y": 1}]), f)
    common = ["--pc2", keep["pc2"], "--mdd", keep["mdd"]]
    for argv in (
        ["replay", ARM, bad] + common + ["--keys", keep["keys"]],
        ["replay", ARM, ELBOW_FIX, "--keys", keep["keys"], "--fps", "0"] + common,
        ["bake", ARM, tmp("missing.layer.json")] + common,
        ["--plugin", tmp("none.so"), "replay", ARM, ELBOW_FIX] + common,
    ):
        pointanim(*argv, expect=2)
        for name, path in keep.items():
            with open(path) as f:
                check(f.read() == "precious %s\n" % name, "%s was changed by %s" % (path, argv))
    leftovers = [
        n
        for n in os.listdir(e2e_harness.ARGS.tmp)
        if n.startswith("keep.") and n not in ("keep.pc2", "keep.mdd", "keep.layer.json")
    ]
    check(not leftovers, "temporary files left behind: %s" % leftovers)


# ---------------------------------------------------------------- writes that fail half way


def file_size_limit(size):
    """A preexec_fn: the child may not grow any file beyond `size` bytes, and SIGXFSZ is
    ignored so that the write returns EFBIG (as on a full disk) instead of killing it."""

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))

    return limit


def pointanim_limited(argv, size):
    return pointanim(*argv, expect=None, preexec_fn=file_size_limit(size))


def snapshot(folder):
    """{relative path: bytes} of every file under `folder` (hidden temporaries included)."""
    found = {}
    for parent, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(parent, name)
            found[os.path.relpath(path, folder)] = read(path)
    return found


def interrupted_outputs(keys):
    """(what, argv with OUT standing for the output, is the output a folder): one output per
    run, every kind the host writes."""
    session_30 = ["--frames", "28:32"]
    return [
        ("replay --pc2", ["replay", ARM, ELBOW_FIX, "--pc2", "OUT"] + session_30, False),
        ("replay --mdd", ["replay", ARM, ELBOW_FIX, "--mdd", "OUT"] + session_30, False),
        ("replay --keys", ["replay", ARM, ELBOW_FIX, "--keys", "OUT"], False),
        ("replay --obj-dir", ["replay", ARM, ELBOW_FIX, "--obj-dir", "OUT"] + session_30, True),
        ("bake --pc2", ["bake", ARM, keys, "--pc2", "OUT"] + session_30, False),
        ("bake --obj-dir", ["bake", ARM, keys, "--obj-dir", "OUT"] + session_30, True),
        (
            "render --out",
            ["render", ARM, ELBOW_FIX, "--frame", "30", "--width", "160", "--out", "OUT"],
            False,
        ),
    ]


def fill(argv, path):
    return [path if a == "OUT" else a for a in argv]


@case
def interrupted_write_keeps_existing_output():
    """Each output the host writes (PC2, MDD, layer file, OBJ folder, PNG), its run made to fail
    half way through writing it (RLIMIT_FSIZE at half the new file's size): exit 1 with a
    message naming the file, the existing file's old bytes intact, no temporary file left.
    (host.failed_run_keeps_existing_output fails runs before anything is written; this fails
    them inside write().) Planted (src/io/atomic_file.cpp, reverted): writing the target in
    place instead of a temporary failed every kind; not unlinking the temporary on a failed
    write failed every kind on the leftover."""
    keys = tmp("interrupt.layer.json")
    replay(ARM, ELBOW_FIX, "--keys", keys)
    failures = []
    for index, (what, argv, is_folder) in enumerate(interrupted_outputs(keys)):
        try:
            interrupt_one(index, what, argv, is_folder)
        except Failure as failure:
            failures.append(str(failure))
    check(not failures, "\n".join(failures))


def interrupt_one(index, what, argv, is_folder):
    probe = tmp("probe_%d" % index)
    os.makedirs(probe)
    name = "out.png" if what.startswith("render") else "out" + ("" if is_folder else ".bin")
    pointanim(*fill(argv, os.path.join(probe, name)))
    written = snapshot(probe)
    check(written, "%s wrote nothing" % what)
    smallest = min(len(b) for b in written.values())
    # The output's folder holds old outputs (every file the run would write, with other bytes)
    # and a bystander, which must all survive.
    folder = tmp("interrupted_%d" % index)
    os.makedirs(folder)
    old = {relative: ("precious %s %s\n" % (what, relative)).encode() * 4 for relative in written}
    old["bystander.txt"] = b"not an output\n"
    for relative, data in old.items():
        os.makedirs(os.path.dirname(os.path.join(folder, relative)), exist_ok=True)
        with open(os.path.join(folder, relative), "wb") as f:
            f.write(data)
    limit = smallest // 2
    check(limit > max(len(b) for b in old.values()), "%s: outputs too small" % what)
    target = os.path.join(folder, name)
    run = pointanim_limited(fill(argv, target), limit)
    check(run.status == 1, "%s: a write that fails half way is exit 1\n%s" % (what, run.describe()))
    errors = [l for l in run.stderr.splitlines() if "error" in l]
    check(
        len(errors) == 1 and (target in errors[0] or folder in errors[0]),
        "%s: one error naming the output\n%s" % (what, run.describe()),
    )
    after = snapshot(folder)
    leftovers = sorted(set(after) - set(old))
    check(not leftovers, "%s: files left behind: %s" % (what, leftovers))
    for relative, data in old.items():
        check(
            after.get(relative) == data,
            "%s: %s changed by the failed run (%d bytes now)"
            % (what, relative, len(after.get(relative, b""))),
        )
    print(
        "%-16s failed at %d of %d bytes: old bytes intact, nothing left behind (%s)"
        % (what, limit, smallest, errors[0].split(": ", 2)[-1])
    )


@case
def interrupted_run_changes_no_other_output():
    """docs/cli.md: a failed run "never changes an existing file". A run with several outputs
    that fails while writing a later one must not have replaced the earlier ones: the PC2 when
    the MDD fails (it is 4 bytes a frame larger than the PC2), the first OBJ of a folder when a
    larger later one fails, the caches when the layer file fails. The host stages every output
    and renames them together (io::AtomicBatch); when they were written one after the other
    (before that change) all three cases failed."""
    folder = tmp("together")
    os.makedirs(folder)
    broken = []

    def attempt(what, argv, outputs, limit):
        for path in outputs:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "wb") as f:
                f.write(b"precious\n")
        run = pointanim_limited(argv, limit)
        check(run.status == 1, "%s: exit 1 expected\n%s" % (what, run.describe()))
        changed = [os.path.relpath(p, folder) for p in outputs if read(p) != b"precious\n"]
        if changed:
            broken.append(
                "%s: the failed run (%s) replaced %s"
                % (what, run.stderr.strip().split(": ", 2)[-1], changed)
            )

    pc2, mdd, keys = (os.path.join(folder, n) for n in ("a.pc2", "a.mdd", "a.layer.json"))
    pc2_size = 32 + 12 * ARM_VERTICES * 49
    attempt(
        "--pc2 and --mdd (the MDD fails)",
        ["replay", ARM, ELBOW_FIX, "--pc2", pc2, "--mdd", mdd],
        [pc2, mdd],
        pc2_size + 8,
    )
    probe = tmp("together_probe")
    pointanim("replay", ARM, ELBOW_FIX, "--obj-dir", probe, "--frames", "0:1")
    sizes = [os.path.getsize(os.path.join(probe, "frame_%04d.obj" % f)) for f in (0, 1)]
    check(sizes[0] < sizes[1], "OBJ sizes %s: the first frame is not the smaller" % sizes)
    objs = os.path.join(folder, "objs")
    attempt(
        "--obj-dir (the second OBJ fails)",
        ["replay", ARM, ELBOW_FIX, "--obj-dir", objs, "--frames", "0:1"],
        [os.path.join(objs, "frame_0000.obj"), os.path.join(objs, "frame_0001.obj")],
        (sizes[0] + sizes[1]) // 2,
    )
    one_frame_pc2 = 32 + 12 * ARM_VERTICES
    attempt(
        "--pc2 and --keys (the layer file fails)",
        ["replay", ARM, ELBOW_FIX, "--pc2", pc2, "--keys", keys, "--frames", "48:48"],
        [pc2, keys],
        one_frame_pc2 + 8,
    )
    if broken:
        raise PromiseBroken("\n".join(broken))


# ---------------------------------------------------------------- info and version

# Counts of the sample characters (sample_scenes/*/LICENSE.md and their source's README).
KNOWN_SCENES = {
    "arm.gltf": {
        "vertices": ARM_VERTICES,
        "triangles": ARM_TRIANGLES,
        "joints": 2,
        "animations": [("bend90", 2.0, 49), ("bend180", 2.0, 49), ("turn", 2.0, 49)],
    },
    "SimpleSkin.gltf": {"vertices": 10, "triangles": 8, "joints": 2},
    "RiggedSimple.glb": {"vertices": 960, "triangles": 892, "joints": 4},
    "Fox.glb": {
        "vertices": 1728,
        "triangles": 576,
        "joints": 24,
        "animation_names": ["Survey", "Walk", "Run"],
    },
    "CesiumMan.glb": {"vertices": 3273, "triangles": 4672, "joints": 19},
}


@case
def info_sample_scenes():
    """info (text and --json) on every sample scene; known counts where we have them."""
    scenes = sorted(
        p
        for ext in ("gltf", "glb", "obj")
        for p in glob.glob(repo("sample_scenes", "*", "*." + ext))
    )
    check(ARM in scenes, "the arm sample is missing from sample_scenes/")
    for scene in scenes:
        text = pointanim("info", scene).stdout
        info = json.loads(pointanim("info", scene, "--json").stdout)
        check(info["vertices"] > 0 and info["triangles"] > 0, "%s: empty mesh %s" % (scene, info))
        check(
            "vertices    %d" % info["vertices"] in text,
            "%s: text output lacks the vertex count" % scene,
        )
        for a in info["animations"]:
            want = math.floor(a["duration"] * 24 + 1e-6) + 1
            check(
                a["frames"] == want,
                "%s: animation %s has %d frames at 24 fps, want %d"
                % (scene, a["name"], a["frames"], want),
            )
        known = KNOWN_SCENES.get(os.path.basename(scene))
        if known is None:
            continue
        got = {k: info[k] for k in ("vertices", "triangles", "joints")}
        want = {k: known[k] for k in ("vertices", "triangles", "joints")}
        check(got == want, "%s: %s, want %s" % (scene, got, want))
        if "animations" in known:
            got = [(a["name"], a["duration"], a["frames"]) for a in info["animations"]]
            check(got == known["animations"], "%s: animations %s" % (scene, got))
        if "animation_names" in known:
            got = [a["name"] for a in info["animations"]]
            check(got == known["animation_names"], "%s: animation names %s" % (scene, got))
    at30 = json.loads(pointanim("info", ARM, "--json", "--fps", "30").stdout)
    check([a["frames"] for a in at30["animations"]] == [61, 61, 61], "frames at 30 fps: %s" % at30)


@case
def version():
    """--version names the host's and the plugin's versions; the executable does not link the
    plugin (readelf NEEDED entries)."""
    run = pointanim("--version")
    with open(repo("include", "pointanim", "pointanim.h")) as header:
        abi = re.search(r"#define PA_ABI_VERSION (\d+)", header.read()).group(1)
    check(
        run.stdout.startswith("pointanim ")
        and "plugin " in run.stdout
        and "ABI %s" % abi in run.stdout,
        run.describe(),
    )
    check("unavailable" not in run.stdout, "the built plugin did not load: %s" % run.stdout)
    # The host reaches the plugin only through dlopen: it must not be linked against it.
    dynamic = subprocess.run(
        ["readelf", "-d", e2e_harness.ARGS.exe], capture_output=True, text=True, check=True
    )
    needed = [l for l in dynamic.stdout.splitlines() if "(NEEDED)" in l]
    check(
        needed and not any("libpointanim" in l for l in needed),
        "pointanim links the plugin: %s" % needed,
    )


def main():
    def add_arguments(parser):
        parser.add_argument("--fake-plugin-dir", required=True)

    def before():
        global ARM, ELBOW_FIX
        ARM = repo("sample_scenes", "arm", "arm.gltf")
        ELBOW_FIX = repo("sample_scenes", "arm", "sessions", "elbow_fix.json")

    return e2e_harness.main(CASES, "pa_host_", __doc__, add_arguments, before)


if __name__ == "__main__":
    sys.exit(main())
