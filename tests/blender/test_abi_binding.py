# SPDX-License-Identifier: MIT
"""The ctypes binding (hosts/blender/pointanim/abi.py) against the C header and the plugin:
every prototype of pointanim.h is bound with the same argument count and kinds, and a few
calls give hand-computed results through the binding."""

import ctypes
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pa_blender_test as t  # noqa: E402

sys.path.insert(0, t.ADDON_FOLDER)
from pointanim import abi  # noqa: E402  (the add-on's package, without Blender registration)

HEADER = os.path.join(t.OPTIONS.source, "include", "pointanim", "pointanim.h")


def header_prototypes():
    """{name: (return kind, [argument kinds])} of every PA_API function in the header."""
    with open(HEADER, encoding="utf-8") as file:
        text = file.read()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    result = {}
    for match in re.finditer(r"PA_API\s+([^;{]*?)\b(pa_\w+)\s*\(([^)]*)\)\s*;", text, flags=re.S):
        returns, name, arguments = match.group(1).strip(), match.group(2), match.group(3)
        arguments = [a.strip() for a in arguments.split(",")]
        if arguments == ["void"]:
            arguments = []
        result[name] = (kind(returns), [kind(a) for a in arguments])
    return result


def kind(declaration):
    """A coarse type class of a C declaration, enough to catch a wrong binding."""
    d = " ".join(declaration.split())
    if d == "void":
        return "void"
    if "char*" in d.replace(" *", "*") and d.count("*") == 1:  # not char** nor char* const*
        return "string"
    if "*" in d or "[" in d:
        return "pointer"
    for name, result in (
        ("double", "double"),
        ("float", "float"),
        ("int32_t", "int"),
        ("uint32_t", "int"),
        ("size_t", "int"),
        ("pa_status", "int"),
        ("pa_interpolation", "int"),
        ("pa_tool", "int"),
        ("pa_falloff", "int"),
        ("pa_mirror", "int"),
        ("int", "int"),
    ):
        if re.search(rf"\b{name}\b", d):
            return result
    raise AssertionError(f"unknown C type in '{declaration}'")


def ctypes_kind(ctype):
    if ctype is None:
        return "void"
    if ctype is ctypes.c_char_p:
        return "string"
    if ctype is ctypes.c_double:
        return "double"
    if ctype is ctypes.c_float:
        return "float"
    if ctype in (ctypes.c_int, ctypes.c_int32, ctypes.c_uint32, ctypes.c_size_t):
        return "int"
    return "pointer"


class BindingMatchesHeader(t.unittest.TestCase):
    def test_every_header_function_is_bound_alike(self):
        declared = header_prototypes()
        self.assertGreaterEqual(len(declared), 40, "the header parser found too few functions")
        # Every header function is bound; the binding may also know OPTIONAL entry points that
        # this header does not declare yet (the add-on loads plugins without them).
        self.assertEqual(sorted(set(declared) - set(abi.PROTOTYPES)), [])
        self.assertEqual(sorted(set(abi.PROTOTYPES) - set(declared) - abi.OPTIONAL), [])
        for name, (returns, arguments) in declared.items():
            restype, argtypes = abi.PROTOTYPES[name]
            self.assertEqual(ctypes_kind(restype), returns, f"{name}: return type")
            self.assertEqual([ctypes_kind(a) for a in argtypes], arguments, f"{name}: arguments")

    def test_enum_values_match_header(self):
        with open(HEADER, encoding="utf-8") as file:
            text = file.read()
        names = {
            "PA_INTERPOLATION_STEP": abi.INTERPOLATIONS["step"],
            "PA_INTERPOLATION_LINEAR": abi.INTERPOLATIONS["linear"],
            "PA_INTERPOLATION_CATMULL_ROM": abi.INTERPOLATIONS["catmull-rom"],
            "PA_TOOL_MOVE": abi.TOOLS["move"],
            "PA_TOOL_SMOOTH": abi.TOOLS["smooth"],
            "PA_TOOL_INFLATE": abi.TOOLS["inflate"],
            "PA_TOOL_ERASE": abi.TOOLS["erase"],
            "PA_TOOL_MASK": abi.TOOLS["mask"],
            "PA_TOOL_UNMASK": abi.TOOLS["unmask"],
            "PA_FALLOFF_SMOOTH": abi.FALLOFFS["smooth"],
            "PA_FALLOFF_LINEAR": abi.FALLOFFS["linear"],
            "PA_FALLOFF_CONSTANT": abi.FALLOFFS["constant"],
            "PA_FALLOFF_SPHERE": abi.FALLOFFS["sphere"],
            "PA_ERROR_NOT_FOUND": abi.ERROR_NOT_FOUND,
            "PA_ERROR_INACTIVE_LAYER": abi.ERROR_INACTIVE_LAYER,
            "PA_ABI_VERSION": abi.ABI_VERSION,
        }
        for name, value in names.items():
            match = re.search(rf"\b{name}\s*=?\s*(\d+)", text)
            self.assertIsNotNone(match, name)
            self.assertEqual(int(match.group(1)), value, name)

    def test_surface_point_layout(self):
        # uint32 triangle, float u, v, float position[3], uint32 nearest_vertex, float distance
        self.assertEqual(ctypes.sizeof(abi.SurfacePoint), 4 * 8)
        # five uint32, padding to 8, two doubles
        self.assertEqual(ctypes.sizeof(abi.TransferReport), 24 + 16)
        self.assertEqual(abi.TransferReport.tolerance.offset, 24)


