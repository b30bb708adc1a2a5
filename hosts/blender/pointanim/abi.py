# SPDX-License-Identifier: MIT
"""ctypes binding of the plugin's C ABI (include/pointanim/pointanim.h).

This module is the add-on's only way into libpointanim.so: the same entry points the
reference host calls after dlopen. It knows nothing of Blender, so the test suite can check
it against the header. Every call that returns a pa_status is checked; a failure raises
PluginError with the message of the handle (pa_layer_last_error / pa_picker_last_error) or of
the thread (pa_last_error).
"""

import ctypes
import os

import numpy as np

ABI_VERSION = 7

# pa_status
OK = 0
STATUS_NAMES = {
    0: "PA_OK",
    1: "PA_ERROR_INVALID_ARGUMENT",
    2: "PA_ERROR_NOT_BOUND",
    3: "PA_ERROR_NOT_FOUND",
    4: "PA_ERROR_TOPOLOGY_MISMATCH",
    5: "PA_ERROR_PARSE",
    6: "PA_ERROR_IO",
    7: "PA_ERROR_STATE",
    8: "PA_ERROR_OUT_OF_MEMORY",
    9: "PA_ERROR_INTERNAL",
    10: "PA_ERROR_INACTIVE_LAYER",
}
ERROR_NOT_FOUND = 3
ERROR_INACTIVE_LAYER = 10

# pa_interpolation; the names are those of click-session-v1.
INTERPOLATIONS = {"step": 0, "linear": 1, "catmull-rom": 2}
# pa_tool
TOOLS = {"move": 0, "smooth": 1, "inflate": 2, "erase": 3, "mask": 4, "unmask": 5}
# The tools that paint the current layer's mask (no key is made, the mesh does not move).
MASK_TOOLS = ("mask", "unmask")
# pa_falloff
FALLOFFS = {"smooth": 0, "linear": 1, "constant": 2, "sphere": 3}
# A tool event's "mirror" (pa_mirror; absent: 0, none): the plane of the plugin's rest positions.
MIRRORS = {"x": 1, "y": 2, "z": 3}


class PluginError(RuntimeError):
    """A failed plugin call, or a plugin that cannot be loaded."""

    def __init__(self, message, status=None):
        super().__init__(message)
        self.status = status


class SurfacePoint(ctypes.Structure):
    """pa_surface_point."""

    _fields_ = [
        ("triangle", ctypes.c_uint32),
        ("u", ctypes.c_float),
        ("v", ctypes.c_float),
        ("position", ctypes.c_float * 3),
        ("nearest_vertex", ctypes.c_uint32),
        ("distance", ctypes.c_float),
    ]


class TransferReport(ctypes.Structure):
    """pa_transfer_report."""

    _fields_ = [
        ("vertex_count", ctypes.c_uint32),
        ("matched", ctypes.c_uint32),
        ("unmatched", ctypes.c_uint32),
        ("keys", ctypes.c_uint32),
        ("degenerate_triangles", ctypes.c_uint32),
        ("tolerance", ctypes.c_double),
        ("max_distance", ctypes.c_double),
    ]


class ExportOptions(ctypes.Structure):
    """pa_export_options."""

    _fields_ = [
        ("fps", ctypes.c_double),
        ("tolerance", ctypes.c_double),
        ("animation_count", ctypes.c_uint32),
        ("animations", ctypes.POINTER(ctypes.c_uint32)),
        ("vertex_map_count", ctypes.c_uint32),
        ("layer_vertex_of", ctypes.POINTER(ctypes.c_uint32)),
    ]


class ExportReport(ctypes.Structure):
    """pa_export_report."""

    _fields_ = [
        ("existing_targets", ctypes.c_uint32),
        ("key_targets", ctypes.c_uint32),
        ("residual_targets", ctypes.c_uint32),
        ("negated_copies", ctypes.c_uint32),
        ("sparse_targets", ctypes.c_uint32),
        ("clips", ctypes.c_uint32),
        ("frames", ctypes.c_uint32),
        ("support_vertices", ctypes.c_uint32),
        ("singular_vertices", ctypes.c_uint32),
        ("singular_samples", ctypes.c_uint32),
        ("step_weights", ctypes.c_int32),
        ("size", ctypes.c_double),
        ("tolerance", ctypes.c_double),
        ("key_frame_tolerance", ctypes.c_double),
        ("max_error", ctypes.c_double),
        ("worst_animation", ctypes.c_uint32),
        ("worst_frame", ctypes.c_int32),
        ("worst_vertex", ctypes.c_uint32),
        ("max_regular_error", ctypes.c_double),
        ("max_key_frame_error", ctypes.c_double),
        ("file_bytes", ctypes.c_uint64),
        ("notes", ctypes.c_char_p),
    ]


_status = ctypes.c_int
_u32 = ctypes.c_uint32
_i32 = ctypes.c_int32
_f32 = ctypes.c_float
_f64 = ctypes.c_double
_vp = ctypes.c_void_p
_pf32 = ctypes.POINTER(ctypes.c_float)
_pf64 = ctypes.POINTER(ctypes.c_double)
_pu32 = ctypes.POINTER(ctypes.c_uint32)
_pu64 = ctypes.POINTER(ctypes.c_uint64)
_pi32 = ctypes.POINTER(ctypes.c_int32)
_pint = ctypes.POINTER(ctypes.c_int)
_pvp = ctypes.POINTER(ctypes.c_void_p)
_ppoint = ctypes.POINTER(SurfacePoint)

