# SPDX-License-Identifier: MIT
"""The packaged add-on (hosts/blender/CMakeLists.txt: pointanim_blender_addon.zip) installs
from its zip like any add-on, finds the libpointanim.so installed beside it when its
preference is empty, and unregisters cleanly. Run with BLENDER_USER_SCRIPTS pointing to a
scratch folder, so the installation does not touch the user's Blender."""

import os
import sys

import addon_utils
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402


class InstalledFromTheZip(t.unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        user_scripts = os.environ.get("BLENDER_USER_SCRIPTS", "")
        assert user_scripts and os.path.abspath(user_scripts).startswith(
            os.path.abspath(t.OPTIONS.work)
        ), "BLENDER_USER_SCRIPTS must point into the test's work folder"
        assert os.path.isfile(t.OPTIONS.zip), f"no add-on zip at {t.OPTIONS.zip}"
        bpy.ops.preferences.addon_install(filepath=t.OPTIONS.zip, overwrite=True)
        bpy.ops.preferences.addon_enable(module="pointanim")
        import pointanim

        cls.module = pointanim
        cls.installed = os.path.join(user_scripts, "addons", "pointanim")

    def test_installed_into_the_user_scripts(self):
        self.assertEqual(
            os.path.dirname(os.path.abspath(self.module.__file__)), os.path.abspath(self.installed)
        )
        self.assertEqual(self.module.bl_info["name"], "Point Animation")
        self.assertTrue(os.path.isfile(os.path.join(self.installed, "libpointanim.so")))
        # The guide travels with it: the add-on's doc_url (Preferences > Documentation).
        guide = os.path.join(self.installed, "blender.md")
        self.assertTrue(os.path.isfile(guide))
        self.assertEqual(addon_utils.module_bl_info(self.module)["doc_url"], "file://" + guide)

    def test_default_plugin_is_the_one_beside_it(self):
        preferences = bpy.context.preferences.addons["pointanim"].preferences
        self.assertEqual(preferences.plugin_path, "")
        self.assertEqual(
            self.module.layers.plugin_path(), os.path.join(self.installed, "libpointanim.so")
        )
        t.empty_scene()
        source = t.import_gltf(t.ARM_SCENE)
        bpy.ops.pointanim.add_layer()
        bpy.ops.pointanim.replay_session(filepath=t.ARM_SESSION)
        self.assertEqual([f for f, _ in self.module.layers.runtime(source).layer.keys()], [12, 48])

    def test_disable_and_enable_again(self):
        handlers = bpy.app.handlers
        counts = (len(handlers.frame_change_post), len(handlers.undo_post), len(handlers.load_post))
        addon_utils.disable("pointanim", default_set=True)
        self.assertNotIn("pointanim", bpy.context.preferences.addons)
        self.assertFalse(hasattr(bpy.types.Object, "pointanim"))
        self.assertEqual(len(handlers.frame_change_post), counts[0] - 1)
        addon_utils.enable("pointanim", default_set=True)
        self.assertTrue(hasattr(bpy.types.Object, "pointanim"))
        self.assertEqual(
            (len(handlers.frame_change_post), len(handlers.undo_post), len(handlers.load_post)),
            counts,
        )


t.run()
