# SPDX-License-Identifier: MIT
"""Shared set-up of the add-on tests. They run inside Blender:

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_X.py -- \
        --plugin build/bin/libpointanim.so --host build/bin/pointanim --source . --work DIR

Each test module calls run() at its end: unittest, exit status 1 on any failure.
"""

import argparse
import faulthandler
import os
import subprocess
import sys
import unittest

import bpy
import numpy as np


def _options():
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    parser = argparse.ArgumentParser()
    parser.add_argument("--plugin", required=True, help="libpointanim.so")
    parser.add_argument("--host", required=True, help="the reference host `pointanim`")
    parser.add_argument("--source", required=True, help="the repository")
    parser.add_argument("--work", required=True, help="a folder for this test's files")
    parser.add_argument("--zip", default="", help="the packaged add-on")
    parser.add_argument("-k", dest="patterns", action="append", help="run only matching tests")
    return parser.parse_args(argv)


faulthandler.enable()  # a crash inside Blender or the plugin still shows the Python stack
OPTIONS = _options()
os.makedirs(OPTIONS.work, exist_ok=True)
ADDON_FOLDER = os.path.join(OPTIONS.source, "hosts", "blender")
ARM_SCENE = os.path.join(OPTIONS.source, "sample_scenes", "arm", "arm.gltf")
ARM_SESSION = os.path.join(OPTIONS.source, "sample_scenes", "arm", "sessions", "elbow_fix.json")
FPS = 24


def work(name):
    return os.path.join(OPTIONS.work, name)


def enable_addon(plugin=None):
    """Enables the add-on from the repository's folder and points it at the plugin."""
    import addon_utils

    if ADDON_FOLDER not in sys.path:
        sys.path.insert(0, ADDON_FOLDER)
    addon_utils.enable("pointanim", default_set=True, handle_error=_raise)
    preferences = bpy.context.preferences.addons["pointanim"].preferences
    preferences.plugin_path = OPTIONS.plugin if plugin is None else plugin
    import pointanim

    return pointanim


def _raise(error):
    raise error


def empty_scene():
    """A new empty file (the add-on and its preferences stay)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = FPS
    scene.render.fps_base = 1.0
    return scene


def import_gltf(path):
    """Imports a glTF scene; the skinned mesh object is returned and made active. Blender
    3.4's importer needs numpy.bool, which Debian's numpy 1.24 removed: the enabled add-on
    supplies it (compat.py), so every test that imports also checks that."""
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=path)
    meshes = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    assert len(meshes) == 1, f"{path}: expected one mesh object, got {meshes}"
    obj = meshes[0]
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    return obj


def layered_scene(path=ARM_SCENE, session=None):
    """The set-up most add-on tests start from: the add-on enabled in a new empty file, the
    glTF scene at `path` imported and a layer added on its mesh, then `session` replayed into
    the layer when given. Returns (the add-on module, the layered source object)."""
    addon = enable_addon()
    empty_scene()
    source = import_gltf(path)
    bpy.ops.pointanim.add_layer()
    if session is not None:
        bpy.ops.pointanim.replay_session(filepath=session)
    return addon, source


def to_gltf(blender_xyz):
    b = np.asarray(blender_xyz, dtype=np.float64)
    return np.stack([b[..., 0], b[..., 2], -b[..., 1]], axis=-1)


def read_pc2(path):
    """(start frame, float64 (samples, points, 3)); an independent reader of the format."""
    with open(path, "rb") as file:
        data = file.read()
    assert data[:12] == b"POINTCACHE2\0", f"{path}: no PC2 signature"
    header = np.frombuffer(data, dtype="<i4", count=5, offset=12)
    version, points, samples = int(header[0]), int(header[1]), int(header[4])
    start = float(np.frombuffer(data, dtype="<f4", count=1, offset=20)[0])
    rate = float(np.frombuffer(data, dtype="<f4", count=1, offset=24)[0])
    assert version == 1 and rate == 1.0, f"{path}: version {version}, sample rate {rate}"
    assert len(data) == 32 + samples * points * 12, f"{path}: size does not match the header"
    xyz = np.frombuffer(data, dtype="<f4", offset=32).reshape(samples, points, 3)
    assert_finite(xyz, path)
    return start, xyz.astype(np.float64)


def _float_array(value):
    array = np.asarray(value)
    return array if array.dtype.kind in "fc" else None


def _refusing_non_finite(compare):
    """`compare` (a numpy.testing assertion) that first requires both sides' floats to be
    finite: numpy's assert_allclose and assert_array_equal take NaN in the same place on both
    sides as equal, so two layers that both evaluate to NaN would pass (planted: the binding's
    evaluate returning NaN for a vertex passed test_abi_binding's round trips before this)."""

    def strict(actual, desired, *args, **kwargs):
        for side, value in (("actual", actual), ("desired", desired)):
            array = _float_array(value)
            if array is not None:
                assert_finite(array, f"{compare.__name__}: {side}")
        return compare(actual, desired, *args, **kwargs)

    strict.__name__ = compare.__name__
    strict.__doc__ = compare.__doc__
    return strict


def assert_finite(xyz, what):
    """Every position a test compares must be finite: np.testing.assert_allclose treats NaN as
    equal to NaN (equal_nan=True), so two NaN arrays would compare as the same positions."""
    bad = np.argwhere(~np.isfinite(np.asarray(xyz)))
    if len(bad):
        raise AssertionError(f"{what}: {len(bad)} non-finite coordinates, the first at {bad[0]}")


# Every test module compares positions with numpy.testing: make those comparisons refuse NaN and
# infinities (installed once here, before any test runs; see _refusing_non_finite).
np.testing.assert_allclose = _refusing_non_finite(np.testing.assert_allclose)
np.testing.assert_array_equal = _refusing_non_finite(np.testing.assert_array_equal)


def host(*arguments):
    """Runs the reference host; returns the CompletedProcess (never raises on status)."""
    command = [OPTIONS.host, "--plugin", OPTIONS.plugin, *arguments]
    return subprocess.run(command, capture_output=True, text=True)


def host_replay_pc2(scene, session, out, frames):
    result = host("--quiet", "replay", scene, session, "--pc2", out, "--frames", frames)
    if result.returncode != 0:
        raise AssertionError(f"pointanim replay failed ({result.returncode}): {result.stderr}")
    return read_pc2(out)


def evaluated_positions(obj):
    """World positions of an object's evaluated mesh (Blender axes), float64 (n, 3)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.data
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    m = np.array(evaluated.matrix_world, dtype=np.float64)
    assert_finite(co, f"evaluated mesh of {obj.name}")
    return co.reshape(-1, 3).astype(np.float64) @ m[:3, :3].T + m[:3, 3]


def largest_distance_to_bake(obj, bake_xyz):
    """Largest distance, over frames 0 .. len(bake_xyz) - 1, between obj's evaluated mesh (in
    glTF axes) and a bake's positions at that frame (read_pc2's array)."""
    worst = 0.0
    for frame in range(bake_xyz.shape[0]):
        bpy.context.scene.frame_set(frame)
        played = to_gltf(evaluated_positions(obj))
        worst = max(worst, float(np.linalg.norm(played - bake_xyz[frame], axis=1).max()))
    return worst


def skinned_positions(source):
    """World positions (Blender axes, float64 (n, 3)) of a layered source as its own modifiers
    skin it. The add-on keeps such a source out of the viewport's depsgraph while the plugin
    skins it (hosts/blender/pointanim/rig.py), so its evaluated copy would hold the rest shape:
    it is let in for this one read, with the add-on's handlers suspended."""
    import pointanim

    kept = source.hide_viewport
    with pointanim.layers.suspended():
        source.hide_viewport = False
        bpy.context.view_layer.update()
        world = evaluated_positions(source)
        source.hide_viewport = kept
        bpy.context.view_layer.update()
    return world