def quad_grid(n):
    """An n x n grid of unit quads in the glTF xz plane (y = 0): vertices, sizes, corners."""
    xs, zs = np.meshgrid(np.arange(n + 1, dtype=np.float32), np.arange(n + 1, dtype=np.float32))
    vertices = np.stack([xs.ravel(), np.zeros(xs.size, np.float32), zs.ravel()], axis=1)
    corners = []
    for row in range(n):
        for column in range(n):
            a = row * (n + 1) + column
            corners += [a, a + n + 1, a + n + 2, a + 1]  # normal +y
    return vertices, np.full(n * n, 4, np.uint32), np.array(corners, np.uint32)


class BindingCallsThePlugin(t.unittest.TestCase):
    def setUp(self):
        self.lib = abi.load(t.OPTIONS.plugin)
        self.rest, self.sizes, self.corners = quad_grid(4)
        self.layer = abi.Layer(self.lib, len(self.rest), self.sizes, self.corners)
        self.layer.bind(self.rest)

    def tearDown(self):
        self.layer.close()

    def test_version(self):
        self.assertRegex(self.lib.version(), r"^\d+\.\d+\.\d+$")

    def test_no_keys_shows_the_skinned_mesh(self):
        skinned = self.rest + np.float32([0.5, 1.0, -2.0])
        np.testing.assert_array_equal(self.layer.evaluate(3.5, skinned), skinned)

    def test_set_displayed_is_exact_at_its_key_and_held_outside(self):
        skinned = self.rest.copy()
        target = skinned[[7, 12]] + np.float32([[0.0, 0.3, 0.0], [0.1, 0.0, 0.2]])
        self.layer.set_displayed(10, skinned, [7, 12], target)
        self.assertEqual(self.layer.keys(), [(10, 2)])
        at_key = self.layer.evaluate(10, skinned)
        np.testing.assert_allclose(at_key[[7, 12]], target, atol=1e-6)
        untouched = np.setdiff1d(np.arange(len(skinned)), [7, 12])
        np.testing.assert_array_equal(at_key[untouched], skinned[untouched])
        # One key: held before and after it (click-session-v1, keys and interpolation).
        np.testing.assert_allclose(self.layer.evaluate(-4, skinned), at_key, atol=1e-6)

    def test_linear_interpolation_halfway(self):
        skinned = self.rest.copy()
        self.layer.set_interpolation("linear")
        self.assertEqual(self.layer.interpolation(), "linear")
        self.layer.set_displayed(0, skinned, [5], skinned[[5]] + np.float32([0, 0.2, 0]))
        self.layer.set_displayed(10, skinned, [5], skinned[[5]] + np.float32([0, 0.6, 0]))
        halfway = self.layer.evaluate(5, skinned)
        # Flat grid, same frames at every frame: offsets are along the normal (+y) only.
        np.testing.assert_allclose(halfway[5], skinned[5] + [0, 0.4, 0], atol=1e-6)

    def test_errors_carry_the_plugin_message(self):
        with self.assertRaises(abi.PluginError) as caught:
            self.layer.delete_key(99)
        self.assertEqual(caught.exception.status, abi.ERROR_NOT_FOUND)
        self.assertIn("pa_layer_delete_key failed (PA_ERROR_NOT_FOUND)", str(caught.exception))
        with self.assertRaises(abi.PluginError):
            abi.Layer(self.lib, 3, [3], [0, 1, 7])  # corner index past the vertex count

    def test_save_and_load_memory_round_trip(self):
        skinned = self.rest.copy()
        self.layer.set_displayed(4, skinned, [3], skinned[[3]] + np.float32([0, 0.5, 0]))
        data = self.layer.save_memory()
        other = abi.Layer(self.lib, len(self.rest), self.sizes, self.corners)
        other.bind(self.rest)
        other.load_memory(data)
        self.assertEqual(other.keys(), [(4, 1)])
        np.testing.assert_array_equal(other.evaluate(4, skinned), self.layer.evaluate(4, skinned))
        other.close()

    def test_pose_layer_through_the_binding(self):
        skinned = self.rest.copy()
        self.layer.stack_add("corrective")
        self.layer.stack_set_drivers(1, ["forearm", "upper"])
        self.assertEqual(self.layer.stack_drivers(1), ["forearm", "upper"])
        self.assertEqual(self.layer.stack_drivers(0), [])
        self.assertEqual(self.layer.stack_pose_radius(1), 0.5)
        self.layer.stack_set_pose_radius(1, 0.8)
        self.assertEqual(self.layer.stack_pose_radius(1), 0.8)
        self.assertEqual(self.layer.pose_size(), 2)
        h = np.float32(np.sqrt(0.5))
        bent = [[0, 0, h, h], [0, 0, 0, 1]]
        with self.assertRaises(abi.PluginError):
            self.layer.evaluate(0, skinned)  # no pose given yet
        self.layer.set_pose(bent)
        target = skinned[[7]] + np.float32([0, 0.3, 0])
        self.layer.set_displayed(12, skinned, [7], target)
        np.testing.assert_allclose(self.layer.evaluate(99, skinned)[7], target[0], atol=1e-6)
        np.testing.assert_array_equal(self.layer.key_pose(0), np.float32(bent))
        self.layer.set_pose([[0, 0, 0, 1], [0, 0, 0, 1]])  # at rest: nothing shows
        np.testing.assert_allclose(self.layer.evaluate(12, skinned), skinned, atol=1e-6)
        with self.assertRaises(abi.PluginError):
            self.layer.set_pose([[0, 0, 0, 2], [0, 0, 0, 1]])

    def test_transfer_onto_the_same_mesh_keeps_the_layer(self):
        if not self.lib.has("pa_layer_transfer"):
            self.skipTest("this plugin build has no pa_layer_transfer yet")
        skinned = self.rest.copy()
        self.layer.set_displayed(6, skinned, [7], skinned[[7]] + np.float32([0, 0.25, 0]))
        target = abi.Layer(self.lib, len(self.rest), self.sizes, self.corners)
        target.bind(self.rest)
        report, unmatched = target.transfer_from(self.layer, self.rest, self.rest)
        self.assertEqual((report.vertex_count, report.matched, report.keys), (25, 25, 1))
        self.assertEqual(len(unmatched), 0)
        self.assertAlmostEqual(report.max_distance, 0.0, places=6)
        np.testing.assert_allclose(
            target.evaluate(6, skinned), self.layer.evaluate(6, skinned), atol=1e-6
        )
        target.close()

    def test_picker_ray_matches_the_spec(self):
        picker = abi.Picker(self.lib, len(self.rest), self.sizes, self.corners)
        picker.set_camera([2, 5, 2], [2, 0, 2], [0, 0, -1], 90.0, 200, 100)
        # Pixel (200, 0) is the top-right corner: sx = t * aspect = 2, sy = t = 1.
        # f = (0,-1,0); r = f x up = (1,0,0); u = r x f = (0,0,-1).
        direction = np.array(picker.ray(200, 0))
        expected = np.array([2.0, -1.0, -1.0]) / np.sqrt(6.0)
        np.testing.assert_allclose(direction, expected, atol=1e-12)
        picker.set_mesh(self.rest, self.rest)
        point = picker.pick(100, 50)  # the centre ray hits (2, 0, 2), vertex 12
        self.assertIsNotNone(point)
        np.testing.assert_allclose(list(point.position), [2, 0, 2], atol=1e-5)
        self.assertEqual(point.nearest_vertex, 12)
        self.assertAlmostEqual(point.distance, 5.0, places=5)
        self.assertIsNone(picker.pick(0, 0))  # the corner ray passes beside the grid
        picker.close()


t.run()
