#!/usr/bin/env python3
"""End-to-end tests of `pointanim bench` (src/host/bench_command.cpp) on the committed arm scene:
the JSON fields and counts the issue asks for, hand-computed counts of the synthetic layer,
bit-identical results with one and two threads, and bad options refused with exit status 2.
Timings are only checked to be present and non-negative: speed is never asserted in a test.

Usage: bench_e2e.py --exe PATH/pointanim --source-dir REPO CASE
"""
import argparse
import json
import os
import subprocess
import sys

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
    sums = set()
    for threads in ("1", "2"):
        for edited in ("1", "0.05"):
            doc = bench_json(arm(), "--edited", edited, "--threads", threads)
            sums.add((edited, doc["displayed_checksum"]))
    check(len(sums) == 2, f"checksums differ between thread counts: {sorted(sums)}")


def case_text_output():
    out = bench(arm(), "--frames", "0:3").stdout
    for label in ("bind", "skinning", "evaluate", "bvh refit", "pick", "stroke", "memory"):
        check(any(line.startswith(label) for line in out.splitlines()), f"no '{label}' line")


def case_bad_options():
    for args in (["--edited", "-0.1"], ["--edited", "1.5"], ["--threads", "5000"],
                 ["--passes", "0"], ["--relax", "2000"], ["--frames", "5:2"], ["--fps", "0"]):
        run = bench(arm(), *args, expect=2)
        check("error" in run.stderr, f"{args}: no error message: {run.stderr}")
    bench(os.path.join(ARGS.source_dir, "no", "such.glb"), expect=2)


CASES = {name[len("case_"):]: f for name, f in globals().items() if name.startswith("case_")}

if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--exe", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("case", choices=sorted(CASES))
    ARGS = parser.parse_args()
    CASES[ARGS.case]()
    print("ok", ARGS.case)
