#!/usr/bin/env python3
"""Writes the recorded click sessions of the regression suite and its manifest.

usage: tools/make_sessions.py --exe build/bin/pointanim [--only NAME ...]
       tools/make_sessions.py --exe build/bin/pointanim --check

Each session below is a *plan*: cameras, tools, interpolation modes and strokes that name what
they aim at (a vertex, or the visible vertex nearest to a world point) and a world-space drag.
The generator turns a plan into click-session-v1 events by projecting the aimed points into
pixels with the spec's camera model (tests/sessions/session_suite.py, Camera.pixel), using the
positions the real `pointanim` displays at that moment: before each stroke it replays the events
written so far and reads the frame of the stroke from the PC2. It checks with its own ray cast
that every aimed point is the nearest hit of its pixel's ray (nothing in front of it) and that
every planned miss hits nothing. Each written session carries a top-level `strokes` list (ignored
by readers, as the spec allows) saying what each press aims at, so the pixels are explainable.

Outputs: tests/sessions/sessions/*.json (the two-bone arm), sample_scenes/<Name>/sessions/*.json
(the characters) and tests/sessions/manifest.json (scene, animation, frame range and golden
frames of every session, including the existing sample_scenes/arm/sessions/elbow_fix.json).
After regenerating, re-record the goldens: tools/record_goldens.py --update. With --check it
writes nothing and requires the committed sessions and manifest to be what the plans give today
(same events and aimed vertices, pixels within PIXEL_TOLERANCE): the ctest
sessions.generator_reproduces.
Standard library only.
"""
import argparse
import json
import math
import os
import sys
import tempfile

sys.path.insert(
    0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "sessions")
)
import session_suite as S  # noqa: E402

ARM = "sample_scenes/arm/arm.gltf"
SIMPLE_SKIN = "sample_scenes/SimpleSkin/SimpleSkin.gltf"
RIGGED_SIMPLE = "sample_scenes/RiggedSimple_blender_reexport/RiggedSimple.glb"
FOX = "sample_scenes/Fox/Fox.glb"
CESIUM_MAN = "sample_scenes/CesiumMan/CesiumMan.glb"


def arm_vertex(ring, segment):
    """Arm vertex of ring i (x = 0.05 i) and segment j (15 j degrees from +Y towards +Z)."""
    return 24 * ring + segment % 24


# ---------------------------------------------------------------- plan items


def camera(eye, target, up=(0, 1, 0), fov=40.0):
    return S.look_at(eye, target, up, fov)


def tool(name, radius, strength=1.0, falloff="smooth"):
    return {
        "type": "tool",
        "name": name,
        "radius": float(radius),
        "strength": float(strength),
        "falloff": falloff,
    }


def interpolation(mode):
    return {"type": "interpolation", "mode": mode}


def undo():
    return {"type": "undo"}


def redo():
    return {"type": "redo"}


def delete_key(frame):
    return {"type": "delete_key", "frame": frame}


def layer(name):
    """Makes the layer `name` current, creating it on top of the stack when new."""
    return {"type": "layer", "name": name}


def weight(frame, value):
    return {"type": "weight", "frame": frame, "value": float(value)}


def mute(value):
    return {"type": "mute", "value": bool(value)}


def solo(value):
    return {"type": "solo", "value": bool(value)}


def stroke(frame, vertex=None, near=None, delta=(0, 0, 0), drags=1, note=""):
    """A stroke at `frame` pressed on `vertex` (or on the visible vertex nearest to the world
    point `near`) and released where the grab point moved by `delta` (projected onto the camera
    plane, so that the move tool's Q - P is exactly that projection)."""
    return {
        "stroke": {
            "frame": frame,
            "vertex": vertex,
            "near": near,
            "delta": list(delta),
            "drags": drags,
            "note": note,
        }
    }


def miss(frame, press, release=None, drags=(), note=""):
    """A stroke whose press ray hits nothing (checked): replay warns and ignores it."""
    return {
        "miss": {
            "frame": frame,
            "press": press,
            "release": release or press,
            "drags": list(drags),
            "note": note,
        }
    }