# name: (restype, argtypes), in the order of pointanim.h. tests/blender/test_abi_binding.py
# compares this table with the header's prototypes, so it cannot drift silently.
PROTOTYPES = {
    "pa_abi_version": (_u32, []),
    "pa_version_string": (ctypes.c_char_p, []),
    "pa_last_error": (ctypes.c_char_p, []),
    "pa_free": (None, [_vp]),
    "pa_set_thread_count": (_status, [_u32]),
    "pa_thread_count": (_u32, []),
    "pa_skin_linear": (_status, [_u32, _pf32, _u32, _pu32, _pf32, _u32, _pf32, _pf32, _pf32]),
    "pa_transform_points": (_status, [_u32, _pf32, _pf32, _pf32]),
    "pa_layer_create": (_status, [_u32, _pu32, _u32, _pu32, _pvp]),
    "pa_layer_destroy": (None, [_vp]),
    "pa_layer_last_error": (ctypes.c_char_p, [_vp]),
    "pa_layer_vertex_count": (_status, [_vp, _pu32]),
    "pa_layer_bind": (_status, [_vp, _pf32]),
    "pa_layer_set_weld_keys": (_status, [_vp, _pu64]),
    "pa_layer_set_skin_hint": (_status, [_vp, _u32, _pu32, _pf32]),
    "pa_layer_set_mirror": (_status, [_vp, ctypes.c_int]),
    "pa_layer_welded_count": (_status, [_vp, _pu32]),
    "pa_layer_fallback_count": (_status, [_vp, _pu32]),
    "pa_layer_memory": (_status, [_vp, _pu64, _pu64, _pu64, _pu64]),
    "pa_layer_set_relax": (_status, [_vp, _u32, _f32]),
    "pa_layer_get_relax": (_status, [_vp, _pu32, _pf32]),
    "pa_layer_set_interpolation": (_status, [_vp, ctypes.c_int]),
    "pa_layer_get_interpolation": (_status, [_vp, _pint]),
    "pa_layer_evaluate": (_status, [_vp, _f64, _pf32, _pf32]),
    "pa_layer_evaluate_without_current": (_status, [_vp, _f64, _pf32, _pf32]),
    "pa_layer_frames": (_status, [_vp, _pf32, _pf32]),
    "pa_layer_set_displayed": (_status, [_vp, _i32, _pf32, _u32, _pu32, _pf32]),
    "pa_layer_key_count": (_status, [_vp, _pu32]),
    "pa_layer_key_info": (_status, [_vp, _u32, _pi32, _pu32]),
    "pa_layer_delete_key": (_status, [_vp, _i32]),
    "pa_layer_undo": (_status, [_vp]),
    "pa_layer_redo": (_status, [_vp]),
    "pa_layer_save_file": (_status, [_vp, ctypes.c_char_p]),
    "pa_layer_load_file": (_status, [_vp, ctypes.c_char_p]),
    "pa_layer_save_memory": (
        _status,
        [_vp, ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_size_t)],
    ),
    "pa_layer_load_memory": (_status, [_vp, ctypes.c_char_p, ctypes.c_size_t]),
    "pa_layer_stack_count": (_status, [_vp, _pu32]),
    "pa_layer_stack_add": (_status, [_vp, ctypes.c_char_p, _pu32]),
    "pa_layer_stack_find": (_status, [_vp, ctypes.c_char_p, _pu32]),
    "pa_layer_stack_select": (_status, [_vp, _u32]),
    "pa_layer_stack_current": (_status, [_vp, _pu32]),
    "pa_layer_stack_name": (_status, [_vp, _u32, ctypes.POINTER(ctypes.c_char_p)]),
    "pa_layer_stack_rename": (_status, [_vp, _u32, ctypes.c_char_p]),
    "pa_layer_stack_remove": (_status, [_vp, _u32]),
    "pa_layer_stack_move": (_status, [_vp, _u32, _u32]),
    "pa_layer_stack_set_mute": (_status, [_vp, _u32, ctypes.c_int]),
    "pa_layer_stack_set_solo": (_status, [_vp, _u32, ctypes.c_int]),
    "pa_layer_stack_flags": (_status, [_vp, _u32, _pint, _pint, _pint]),
    "pa_layer_stack_info": (_status, [_vp, _u32, _pu32, _pu32, _pu32]),
    "pa_layer_stack_set_drivers": (_status, [_vp, _u32, ctypes.POINTER(ctypes.c_char_p), _u32]),
    "pa_layer_stack_driver_count": (_status, [_vp, _u32, _pu32]),
    "pa_layer_stack_driver_name": (_status, [_vp, _u32, _u32, ctypes.POINTER(ctypes.c_char_p)]),
    "pa_layer_stack_set_pose_radius": (_status, [_vp, _u32, ctypes.c_double]),
    "pa_layer_stack_pose_radius": (_status, [_vp, _u32, _pf64]),
    "pa_layer_pose_size": (_status, [_vp, _pu32]),
    "pa_layer_set_pose": (_status, [_vp, _pf32, _u32]),
    "pa_layer_key_pose": (_status, [_vp, _u32, _pf32]),
    "pa_layer_set_weight_key": (_status, [_vp, _i32, _f64]),
    "pa_layer_delete_weight_key": (_status, [_vp, _i32]),
    "pa_layer_weight_key_count": (_status, [_vp, _pu32]),
    "pa_layer_weight_key_info": (_status, [_vp, _u32, _pi32, _pf64]),
    "pa_layer_weight_at": (_status, [_vp, _f64, _pf64]),
    "pa_layer_set_mask": (_status, [_vp, _pf32]),
    "pa_layer_get_mask": (_status, [_vp, _pf32]),
    "pa_layer_transfer": (
        _status,
        [_vp, _pf32, _vp, _pf32, _f64, ctypes.POINTER(TransferReport), _pu32],
    ),
    "pa_export_gltf": (
        _status,
        [
            _vp,
            ctypes.c_char_p,
            ctypes.c_char_p,
            ctypes.POINTER(ExportOptions),
            ctypes.POINTER(ExportReport),
        ],
    ),
    "pa_picker_create": (_status, [_u32, _pu32, _u32, _pu32, _pvp]),
    "pa_picker_destroy": (None, [_vp]),
    "pa_picker_last_error": (ctypes.c_char_p, [_vp]),
    "pa_picker_set_mesh": (_status, [_vp, _pf32, _pf32]),
    "pa_picker_set_camera": (_status, [_vp, _pf64, _pf64, _pf64, _f64, _u32, _u32]),
    "pa_picker_set_ortho_camera": (_status, [_vp, _pf64, _pf64, _pf64, _f64, _u32, _u32]),
    "pa_picker_ray": (_status, [_vp, _f64, _f64, _pf64]),
    "pa_picker_ray_origin": (_status, [_vp, _f64, _f64, _pf64]),
    "pa_picker_pick": (_status, [_vp, _f64, _f64, _pint, _ppoint]),
    "pa_picker_set_brush": (_status, [_vp, ctypes.c_int, _f64, _f64, ctypes.c_int]),
    "pa_picker_press": (_status, [_vp, _f64, _f64, _pint, _ppoint]),
    "pa_picker_drag": (_status, [_vp, _f64, _f64]),
    "pa_picker_release": (_status, [_vp, _f64, _f64]),
    "pa_picker_result_count": (_status, [_vp, _pu32]),
    "pa_picker_result_get": (_status, [_vp, _pu32, _pf32]),
    "pa_picker_result_weights": (_status, [_vp, _pf32]),
    "pa_layer_apply_stroke": (_status, [_vp, _vp, _i32, _pf32]),
}


