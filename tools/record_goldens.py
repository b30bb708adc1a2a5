#!/usr/bin/env python3
"""Records (or compares) the golden results of the session regression suite.

usage: tools/record_goldens.py --exe build/bin/pointanim [--update] [NAME ...]

For every session of tests/sessions/manifest.json (or only the NAMEs given) it replays the
session with the real `pointanim` over the manifest's frame range and compares the displayed
positions at the golden frames with tests/sessions/golden/NAME.f32. It prints, per session and
frame, the largest and the mean displacement of a vertex from the committed golden (or "new").
Without --update nothing is written (a dry run that says what would change); with --update the
goldens of sessions that changed (or are new) are rewritten:

  tests/sessions/golden/NAME.json  scene, animation, frames, vertex count, tolerance, and per
                                   frame the largest displacement from the layer-less mesh
                                   (so a reviewer sees how much the layer does at each frame)
  tests/sessions/golden/NAME.f32   float32 little-endian x, y, z per vertex per golden frame,
                                   in the order of `frames` (the PC2's own floats)

Exit status: 0 when nothing differs beyond the tolerance (or after --update), 1 otherwise.
Standard library only. See docs/regression-suite.md.
"""
import argparse
import json
import os
import struct
import sys

sys.path.insert(
    0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "sessions")
)
import session_suite as S  # noqa: E402


def record(exe, entry, update):
    _, current = S.replay_entry(exe, entry)
    frames = entry["golden_frames"]
    missing = [f for f in frames if f not in current]
    S.check(
        not missing,
        "%s: golden frames %s are outside the replayed range" % (entry["name"], missing),
    )
    meta_path, data_path = S.golden_paths(entry["name"])
    tolerance = entry.get("tolerance", S.TOLERANCE)
    changed = True
    try:
        meta, golden = S.read_golden(entry["name"])
        if meta["frames"] != frames or meta["vertices"] != len(current[frames[0]]):
            print(
                "%s: frames or vertex count changed (%s, %d vertices -> %s, %d vertices)"
                % (entry["name"], meta["frames"], meta["vertices"], frames, len(current[frames[0]]))
            )
        else:
            stats, worst = S.compare(golden, current, frames)
            for frame in frames:
                largest, mean = stats[frame]
                print(
                    "%-28s frame %4d: max %.3e  mean %.3e" % (entry["name"], frame, largest, mean)
                )
            worst = worst[0]
            changed = worst > tolerance
            identical = all(golden[f] == current[f] for f in frames)
            print(
                "%-28s %s"
                % (
                    entry["name"],
                    "identical"
                    if identical
                    else (
                        "CHANGED (largest coordinate error %.3e > %g)" % (worst, tolerance)
                        if changed
                        else "within tolerance %g (largest %.3e)" % (tolerance, worst)
                    ),
                )
            )
    except S.Failure:
        print("%-28s new (no golden yet)" % entry["name"])
    if update and changed:
        _, skinned = S.replay_frames(
            exe,
            entry["scene"],
            S.empty_session(),
            frames_range=tuple(entry["frames_range"]),
            animation=entry.get("animation"),
        )
        layer_effect = {
            str(f): max(S.distance(p, q) for p, q in zip(current[f], skinned[f])) for f in frames
        }
        meta = {
            "comment": "golden of %s, written by tools/record_goldens.py; positions in "
            "%s" % (entry["session"], os.path.basename(data_path)),
            "session": entry["session"],
            "scene": entry["scene"],
            "animation": entry.get("animation"),
            "frames_range": entry["frames_range"],
            "frames": frames,
            "vertices": len(current[frames[0]]),
            "tolerance": tolerance,
            "largest_layer_displacement": layer_effect,
        }
        os.makedirs(S.GOLDEN_DIR, exist_ok=True)
        values = [c for f in frames for p in current[f] for c in p]
        with open(data_path + ".tmp", "wb") as f:
            f.write(struct.pack("<%df" % len(values), *values))
        os.replace(data_path + ".tmp", data_path)
        with open(meta_path + ".tmp", "w") as f:
            json.dump(meta, f, indent=1)
            f.write("\n")
        os.replace(meta_path + ".tmp", meta_path)
        print("%-28s golden written" % entry["name"])
        return False
    return changed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exe", required=True, help="the built pointanim")
    parser.add_argument("--update", action="store_true", help="rewrite the goldens that changed")
    parser.add_argument("names", nargs="*", help="sessions to record (default: all)")
    args = parser.parse_args()
    entries = S.load_manifest()["sessions"]
    unknown = set(args.names) - {e["name"] for e in entries}
    if unknown:
        parser.error("not in the manifest: %s" % ", ".join(sorted(unknown)))
    differing = [
        e["name"]
        for e in entries
        if (not args.names or e["name"] in args.names) and record(args.exe, e, args.update)
    ]
    if differing:
        print("differ from their goldens: %s (re-record with --update)" % ", ".join(differing))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
