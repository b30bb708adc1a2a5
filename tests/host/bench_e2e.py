#!/usr/bin/env python3
"""End-to-end tests of `pointanim bench` (src/host/bench_command.cpp) on the committed arm scene:
the JSON fields and counts the issue asks for, hand-computed counts of the synthetic layer,
bit-identical results with one and two threads, and bad options refused with exit status 2.
Timings are only checked to be present and non-negative: speed is never asserted in a test.

Also the scene generator (tools/make_bench_scene.cpp): counts, bytes, and the rig's pose.

Usage: bench_e2e.py --exe PATH/pointanim --source-dir REPO [--generator PATH] CASE
"""
import argparse
import json
import math
import os
import struct
import subprocess
import sys
import tempfile

REQUIRED = [
    "vertices", "triangles", "edited_vertices", "keys", "relax_iterations", "threads", "bind_ms",
    "skin_median_ms", "evaluate_median_ms", "evaluate_p90_ms", "refit_median_ms",
    "pick_median_us", "stroke_median_ms", "peak_rss_mb",
]


def bench(*args, expect=0):
    run = subprocess.run([ARGS.exe, "bench", *args], capture_output=True, text=True, timeout=300)
    if run.returncode != expect:
        sys.exit(f"FAILED: bench {' '.join(args)} exited {run.returncode}, expected {expect}\n"
                 f"stdout: {run.stdout}\nstderr: {run.stderr}")
    return run


def bench_json(*args):
    run = bench(*args, "--json")
    lines = run.stdout.strip().splitlines()
    if len(lines) != 1:
        sys.exit(f"FAILED: --json printed {len(lines)} lines, expected one object")
    return json.loads(lines[0])


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def arm():
    return os.path.join(ARGS.source_dir, "sample_scenes", "arm", "arm.gltf")


def case_json_fields():
    # arm.gltf: 41 rings x 24 segments + 2 cap centres = 986 vertices; 40 ring gaps x 24 quads
    # x 2 triangles + 2 caps x 24 triangles = 1968 triangles.
    doc = bench_json(arm(), "--edited", "0.2", "--relax", "3", "--threads", "1")
    for field in REQUIRED:
        check(field in doc, f"field {field} missing from {sorted(doc)}")
        check(isinstance(doc[field], (int, float)) and doc[field] >= 0, f"{field} = {doc[field]}")
    check(doc["vertices"] == 986, f"vertices {doc['vertices']}")
    check(doc["triangles"] == 1968, f"triangles {doc['triangles']}")
    check(doc["edited_vertices"] == round(0.2 * 986), f"edited {doc['edited_vertices']}")
    # bend90 lasts 2 s at 24 fps: frames 0..48, keys at 0, 16, 32 and 48.
    check(doc["frames"] == 49, f"frames {doc['frames']}")
    check(doc["keys"] == 4, f"keys {doc['keys']}")
    check(doc["relax_iterations"] == 3, f"relax {doc['relax_iterations']}")
    check(doc["threads"] == 1, f"threads {doc['threads']}")
    check(doc["evaluate_samples"] == 49, f"samples {doc['evaluate_samples']}")
    check(doc["pick_hits"] == 49, f"the probe vertex was hit {doc['pick_hits']} of 49 times")
    check(doc["strokes"] == 20, f"strokes {doc['strokes']}")
    # Four keys of 197 entries (4 + 12 bytes each) at least.
    check(doc["key_bytes"] >= 4 * 197 * 16, f"key bytes {doc['key_bytes']}")
    check(doc["bind_bytes_per_vertex"] > 0, "bind bytes")


def case_passes_and_range():
    doc = bench_json(arm(), "--frames", "10:19", "--passes", "3", "--edited", "0")
    check(doc["frames"] == 10 and doc["passes"] == 3, f"{doc['frames']} x {doc['passes']}")
    check(doc["evaluate_samples"] == 30, f"samples {doc['evaluate_samples']}")
    check(doc["keys"] == 0 and doc["edited_vertices"] == 0, "an empty layer has no keys")


def case_threads_give_the_same_bits():
    # The same bits from runs that really used 1 and 2 threads: the plugin reports the thread
    # count of its arena (pa_thread_count), so a --threads that does not reach the plugin (on
    # this 2-CPU machine both runs would then use 2) fails here rather than comparing a run
    # with itself (planted: bench_command.cpp not calling pa_set_thread_count passed the
    # checksum comparison and fails the thread counts).
    sums = set()
    for threads in ("1", "2"):
        for edited in ("1", "0.05"):
            doc = bench_json(arm(), "--edited", edited, "--threads", threads)
            check(doc["threads"] == int(threads),
                  f"--threads {threads} ran with {doc['threads']} threads")
            sums.add((edited, doc["displayed_checksum"]))
    check(len(sums) == 2, f"checksums differ between thread counts: {sorted(sums)}")