# Entry points added to the ABI after the add-on's first release: a plugin without them still
# loads (Library.has tells), and calling one raises PluginError.
OPTIONAL = frozenset(
    {
        "pa_layer_transfer",
        "pa_set_thread_count",
        "pa_thread_count",
        "pa_layer_memory",
        "pa_export_gltf",
    }
)


def _absent(path, name):
    def call(*args):
        raise PluginError(f"the plugin '{path}' is older than this add-on: it has no {name}")

    return call


def _text(raw):
    return raw.decode("utf-8", "replace") if raw else ""


def _f32_ptr(array):
    return array.ctypes.data_as(_pf32)


def _u32_ptr(array):
    return array.ctypes.data_as(_pu32)


def positions(array, vertex_count, what):
    """A C-contiguous float32 (vertex_count, 3) array, or PluginError naming `what`."""
    result = np.ascontiguousarray(array, dtype=np.float32)
    if result.size != 3 * vertex_count:
        raise PluginError(
            f"{what}: {result.size // 3} positions given, the mesh has {vertex_count} vertices"
        )
    return result.reshape(vertex_count, 3)


class Library:
    """A loaded libpointanim.so with its prototypes set."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        if not os.path.isfile(self.path):
            raise PluginError(f"the plugin library '{self.path}' does not exist")
        try:
            self._dll = ctypes.CDLL(self.path)
        except OSError as error:
            raise PluginError(f"the plugin library '{self.path}' cannot be loaded: {error}")
        missing = [
            name for name in PROTOTYPES if name not in OPTIONAL and not hasattr(self._dll, name)
        ]
        if missing:
            listed = ", ".join(missing[:3]) + (
                f" and {len(missing) - 3} more" if len(missing) > 3 else ""
            )
            raise PluginError(f"'{self.path}' is not a Point Animation plugin: it lacks {listed}")
        for name, (restype, argtypes) in PROTOTYPES.items():
            if not hasattr(self._dll, name):
                setattr(self, name, _absent(self.path, name))
                continue
            function = getattr(self._dll, name)
            function.restype = restype
            function.argtypes = argtypes
            setattr(self, name, function)
        version = self.pa_abi_version()
        if version != ABI_VERSION:
            raise PluginError(
                f"'{self.path}' implements ABI version {version}; this add-on needs {ABI_VERSION}"
            )

    def has(self, name):
        """Whether the loaded plugin exports the entry point `name` (see OPTIONAL)."""
        return hasattr(self._dll, name)

    def version(self):
        return _text(self.pa_version_string())

    def skin_linear(self, rest, joints, weights, matrices, base, out):
        """Linear blend skinning into `out` ((n, 3) float32): rest (n, 3) float32, joints and
        weights (n, k) uint32 and float32, matrices (joint count, 3, 4) and base (3, 4) float32
        (pa_skin_linear: weighted mean of the joints' maps, base where the weights add up to at
        most 1e-4)."""
        count = rest.shape[0]
        influences = joints.shape[1] if joints.ndim == 2 else 0
        if out.shape != (count, 3) or out.dtype != np.float32 or not out.flags.c_contiguous:
            raise PluginError("pa_skin_linear: out must be a contiguous (n, 3) float32 array")
        rest = np.ascontiguousarray(rest, dtype=np.float32)
        joints = np.ascontiguousarray(joints, dtype=np.uint32)
        weights = np.ascontiguousarray(weights, dtype=np.float32)
        matrices = np.ascontiguousarray(matrices, dtype=np.float32)
        base = np.ascontiguousarray(base, dtype=np.float32)
        self.check(
            self.pa_skin_linear(
                count,
                _f32_ptr(rest),
                influences,
                _u32_ptr(joints),
                _f32_ptr(weights),
                matrices.shape[0],
                _f32_ptr(matrices),
                _f32_ptr(base),
                _f32_ptr(out),
            ),
            "pa_skin_linear",
        )
        return out

    def transform_points(self, points, matrix, out):
        """out = matrix (points, 1) for (n, 3) float32 points and a 3x4 (or 4x4: its top rows)
        affine map, in double, into `out` ((n, 3) float32, contiguous; may be `points`)
        (pa_transform_points: numpy's own float32 matmul costs 0.8 ms per 100k points here)."""
        if out.shape != points.shape or out.dtype != np.float32 or not out.flags.c_contiguous:
            raise PluginError("pa_transform_points: out must be a contiguous (n, 3) float32 array")
        if points.ndim != 2 or points.shape[1] != 3:
            raise PluginError("pa_transform_points: points must be an (n, 3) array")
        points = np.ascontiguousarray(points, dtype=np.float32)
        affine = np.ascontiguousarray(np.asarray(matrix)[:3, :4], dtype=np.float32)
        self.check(
            self.pa_transform_points(
                points.shape[0], _f32_ptr(points), _f32_ptr(affine), _f32_ptr(out)
            ),
            "pa_transform_points",
        )
        return out

    def check(self, status, what, message_source=None):
        """Raises PluginError for a failed call; message_source gives the handle's message."""
        if status == OK:
            return
        message = message_source() if message_source is not None else _text(self.pa_last_error())
        name = STATUS_NAMES.get(status, f"status {status}")
        raise PluginError(f"{what} failed ({name}): {message or 'no message'}", status)


class _Handle:
    """Shared parts of Layer and Picker: creation on a mesh topology (pa_layer_create and
    pa_picker_create take the same arguments), the pointer, destruction and error messages."""

    _create_name = ""
    _destroy_name = ""
    _error_name = ""

    def __init__(self, library, vertex_count, polygon_sizes, polygon_indices):
        sizes = np.ascontiguousarray(polygon_sizes, dtype=np.uint32)
        indices = np.ascontiguousarray(polygon_indices, dtype=np.uint32)
        out = ctypes.c_void_p()
        status = getattr(library, self._create_name)(
            vertex_count, _u32_ptr(sizes), len(sizes), _u32_ptr(indices), ctypes.byref(out)
        )
        library.check(status, self._create_name)
        self.lib = library
        self.handle = out.value
        self.vertex_count = vertex_count

    def close(self):
        if self.handle:
            getattr(self.lib, self._destroy_name)(self.handle)
            self.handle = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the library may be gone already
            pass

    def last_error(self):
        return _text(getattr(self.lib, self._error_name)(self.handle))

    def _check(self, status, what):
        self.lib.check(status, what, self.last_error)


class Layer(_Handle):
    """A pa_layer: keys, bind data, evaluation and history."""

    _create_name = "pa_layer_create"
    _destroy_name = "pa_layer_destroy"
    _error_name = "pa_layer_last_error"

    def bind(self, rest_xyz):
        rest = positions(rest_xyz, self.vertex_count, "pa_layer_bind")
        self._check(self.lib.pa_layer_bind(self.handle, _f32_ptr(rest)), "pa_layer_bind")

    def set_weld_keys(self, keys):
        """What moves together: vertex_count uint64 keys (None: position alone)."""
        if keys is None:
            pointer = None
        else:
            keys = np.ascontiguousarray(keys, dtype=np.uint64)
            if keys.shape != (self.vertex_count,):
                raise PluginError(
                    f"pa_layer_set_weld_keys: {keys.size} keys for {self.vertex_count} vertices"
                )
            pointer = keys.ctypes.data_as(_pu64)
        self._check(self.lib.pa_layer_set_weld_keys(self.handle, pointer), "pa_layer_set_weld_keys")

    def set_skin_hint(self, joints, weights):
        """The skin as a hint of what moves as one: (vertex_count, influences) joint indices and
        weights in [0, 1]; None or zero influences: none."""
        if joints is None or weights is None or np.shape(joints)[1:] == (0,):
            self._check(
                self.lib.pa_layer_set_skin_hint(self.handle, 0, None, None),
                "pa_layer_set_skin_hint",
            )
            return
        joints = np.ascontiguousarray(joints, dtype=np.uint32)
        weights = np.ascontiguousarray(weights, dtype=np.float32)
        if (
            joints.ndim != 2
            or joints.shape[0] != self.vertex_count
            or weights.shape != joints.shape
        ):
            raise PluginError(
                f"pa_layer_set_skin_hint: joints {joints.shape} and weights {weights.shape} "
                f"for {self.vertex_count} vertices"
            )
        self._check(
            self.lib.pa_layer_set_skin_hint(
                self.handle, joints.shape[1], joints.ctypes.data_as(_pu32), _f32_ptr(weights)
            ),
            "pa_layer_set_skin_hint",
        )

    def welded_count(self):
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_welded_count(self.handle, ctypes.byref(count)),
            "pa_layer_welded_count",
        )
        return count.value

    def fallback_count(self):
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_fallback_count(self.handle, ctypes.byref(count)),
            "pa_layer_fallback_count",
        )
        return count.value

    def set_relax(self, iterations, strength):
        self._check(
            self.lib.pa_layer_set_relax(self.handle, int(iterations), float(strength)),
            "pa_layer_set_relax",
        )

    def relax(self):
        iterations, strength = ctypes.c_uint32(), ctypes.c_float()
        self._check(
            self.lib.pa_layer_get_relax(
                self.handle, ctypes.byref(iterations), ctypes.byref(strength)
            ),
            "pa_layer_get_relax",
        )
        return iterations.value, strength.value

    def set_mirror(self, axis):
        """Mirrors later edits across the plugin's rest plane `axis` ("x", "y", "z"; None: off)."""
        if axis is not None and axis not in MIRRORS:
            raise PluginError(f"unknown mirror '{axis}'")
        self._check(
            self.lib.pa_layer_set_mirror(self.handle, MIRRORS.get(axis, 0)),
            "pa_layer_set_mirror",
        )

    def set_interpolation(self, name):
        if name not in INTERPOLATIONS:
            raise PluginError(f"unknown interpolation '{name}'")
        self._check(
            self.lib.pa_layer_set_interpolation(self.handle, INTERPOLATIONS[name]),
            "pa_layer_set_interpolation",
        )

    def interpolation(self):
        mode = ctypes.c_int()
        self._check(
            self.lib.pa_layer_get_interpolation(self.handle, ctypes.byref(mode)),
            "pa_layer_get_interpolation",
        )
        for name, value in INTERPOLATIONS.items():
            if value == mode.value:
                return name
        raise PluginError(f"pa_layer_get_interpolation returned unknown mode {mode.value}")

    def evaluate(self, frame, skinned_xyz, out=None):
        skinned = positions(skinned_xyz, self.vertex_count, "pa_layer_evaluate")
        if out is None:
            out = np.empty_like(skinned)
        self._check(
            self.lib.pa_layer_evaluate(self.handle, float(frame), _f32_ptr(skinned), _f32_ptr(out)),
            "pa_layer_evaluate",
        )
        return out

    def evaluate_without_current(self, frame, skinned_xyz, out=None):
        """The stack without its current layer (erase's target: for one layer, skinned)."""
        skinned = positions(skinned_xyz, self.vertex_count, "pa_layer_evaluate_without_current")
        if out is None:
            out = np.empty_like(skinned)
        self._check(
            self.lib.pa_layer_evaluate_without_current(
                self.handle, float(frame), _f32_ptr(skinned), _f32_ptr(out)
            ),
            "pa_layer_evaluate_without_current",
        )
        return out

    def frames(self, skinned_xyz):
        skinned = positions(skinned_xyz, self.vertex_count, "pa_layer_frames")
        out = np.empty((self.vertex_count, 9), dtype=np.float32)
        self._check(
            self.lib.pa_layer_frames(self.handle, _f32_ptr(skinned), _f32_ptr(out)),
            "pa_layer_frames",
        )
        return out

    def set_displayed(self, frame, skinned_xyz, vertices, displayed_xyz):
        skinned = positions(skinned_xyz, self.vertex_count, "pa_layer_set_displayed")
        vertices = np.ascontiguousarray(vertices, dtype=np.uint32)
        displayed = positions(displayed_xyz, len(vertices), "pa_layer_set_displayed")
        self._check(
            self.lib.pa_layer_set_displayed(
                self.handle,
                int(frame),
                _f32_ptr(skinned),
                len(vertices),
                _u32_ptr(vertices),
                _f32_ptr(displayed),
            ),
            "pa_layer_set_displayed",
        )

    def keys(self):
        """[(frame, stored vertex count)] ascending by frame."""
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_key_count(self.handle, ctypes.byref(count)), "pa_layer_key_count"
        )
        result = []
        for index in range(count.value):
            frame, vertices = ctypes.c_int32(), ctypes.c_uint32()
            self._check(
                self.lib.pa_layer_key_info(
                    self.handle, index, ctypes.byref(frame), ctypes.byref(vertices)
                ),
                "pa_layer_key_info",
            )
            result.append((frame.value, vertices.value))
        return result

    def delete_key(self, frame):
        self._check(self.lib.pa_layer_delete_key(self.handle, int(frame)), "pa_layer_delete_key")

    def undo(self):
        self._check(self.lib.pa_layer_undo(self.handle), "pa_layer_undo")

    def redo(self):
        self._check(self.lib.pa_layer_redo(self.handle), "pa_layer_redo")

    def save_file(self, path):
        self._check(
            self.lib.pa_layer_save_file(self.handle, os.fsencode(path)), "pa_layer_save_file"
        )

    def load_file(self, path):
        self._check(
            self.lib.pa_layer_load_file(self.handle, os.fsencode(path)), "pa_layer_load_file"
        )

    def save_memory(self):
        """The layer file as bytes."""
        data, size = ctypes.c_void_p(), ctypes.c_size_t()
        self._check(
            self.lib.pa_layer_save_memory(self.handle, ctypes.byref(data), ctypes.byref(size)),
            "pa_layer_save_memory",
        )
        try:
            return ctypes.string_at(data.value, size.value) if size.value else b""
        finally:
            self.lib.pa_free(data)

    def load_memory(self, data):
        self._check(
            self.lib.pa_layer_load_memory(self.handle, data, len(data)), "pa_layer_load_memory"
        )

    # ---- the stack (settings, not undo steps); index 0 is the bottom layer

    def stack_count(self):
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_stack_count(self.handle, ctypes.byref(count)), "pa_layer_stack_count"
        )
        return count.value

    def stack_add(self, name):
        """Adds an empty layer `name` on top and makes it current; returns its index."""
        index = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_stack_add(self.handle, name.encode("utf-8"), ctypes.byref(index)),
            "pa_layer_stack_add",
        )
        return index.value

    def stack_find(self, name):
        """The index of the layer `name`, or None."""
        index = ctypes.c_uint32()
        status = self.lib.pa_layer_stack_find(
            self.handle, name.encode("utf-8"), ctypes.byref(index)
        )
        if status == ERROR_NOT_FOUND:
            return None
        self._check(status, "pa_layer_stack_find")
        return index.value

    def stack_select(self, index):
        self._check(
            self.lib.pa_layer_stack_select(self.handle, int(index)), "pa_layer_stack_select"
        )

    def stack_current(self):
        index = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_stack_current(self.handle, ctypes.byref(index)),
            "pa_layer_stack_current",
        )
        return index.value

    def stack_name(self, index):
        name = ctypes.c_char_p()
        self._check(
            self.lib.pa_layer_stack_name(self.handle, int(index), ctypes.byref(name)),
            "pa_layer_stack_name",
        )
        return _text(name.value)

    def stack_names(self):
        return [self.stack_name(index) for index in range(self.stack_count())]

    def stack_rename(self, index, name):
        self._check(
            self.lib.pa_layer_stack_rename(self.handle, int(index), name.encode("utf-8")),
            "pa_layer_stack_rename",
        )

    def stack_remove(self, index):
        self._check(
            self.lib.pa_layer_stack_remove(self.handle, int(index)), "pa_layer_stack_remove"
        )

    def stack_move(self, source, target):
        self._check(
            self.lib.pa_layer_stack_move(self.handle, int(source), int(target)),
            "pa_layer_stack_move",
        )

    def stack_set_mute(self, index, mute):
        self._check(
            self.lib.pa_layer_stack_set_mute(self.handle, int(index), 1 if mute else 0),
            "pa_layer_stack_set_mute",
        )

    def stack_set_solo(self, index, solo):
        self._check(
            self.lib.pa_layer_stack_set_solo(self.handle, int(index), 1 if solo else 0),
            "pa_layer_stack_set_solo",
        )

    def stack_flags(self, index):
        """(mute, solo, active) of layer `index`."""
        mute, solo, active = ctypes.c_int(), ctypes.c_int(), ctypes.c_int()
        self._check(
            self.lib.pa_layer_stack_flags(
                self.handle,
                int(index),
                ctypes.byref(mute),
                ctypes.byref(solo),
                ctypes.byref(active),
            ),
            "pa_layer_stack_flags",
        )
        return bool(mute.value), bool(solo.value), bool(active.value)

    def stack_info(self, index):
        """(keys, weight keys, masked vertices) of layer `index`."""
        keys, weights, masked = ctypes.c_uint32(), ctypes.c_uint32(), ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_stack_info(
                self.handle,
                int(index),
                ctypes.byref(keys),
                ctypes.byref(weights),
                ctypes.byref(masked),
            ),
            "pa_layer_stack_info",
        )
        return keys.value, weights.value, masked.value

    # ---- pose-driven layers (settings; docs/poses.md)

    def stack_set_drivers(self, index, joints):
        """Makes layer `index` pose-driven by these joint names (refused once it has keys)."""
        names = (ctypes.c_char_p * len(joints))(*[j.encode("utf-8") for j in joints])
        self._check(
            self.lib.pa_layer_stack_set_drivers(self.handle, int(index), names, len(joints)),
            "pa_layer_stack_set_drivers",
        )

    def stack_drivers(self, index):
        """The driver joint names of layer `index` ([] for a time-driven layer)."""
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_stack_driver_count(self.handle, int(index), ctypes.byref(count)),
            "pa_layer_stack_driver_count",
        )
        names = []
        for driver in range(count.value):
            name = ctypes.c_char_p()
            self._check(
                self.lib.pa_layer_stack_driver_name(
                    self.handle, int(index), driver, ctypes.byref(name)
                ),
                "pa_layer_stack_driver_name",
            )
            names.append(_text(name.value))
        return names

    def stack_set_pose_radius(self, index, radius):
        self._check(
            self.lib.pa_layer_stack_set_pose_radius(self.handle, int(index), float(radius)),
            "pa_layer_stack_set_pose_radius",
        )

    def stack_pose_radius(self, index):
        radius = ctypes.c_double()
        self._check(
            self.lib.pa_layer_stack_pose_radius(self.handle, int(index), ctypes.byref(radius)),
            "pa_layer_stack_pose_radius",
        )
        return radius.value

    def pose_size(self):
        """Rotations a pose of this stack holds: the drivers of all its pose layers."""
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_pose_size(self.handle, ctypes.byref(count)), "pa_layer_pose_size"
        )
        return count.value

    def set_pose(self, rotations_xyzw):
        """The pose later evaluations and edits use: (pose_size, 4) quaternions x, y, z, w."""
        rotations = np.ascontiguousarray(rotations_xyzw, dtype=np.float32).reshape(-1, 4)
        self._check(
            self.lib.pa_layer_set_pose(self.handle, _f32_ptr(rotations), len(rotations)),
            "pa_layer_set_pose",
        )

    def key_pose(self, index):
        """Key `index` of the current (pose) layer: its pose, (drivers, 4) x, y, z, w."""
        drivers = len(self.stack_drivers(self.stack_current()))
        out = np.zeros((max(drivers, 1), 4), dtype=np.float32)
        self._check(
            self.lib.pa_layer_key_pose(self.handle, int(index), _f32_ptr(out)), "pa_layer_key_pose"
        )
        return out[:drivers]

    # ---- the current layer's weight track and mask (undo steps)

    def set_weight_key(self, frame, value):
        self._check(
            self.lib.pa_layer_set_weight_key(self.handle, int(frame), float(value)),
            "pa_layer_set_weight_key",
        )

    def delete_weight_key(self, frame):
        self._check(
            self.lib.pa_layer_delete_weight_key(self.handle, int(frame)),
            "pa_layer_delete_weight_key",
        )

    def weight_keys(self):
        """[(frame, value)] of the current layer, ascending by frame."""
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_layer_weight_key_count(self.handle, ctypes.byref(count)),
            "pa_layer_weight_key_count",
        )
        result = []
        for index in range(count.value):
            frame, value = ctypes.c_int32(), ctypes.c_double()
            self._check(
                self.lib.pa_layer_weight_key_info(
                    self.handle, index, ctypes.byref(frame), ctypes.byref(value)
                ),
                "pa_layer_weight_key_info",
            )
            result.append((frame.value, value.value))
        return result

    def weight_at(self, frame):
        weight = ctypes.c_double()
        self._check(
            self.lib.pa_layer_weight_at(self.handle, float(frame), ctypes.byref(weight)),
            "pa_layer_weight_at",
        )
        return weight.value

    def set_mask(self, mask):
        """The current layer's mask: vertex_count values in [0, 1] (None: 1 everywhere)."""
        if mask is None:
            pointer = None
        else:
            mask = np.ascontiguousarray(mask, dtype=np.float32)
            if mask.shape != (self.vertex_count,):
                raise PluginError(
                    f"pa_layer_set_mask: {mask.size} values for {self.vertex_count} vertices"
                )
            pointer = _f32_ptr(mask)
        self._check(self.lib.pa_layer_set_mask(self.handle, pointer), "pa_layer_set_mask")

    def mask(self):
        out = np.empty(self.vertex_count, dtype=np.float32)
        self._check(self.lib.pa_layer_get_mask(self.handle, _f32_ptr(out)), "pa_layer_get_mask")
        return out

    def transfer_from(self, source, source_rest_xyz, target_rest_xyz, tolerance=-1.0):
        """Replaces this layer's keys by `source`'s mapped onto this mesh (pa_layer_transfer;
        a negative tolerance selects the plugin's default). Returns (TransferReport, unmatched
        vertex indices uint32)."""
        source_rest = positions(source_rest_xyz, source.vertex_count, "pa_layer_transfer")
        target_rest = positions(target_rest_xyz, self.vertex_count, "pa_layer_transfer")
        report = TransferReport()
        unmatched = np.empty(self.vertex_count, dtype=np.uint32)
        self._check(
            self.lib.pa_layer_transfer(
                source.handle,
                _f32_ptr(source_rest),
                self.handle,
                _f32_ptr(target_rest),
                float(tolerance),
                ctypes.byref(report),
                _u32_ptr(unmatched),
            ),
            "pa_layer_transfer",
        )
        return report, unmatched[: report.unmatched].copy()

    def export_gltf(
        self, scene_path, out_path, fps, tolerance=-1.0, animations=(), layer_vertex_of=None
    ):
        """Writes out_path, the glTF at scene_path with the stack as morph targets and weights
        channels (pa_export_gltf, docs/export.md; a negative tolerance selects the default, no
        animations: every one). The scene's merged mesh must be this layer's, unless
        layer_vertex_of gives per scene vertex the layer vertex it shows (split copies of the
        layer's vertices). Returns the ExportReport and its notes as a list of lines."""
        chosen = (ctypes.c_uint32 * len(animations))(*animations) if animations else None
        vertex_map = None
        if layer_vertex_of is not None:
            vertex_map = np.ascontiguousarray(layer_vertex_of, dtype=np.uint32).reshape(-1)
            if len(vertex_map) == 0:
                raise ValueError("pa_export_gltf: an empty vertex map")
        options = ExportOptions(
            float(fps),
            float(tolerance),
            len(animations),
            ctypes.cast(chosen, ctypes.POINTER(ctypes.c_uint32)) if chosen else None,
            0 if vertex_map is None else len(vertex_map),
            None if vertex_map is None else _u32_ptr(vertex_map),
        )
        report = ExportReport()
        self._check(
            self.lib.pa_export_gltf(
                self.handle,
                os.fsencode(scene_path),
                os.fsencode(out_path),
                ctypes.byref(options),
                ctypes.byref(report),
            ),
            "pa_export_gltf",
        )
        notes = [line for line in _text(report.notes).splitlines() if line]
        return report, notes

    def apply_stroke(self, picker, frame, skinned_xyz):
        skinned = positions(skinned_xyz, self.vertex_count, "pa_layer_apply_stroke")
        self._check(
            self.lib.pa_layer_apply_stroke(
                self.handle, picker.handle, int(frame), _f32_ptr(skinned)
            ),
            "pa_layer_apply_stroke",
        )


