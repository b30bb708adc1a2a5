# SPDX-License-Identifier: MIT
"""Editing the mesh under a layer: a topology change stops the layer with a message that
points to Transfer Layer, which maps the keys onto the edited mesh (pa_layer_transfer); the
output takes the new topology, and vertices far from the edit show what they showed before.
Moving rest vertices without changing the topology rebinds the layer."""

import os
import sys

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

FRAME = 48


def edit_mesh(obj, change):
    """Applies change(bm) to the object's mesh as a user does: the source shown, Edit Mode,
    the change, back to Object Mode."""
    obj.hide_set(False)
    for other in bpy.context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    bpy.context.view_layer.update()  # shown: the add-on lets Blender evaluate it again
    bpy.ops.object.mode_set(mode="EDIT")
    bm = bmesh.from_edit_mesh(obj.data)
    change(bm)
    bmesh.update_edit_mesh(obj.data)
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.context.view_layer.update()


class Transfer(t.unittest.TestCase):
    def setUp(self):
        self.addon, self.source = t.layered_scene(session=t.ARM_SESSION)
        self.name = self.source.name
        bpy.context.scene.frame_set(FRAME)
        self.before = t.evaluated_positions(self.source.pointanim.output)

    def shown(self):
        bpy.context.scene.frame_set(FRAME - 1)
        bpy.context.scene.frame_set(FRAME)
        return t.evaluated_positions(bpy.data.objects[self.name].pointanim.output)

    def test_topology_change_then_transfer(self):
        rest = np.array([v.co for v in self.source.data.vertices])

        # Subdivide the faces around the elbow (x near 1, glTF x = Blender x), where the elbow
        # fix moves the mesh at frame 48.
        def subdivide(bm):
            edges = [e for e in bm.edges if all(abs(v.co.x - 1.0) < 0.15 for v in e.verts)]
            bmesh.ops.subdivide_edges(bm, edges=edges, cuts=1, use_grid_fill=True)

        edit_mesh(self.source, subdivide)
        new_count = len(self.source.data.vertices)
        self.assertGreater(new_count, 986)
        self.assertTrue(self.addon.layers.topology_changed(self.source))
        bpy.context.scene.frame_set(10)
        self.assertIn("Transfer Layer", self.addon.layers.error_of(self.source))
        with self.assertRaises(RuntimeError) as caught:
            bpy.ops.pointanim.delete_key(frame=12)
        self.assertIn("changed topology", str(caught.exception))

        self.assertEqual(bpy.ops.pointanim.transfer_layer(), {"FINISHED"})
        source = bpy.data.objects[self.name]
        state = self.addon.layers.runtime(source)
        self.assertEqual(state.vertex_count, new_count)
        self.assertEqual([f for f, _ in state.layer.keys()], [12, 48])
        self.assertFalse(self.addon.layers.topology_changed(source))
        self.assertEqual(len(source.pointanim.rest_mesh.vertices), new_count)
        self.assertEqual(self.addon.layers.error_of(source), "")
        # The new output mesh, like the first, carries no copy of the skin's vertex groups.
        output = source.pointanim.output
        self.assertEqual(len(output.data.vertices), new_count)
        self.assertEqual(len(output.vertex_groups), 0)
        self.assertGreater(len(source.vertex_groups), 0)
        after = self.shown()
        self.assertEqual(len(after), new_count)
        # bmesh keeps the old vertices first, in order. Away from the edit (beyond the reach of
        # the frames' relaxing) the old vertices show exactly what they showed before.
        far = np.flatnonzero(np.abs(rest[:, 0] - 1.0) > 0.5)
        np.testing.assert_allclose(after[far], self.before[far], atol=1e-5)
        # The new vertices took interpolated offsets: the layer moves them off the skinned mesh.
        skinned = t.skinned_positions(source)
        self.assertGreater(np.linalg.norm(after[986:] - skinned[986:], axis=1).max(), 0.01)

    def test_every_layer_of_the_stack_is_transferred(self):
        """pa_layer_transfer maps the current layer: the add-on maps each layer in turn, with
        its name, weight keys and flags; a mask (per old vertex) is reset, with a warning."""
        bpy.ops.pointanim.stack_add(name="fix")
        bpy.ops.pointanim.key_weight(frame=0, value=0.5)
        state = self.addon.layers.runtime(self.source)
        state.layer.set_mask(np.full(state.vertex_count, 0.5, np.float32))
        self.addon.layers.commit(self.source, state)
        bpy.ops.pointanim.stack_add(name="muted")
        self.source.pointanim.stack[2].mute = True
        self.source.pointanim.stack_index = 1
        bpy.context.scene.frame_set(FRAME)
        before = t.evaluated_positions(self.source.pointanim.output)

        def subdivide(bm):
            edges = [e for e in bm.edges if all(abs(v.co.x - 1.0) < 0.15 for v in e.verts)]
            bmesh.ops.subdivide_edges(bm, edges=edges, cuts=1, use_grid_fill=True)

        rest = np.array([v.co for v in self.source.data.vertices])
        edit_mesh(self.source, subdivide)
        self.assertEqual(bpy.ops.pointanim.transfer_layer(), {"FINISHED"})
        source = bpy.data.objects[self.name]
        layer = self.addon.layers.runtime(source).layer
        self.assertEqual(layer.stack_names(), ["Layer 1", "fix", "muted"])
        self.assertEqual([item.name for item in source.pointanim.stack], layer.stack_names())
        self.assertEqual(layer.stack_current(), 1)
        self.assertEqual(layer.weight_keys(), [(0, 0.5)])
        self.assertTrue(np.all(layer.mask() == 1.0))
        self.assertEqual([layer.stack_flags(i)[0] for i in range(3)], [False, False, True])
        layer.stack_select(0)
        self.assertEqual([f for f, _ in layer.keys()], [12, 48])
        layer.stack_select(1)
        far = np.flatnonzero(np.abs(rest[:, 0] - 1.0) > 0.5)
        np.testing.assert_allclose(self.shown()[far], before[far], atol=1e-5)

    def test_moving_rest_vertices_rebinds(self):
        def lift(bm):
            for v in bm.verts:
                if v.co.x < 0.2:
                    v.co.z += 0.05

        edit_mesh(self.source, lift)
        self.assertFalse(self.addon.layers.topology_changed(self.source))
        source = bpy.data.objects[self.name]
        np.testing.assert_array_equal(
            self.addon.geometry.vertex_positions(source.pointanim.rest_mesh),
            self.addon.geometry.vertex_positions(source.data),
        )
        after = self.shown()
        self.assertEqual([f for f, _ in self.addon.layers.runtime(source).layer.keys()], [12, 48])
        moved = np.abs(after - self.before).max(axis=1)
        self.assertGreater(moved.max(), 0.04)  # the lifted shoulder shows lifted
        # The rebound layer is the layer a reload (which binds the current rest) gives.
        self.addon.layers.drop_all()
        np.testing.assert_array_equal(self.shown(), after)

    def test_transfer_without_a_topology_change_is_refused(self):
        with self.assertRaises(RuntimeError) as caught:
            bpy.ops.pointanim.transfer_layer()
        self.assertIn("nothing to transfer", str(caught.exception))


t.run()