# ---------------------------------------------------------------- the sessions

FRONT = camera((1.0, 0.35, 4.0), (1.0, 0.35, 0.0))
OBLIQUE = camera((2.6, 1.8, 3.2), (0.9, 0.3, 0.0), fov=45.0)
ABOVE = camera((0.0, 5.0, 0.6), (0.0, 0.0, 0.0), up=(0, 0, -1), fov=50.0)

SESSIONS = [
    dict(
        name="arm_move_catmull_rom",
        scene=ARM,
        animation="bend90",
        description="move strokes (smooth falloff) on the forearm at frames 8, 24 and 40 under "
        "catmull-rom: interior keys get non-zero tangents; a second region keyed at "
        "frame 24 only (linear falloff)",
        plan=[
            FRONT,
            interpolation("catmull-rom"),
            tool("move", 0.3),
            stroke(8, vertex=arm_vertex(30, 6), delta=(0, 0.06, 0), drags=2),
            stroke(24, vertex=arm_vertex(30, 6), delta=(0.04, -0.03, 0), drags=3),
            stroke(40, vertex=arm_vertex(30, 6), delta=(0, 0.05, 0)),
            tool("move", 0.2, 1.0, "linear"),
            stroke(24, vertex=arm_vertex(8, 6), delta=(0, -0.05, 0)),
        ],
    ),
    dict(
        name="arm_falloffs_linear",
        scene=ARM,
        animation="bend180",
        description="one move stroke per falloff (smooth, linear, constant, sphere; strengths "
        "1, 0.6, 1, -0.5) at frames 0, 10, 10 and 30 under linear interpolation",
        plan=[
            FRONT,
            interpolation("linear"),
            tool("move", 0.25, 1.0, "smooth"),
            stroke(0, vertex=arm_vertex(4, 6), delta=(0, 0.08, 0)),
            tool("move", 0.25, 0.6, "linear"),
            stroke(10, vertex=arm_vertex(10, 6), delta=(0.03, 0.06, 0)),
            tool("move", 0.2, 1.0, "constant"),
            stroke(10, vertex=arm_vertex(15, 6), delta=(0, -0.05, 0)),
            tool("move", 0.3, -0.5, "sphere"),
            stroke(30, vertex=arm_vertex(30, 6), delta=(0.06, 0, 0)),
        ],
    ),
    dict(
        name="arm_step_turn",
        scene=ARM,
        animation="turn",
        description="step interpolation on the turning arm seen from above: constant and sphere "
        "falloffs at frames 6, 20 and 36",
        plan=[
            ABOVE,
            interpolation("step"),
            tool("move", 0.3, 1.0, "constant"),
            stroke(6, vertex=arm_vertex(10, 0), delta=(0.05, 0, 0.05)),
            tool("move", 0.35, 1.0, "sphere"),
            stroke(20, vertex=arm_vertex(30, 0), delta=(0, 0, 0.08), drags=2),
            stroke(36, vertex=arm_vertex(30, 0), delta=(-0.05, 0, 0)),
        ],
    ),
    dict(
        name="arm_smooth_tool",
        scene=ARM,
        animation="bend180",
        description="the smooth tool on the collapsed elbow of bend180: two passes at frame 48 "
        "(smooth falloff), one at frame 24 (linear falloff, strength 0.5)",
        plan=[
            FRONT,
            interpolation("catmull-rom"),
            tool("smooth", 0.3, 1.0, "smooth"),
            stroke(48, near=(1.0, 0.0, 0.25)),
            stroke(48, near=(1.0, 0.0, 0.25)),
            tool("smooth", 0.3, 0.5, "linear"),
            stroke(24, near=(1.0, 0.1, 0.25)),
        ],
    ),
    dict(
        name="arm_inflate_tool",
        scene=ARM,
        animation="bend90",
        description="inflate twice at the elbow at frame 48 (linear falloff), inflate the forearm "
        "at frame 0 (sphere), deflate (strength -1, constant) at frame 20; linear "
        "interpolation",
        plan=[
            FRONT,
            interpolation("linear"),
            tool("inflate", 0.3, 1.0, "linear"),
            stroke(48, near=(1.0, 0.2, 0.25)),
            stroke(48, near=(1.0, 0.2, 0.25)),
            tool("inflate", 0.25, 1.0, "sphere"),
            stroke(0, vertex=arm_vertex(32, 6)),
            tool("inflate", 0.2, -1.0, "constant"),
            stroke(20, vertex=arm_vertex(10, 6)),
        ],
    ),
    dict(
        name="arm_erase_tool",
        scene=ARM,
        animation="bend90",
        description="wide move strokes at frames 10 and 30, then erase half (linear, strength "
        "0.5) at frame 30 and all of it (smooth) around one point at frame 10",
        plan=[
            FRONT,
            interpolation("catmull-rom"),
            tool("move", 0.5, 1.0, "constant"),
            stroke(10, vertex=arm_vertex(26, 6), delta=(0, 0.05, 0)),
            stroke(30, vertex=arm_vertex(26, 6), delta=(0.05, 0, 0)),
            tool("erase", 0.4, 0.5, "linear"),
            stroke(30, vertex=arm_vertex(26, 6)),
            tool("erase", 0.3, 1.0, "smooth"),
            stroke(10, vertex=arm_vertex(24, 6)),
        ],
    ),
    dict(
        name="arm_undo_redo_delete",
        scene=ARM,
        animation="bend90",
        description="strokes at 12 and 36, undo/redo, a stroke undone and replaced (a redo then "
        "has nothing to redo: warning), delete_key, undo of the deletion, a second "
        "deletion, and a switch to step interpolation at the end",
        plan=[
            FRONT,
            interpolation("catmull-rom"),
            tool("move", 0.3),
            stroke(12, vertex=arm_vertex(28, 6), delta=(0, 0.06, 0)),
            stroke(36, vertex=arm_vertex(28, 6), delta=(0.05, 0, 0)),
            undo(),
            redo(),
            stroke(24, vertex=arm_vertex(12, 6), delta=(0, 0.05, 0)),
            undo(),
            stroke(24, vertex=arm_vertex(12, 6), delta=(0, -0.05, 0)),
            redo(),
            delete_key(12),
            undo(),
            delete_key(36),
            interpolation("step"),
        ],
    ),
    dict(
        name="arm_misses",
        scene=ARM,
        animation="bend90",
        description="strokes that miss (sky, a drag across the arm, the erase tool on nothing) "
        "between strokes that hit, one released off the arm",
        plan=[
            FRONT,
            tool("move", 0.25),
            miss(0, press=(20.0, 20.0), release=(60.0, 40.0), note="sky, top-left"),
            stroke(0, vertex=arm_vertex(6, 6), delta=(0, 0.05, 0)),
            miss(
                48,
                press=(480.0, 520.0),
                release=(480.0, 300.0),
                drags=[(480.0, 400.0)],
                note="below the arm, released over it: still ignored",
            ),
            stroke(
                48,
                vertex=arm_vertex(34, 6),
                delta=(-0.3, 0, 0),
                drags=2,
                note="released off the arm (the plane point is still defined)",
            ),
            tool("erase", 0.5, 1.0, "constant"),
            miss(48, press=(940.0, 30.0), note="erase on nothing"),
        ],
    ),
    dict(
        name="arm_frames_outside_range",
        scene=ARM,
        animation="bend180",
        frames_range=(-8, 56),
        description="keys at frames -6 and 60, outside the animation (its first and last poses "
        "hold there), written over frames -8..56",
        plan=[
            FRONT,
            interpolation("catmull-rom"),
            tool("move", 0.3),
            stroke(-6, vertex=arm_vertex(30, 6), delta=(0, 0.07, 0)),
            stroke(60, near=(0.7, 0.0, 0.25), delta=(0, 0.06, 0)),
        ],
    ),
    dict(
        name="arm_cameras_and_drags",
        scene=ARM,
        animation="turn",
        description="several cameras, two strokes on the same key with different cameras, and a "
        "stroke with ten drag events; catmull-rom over four keys",
        plan=[
            OBLIQUE,
            interpolation("catmull-rom"),
            tool("move", 0.3, 0.8, "smooth"),
            stroke(0, near=(1.6, 0.25, 0.1), delta=(0, 0.06, 0), drags=10),
            ABOVE,
            stroke(0, vertex=arm_vertex(20, 0), delta=(0.0, 0.0, 0.05)),
            stroke(16, vertex=arm_vertex(12, 0), delta=(0.04, 0, 0)),
            tool("move", 0.25, 1.0, "linear"),
            stroke(32, vertex=arm_vertex(28, 0), delta=(0, 0, -0.05)),
            stroke(48, vertex=arm_vertex(8, 0), delta=(0.05, 0, 0)),
        ],
    ),
    # ---- the characters
    dict(
        name="simpleskin_strip",
        scene=SIMPLE_SKIN,
        animation=None,
        frames_range=(0, 120),
        out="sample_scenes/SimpleSkin/sessions/strip.json",
        description="SimpleSkin (a skinned strip of 10 vertices): move strokes at frames 30 and "
        "90 (sphere falloff), an erase at frame 60, linear interpolation",
        plan=[
            camera((0.0, 1.0, 5.0), (0.0, 1.0, 0.0)),
            interpolation("linear"),
            tool("move", 0.8, 1.0, "sphere"),
            stroke(30, near=(0.5, 2.0, 0.0), delta=(0.2, 0.0, 0.0)),
            stroke(90, near=(-0.5, 1.0, 0.0), delta=(-0.15, 0.1, 0.0)),
            tool("erase", 0.6, 1.0, "constant"),
            stroke(60, near=(0.5, 2.0, 0.0)),
        ],
    ),
    dict(
        name="arm_stack_weighted",
        scene=ARM,
        animation="bend90",
        description="a layer stack: Layer 1 keyed at frames 12 and 36, a layer 'fix' above it "
        "with weight keys 0 at frame 0 and 1.5 at 48 (linear), moved at frame 24 where its weight is "
        "0.75 (what you see), erased at 36, and a stroke back on Layer 1 at 24",
        plan=[
            FRONT,
            interpolation("catmull-rom"),
            tool("move", 0.3),
            stroke(12, vertex=arm_vertex(30, 6), delta=(0, 0.05, 0)),
            stroke(36, vertex=arm_vertex(30, 6), delta=(0.03, 0.02, 0)),
            layer("fix"),
            interpolation("linear"),
            weight(0, 0.0),
            weight(48, 1.5),
            stroke(24, vertex=arm_vertex(28, 6), delta=(0, -0.06, 0), drags=2),
            tool("erase", 0.2, 0.5, "linear"),
            stroke(36, vertex=arm_vertex(28, 6)),
            layer("Layer 1"),
            tool("move", 0.2, 1.0, "linear"),
            stroke(24, vertex=arm_vertex(10, 6), delta=(0, 0.04, 0)),
        ],
    ),
    dict(
        name="arm_stack_masked",
        scene=ARM,
        animation="bend180",
        description="mask painting: a layer 'masked' whose mask is painted to 0 around the "
        "elbow (constant, radius 0.15) and partly back (unmask, linear, 0.5), then moved at frames "
        "20 and 40 across the painted mask",
        plan=[
            FRONT,
            layer("masked"),
            tool("mask", 0.15, 1.0, "constant"),
            stroke(20, vertex=arm_vertex(20, 6)),
            tool("unmask", 0.1, 0.5, "linear"),
            stroke(20, vertex=arm_vertex(20, 6)),
            tool("move", 0.35),
            stroke(20, vertex=arm_vertex(22, 6), delta=(0, 0.07, 0)),
            stroke(40, vertex=arm_vertex(26, 6), delta=(0.05, 0, 0)),
        ],
    ),
    dict(
        name="arm_stack_mute_solo",
        scene=ARM,
        animation="bend90",
        description="mute and solo: layers 'upper' and 'lower' moved at frame 16, 'upper' muted "
        "(a stroke on it is ignored), 'lower' soloed and moved at 32, solo off, 'upper' unmuted",
        plan=[
            FRONT,
            tool("move", 0.25),
            layer("upper"),
            stroke(16, vertex=arm_vertex(6, 6), delta=(0, 0.06, 0)),
            layer("lower"),
            stroke(16, vertex=arm_vertex(32, 6), delta=(0, -0.05, 0)),
            layer("upper"),
            mute(True),
            stroke(16, vertex=arm_vertex(6, 6), delta=(0.05, 0, 0), note="on a muted layer: ignored"),
            layer("lower"),
            solo(True),
            stroke(32, vertex=arm_vertex(32, 6), delta=(0.04, 0, 0)),
            solo(False),
            layer("upper"),
            mute(False),
        ],
    ),
    dict(
        name="arm_stack_undo_layers",
        scene=ARM,
        animation="bend90",
        description="one history across layers: strokes on 'a' and 'b', a weight key on 'b' and a "
        "key deletion on 'a', three undos and one redo, then a new stroke on 'b'",
        plan=[
            OBLIQUE,
            tool("move", 0.3),
            layer("a"),
            stroke(10, vertex=arm_vertex(30, 4), delta=(0, 0.05, 0)),
            stroke(30, vertex=arm_vertex(30, 4), delta=(0.03, 0, 0)),
            layer("b"),
            stroke(20, vertex=arm_vertex(24, 4), delta=(0, -0.04, 0)),
            weight(20, 0.5),
            layer("a"),
            delete_key(10),
            undo(),
            undo(),
            undo(),
            redo(),
            layer("b"),
            stroke(40, vertex=arm_vertex(30, 4), delta=(0.02, 0.02, 0)),
        ],
    ),
    dict(
        name="riggedsimple_bend",
        scene=RIGGED_SIMPLE,
        animation=None,
        frames_range=(0, 90),
        out="sample_scenes/RiggedSimple_blender_reexport/sessions/bend.json",
        description="RiggedSimple (a bending cylinder): move at frames 0 and 40, inflate at "
        "frame 80, smooth at 40; catmull-rom",
        plan=[
            camera((2.0, 5.0, 22.0), (2.0, 5.0, 0.0)),
            interpolation("catmull-rom"),
            tool("move", 1.5),
            stroke(0, near=(0.0, 5.0, 1.0), delta=(0.4, 0.0, 0.0), drags=2),
            stroke(40, near=(0.0, 5.0, 1.0), delta=(0.0, 0.3, 0.0)),
            tool("inflate", 1.2, 1.0, "linear"),
            stroke(80, near=(0.0, 2.0, 1.0)),
            tool("smooth", 1.5, 1.0, "smooth"),
            stroke(40, near=(0.5, 7.0, 1.0)),
        ],
    ),
    dict(
        name="fox_walk",
        scene=FOX,
        animation="Walk",
        frames_range=(0, 17),
        tolerance=1e-4,
        out="sample_scenes/Fox/sessions/walk.json",
        description="Fox, animation Walk: pull the tail up at frames 0 and 8, inflate the head "
        "at frame 16, step interpolation",
        plan=[
            camera((260.0, 40.0, 0.0), (0.0, 35.0, 0.0)),
            interpolation("step"),
            tool("move", 15.0),
            stroke(0, near=(0.0, 40.0, -70.0), delta=(0.0, 8.0, 0.0), drags=2),
            stroke(8, near=(0.0, 40.0, -70.0), delta=(0.0, 6.0, -4.0)),
            tool("inflate", 12.0, 1.0, "sphere"),
            stroke(16, near=(0.0, 60.0, 40.0)),
        ],
    ),
    dict(
        name="cesiumman_walk",
        scene=CESIUM_MAN,
        animation=None,
        frames_range=(0, 48),
        out="sample_scenes/CesiumMan/sessions/walk.json",
        description="CesiumMan: move the head at frames 0 and 24 (smooth), smooth the belly at "
        "12, erase at 36, then undo the erase; linear interpolation",
        plan=[
            camera((3.0, 0.9, 0.0), (0.0, 0.8, 0.0)),
            interpolation("linear"),
            tool("move", 0.12),
            stroke(0, near=(0.1, 1.4, 0.0), delta=(0.0, 0.04, 0.0)),
            stroke(24, near=(0.1, 1.4, 0.0), delta=(0.0, 0.0, 0.04), drags=2),
            tool("smooth", 0.15, 1.0, "linear"),
            stroke(12, near=(0.2, 0.9, 0.0)),
            tool("erase", 0.1, 1.0, "constant"),
            stroke(36, near=(0.1, 1.4, 0.0)),
            undo(),
        ],
    ),
]

