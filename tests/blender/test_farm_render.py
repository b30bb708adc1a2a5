# SPDX-License-Identifier: MIT
"""Command-line renders as a render farm runs them: the add-on installed from the built zip
into a user configuration of its own (BLENDER_USER_CONFIG, BLENDER_USER_SCRIPTS in this test's
work folder), enabled there and the preferences saved; then, without --factory-startup,
`blender -b FILE.blend --render-frame N` and a script that calls frame_set. Both must show the
layer: the positions the render engine receives, and those after frame_set, equal the
reference host's bake of the layer stored in the .blend, to 1e-5 of the model's size, and
Blender's output has no "Exception in module register()" (issue 18, item 1: a background
Blender has no key configurations when it enables add-ons from the preferences, and the
tool's registration used to stop the add-on's before its frame handlers).

The render engine is a small Python RenderEngine (farm_probe.py) that writes the evaluated
positions of the output object in the depsgraph Blender renders: it runs the render pipeline's
own depsgraph set-up and frame change handlers, as Cycles does, without its cost."""

import json
import os
import shutil
import subprocess
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PROBE = os.path.join(HERE, "farm_probe.py")
CESIUM_SCENE = os.path.join(t.OPTIONS.source, "sample_scenes", "CesiumMan", "CesiumMan.glb")
CESIUM_SESSION = os.path.join(HERE, "data", "cesium_man_strokes.json")
FOX_SCENE = os.path.join(t.OPTIONS.source, "sample_scenes", "Fox", "Fox.glb")
REGISTER_FAILURE = "Exception in module register()"


def user_environment():
    """The environment of a farm Blender: its own user configuration and scripts."""
    environment = dict(os.environ)
    environment["BLENDER_USER_CONFIG"] = t.work("user_config")
    environment["BLENDER_USER_SCRIPTS"] = t.work("user_scripts")
    return environment


def blender(*arguments):
    """Runs a Blender with the farm's user configuration (never --factory-startup); returns
    the CompletedProcess after checking its exit status and that every add-on registered."""
    command = [bpy.app.binary_path, "-b", *arguments]
    result = subprocess.run(command, capture_output=True, text=True, env=user_environment())
    output = result.stdout + result.stderr
    if result.returncode != 0:
        raise AssertionError(f"{command} failed ({result.returncode}):\n{output}")
    return result


