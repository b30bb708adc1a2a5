#!/usr/bin/env python3
"""The session regression suite: replays recorded sessions and compares them with their goldens.

usage: run_session.py --exe PATH/pointanim golden NAME
       run_session.py --exe PATH/pointanim manifest

`golden NAME` replays the session NAME of tests/sessions/manifest.json over its frame range on
every CPU and on one CPU (taskset -c 0): the two PC2 files must be byte-identical, and the
positions at the golden frames must match tests/sessions/golden/NAME.f32 to the tolerance
(1e-5 per coordinate unless the manifest says otherwise). `manifest` checks that the sessions
and goldens on disk and the manifest agree, and that together the sessions cover every tool,
falloff, interpolation mode and edit event. Registered one ctest per case by CMakeLists.txt.
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import session_suite as S


def golden(exe, name):
    entry = S.manifest_entry(name)
    tolerance = entry.get("tolerance", S.TOLERANCE)
    meta, expected = S.read_golden(name)
    S.check(
        meta["frames"] == entry["golden_frames"],
        "golden frames %s, manifest %s: re-record" % (meta["frames"], entry["golden_frames"]),
    )
    data, current = S.replay_entry(exe, entry)
    first, last = entry["frames_range"]
    S.check(
        sorted(current) == list(range(first, last + 1)),
        "replay wrote frames %d..%d, manifest range %d..%d"
        % (min(current), max(current), first, last),
    )
    stats, worst = S.compare(expected, current, meta["frames"])
    for frame in meta["frames"]:
        print("frame %4d: max displacement from golden %.3e, mean %.3e" % ((frame,) + stats[frame]))
    error, frame, vertex, want, got = worst
    if not error <= tolerance:  # false for NaN too (compare() already refuses non-finite)
        raise S.Failure(
            "largest coordinate error %.3e > tolerance %g: frame %d, vertex %d at %s, golden %s "
            "(if intended: tools/record_goldens.py --update %s)"
            % (error, tolerance, frame, vertex, list(got), list(want), name)
        )
    # Determinism: one CPU (oneTBB follows the affinity mask) writes the same bytes.
    workdir = tempfile.mkdtemp(prefix="pa_sessions_cpu_")
    try:
        out = os.path.join(workdir, "one_cpu.pc2")
        argv = [
            "taskset",
            "-c",
            "0",
            exe,
            "replay",
            S.scene_path(entry["scene"]),
            os.path.join(S.SOURCE_DIR, entry["session"]),
            "--pc2",
            out,
            "--frames",
            "%d:%d" % tuple(entry["frames_range"]),
        ]
        argv += S.animation_args(entry.get("animation"))
        completed = subprocess.run(argv, capture_output=True, text=True, timeout=300)
        S.check(completed.returncode == 0, "one-CPU replay failed: %s" % completed.stderr)
        with open(out, "rb") as f:
            S.check(f.read() == data, "the PC2 of a one-CPU replay differs from the all-CPU one")
        check_misses(entry, completed.stderr)
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    print(
        "%s: %d frames match the golden (largest coordinate error %.3e, tolerance %g); "
        "one CPU == all CPUs" % (name, len(meta["frames"]), error, tolerance)
    )


def check_misses(entry, stderr):
    """Exactly the presses the session's `strokes` list marks as misses warn that they hit
    nothing: every aimed stroke really hit the mesh."""
    with open(os.path.join(S.SOURCE_DIR, entry["session"])) as f:
        document = json.load(f)
    if "strokes" not in document:
        return  # a session not written by tools/make_sessions.py
    planned = sorted(s["press_event"] for s in document["strokes"] if s.get("miss"))
    warned = sorted(
        int(m.group(1)) for m in re.finditer(r"event (\d+) \(press\): ray hits nothing", stderr)
    )
    S.check(warned == planned, "presses that missed: %s, planned misses: %s" % (warned, planned))


def session_files():
    found = glob.glob(os.path.join(S.HERE, "sessions", "*.json"))
    found += glob.glob(os.path.join(S.SOURCE_DIR, "sample_scenes", "*", "sessions", "*.json"))
    return sorted(os.path.relpath(p, S.SOURCE_DIR) for p in found)


REQUIRED = {
    "tool": {"move", "smooth", "inflate", "erase", "mask", "unmask"},
    "falloff": {"smooth", "linear", "constant", "sphere"},
    "interpolation": {"catmull-rom", "linear", "step"},
    "event": {"undo", "redo", "delete_key", "drag", "camera", "frame", "layer", "weight", "mute",
              "solo"},
}


def manifest(exe):
    entries = S.load_manifest()["sessions"]
    names = [e["name"] for e in entries]
    S.check(len(set(names)) == len(names), "duplicate names in the manifest")
    listed = sorted(e["session"] for e in entries)
    S.check(
        listed == session_files(),
        "sessions on disk %s, in the manifest %s" % (session_files(), listed),
    )
    goldens = sorted(os.path.basename(p) for p in glob.glob(os.path.join(S.GOLDEN_DIR, "*")))
    wanted = sorted(n + ext for n in names for ext in (".json", ".f32"))
    S.check(goldens == wanted, "golden files %s, expected %s" % (goldens, wanted))
    seen = {k: set() for k in REQUIRED}
    stroke_frames, misses, scenes = set(), 0, set()
    for entry in entries:
        with open(os.path.join(S.SOURCE_DIR, entry["session"])) as f:
            document = json.load(f)
        scenes.add(entry["scene"])
        for event in document["events"]:
            kind = event["type"]
            seen["event"].add(kind)
            if kind == "tool":
                seen["tool"].add(event["name"])
                seen["falloff"].add(event.get("falloff", "smooth"))
            elif kind == "interpolation":
                seen["interpolation"].add(event["mode"])
            elif kind == "frame":
                stroke_frames.add(event["frame"])
        misses += sum(1 for s in document.get("strokes", []) if s.get("miss"))
        S.check(
            entry["golden_frames"]
            and all(
                entry["frames_range"][0] <= f <= entry["frames_range"][1]
                for f in entry["golden_frames"]
            ),
            "%s: golden frames outside its range" % entry["name"],
        )
    for kind, wanted_values in REQUIRED.items():
        S.check(
            wanted_values <= seen[kind],
            "no session uses %s %s" % (kind, sorted(wanted_values - seen[kind])),
        )
    S.check(misses >= 3, "only %d strokes that miss" % misses)
    S.check(len(stroke_frames) >= 10, "strokes at only %d frames" % len(stroke_frames))
    characters = {
        "sample_scenes/%s" % n
        for n in ("CesiumMan", "Fox", "SimpleSkin", "RiggedSimple_blender_reexport", "arm")
    }
    S.check(characters <= {os.path.dirname(s) for s in scenes}, "scenes covered: %s" % scenes)
    info = S.run(exe, "--version").stdout
    print(
        "%d sessions on %d scenes, every tool, falloff, interpolation and edit event; %d misses; "
        "%s" % (len(entries), len(scenes), misses, info.splitlines()[0])
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exe", required=True)
    parser.add_argument("case", choices=["golden", "manifest"])
    parser.add_argument("name", nargs="?")
    args = parser.parse_args()
    try:
        if args.case == "golden":
            golden(args.exe, args.name)
        else:
            manifest(args.exe)
    except S.Failure as failure:
        print("FAILED: %s" % failure)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