# Sessions written elsewhere that the suite replays too.
EXISTING = [
    dict(
        name="arm_elbow_fix",
        scene=ARM,
        animation="bend90",
        session="sample_scenes/arm/sessions/elbow_fix.json",
        description="the sample session of sample_scenes/arm (written by pa_make_arm_scene)",
        golden_frames=[0, 12, 24, 30, 40, 48],
    ),
    dict(
        name="arm_poses_elbow_pose_fix",
        scene="sample_scenes/arm_poses/arm_poses.gltf",
        animation="bend",
        session="sample_scenes/arm_poses/sessions/elbow_pose_fix.json",
        description="a pose-driven layer (driver forearm, radius 0.6): the elbow fix keyed at "
        "frame 48 of clip bend (elbow at 90 degrees) grows with the elbow's bend (written by "
        "pa_make_arm_scene --poses)",
        golden_frames=[0, 12, 24, 36, 48],
    ),
]

VIEWPORT = {"width": 960, "height": 540}

# ---------------------------------------------------------------- turning a plan into events


class Generator:
    def __init__(self, exe, spec):
        self.exe, self.spec = exe, spec
        self.events = []
        self.explained = []
        self.triangles = S.triangles_of(exe, spec["scene"], spec.get("animation"))
        self.frame = None
        self.camera_event = None

    def document(self, with_notes=True):
        document = {"format": "pointanim-session", "version": 1, "viewport": dict(VIEWPORT)}
        if with_notes:
            document[
                "description"
            ] = "%s, animation %s: %s (generated by tools/make_sessions.py)" % (
                os.path.basename(self.spec["scene"]),
                self.spec.get("animation") or 0,
                self.spec["description"],
            )
            document["strokes"] = self.explained
        document["events"] = list(self.events)
        return document

    def displayed(self, frame):
        """Displayed positions at `frame` after the events written so far."""
        _, frames = S.replay_frames(
            self.exe,
            self.spec["scene"],
            self.document(False),
            frames_range=(frame, frame),
            animation=self.spec.get("animation"),
        )
        return frames[frame]

    def go_to(self, frame):
        if frame != self.frame:
            self.events.append({"type": "frame", "frame": frame})
            self.frame = frame

    def camera(self):
        S.check(self.camera_event is not None, "a stroke before any camera in the plan")
        return S.Camera(self.camera_event, VIEWPORT)

    def visible(self, cam, positions, vertex):
        """True when the ray through `vertex` meets the surface first at that vertex, at an
        angle that is not grazing."""
        point = positions[vertex]
        direction = S.normalize(S.sub(point, cam.eye))
        hit = S.intersect(cam.eye, direction, positions, self.triangles)
        if hit is None or hit[0] < S.distance(point, cam.eye) * (1 - 1e-6):
            return False
        a, b, c = (positions[i] for i in self.triangles[hit[1]])
        normal = S.normalize(S.cross(S.sub(b, a), S.sub(c, a)))
        return abs(S.dot(normal, direction)) > 0.25

    def aim(self, plan, positions, cam):
        if plan["vertex"] is not None:
            S.check(
                self.visible(cam, positions, plan["vertex"]),
                "%s: vertex %d is hidden or grazing from the camera at frame %d"
                % (self.spec["name"], plan["vertex"], plan["frame"]),
            )
            return plan["vertex"]
        order = sorted(range(len(positions)), key=lambda i: S.distance(positions[i], plan["near"]))
        for vertex in order[:200]:
            if self.visible(cam, positions, vertex):
                return vertex
        raise S.Failure(
            "%s: no visible vertex near %s at frame %d"
            % (self.spec["name"], plan["near"], plan["frame"])
        )

    def add_stroke(self, plan):
        self.go_to(plan["frame"])
        positions = self.displayed(plan["frame"])
        cam = self.camera()
        vertex = self.aim(plan, positions, cam)
        grab = list(positions[vertex])
        delta = plan["delta"]
        in_plane = S.sub(delta, S.scale(cam.f, S.dot(delta, cam.f)))
        press = cam.pixel(grab)
        release = cam.pixel(S.add(grab, in_plane))
        index = len(self.events)
        self.events.append({"type": "press", "x": press[0], "y": press[1]})
        for k in range(1, plan["drags"] + 1):
            s = k / (plan["drags"] + 1)
            x, y = cam.pixel(S.add(grab, S.scale(in_plane, s)))
            # A small sideways wobble: drags are previews only and must not matter.
            self.events.append({"type": "drag", "x": x + 3.0 * math.sin(7 * s), "y": y})
        self.events.append({"type": "release", "x": release[0], "y": release[1]})
        entry = {
            "press_event": index,
            "frame": plan["frame"],
            "aim_vertex": vertex,
            "aim_world": [round(v, 6) for v in grab],
            "delta_world": [round(v, 6) for v in in_plane],
        }
        if plan["note"]:
            entry["note"] = plan["note"]
        self.explained.append(entry)

    def add_miss(self, plan):
        self.go_to(plan["frame"])
        positions = self.displayed(plan["frame"])
        cam = self.camera()
        x, y = plan["press"]
        S.check(
            S.intersect(cam.eye, cam.ray(x, y), positions, self.triangles) is None,
            "%s: the planned miss at %s hits the mesh" % (self.spec["name"], plan["press"]),
        )
        index = len(self.events)
        self.events.append({"type": "press", "x": float(x), "y": float(y)})
        for dx, dy in plan["drags"]:
            self.events.append({"type": "drag", "x": float(dx), "y": float(dy)})
        self.events.append(
            {"type": "release", "x": float(plan["release"][0]), "y": float(plan["release"][1])}
        )
        entry = {"press_event": index, "frame": plan["frame"], "miss": True}
        if plan["note"]:
            entry["note"] = plan["note"]
        self.explained.append(entry)

    def run(self):
        for item in self.spec["plan"]:
            if "stroke" in item:
                self.add_stroke(item["stroke"])
            elif "miss" in item:
                self.add_miss(item["miss"])
            else:
                if item["type"] == "camera":
                    self.camera_event = item
                self.events.append(dict(item))
        return self.document()