class RenderFarm(t.unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        for folder in ("user_config", "user_scripts"):
            shutil.rmtree(t.work(folder), ignore_errors=True)
            os.makedirs(t.work(folder))
        assert os.path.isfile(t.OPTIONS.zip), f"no add-on zip at {t.OPTIONS.zip}"
        cls.install = blender(
            "--python-exit-code",
            "1",
            "--python-expr",
            t.install_addon_script(t.OPTIONS.zip),
        )
        cls.scenes = {}
        for name, scene, session, frame in (
            ("arm", t.ARM_SCENE, t.ARM_SESSION, 30),
            ("cesium", CESIUM_SCENE, CESIUM_SESSION, 20),
        ):
            cls.scenes[name] = cls._make_scene(name, scene, session, frame)

    @classmethod
    def _make_scene(cls, name, scene, session, frame):
        """Builds FILE.blend in a farm Blender (the add-on from the preferences): the scene
        imported, a layer, the session replayed, saved at frame 0; then renders and
        frame_sets it. Returns what the runs wrote."""
        blend = t.work(f"{name}.blend")
        made = blender(
            "--python-exit-code",
            "1",
            "--python",
            PROBE,
            "--",
            "make",
            json.dumps({"scene": scene, "session": session, "blend": blend, "work": t.work(name)}),
        )
        layer_file = t.work(f"{name}.layer.json")
        with open(t.work(name) + ".made.json") as file:
            info = json.load(file)
        render_out = t.work(f"{name}.render.npy")
        rendered = blender(
            blend,
            "--python",
            PROBE,
            "--render-frame",
            str(frame),
            "--",
            "engine",
            json.dumps({"object": info["output"], "out": render_out, "work": t.work(name)}),
        )
        frame_out = t.work(f"{name}.frame_set.npy")
        framed = blender(
            blend,
            "--python-exit-code",
            "1",
            "--python",
            PROBE,
            "--",
            "frame_set",
            json.dumps({"object": info["output"], "out": frame_out, "frame": frame}),
        )
        host_pc2 = t.work(f"{name}.host.pc2")
        result = t.host(
            "--quiet", "bake", scene, layer_file, "--pc2", host_pc2, "--frames", f"{frame}:{frame}"
        )
        if result.returncode != 0:
            raise AssertionError(f"pointanim bake failed ({result.returncode}): {result.stderr}")
        _, host_xyz = t.read_pc2(host_pc2)
        return {
            "runs": (made, rendered, framed),
            "info": info,
            "rendered": np.load(render_out),
            "frame_set": np.load(frame_out),
            "host": host_xyz[0],
            "frame": frame,
        }

    def test_the_add_on_is_the_installed_one_enabled_from_the_preferences(self):
        self.assertTrue(os.path.isfile(t.work("user_config/userpref.blend")))
        for scene in self.scenes.values():
            self.assertEqual(
                os.path.dirname(scene["info"]["addon_file"]),
                os.path.join(t.work("user_scripts"), "addons", "pointanim"),
            )

    def test_no_register_exception(self):
        for name, scene in self.scenes.items():
            for run in (self.install, *scene["runs"]):
                for stream in (run.stdout, run.stderr):
                    self.assertNotIn(REGISTER_FAILURE, stream, f"{name}: {run.args}")
                    self.assertNotIn("Traceback", stream, f"{name}: {run.args}")

    def test_gltf_import_works_with_the_add_on_enabled(self):
        """Item 2: Blender 3.4's glTF importer on numpy 1.24 (numpy.bool gone) imports a
        character whole while the add-on is enabled from the preferences; once it is disabled
        the shim is gone again (and, where numpy lacks bool, the import fails as before)."""
        out = t.work("gltf_import.json")
        run = blender(
            "--python-exit-code",
            "1",
            "--python",
            PROBE,
            "--",
            "gltf_import",
            json.dumps({"scene": FOX_SCENE, "out": out, "frame": 10}),
        )
        self.assertNotIn(REGISTER_FAILURE, run.stdout + run.stderr)
        with open(out) as file:
            result = json.load(file)
        print({k: v if k != "error_without_addon" else v[-120:] for k, v in result.items()})
        self.assertEqual(result["error"], "")
        self.assertTrue(result["numpy_bool_is_bool"])
        self.assertEqual(result["types"], ["ARMATURE", "MESH"])
        self.assertEqual(result["armature_modifiers"], [result["armature"]])
        self.assertEqual(result["bones"], 24)
        self.assertGreaterEqual(result["actions"], 1)
        self.assertEqual(result["vertices"], 1728)
        self.assertGreater(result["moved"], 0.5)  # skinned and animated (the Fox is ~100 units)
        self.assertFalse(result["after_disable_has_numpy_bool"])
        numpy_version = tuple(int(p) for p in result["numpy"].split(".")[:2])
        if numpy_version >= (1, 24):  # numpy.bool removed: the add-on is what made it work
            self.assertTrue(result["shimmed"])
            self.assertIn("'bool'", result["error_without_addon"])
        self.assertIn("numpy.bool = bool", run.stdout)

    def _check(self, name, which):
        scene = self.scenes[name]
        host = scene["host"]
        size = float(np.linalg.norm(host.max(axis=0) - host.min(axis=0)))
        shown = t.to_gltf(scene[which])
        difference = np.abs(shown - host).max()
        print(
            f"{name} {which} frame {scene['frame']}: max |blender - host| {difference:.3g}, "
            f"model size {size:.3g}"
        )
        self.assertLess(difference, 1e-5 * size)
        # Guards the comparison: the mesh saved in the file (frame 0) is far from the frame's.
        stale = t.to_gltf(np.asarray(scene["info"]["saved_sample"]))
        index = scene["info"]["sample_indices"]
        self.assertGreater(np.abs(stale - host[index]).max(), 0.01 * size)

    def test_render_frame_shows_the_layer_arm(self):
        self._check("arm", "rendered")

    def test_render_frame_shows_the_layer_cesium_man(self):
        self._check("cesium", "rendered")

    def test_frame_set_shows_the_layer_arm(self):
        self._check("arm", "frame_set")

    def test_frame_set_shows_the_layer_cesium_man(self):
        self._check("cesium", "frame_set")


t.run()
