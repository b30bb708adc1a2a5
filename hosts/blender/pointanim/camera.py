# SPDX-License-Identifier: MIT
"""The camera of a 3D view region, as a click-session camera.

A session camera (click-session-v1) is eye, target, up, vertical field of view and a viewport
of width x height pixels, origin top-left, y down; the ray through pixel (x, y) has direction
    f + sx r + sy u,  sx = (2x/w - 1) t (w/h),  sy = (1 - 2y/h) t,  t = tan(fov_y / 2).
A Blender view is a view matrix (world to view) and a projection (window) matrix that may be
off-centre (camera shift, a zoomed or panned camera view). For a perspective projection P the
view-space ray through region pixel (mx, my) (origin bottom-left) is (xv, yv, -1) with
    xv = (2 mx / W - 1 + P[0][2]) / P[0][0],   yv = (2 my / H - 1 + P[1][2]) / P[1][1].
The session camera takes the view's eye and axes and t = 1 / P[1][1]; a region pixel is then
mapped to the session pixel whose ray is the same (any viewport size, so one recorded session
can hold strokes made in regions of different sizes).

An orthographic view (front, side, top, or an orthographic camera) is the `ortho_camera` of
layers-and-poses.md: eye, target, up and `height`, the view's vertical extent; the ray through
session pixel (x, y) starts at eye + sx r + sy u, sx = (2x/w - 1)(height/2)(w/h),
sy = (1 - 2y/h)(height/2), and runs along f. For an orthographic projection P the view-space
offset of region pixel (mx, my) is
    xv = (2 mx / W - 1 - P[0][3]) / P[0][0],   yv = (2 my / H - 1 - P[1][3]) / P[1][1],
so height = 2 / P[1][1] and the session pixel is x = w/2 (xv / ((height/2) w/h) + 1),
y = h/2 (1 - yv / (height/2)). Blender draws what lies behind an orthographic view's origin
too (its clipping starts behind it), while a session's rays start at the eye: the eye is the
view's origin moved back along -f by `behind` (the caller's distance, enough for the mesh).
"""

import math

from . import geometry


class ViewError(RuntimeError):
    pass


class SessionCamera:
    """A click-session camera in glTF axes (eye, target, up as float tuples)."""

    def __init__(self, eye, target, up, fov_y_deg):
        self.eye = tuple(float(v) for v in eye)
        self.target = tuple(float(v) for v in target)
        self.up = tuple(float(v) for v in up)
        self.fov_y_deg = float(fov_y_deg)

    def event(self):
        return {
            "type": "camera",
            "eye": list(self.eye),
            "target": list(self.target),
            "up": list(self.up),
            "fov_y_deg": self.fov_y_deg,
        }

    def key(self):
        return ("camera",) + self.eye + self.target + self.up + (self.fov_y_deg,)

    def apply(self, picker, viewport):
        picker.set_camera(self.eye, self.target, self.up, self.fov_y_deg, *viewport)


class OrthoSessionCamera:
    """An `ortho_camera` (layers-and-poses.md) in glTF axes: eye, target, up, height."""

    def __init__(self, eye, target, up, height):
        self.eye = tuple(float(v) for v in eye)
        self.target = tuple(float(v) for v in target)
        self.up = tuple(float(v) for v in up)
        self.height = float(height)

    def event(self):
        return {
            "type": "ortho_camera",
            "eye": list(self.eye),
            "target": list(self.target),
            "up": list(self.up),
            "height": self.height,
        }

    def key(self):
        return ("ortho_camera",) + self.eye + self.target + self.up + (self.height,)

    def apply(self, picker, viewport):
        """pa_picker_set_ortho_camera (abi.py declares it; its Picker has no method for it)."""
        import ctypes

        def vector(values):
            return (ctypes.c_double * 3)(*[float(v) for v in values])

        status = picker.lib.pa_picker_set_ortho_camera(
            picker.handle,
            vector(self.eye),
            vector(self.target),
            vector(self.up),
            self.height,
            int(viewport[0]),
            int(viewport[1]),
        )
        picker.lib.check(status, "pa_picker_set_ortho_camera", picker.last_error)


class RegionView:
    """A 3D view region's camera: SessionCamera plus the region-to-session pixel mapping."""

    def __init__(self, region, region_3d, behind=0.0):
        if region is None or region_3d is None:
            raise ViewError("no 3D view region: run this from a 3D Viewport")
        self.width, self.height = int(region.width), int(region.height)
        if self.width <= 0 or self.height <= 0:
            raise ViewError("the 3D view region has no size")
        view_to_world = region_3d.view_matrix.inverted()
        eye = view_to_world.translation
        forward = -view_to_world.col[2].xyz.normalized()
        up = view_to_world.col[1].xyz.normalized()
        p = region_3d.window_matrix
        self.p00, self.p11 = float(p[0][0]), float(p[1][1])
        self.orthographic = not region_3d.is_perspective
        if self.orthographic:  # the offsets are the projection's translation
            self.p02, self.p12 = -float(p[0][3]), -float(p[1][3])
        else:
            self.p02, self.p12 = float(p[0][2]), float(p[1][2])
        if self.p00 <= 0 or self.p11 <= 0:
            raise ViewError("the view's projection matrix is degenerate")
        if self.orthographic:
            self.half_height = 1.0 / self.p11
            eye = eye - float(behind) * forward
            self.camera = OrthoSessionCamera(
                geometry.vector_to_gltf(eye),
                geometry.vector_to_gltf(eye + forward),
                geometry.vector_to_gltf(up),
                2.0 * self.half_height,
            )
            return
        self.tan_half_fov = 1.0 / self.p11
        fov = math.degrees(2.0 * math.atan(self.tan_half_fov))
        self.camera = SessionCamera(
            geometry.vector_to_gltf(eye),
            geometry.vector_to_gltf(eye + forward),
            geometry.vector_to_gltf(up),
            fov,
        )

    def view_ray(self, mx, my):
        """(xv, yv): the view-space ray (xv, yv, -1) through region pixel (mx, my); in an
        orthographic view, the ray's view-space offset (xv, yv, 0) from the view's axis."""
        xv = (2.0 * mx / self.width - 1.0 + self.p02) / self.p00
        yv = (2.0 * my / self.height - 1.0 + self.p12) / self.p11
        return xv, yv

    def session_pixel(self, mx, my, viewport):
        """The pixel of a `viewport` (width, height) session camera whose ray is the ray of
        region pixel (mx, my)."""
        width, height = viewport
        xv, yv = self.view_ray(mx, my)
        aspect = width / height
        half = self.half_height if self.orthographic else self.tan_half_fov
        x = 0.5 * width * (xv / (half * aspect) + 1.0)
        y = 0.5 * height * (1.0 - yv / half)
        return x, y