# A twentieth of a pixel: the press still lands within a few 1e-4 world units of its vertex.
PIXEL_TOLERANCE = 0.05


def compare_sessions(committed, generated, where):
    """Pixel differences between two versions of a session; anything else must be equal."""
    a, b = committed["events"], generated["events"]
    S.check(len(a) == len(b), "%s: %d events, the plan gives %d" % (where, len(a), len(b)))
    differences = []
    for index, (x, y) in enumerate(zip(a, b)):
        if x["type"] in ("press", "drag", "release") and x["type"] == y["type"]:
            differences += [abs(x["x"] - y["x"]), abs(x["y"] - y["y"])]
            S.check(
                max(differences[-2:]) <= PIXEL_TOLERANCE,
                "%s: event %d at (%r, %r), the plan gives (%r, %r)"
                % (where, index, x["x"], x["y"], y["x"], y["y"]),
            )
        else:
            S.check(x == y, "%s: event %d is %s, the plan gives %s" % (where, index, x, y))
    S.check(
        [dict(s, aim_world=None, delta_world=None) for s in committed["strokes"]]
        == [dict(s, aim_world=None, delta_world=None) for s in generated["strokes"]],
        "%s: the strokes aim at other vertices than the plan" % where,
    )
    return differences


def golden_frames(spec, frames_range):
    """Range ends, every stroke frame inside the range, and the midpoints between them."""
    first, last = frames_range
    keys = sorted(
        {i["stroke"]["frame"] for i in spec["plan"] if "stroke" in i}
        | {i["frame"] for i in spec["plan"] if i.get("type") == "delete_key"}
    )
    points = sorted({first, last} | {k for k in keys if first <= k <= last})
    chosen = set(points)
    for a, b in zip(points, points[1:]):
        if b - a > 1:
            chosen.add((a + b) // 2)
    return sorted(chosen)


def default_range(exe, scene, animation):
    info = json.loads(S.run(exe, "info", S.scene_path(scene), "--json").stdout)
    animations = info["animations"]
    if not animations:
        return (0, 0)
    chosen = (
        animations[0]
        if animation is None
        else next(a for a in animations if a["name"] == animation)
    )
    return (0, chosen["last_frame"])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exe", required=True, help="the built pointanim")
    parser.add_argument("--only", nargs="*", help="regenerate only these sessions")
    parser.add_argument(
        "--check",
        action="store_true",
        help="write nothing; require that the committed sessions and manifest are "
        "what the plans give (pixels to %g px)" % PIXEL_TOLERANCE,
    )
    args = parser.parse_args()
    entries = []
    for spec in SESSIONS:
        out = spec.get("out", "tests/sessions/sessions/%s.json" % spec["name"])
        frames_range = spec.get("frames_range") or default_range(
            args.exe, spec["scene"], spec.get("animation")
        )
        if args.check:
            document = Generator(args.exe, spec).run()
            with open(os.path.join(S.SOURCE_DIR, out)) as f:
                committed = json.load(f)
            worst = max([0.0] + compare_sessions(committed, document, out))
            print("%s: as planned (largest pixel difference %.2e)" % (out, worst))
        elif not args.only or spec["name"] in args.only:
            document = Generator(args.exe, spec).run()
            path = os.path.join(S.SOURCE_DIR, out)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with tempfile.NamedTemporaryFile("w", dir=os.path.dirname(path), delete=False) as f:
                json.dump(document, f, indent=1)
                f.write("\n")
            os.replace(f.name, path)
            print(
                "wrote %s (%d events, %d strokes)"
                % (out, len(document["events"]), len(document["strokes"]))
            )
        entries.append(
            {
                "name": spec["name"],
                "scene": spec["scene"],
                "animation": spec.get("animation"),
                "session": out,
                "frames_range": list(frames_range),
                "golden_frames": golden_frames(spec, frames_range),
                "tolerance": spec.get("tolerance", S.TOLERANCE),
                "description": spec["description"],
            }
        )
    for spec in EXISTING:
        entries.append(
            {
                "name": spec["name"],
                "scene": spec["scene"],
                "animation": spec["animation"],
                "session": spec["session"],
                "frames_range": list(default_range(args.exe, spec["scene"], spec["animation"])),
                "golden_frames": spec["golden_frames"],
                "tolerance": S.TOLERANCE,
                "description": spec["description"],
            }
        )
    manifest = {
        "comment": "written by tools/make_sessions.py; goldens by tools/record_goldens.py",
        "tolerance": S.TOLERANCE,
        "sessions": entries,
    }
    if args.check:
        S.check(
            S.load_manifest() == json.loads(json.dumps(manifest)),
            "%s is not what the plans give: run tools/make_sessions.py" % S.MANIFEST,
        )
        print("manifest as planned")
        return
    with open(S.MANIFEST, "w") as f:
        json.dump(manifest, f, indent=1)
        f.write("\n")
    print("wrote %s (%d sessions)" % (os.path.relpath(S.MANIFEST, S.SOURCE_DIR), len(entries)))


if __name__ == "__main__":
    main()
