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
can hold strokes made in regions of different sizes). Orthographic views have no eye; they
are refused (a session camera is perspective).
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
        return self.eye + self.target + self.up + (self.fov_y_deg,)


class RegionView:
    """A 3D view region's camera: SessionCamera plus the region-to-session pixel mapping."""

    def __init__(self, region, region_3d):
        if region is None or region_3d is None:
            raise ViewError("no 3D view region: run this from a 3D Viewport")
        if not region_3d.is_perspective:
            raise ViewError(
                "the view is orthographic; Point Animation picks with perspective cameras "
                "(switch with View > Perspective/Orthographic, Numpad 5)"
            )
        self.width, self.height = int(region.width), int(region.height)
        if self.width <= 0 or self.height <= 0:
            raise ViewError("the 3D view region has no size")
        view_to_world = region_3d.view_matrix.inverted()
        eye = view_to_world.translation
        forward = -view_to_world.col[2].xyz.normalized()
        up = view_to_world.col[1].xyz.normalized()
        p = region_3d.window_matrix
        self.p00, self.p11 = float(p[0][0]), float(p[1][1])
        self.p02, self.p12 = float(p[0][2]), float(p[1][2])
        if self.p00 <= 0 or self.p11 <= 0:
            raise ViewError("the view's projection matrix is degenerate")
        self.tan_half_fov = 1.0 / self.p11
        fov = math.degrees(2.0 * math.atan(self.tan_half_fov))
        self.camera = SessionCamera(
            geometry.vector_to_gltf(eye),
            geometry.vector_to_gltf(eye + forward),
            geometry.vector_to_gltf(up),
            fov,
        )

    def view_ray(self, mx, my):
        """(xv, yv): the view-space ray (xv, yv, -1) through region pixel (mx, my)."""
        xv = (2.0 * mx / self.width - 1.0 + self.p02) / self.p00
        yv = (2.0 * my / self.height - 1.0 + self.p12) / self.p11
        return xv, yv

    def session_pixel(self, mx, my, viewport):
        """The pixel of a `viewport` (width, height) session camera whose ray is the ray of
        region pixel (mx, my)."""
        width, height = viewport
        xv, yv = self.view_ray(mx, my)
        aspect = width / height
        x = 0.5 * width * (xv / (self.tan_half_fov * aspect) + 1.0)
        y = 0.5 * height * (1.0 - yv / self.tan_half_fov)
        return x, y
