#!/usr/bin/env python3
"""The Khronos glTF validator on every file `pointanim export` writes in the export tests' scenes
(the arm's elbow fix, a two-layer stack with weights and a step layer, a mesh with a morph
target of its own, the arm in two primitives, arm_poses' pose layer (every clip, and one),
CesiumMan, the Fox's three clips, RiggedSimple as
Blender exports it, SimpleSkin): no errors.

usage: gltf_validator_e2e.py --exe PATH/pointanim --source-dir REPO --cache DIR

The validator is the npm package gltf-validator, installed into DIR by
scripts/install-gltf-validator.sh (node and npm from Debian: scripts/install-deps.sh). When the
npm registry cannot be reached the test says so and exits 77, which ctest shows as skipped
(SKIP_RETURN_CODE) and scripts/test.sh lists with its reason.
"""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import e2e_harness  # noqa: E402
import export_e2e  # noqa: E402

SKIPPED = 77


def exported_files():
    """(name, .glb) of every export scenario of export_e2e.py."""
    e = export_e2e
    arm = e.repo("sample_scenes", "arm", "arm.gltf")
    elbow = e.stack_of(arm, e.repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), "arm")
    yield "arm", e.export(arm, elbow, "arm")[0]
    two = e.stack_of(arm, e.two_layer_session(), "two")
    yield "arm, two layers", e.export(arm, two, "two")[0]
    morph, _, _ = e.arm_with_morph_target()
    yield "arm with a morph target", e.export(morph, elbow, "morph")[0]
    yield "arm, one clip of a tight tolerance", e.export(
        arm, elbow, "tight", "--animation", "0", "--tolerance", "1e-6"
    )[0]
    two = e.arm_in_two_primitives()
    yield "arm in two primitives", e.export(
        two,
        e.stack_of(two, e.repo("sample_scenes", "arm", "sessions", "elbow_fix.json"), "two_p"),
        "two_p",
    )[0]
    yield "arm_poses, pose layer", e.export(e.arm_poses(), e.pose_stack("pose"), "pose")[0]
    yield "arm_poses, hold only", e.export(
        e.arm_poses(), e.pose_stack("pose"), "pose_hold", "--animation", "hold"
    )[0]
    for folder, scene, session in (
        ("CesiumMan", "CesiumMan.glb", "walk.json"),
        ("Fox", "Fox.glb", "walk.json"),
        ("RiggedSimple_blender_reexport", "RiggedSimple.glb", "bend.json"),
        ("SimpleSkin", "SimpleSkin.gltf", "strip.json"),
    ):
        path = e.repo("sample_scenes", folder, scene)
        stack = e.stack_of(path, e.repo("sample_scenes", folder, "sessions", session), folder)
        yield folder, e.export(path, stack, folder)[0]


def broken_copy(glb, path):
    """`glb` with one of the export's morph-target accessors given a wrong max: the validator
    must report it (the check can fail)."""
    document, binary = export_e2e.gltf_playback.parse_glb(export_e2e.read(glb))
    accessor = document["meshes"][0]["primitives"][0]["targets"][-1]["POSITION"]
    document["accessors"][accessor]["max"] = [1e6, 1e6, 1e6]
    text = json.dumps(document).encode("utf-8")
    text += b" " * (-len(text) % 4)
    data = (
        struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(binary))
        + struct.pack("<II", len(text), 0x4E4F534A)
        + text
        + struct.pack("<II", len(binary), 0x004E4942)
        + binary
    )
    with open(path, "wb") as f:
        f.write(data)
    return path


def validate(script, modules, glb):
    done = subprocess.run(
        ["node", script, modules, glb], capture_output=True, text=True, timeout=600
    )
    if done.returncode != 0:
        raise e2e_harness.Failure("the validator failed on %s: %s" % (glb, done.stderr.strip()))
    return json.loads(done.stdout)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--exe", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--cache", required=True)
    args = parser.parse_args()
    install = subprocess.run(
        [os.path.join(args.source_dir, "scripts", "install-gltf-validator.sh"), args.cache],
        capture_output=True,
        text=True,
    )
    if install.returncode == 3:
        print(
            "SKIPPED: the npm registry cannot be reached, so the Khronos glTF validator is not "
            "installed: %s" % install.stderr.strip()
        )
        return SKIPPED
    if install.returncode != 0:
        print("FAILED: scripts/install-gltf-validator.sh: %s" % install.stderr.strip())
        return 1
    modules = os.path.join(args.cache, "node_modules")
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gltf_validator.js")
    args.tmp = tempfile.mkdtemp(prefix="pa_export_validator_")
    e2e_harness.use(args)
    failed = False
    try:
        files = list(exported_files())
        control = validate(
            script, modules, broken_copy(files[0][1], os.path.join(args.tmp, "broken.glb"))
        )
        if control["issues"]["numErrors"] == 0:
            print("FAILED: the validator found no error in a file with a wrong accessor max")
            failed = True
        for name, glb in files:
            report = validate(script, modules, glb)
            issues = report["issues"]
            errors = [m for m in issues["messages"] if m["severity"] == 0]
            print(
                "%s: %d errors, %d warnings, %d infos, %d hints (validator %s)"
                % (
                    name,
                    issues["numErrors"],
                    issues["numWarnings"],
                    issues["numInfos"],
                    issues["numHints"],
                    report["validatorVersion"],
                )
            )
            by_code = {}
            for message in issues["messages"]:
                if message["severity"] <= 1:
                    by_code.setdefault(message["code"], []).append(message)
            for code, messages in sorted(by_code.items()):
                first = messages[0]
                print(
                    "  %s x%d (%s), e.g. %s: %s"
                    % (
                        code,
                        len(messages),
                        "error" if first["severity"] == 0 else "warning",
                        first.get("pointer", ""),
                        first["message"],
                    )
                )
            if issues["numErrors"] != 0 or errors:
                failed = True
    except e2e_harness.Failure as failure:
        print("FAILED: %s" % failure)
        failed = True
    if failed:
        print("(files kept in %s)" % args.tmp)
        return 1
    shutil.rmtree(args.tmp, ignore_errors=True)
    print("passed: no validator errors")
    return 0


if __name__ == "__main__":
    sys.exit(main())
