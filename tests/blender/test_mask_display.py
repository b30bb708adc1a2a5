# SPDX-License-Identifier: MIT
"""The mask display (issue 14): the current layer's painted mask shown over the displayed
mesh, drawn with Blender's `gpu` module (sculpt.draw_masks). What it draws is checked here
without a GPU (sculpt.mask_shade): per vertex, the mask read through the ABI and a tint whose
alpha is MASK_ALPHA x (1 - mask) (none where the mask is 1), on the output mesh's positions
(what the output shows, at every frame) and its polygons' triangles. It follows mask strokes,
undo, the current layer and the frame; it is off by default, follows the panel's Show Mask
toggle, and shows by itself while the Point Animation tool paints with Mask or Unmask. A
background Blender has no draw handler (test_ui_habits.py draws it in a window)."""

import os
import sys

import bpy
import numpy as np
from bpy_extras import view3d_utils
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAME = 24


class MaskDisplay(t.unittest.TestCase):
    def setUp(self):
        t.sculpt_set_up(self, FRAME)
        self.sculpt = self.addon.sculpt

    def src(self):
        return bpy.data.objects[self.name]  # undo rebuilds the data: fetch it again

    def output(self):
        return self.src().pointanim.output

    def mask(self):
        return self.addon.layers.runtime(self.src()).layer.mask()

    def override(self):
        return bpy.context.temp_override(window=self.window, area=self.area, region=self.region)

    def paint(self, tool="mask", radius=0.2, mode="NORMAL"):
        """A mask stroke at the elbow's front vertex through the stroke operator."""
        positions = t.evaluated_positions(self.output())
        eye = np.array(self.rv3d.view_matrix.inverted().translation)
        candidates = np.flatnonzero(np.abs(positions[:, 0] - 1.0) < 0.1)
        vertex = candidates[np.argmin(np.linalg.norm(positions[candidates] - eye, axis=1))]
        pixel = view3d_utils.location_3d_to_region_2d(
            self.region, self.rv3d, Vector(positions[vertex])
        )
        press = (float(pixel.x), float(pixel.y))
        self.brush.tool, self.brush.radius, self.brush.strength = tool, radius, 1.0
        with self.override():
            result = bpy.ops.pointanim.stroke(
                stroke=[{"name": "", "x": x, "y": y} for x, y in (press, (press[0] + 4, press[1]))],
                mode=mode,
            )
        self.assertEqual(result, {"FINISHED"})
        bpy.ops.ed.undo_push(message="Point Animation Stroke")

    def check_shade(self):
        """The shade equals the layer's mask, its colours, the output's mesh and polygons."""
        shade = self.sculpt.mask_shade(self.src())
        self.assertIsNotNone(shade)
        mask = self.mask()
        np.testing.assert_array_equal(shade.values, mask)
        np.testing.assert_allclose(
            shade.colours[:, 3], self.sculpt.MASK_ALPHA * (1.0 - mask), atol=1e-7
        )
        np.testing.assert_array_equal(shade.colours[mask == 1.0, 3], 0.0)
        np.testing.assert_allclose(
            shade.colours[:, :3], np.broadcast_to(self.sculpt.MASK_TINT, (len(mask), 3))
        )
        # On the displayed mesh: its object-space positions through the output's matrix are
        # the output's evaluated (shown) positions.
        matrix = np.array(self.output().matrix_world, dtype=np.float64)
        world = shade.positions.astype(np.float64) @ matrix[:3, :3].T + matrix[:3, 3]
        np.testing.assert_allclose(world, t.evaluated_positions(self.output()), atol=1e-6)
        return shade, mask

    def test_off_by_default_and_no_draw_handler_in_the_background(self):
        settings = self.src().pointanim
        self.assertFalse(settings.show_mask)
        self.assertFalse(self.sculpt.mask_shown(bpy.context, self.src()))
        self.assertTrue(bpy.app.background)
        self.assertIsNone(self.sculpt.mask_draw_handle)
        self.assertEqual(self.sculpt.mask_draw_count, 0)

    def test_the_shade_is_the_painted_mask_on_the_displayed_mesh(self):
        self.assertTrue(np.all(self.mask() == 1.0))
        shade, _ = self.check_shade()
        self.assertTrue(np.all(shade.colours[:, 3] == 0.0))  # nothing masked: transparent
        version = shade.version
        self.paint()
        shade, mask = self.check_shade()
        self.assertGreater(shade.version, version)
        self.assertLess(mask.min(), 0.5)  # the stroke painted it
        self.assertTrue((mask == 1.0).any())
        self.assertGreater(shade.colours[:, 3].max(), 0.5 * self.sculpt.MASK_ALPHA)
        # Its triangles cover every polygon of the output (fans: corners - 2 each).
        mesh = self.output().data
        sizes = np.array([len(p.vertices) for p in mesh.polygons])
        self.assertEqual(len(shade.triangles), int((sizes - 2).sum()))
        polygon_vertices = set()
        for polygon in mesh.polygons:
            polygon_vertices.update(polygon.vertices)
        self.assertEqual(set(np.unique(shade.triangles)), polygon_vertices)
        first = mesh.polygons[0].vertices
        self.assertEqual(
            [list(tri) for tri in shade.triangles[: len(first) - 2]],
            [[first[0], first[i], first[i + 1]] for i in range(1, len(first) - 1)],
        )
        # Unmask (Ctrl) paints it back, undo brings the stroke's mask back: the shade follows.
        painted = mask
        self.paint(mode="INVERT")
        _, unmasked = self.check_shade()
        self.assertGreater(unmasked.min(), painted.min())
        bpy.ops.ed.undo()
        _, again = self.check_shade()
        np.testing.assert_array_equal(again, painted)
        # Another frame: the shade is on what the output shows there.
        bpy.context.scene.frame_set(40)
        self.check_shade()

    def test_it_shows_the_current_layer_mask(self):
        self.paint()
        painted = self.mask()
        bpy.ops.pointanim.stack_add(name="top")
        shade, mask = self.check_shade()
        self.assertTrue(np.all(mask == 1.0))
        self.assertTrue(np.all(shade.colours[:, 3] == 0.0))
        self.src().pointanim.stack_index = 0
        shade, mask = self.check_shade()
        np.testing.assert_array_equal(mask, painted)

    def test_it_follows_the_toggle_and_the_mask_tools(self):
        obj = self.src()
        settings = obj.pointanim
        settings.show_mask = True
        self.assertTrue(self.sculpt.mask_shown(bpy.context, obj))
        settings.show_mask = False
        self.assertFalse(self.sculpt.mask_shown(bpy.context, obj))
        # While the Point Animation tool is active with Mask or Unmask, as Sculpt Mode.
        with self.override():
            self.assertEqual(bpy.ops.wm.tool_set_by_id(name="pointanim.sculpt_tool"), {"FINISHED"})
            for tool, shown in (("move", False), ("mask", True), ("unmask", True)):
                self.brush.tool = tool
                self.assertEqual(self.sculpt.mask_shown(bpy.context, obj), shown, tool)
            # Only on the object the tool sculpts (the active one).
            bpy.context.view_layer.objects.active = None
            self.assertFalse(self.sculpt.mask_shown(bpy.context, obj))
            bpy.context.view_layer.objects.active = obj.pointanim.output
            self.assertTrue(self.sculpt.mask_shown(bpy.context, obj))
            bpy.ops.wm.tool_set_by_id(name="builtin.select_box")
            self.assertFalse(self.sculpt.mask_shown(bpy.context, obj))
        # The panel has the toggle.
        self.assertIn("show_mask", settings.bl_rna.properties)

    def test_colours_and_fans(self):
        colours = self.sculpt.mask_colours(np.array([0.0, 0.5, 1.0, 1.5, -1.0], np.float32))
        alpha = self.sculpt.MASK_ALPHA
        np.testing.assert_allclose(colours[:, 3], [alpha, alpha / 2, 0.0, 0.0, alpha])
        fans = self.sculpt.fan_triangles([3, 5], [7, 8, 9, 0, 1, 2, 3, 4])
        self.assertEqual(fans.tolist(), [[7, 8, 9], [0, 1, 2], [0, 2, 3], [0, 3, 4]])


t.run()
