#!/usr/bin/env python3
"""End-to-end tests of `pointanim frames-report` (src/host/frames_report_command.cpp) with the real
plugin on the committed Fox: the JSON shape, numbers that are finite angles in [0, 180] at real
vertices and frames, the region partition, the animation choice, the table, determinism, and bad
input refused with exit status 2 naming the file. The angles themselves are not asserted: they
measure the frame method (tests/deformer/fold_sweep_test.cpp and
tests/host/real_character_frames_test.cpp hold it to the issue's limits).

Usage: frames_report_e2e.py --exe PATH/pointanim --source-dir REPO CASE
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

FOX_VERTICES = 1728
OFFSETS = ["z", "x", "diagonal"]
WORSTS = ["flip", "jump", "excess_jump"]


def run(*args, expect=0):
    done = subprocess.run([ARGS.exe, *args], capture_output=True, text=True, timeout=300)
    if done.returncode != expect:
        sys.exit(f"FAILED: pointanim {' '.join(args)} exited {done.returncode}, expected {expect}\n"
                 f"stdout: {done.stdout}\nstderr: {done.stderr}")
    return done


def report_json(*args):
    done = run("frames-report", *args, "--json")
    lines = done.stdout.strip().splitlines()
    check(len(lines) == 1, f"--json printed {len(lines)} lines, expected one object")
    check(done.stderr == "", f"stderr of a successful run: {done.stderr!r}")
    return json.loads(lines[0])


def check(condition, message):
    if not condition:
        sys.exit("FAILED: " + message)


def fox():
    return os.path.join(ARGS.source_dir, "sample_scenes", "Fox", "Fox.glb")


def check_worst(worst, where, last_frame):
    check(sorted(worst) == sorted(["degrees", "vertex", "frame", "offset"]), f"{where}: {worst}")
    degrees = worst["degrees"]
    check(isinstance(degrees, (int, float)) and math.isfinite(degrees) and 0 <= degrees <= 180,
          f"{where}: degrees {degrees}")
    check(isinstance(worst["vertex"], int) and 0 <= worst["vertex"] < FOX_VERTICES,
          f"{where}: vertex {worst['vertex']}")
    check(isinstance(worst["frame"], int) and 0 <= worst["frame"] <= last_frame,
          f"{where}: frame {worst['frame']}")
    check(worst["offset"] in OFFSETS, f"{where}: offset {worst['offset']}")


def check_fox_document(doc, index, name, last_frame):
    for field in ["scene", "animation", "fps", "first_frame", "last_frame", "key_frame", "offsets",
                  "limits", "regions", "all"]:
        check(field in doc, f"field {field} missing from {sorted(doc)}")
    check(doc["animation"] == {"index": index, "name": name}, f"animation {doc['animation']}")
    check(doc["fps"] == 24.0, f"fps {doc['fps']}")
    check((doc["first_frame"], doc["last_frame"], doc["key_frame"]) == (0, last_frame, 0),
          f"frames {doc['first_frame']}..{doc['last_frame']} keyed at {doc['key_frame']}")
    check(doc["offsets"] == OFFSETS, f"offsets {doc['offsets']}")
    check(doc["limits"] == {"flip_degrees": 90.0, "aim_flip_degrees": 45.0, "jump_degrees": 25.0},
          f"limits {doc['limits']}")
    regions = doc["regions"]
    check(len(regions) > 10, f"{len(regions)} regions: the Fox has 24 joints")
    joints = [r["joint"] for r in regions]
    check(joints == sorted(set(joints)), f"regions not one per joint, ascending: {joints}")
    names = [r["name"] for r in regions]
    check(all(isinstance(n, str) and n.startswith("b_") for n in names), f"names {names}")
    check(len(set(names)) == len(names), f"names repeat: {names}")
    check(all(r["vertices"] > 0 for r in regions), "a region without vertices is listed")
    check(sum(r["vertices"] for r in regions) == FOX_VERTICES,
          f"regions hold {sum(r['vertices'] for r in regions)} vertices, not {FOX_VERTICES}")
    for r in regions:
        check(isinstance(r["node"], int) and r["node"] >= 0, f"node {r['node']}")
        for worst in WORSTS:
            check_worst(r[worst], f"{r['name']}.{worst}", last_frame)
    every = doc["all"]
    check(every["vertices"] == FOX_VERTICES, f"all.vertices {every['vertices']}")
    for worst in WORSTS:
        check_worst(every[worst], f"all.{worst}", last_frame)
        check(every[worst]["degrees"] == max(r[worst]["degrees"] for r in regions),
              f"all.{worst} is not the worst region's")
    samples = FOX_VERTICES * (last_frame + 1) * len(OFFSETS)
    check(every["samples"] == samples, f"samples {every['samples']}, expected {samples}")
    check(every["frame_pairs"] == FOX_VERTICES * last_frame * len(OFFSETS),
          f"frame pairs {every['frame_pairs']}")
    for count in ["flips_over_limit", "flips_over_aim", "jumps_over_limit",
                  "excess_jumps_over_limit"]:
        check(isinstance(every[count], int) and 0 <= every[count] <= samples, f"{count}")
    check(every["flips_over_limit"] <= every["flips_over_aim"], "more flips over 90 than over 45")
    turn = every["reference_turn_degrees"]
    check(math.isfinite(turn) and 0 <= turn <= 180, f"reference turn {turn}")
    # Every face of the Fox is unwelded: 1728 corners at 290 positions.
    check(every["welded_vertices"] == 1438, f"welded vertices {every['welded_vertices']}")
    check(math.isfinite(every["weld_gap"]) and 0 <= every["weld_gap"] <= 2 + 1e-9,
          f"weld gap {every['weld_gap']}")


def case_fox_json():
    doc = report_json(fox())
    check_fox_document(doc, 0, "Survey", 82)  # the default: animation 0


def case_animation_by_index_and_name():
    by_name = report_json(fox(), "--animation", "Run")
    check_fox_document(by_name, 2, "Run", 27)
    check(report_json(fox(), "--animation", "2") == by_name, "--animation 2 and Run differ")
    check(report_json(fox(), "--animation", "1", "--fps", "48")["last_frame"] == 34,
          "Walk (0.708 s) at 48 fps is frames 0..34")


def case_deterministic():
    check(run("frames-report", fox(), "--json").stdout ==
          run("frames-report", fox(), "--json").stdout, "two runs differ")


def case_table():
    doc = report_json(fox(), "--animation", "Walk")
    done = run("frames-report", fox(), "--animation", "Walk")
    check(done.stderr == "", f"stderr {done.stderr!r}")
    lines = done.stdout.splitlines()
    check(lines[0].startswith(fox() + ': animation 1 "Walk", frames 0..17 at 24 fps'), lines[0])
    check(lines[1].split()[:3] == ["joint", "region", "vertices"], f"header {lines[1]}")
    rows = {line.split()[0]: line.split() for line in lines[2:] if line and line[0] != " "}
    for region in doc["regions"] + [dict(doc["all"], name="all")]:
        row = rows.get(region["name"])
        check(row is not None, f"no row for {region['name']} in\n{done.stdout}")
        check(int(row[1]) == region["vertices"], f"{region['name']}: vertices {row[1]}")
        for column, worst in zip((2, 5, 8), WORSTS):
            want = region[worst]
            check(abs(float(row[column]) - want["degrees"]) <= 0.05 + 1e-9
                  and int(row[column + 1]) == want["vertex"]
                  and int(row[column + 2]) == want["frame"],
                  f"{region['name']} {worst}: row {row} against {want}")
    check(any(line.startswith("flips over 90 deg:") for line in lines), "no summary line")


def case_bad_input():
    with tempfile.TemporaryDirectory() as folder:
        missing = os.path.join(folder, "missing.glb")
        static = os.path.join(folder, "triangle.obj")
        with open(static, "w", encoding="utf-8") as file:
            file.write("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
        broken = os.path.join(folder, "broken.glb")
        with open(broken, "wb") as file:
            file.write(b"glTF\x02\x00\x00\x00garbage")
        for args, needle in [
            ([missing], missing),
            ([static], static + ": the mesh has no skin"),
            ([broken], broken),
            ([fox(), "--animation", "Jump"], 'no animation named "Jump" (choices: 0 "Survey"'),
            ([fox(), "--animation", "3"], "no animation 3"),
            ([fox(), "--fps", "0"], "--fps"),
            ([fox(), "--plugin", os.path.join(folder, "none.so")], "none.so"),
            ([fox(), "--bogus"], "--bogus"),
        ]:
            done = run("frames-report", *args, expect=2)
            check(needle in done.stderr, f"frames-report {args}: {done.stderr!r} lacks {needle!r}")
            check(done.stderr.startswith("pointanim: error: "), f"stderr {done.stderr!r}")
            check(done.stdout == "", f"frames-report {args} printed {done.stdout!r}")


CASES = {name[len("case_"):]: f for name, f in globals().items() if name.startswith("case_")}

if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--exe", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("case", choices=sorted(CASES))
    ARGS = parser.parse_args()
    CASES[ARGS.case]()
    print("ok", ARGS.case)