def skinned_checksum(animation, fps):
    """bench's displayed_checksum (docs/performance.md: FNV-1a over the 32-bit words of every
    displayed frame) of an empty layer, computed here from the PC2 that `replay` writes for a
    session without events, with the same --animation and --fps."""
    with tempfile.TemporaryDirectory() as folder:
        session = os.path.join(folder, "empty.json")
        with open(session, "w", encoding="utf-8") as file:
            json.dump({"format": "pointanim-session", "version": 1,
                       "viewport": {"width": 64, "height": 64}, "events": []}, file)
        out = os.path.join(folder, "skinned.pc2")
        subprocess.run([ARGS.exe, "-q", "replay", arm(), session, "--pc2", out, "--animation",
                        animation, "--fps", fps], check=True, timeout=120)
        with open(out, "rb") as file:
            data = file.read()
    points, samples = struct.unpack("<i", data[16:20])[0], struct.unpack("<i", data[28:32])[0]
    words = struct.unpack("<%dI" % (3 * points * samples), data[32:])
    value = 0xcbf29ce484222325
    for word in words:
        value = ((value ^ word) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return samples, "%016x" % value


def case_animation_and_fps():
    # Valid --animation and --fps values (bad_options only tries refused ones): with an empty
    # layer the bench displays the skinned mesh, so its checksum must be that of the frames
    # `replay` writes with the same options; frames and samples follow the clip and the rate
    # (2 s at 30 fps: 61 frames). Planted (bench_command.cpp, reverted): the bench skinning the
    # default animation, or at 24 fps, fails here.
    for animation, fps, frames in (("turn", "30", 61), ("bend180", "12.5", 26), ("0", "24", 49)):
        doc = bench_json(arm(), "--edited", "0", "--animation", animation, "--fps", fps)
        samples, checksum = skinned_checksum(animation, fps)
        check(doc["frames"] == frames == samples and doc["evaluate_samples"] == frames,
              f"--animation {animation} --fps {fps}: {doc['frames']} frames, "
              f"{doc['evaluate_samples']} samples, the replay {samples}, want {frames}")
        check(doc["displayed_checksum"] == checksum,
              f"--animation {animation} --fps {fps}: checksum {doc['displayed_checksum']}, the "
              f"replay's skinned frames give {checksum}")
    by_index = bench_json(arm(), "--edited", "0", "--animation", "2", "--fps", "30")
    check(by_index["displayed_checksum"] == skinned_checksum("turn", "30")[1],
          "--animation 2 is not turn")
    bench(arm(), "--animation", "nosuch", expect=2)


def case_text_output():
    out = bench(arm(), "--frames", "0:3").stdout
    for label in ("bind", "skinning", "evaluate", "bvh refit", "pick", "stroke", "memory"):
        check(any(line.startswith(label) for line in out.splitlines()), f"no '{label}' line")


def case_layers():
    # --layers K: K layers of --edited each on the stack, regions apart; the keys and edited
    # vertices are the sums; one layer is the bench as it was (same checksum as no option).
    one = bench_json(arm(), "--edited", "0.1", "--frames", "0:8")
    check(one["layers"] == 1, f"layers {one['layers']}")
    again = bench_json(arm(), "--edited", "0.1", "--frames", "0:8", "--layers", "1")
    check(again["displayed_checksum"] == one["displayed_checksum"], "--layers 1 changes the bits")
    four = bench_json(arm(), "--edited", "0.1", "--frames", "0:8", "--layers", "4")
    check(four["layers"] == 4, f"layers {four['layers']}")
    check(four["edited_vertices"] == 4 * round(0.1 * 986), f"edited {four['edited_vertices']}")
    check(four["keys"] == 4 * one["keys"], f"keys {four['keys']} for {one['keys']} per layer")
    check(four["displayed_checksum"] != one["displayed_checksum"], "four layers show nothing more")
    # Empty layers add no key bytes: memory grows with the keys, not with the layers.
    empty = bench_json(arm(), "--edited", "0", "--frames", "0:2", "--layers", "8")
    check(empty["key_bytes"] == 0, f"eight empty layers hold {empty['key_bytes']} key bytes")


def case_bad_options():
    for args in (["--edited", "-0.1"], ["--edited", "1.5"], ["--threads", "5000"],
                 ["--layers", "0"], ["--layers", "65"],
                 ["--passes", "0"], ["--relax", "2000"], ["--frames", "5:2"], ["--fps", "0"]):
        run = bench(arm(), *args, expect=2)
        check("error" in run.stderr, f"{args}: no error message: {run.stderr}")
    bench(os.path.join(ARGS.source_dir, "no", "such.glb"), expect=2)


def generate(*args, expect=0):
    run = subprocess.run([ARGS.generator, *args], capture_output=True, text=True, timeout=300)
    if run.returncode != expect:
        sys.exit(f"FAILED: pa_make_bench_scene {' '.join(args)} exited {run.returncode}\n"
                 f"{run.stdout}{run.stderr}")
    return run


def info(scene):
    run = subprocess.run([ARGS.exe, "info", scene, "--json"], capture_output=True, text=True,
                         timeout=120, check=True)
    return json.loads(run.stdout)


def skinned_obj(scene, frame, folder):
    """The skinned positions of `frame`, written by a replay of a session without events."""
    session = os.path.join(folder, "empty.json")
    with open(session, "w", encoding="utf-8") as file:
        json.dump({"format": "pointanim-session", "version": 1,
                   "viewport": {"width": 64, "height": 64}, "events": []}, file)
    out = os.path.join(folder, "frames")
    subprocess.run([ARGS.exe, "-q", "replay", scene, session, "--frames", f"{frame}:{frame}",
                    "--obj-dir", out], check=True, timeout=120)
    with open(os.path.join(out, f"frame_{frame:04d}.obj"), encoding="utf-8") as file:
        return [tuple(map(float, line.split()[1:4])) for line in file if line.startswith("v ")]


def case_generated_tube():
    with tempfile.TemporaryDirectory() as folder:
        # S = round(sqrt(1000 * 2 pi 0.5 / 4)) = round(28.02) = 28 segments, R = round(1000 / 28)
        # = 36 rings: 1008 vertices, 35 x 28 quads = 1960 triangles, as the Blender script.
        scene = os.path.join(folder, "tube.glb")
        generate("tube", "--vertices", "1000", "--bones", "3", "--frames", "12", scene)
        doc = info(scene)
        check(doc["vertices"] == 1008 and doc["triangles"] == 1960, f"counts {doc}")
        check(doc["joints"] == 3 and doc["skinned"], f"rig {doc}")
        check(doc["animations"][0]["frames"] == 12, f"frames {doc['animations']}")
        again = os.path.join(folder, "again.glb")
        generate("tube", "--vertices", "1000", "--bones", "3", "--frames", "12", again)
        with open(scene, "rb") as a, open(again, "rb") as b:
            check(a.read() == b.read(), "two runs wrote different bytes")
        # Bone B0 never moves: the bottom ring (z = 0, weights 1 on B0) stays at rest; the top
        # ring (all on B2) is turned at frame 0 by 0.9 sin(1) and 0.9 sin(2) about the x axis.
        rest = skinned_obj(scene, 0, folder)
        ring0 = rest[:28]
        check(all(abs(p[2]) < 1e-6 and abs(math.hypot(p[0], p[1]) - 0.5) < 1e-5 for p in ring0),
              f"bottom ring moved: {ring0[:2]}")
        top = rest[-28:]
        check(max(abs(p[1]) for p in top) > 0.5, f"top ring not bent: {top[:2]}")
        doc = bench_json(scene, "--frames", "0:5")
        check(doc["vertices"] == 1008 and doc["pick_hits"] == 6, f"bench {doc}")


def case_rigged_static_mesh():
    with tempfile.TemporaryDirectory() as folder:
        # An open square column 2 x 6 x 2, its sides made of unit quads: 8 around, 6 up; y (the
        # longest axis) carries the rig.
        obj = os.path.join(folder, "column.obj")
        vertices, faces, index = [], [], {}

        def vertex(p):
            if p not in index:
                index[p] = len(vertices) + 1
                vertices.append(p)
            return index[p]

        for y in range(6):
            for (x0, z0, x1, z1) in ((0, 0, 1, 0), (1, 0, 2, 0), (2, 0, 2, 1), (2, 1, 2, 2),
                                     (2, 2, 1, 2), (1, 2, 0, 2), (0, 2, 0, 1), (0, 1, 0, 0)):
                faces.append([vertex((x0, y, z0)), vertex((x1, y, z1)), vertex((x1, y + 1, z1)),
                              vertex((x0, y + 1, z0))])
        with open(obj, "w", encoding="utf-8") as file:
            file.writelines(f"v {x} {y} {z}\n" for x, y, z in vertices)
            file.writelines("f " + " ".join(map(str, f)) + "\n" for f in faces)
        scene = os.path.join(folder, "column.glb")
        generate("rig", obj, "--bones", "2", "--frames", "8", scene)
        doc = info(scene)
        # 7 rings of 8 vertices (an open column), 6 x 8 quads = 96 triangles.
        check(doc["vertices"] == 56 and doc["triangles"] == 96, f"counts {doc}")
        check(doc["joints"] == 2 and doc["animations"][0]["frames"] == 8, f"rig {doc}")
        posed = skinned_obj(scene, 2, folder)
        bottom = [i for i, v in enumerate(vertices) if v[1] == 0]
        check(len(bottom) == 8, f"bottom ring {bottom}")
        check(all(max(abs(a - b) for a, b in zip(posed[i], vertices[i])) < 1e-6 for i in bottom),
              "the bottom ring (all on the root bone) moved")
        # The top bone turns about the across axis (z for a y chain): the top ring moves in x.
        check(any(abs(p[0] - v[0]) > 0.1 for p, v in zip(posed, vertices)), "nothing bends")
        generate("rig", os.path.join(folder, "missing.obj"), scene, expect=2)


CASES = {name[len("case_"):]: f for name, f in globals().items() if name.startswith("case_")}

if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--exe", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--generator", help="pa_make_bench_scene (cases that generate scenes)")
    parser.add_argument("case", choices=sorted(CASES))
    ARGS = parser.parse_args()
    CASES[ARGS.case]()
    print("ok", ARGS.case)