class Picker(_Handle):
    """A pa_picker: the displayed mesh's BVH, the camera and the brush."""

    _create_name = "pa_picker_create"
    _destroy_name = "pa_picker_destroy"
    _error_name = "pa_picker_last_error"

    def set_mesh(self, displayed_xyz, skinned_xyz):
        displayed = positions(displayed_xyz, self.vertex_count, "pa_picker_set_mesh")
        skinned = positions(skinned_xyz, self.vertex_count, "pa_picker_set_mesh")
        self._check(
            self.lib.pa_picker_set_mesh(self.handle, _f32_ptr(displayed), _f32_ptr(skinned)),
            "pa_picker_set_mesh",
        )

    def set_camera(self, eye, target, up, fov_y_deg, width, height):
        def vector(values):
            return (ctypes.c_double * 3)(*[float(v) for v in values])

        self._check(
            self.lib.pa_picker_set_camera(
                self.handle,
                vector(eye),
                vector(target),
                vector(up),
                float(fov_y_deg),
                int(width),
                int(height),
            ),
            "pa_picker_set_camera",
        )

    def ray(self, x, y):
        direction = (ctypes.c_double * 3)()
        self._check(
            self.lib.pa_picker_ray(self.handle, float(x), float(y), direction), "pa_picker_ray"
        )
        return tuple(direction)

    def pick(self, x, y):
        """The SurfacePoint under pixel (x, y), or None."""
        hit, point = ctypes.c_int(), SurfacePoint()
        self._check(
            self.lib.pa_picker_pick(
                self.handle, float(x), float(y), ctypes.byref(hit), ctypes.byref(point)
            ),
            "pa_picker_pick",
        )
        return point if hit.value else None

    def set_brush(self, tool, radius, strength, falloff):
        if tool not in TOOLS:
            raise PluginError(f"unknown tool '{tool}'")
        if falloff not in FALLOFFS:
            raise PluginError(f"unknown falloff '{falloff}'")
        self._check(
            self.lib.pa_picker_set_brush(
                self.handle, TOOLS[tool], float(radius), float(strength), FALLOFFS[falloff]
            ),
            "pa_picker_set_brush",
        )

    def press(self, x, y):
        """Starts a stroke; the SurfacePoint hit, or None when the ray misses."""
        hit, point = ctypes.c_int(), SurfacePoint()
        self._check(
            self.lib.pa_picker_press(
                self.handle, float(x), float(y), ctypes.byref(hit), ctypes.byref(point)
            ),
            "pa_picker_press",
        )
        return point if hit.value else None

    def drag(self, x, y):
        self._check(self.lib.pa_picker_drag(self.handle, float(x), float(y)), "pa_picker_drag")

    def release(self, x, y):
        self._check(
            self.lib.pa_picker_release(self.handle, float(x), float(y)), "pa_picker_release"
        )

    def result(self):
        """(vertex indices uint32 (n,), displayed positions float32 (n, 3)) of the last drag
        or release."""
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_picker_result_count(self.handle, ctypes.byref(count)),
            "pa_picker_result_count",
        )
        vertices = np.empty(count.value, dtype=np.uint32)
        displayed = np.empty((count.value, 3), dtype=np.float32)
        if count.value:
            self._check(
                self.lib.pa_picker_result_get(self.handle, _u32_ptr(vertices), _f32_ptr(displayed)),
                "pa_picker_result_get",
            )
        return vertices, displayed

    def result_weights(self):
        """The brush weights (float32 (n,)) of the last drag or release, in result order."""
        count = ctypes.c_uint32()
        self._check(
            self.lib.pa_picker_result_count(self.handle, ctypes.byref(count)),
            "pa_picker_result_count",
        )
        weights = np.empty(count.value, dtype=np.float32)
        if count.value:
            self._check(
                self.lib.pa_picker_result_weights(self.handle, _f32_ptr(weights)),
                "pa_picker_result_weights",
            )
        return weights


_loaded = {}


def load(path):
    """The Library at `path`, loaded once per path for the life of the process (a shared
    library cannot be safely unloaded while handles may exist)."""
    key = os.path.abspath(path)
    library = _loaded.get(key)
    if library is None:
        library = Library(key)
        _loaded[key] = library
    return library


# The defaults of click-session-v1 for a field left out, spelled by the tables above: the mode
# a new pa_layer interpolates with, and a `tool` event's falloff. tests/plugin/names_agree.py
# checks them against the plugin's (deformer.hpp, src/io/session.cpp) and names.hpp.
DEFAULT_INTERPOLATION = "catmull-rom"
DEFAULT_FALLOFF = "smooth"