def sculpt_set_up(case, frame):
    """A viewport-stroke test's set-up: the layered arm at `frame` (case.addon, case.source,
    case.name), its 3D view (case.window, area, region, rv3d) and a smooth move brush of radius
    0.3 and strength 1 (case.brush)."""
    case.addon, case.source = layered_scene()
    case.name = case.source.name
    bpy.context.scene.frame_set(frame)
    case.window, case.area, case.region, case.rv3d = view3d_region()
    case.brush = bpy.context.scene.pointanim_brush
    case.brush.tool, case.brush.radius, case.brush.strength = "move", 0.3, 1.0
    case.brush.falloff = "smooth"


def install_addon_script(zip_path):
    """The Python a fresh Blender runs, as a user does once, to install and enable the add-on zip
    and save the preferences."""
    return (
        "import bpy\n"
        f"bpy.ops.preferences.addon_install(filepath={zip_path!r}, overwrite=True)\n"
        "bpy.ops.preferences.addon_enable(module='pointanim')\n"
        "bpy.ops.wm.save_userpref()\n"
    )


def view3d_region():
    """(window, area, region, region_3d) of the factory startup's Layout 3D view. In
    background mode Blender never redraws, so its matrices are those stored in the startup
    file: a perspective view, self-consistent (perspective = window @ view)."""
    window = bpy.context.window_manager.windows[0]
    for area in window.screen.areas:
        if area.type == "VIEW_3D":
            region = next(r for r in area.regions if r.type == "WINDOW")
            return window, area, region, area.spaces.active.region_3d
    raise AssertionError("no 3D view in the startup file")


def run():
    loader = unittest.TestLoader()
    if OPTIONS.patterns:
        loader.testNamePatterns = [f"*{p}*" for p in OPTIONS.patterns]
    main = sys.modules["__main__"]
    suite = loader.loadTestsFromModule(main)
    result = unittest.TextTestRunner(verbosity=2, stream=sys.stdout).run(suite)
    sys.stdout.flush()
    sys.exit(0 if result.wasSuccessful() else 1)
