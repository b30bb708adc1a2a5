# SPDX-License-Identifier: MIT
"""Sculpt habits, orthographic views and Pose Mode in Blender as users run it (issue 18, items
6 and 7): the add-on installed from the built zip into a user configuration of this test's
own, enabled and saved in its preferences; then a Blender with a window on a virtual display
(xvfb-run, no --factory-startup, --enable-event-simulate) runs ui_habits_probe.py, which
drives Blender's keymaps with simulated events: F / Shift+F (the radial control), a Ctrl and a
Shift stroke, a stroke in View > Front, a stroke in Pose Mode, the onion skin drawn (item 8).
Each of the probe's checks is a
check here; the session it recorded, replayed by the reference host, gives the positions
Blender showed (its PC2 bake) to 1e-5 of the model's size."""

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
PROBE = os.path.join(HERE, "ui_habits_probe.py")
XVFB_RUN = os.environ.get("PA_XVFB_RUN", "")


def user_environment():
    environment = dict(os.environ)
    environment["BLENDER_USER_CONFIG"] = t.work("user_config")
    environment["BLENDER_USER_SCRIPTS"] = t.work("user_scripts")
    return environment


class InTheWindow(t.unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        assert XVFB_RUN and os.path.isfile(XVFB_RUN), "PA_XVFB_RUN must name xvfb-run"
        for folder in ("user_config", "user_scripts"):
            shutil.rmtree(t.work(folder), ignore_errors=True)
            os.makedirs(t.work(folder))
        assert os.path.isfile(t.OPTIONS.zip), f"no add-on zip at {t.OPTIONS.zip}"
        install = subprocess.run(
            [
                bpy.app.binary_path,
                "-b",
                "--python-exit-code",
                "1",
                "--python-expr",
                t.install_addon_script(t.OPTIONS.zip),
            ],
            capture_output=True,
            text=True,
            env=user_environment(),
        )
        assert install.returncode == 0, install.stdout + install.stderr
        cls.out = t.work("probe.json")
        if os.path.exists(cls.out):
            os.remove(cls.out)
        arguments = {
            "scene": t.ARM_SCENE,
            "out": cls.out,
            "work": t.work("habits"),
            "user_scripts": t.work("user_scripts"),
        }
        cls.probe = subprocess.run(
            [
                XVFB_RUN,
                "-a",
                "-s",
                "-screen 0 1280x800x24",
                bpy.app.binary_path,
                "--enable-event-simulate",
                "--python",
                PROBE,
                "--",
                json.dumps(arguments),
            ],
            capture_output=True,
            text=True,
            env=user_environment(),
            timeout=240,
        )
        print(cls.probe.stdout[-6000:], cls.probe.stderr[-3000:])
        with open(cls.out, encoding="utf-8") as file:
            cls.checks = json.load(file)

    def test_every_check_of_the_probe(self):
        self.assertGreaterEqual(len(self.checks), 25)
        failed = [(what, detail) for what, passed, detail in self.checks if not passed]
        self.assertEqual(failed, [])
        self.assertNotIn("Traceback", self.probe.stdout + self.probe.stderr)
        self.assertNotIn("Exception in module register()", self.probe.stdout + self.probe.stderr)

    def test_the_recorded_session_replays_in_the_reference_host(self):
        session = t.work("habits.session.json")
        with open(session, encoding="utf-8") as file:
            events = json.load(file)["events"]
        tools = [(e["name"], e["strength"]) for e in events if e["type"] == "tool"]
        self.assertEqual(tools, [("move", -1.0), ("smooth", 1.0), ("move", 1.0)])
        cameras = [e["type"] for e in events if e["type"] in ("camera", "ortho_camera")]
        self.assertEqual(cameras, ["camera", "ortho_camera"])
        _, ours = t.read_pc2(t.work("habits.pc2"))
        _, theirs = t.host_replay_pc2(t.ARM_SCENE, session, t.work("habits_host.pc2"), "0:48")
        size = float(np.linalg.norm(theirs.max(axis=(0, 1)) - theirs.min(axis=(0, 1))))
        difference = np.abs(t.to_gltf(ours) - theirs).max()
        print(f"window session: max |blender - host| {difference:.3g}, model size {size:.3g}")
        self.assertLess(difference, 1e-5 * size)
        # Guards the comparison: the host's replay of no strokes is far from it.
        empty = t.work("empty.json")
        with open(empty, "w", encoding="utf-8") as file:
            json.dump(
                {
                    "format": "pointanim-session",
                    "version": 1,
                    "viewport": {"width": 8, "height": 8},
                    "events": [],
                },
                file,
            )
        _, skinned = t.host_replay_pc2(t.ARM_SCENE, empty, t.work("empty.pc2"), "0:48")
        self.assertGreater(np.abs(skinned - theirs).max(), 1e-2)


t.run()
