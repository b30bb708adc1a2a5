#!/usr/bin/env python3
"""Property tests of strokes and keys, through the real `pointanim` and its PC2 output.

usage: properties.py --exe PATH/pointanim PROPERTY

Each PROPERTY builds sessions on the two-bone arm (sample_scenes/arm/arm.gltf), replays them and
checks a property of the spec (click-session-v1) against values this file computes on its own:
rays and the move plane from the spec's camera formula, the pick by its own ray cast, weights by
the spec's falloffs, bone rotations fitted to the skinned mesh. Registered one ctest per property
by CMakeLists.txt. Standard library only.
"""
import argparse
import json
import math
import os
import sys

import session_suite as S

ARM = "sample_scenes/arm/arm.gltf"
VIEWPORT = {"width": 960, "height": 540}
FRONT = S.look_at((1.0, 0.35, 4.0), (1.0, 0.35, 0.0))
OBLIQUE = S.look_at((2.2, 1.4, 3.4), (1.0, 0.3, 0.0), fov_y_deg=45.0)
ABOVE = S.look_at((0.0, 5.0, 0.6), (0.0, 0.0, 0.0), up=(0, 0, -1), fov_y_deg=50.0)
ARGS = None
CASES = {}


def case(function):
    CASES[function.__name__] = function
    return function


def arm_vertex(ring, segment):
    return 24 * ring + segment % 24


def session(events):
    return {
        "format": "pointanim-session",
        "version": 1,
        "viewport": dict(VIEWPORT),
        "events": events,
    }


def replay(events, animation, frames_range):
    return S.replay_frames(
        ARGS.exe, ARM, session(events), frames_range=frames_range, animation=animation
    )[1]


class Arm:
    """The arm of one animation: skinned positions of every frame and its triangles."""

    def __init__(self, animation):
        self.animation = animation
        self.skinned = replay([], animation, (0, 48))
        self.triangles = S.triangles_of(ARGS.exe, ARM, animation)

    def pick(self, camera_event, x, y, positions):
        """The spec's pick: the nearest hit of the pixel's ray with the displayed triangles."""
        cam = S.Camera(camera_event, VIEWPORT)
        direction = cam.ray(x, y)
        hit = S.intersect(cam.eye, direction, positions, self.triangles)
        S.check(hit is not None, "pixel (%g, %g) misses the arm" % (x, y))
        return S.add(cam.eye, S.scale(direction, hit[0]))


def stroke_events(frame, brush, press, release):
    return [
        {"type": "frame", "frame": frame},
        dict(brush, type="tool"),
        {"type": "press", "x": press[0], "y": press[1]},
        {"type": "drag", "x": (press[0] + release[0]) / 2 + 5, "y": press[1]},
        {"type": "release", "x": release[0], "y": release[1]},
    ]


@case
def grab_moves_by_drag_delta():
    """At the key frame the grabbed vertex moves by exactly the drag's world delta (times the
    strength), and every vertex by w_i * delta with the spec's falloff; delta from the spec's
    camera and plane formula, the pick from our own ray cast."""
    arm = Arm("bend90")
    frame = 30
    before = arm.skinned[frame]
    cam = S.Camera(OBLIQUE, VIEWPORT)
    grabbed = arm_vertex(30, 4)
    press = cam.pixel(before[grabbed])
    release = (press[0] + 23.5, press[1] - 17.25)
    checked = 0
    for falloff, strength in (
        ("smooth", 1.0),
        ("linear", 1.0),
        ("constant", 0.6),
        ("sphere", -0.8),
    ):
        brush = {"name": "move", "radius": 0.3, "strength": strength, "falloff": falloff}
        after = replay(
            [OBLIQUE] + stroke_events(frame, brush, press, release), "bend90", (frame, frame)
        )[frame]
        grab = arm.pick(OBLIQUE, press[0], press[1], before)
        S.check(
            S.distance(grab, before[grabbed]) < 1e-5, "the press does not hit vertex %d" % grabbed
        )
        delta = S.sub(cam.plane_point(release[0], release[1], grab), grab)
        S.check(0.02 < S.norm(delta) < 0.2, "drag delta %s" % delta)
        moved = S.sub(after[grabbed], before[grabbed])
        want = S.scale(
            delta, strength * S.FALLOFFS[falloff](S.distance(before[grabbed], grab) / 0.3)
        )
        S.check(
            S.distance(moved, want) < 1e-5,
            "%s: the grabbed vertex moved %s, the drag is %s "
            "(strength %g)" % (falloff, moved, delta, strength),
        )
        touched = 0
        for i, (x, y) in enumerate(zip(before, after)):
            t = S.distance(x, grab) / 0.3
            if abs(t - 1) < 1e-4:
                continue  # float rounding decides which side of the rim these fall on
            w = S.weight(S.distance(x, grab), 0.3, strength, falloff)
            touched += w != 0
            expect = S.add(x, S.scale(delta, w))
            S.check(
                S.distance(y, expect) < 1e-5,
                "%s: vertex %d at %s, want %s (w = %g)" % (falloff, i, list(y), expect, w),
            )
            checked += 1
        S.check(touched > 20, "%s: only %d vertices inside the brush" % (falloff, touched))
        print(
            "%-8s strength %4.1f: grabbed vertex moved by w * delta, |delta| = %.4f; %d "
            "vertices touched" % (falloff, strength, S.norm(delta), touched)
        )
    print("%d vertex positions checked" % checked)


@case
def untouched_outside_radius():
    """Vertices at distance >= radius from the grab point (at the stroke's frame) are exactly the
    layer-less mesh at every frame, for every tool; an erase leaves the offsets outside its
    radius exactly as they were."""
    arm = Arm("bend90")
    cam = S.Camera(FRONT, VIEWPORT)
    trials = [
        ("move", "smooth", 24, arm_vertex(26, 6), (0.0, 0.08, 0.0)),
        ("move", "constant", 40, arm_vertex(20, 6), (0.05, 0.0, 0.0)),
        ("smooth", "linear", 48, arm_vertex(20, 5), (0.0, 0.0, 0.0)),
        ("inflate", "sphere", 10, arm_vertex(12, 6), (0.0, 0.0, 0.0)),
    ]
    for name, falloff, frame, vertex, delta in trials:
        before = arm.skinned[frame]
        press = cam.pixel(before[vertex])
        release = cam.pixel(S.add(before[vertex], delta))
        brush = {"name": name, "radius": 0.2, "strength": 1.0, "falloff": falloff}
        frames = replay([FRONT] + stroke_events(frame, brush, press, release), "bend90", (0, 48))
        grab = arm.pick(FRONT, press[0], press[1], before)
        outside = [i for i, x in enumerate(before) if S.distance(x, grab) >= 0.2 * (1 + 1e-4)]
        inside = [i for i, x in enumerate(before) if S.distance(x, grab) < 0.2 * (1 - 1e-4)]
        S.check(
            len(inside) > 20 and len(outside) > 500,
            "%d inside, %d outside" % (len(inside), len(outside)),
        )
        for f in range(49):
            for i in outside:
                S.check(
                    frames[f][i] == arm.skinned[f][i],
                    "%s stroke at frame %d: vertex %d (outside the radius) differs from the "
                    "layer-less mesh at frame %d: %s vs %s"
                    % (name, frame, i, f, frames[f][i], arm.skinned[f][i]),
                )
        changed = sum(1 for i in inside if S.distance(frames[frame][i], before[i]) > 1e-6)
        S.check(changed > 0, "%s stroke changed nothing inside its radius" % name)
        print(
            "%-7s (%s) at frame %2d: %d vertices outside untouched on 49 frames, %d of %d inside "
            "changed" % (name, falloff, frame, len(outside), changed, len(inside))
        )
    # Erase: a wide move, then an erase with a smaller radius; outside the erase radius the
    # positions equal those of the replay without the erase, at every frame.
    frame, vertex = 30, arm_vertex(28, 6)
    before = arm.skinned[frame]
    press = cam.pixel(before[vertex])
    move = [FRONT] + stroke_events(
        frame,
        {"name": "move", "radius": 0.5, "falloff": "constant"},
        press,
        cam.pixel(S.add(before[vertex], (0.0, 0.06, 0.0))),
    )
    moved = replay(move, "bend90", (0, 48))
    displayed = moved[frame]
    erase_press = cam.pixel(displayed[vertex])
    erased = replay(
        move + stroke_events(frame, {"name": "erase", "radius": 0.2}, erase_press, erase_press),
        "bend90",
        (0, 48),
    )
    grab = arm.pick(FRONT, erase_press[0], erase_press[1], displayed)
    outside = [i for i, x in enumerate(displayed) if S.distance(x, grab) >= 0.2 * (1 + 1e-4)]
    for f in range(49):
        for i in outside:
            S.check(
                erased[f][i] == moved[f][i],
                "erase changed vertex %d outside its radius at " "frame %d" % (i, f),
            )
    S.check(
        S.distance(erased[frame][vertex], before[vertex]) < 1e-5, "the erase centre keeps an offset"
    )
    print("erase: %d vertices outside its radius keep their offsets on 49 frames" % len(outside))


def fit_rotation(a_points, b_points, axis):
    """The rotation about `axis` (a unit basis vector) and translation taking a_points to
    b_points, fitted by least squares; checked to be exact to 1e-5 (rigid motion)."""
    k = axis.index(1.0)
    plane = [c for c in range(3) if c != k]
    ca = [sum(p[c] for p in a_points) / len(a_points) for c in range(3)]
    cb = [sum(p[c] for p in b_points) / len(b_points) for c in range(3)]
    sin_sum = cos_sum = 0.0
    for a, b in zip(a_points, b_points):
        u, v = S.sub(a, ca), S.sub(b, cb)
        cos_sum += u[plane[0]] * v[plane[0]] + u[plane[1]] * v[plane[1]]
        sin_sum += u[plane[0]] * v[plane[1]] - u[plane[1]] * v[plane[0]]
    angle = math.atan2(sin_sum, cos_sum)

    def rotate(vector):
        out = list(vector)
        c, s = math.cos(angle), math.sin(angle)
        out[plane[0]] = c * vector[plane[0]] - s * vector[plane[1]]
        out[plane[1]] = s * vector[plane[0]] + c * vector[plane[1]]
        return out

    worst = max(S.distance(S.add(rotate(S.sub(a, ca)), cb), b) for a, b in zip(a_points, b_points))
    S.check(worst < 1e-5, "the bone does not move rigidly about %s (residual %g)" % (axis, worst))
    return angle, rotate


def check_offsets_rotate(arm, after, key_frame, bone_vertices, axis, touched_min, what):
    """The displayed offsets (after - skinned) at every frame are the rotation of the offsets at
    the key frame by the bone's rotation between the two frames, to 1e-4."""
    offsets = {
        f: [S.sub(after[f][i], arm.skinned[f][i]) for i in range(len(after[f]))] for f in after
    }
    touched = [i for i in bone_vertices if S.norm(offsets[key_frame][i]) > 1e-3]
    S.check(
        len(touched) >= touched_min, "%s: only %d vertices carry an offset" % (what, len(touched))
    )
    largest_angle = 0.0
    for f in sorted(after):
        angle, rotate = fit_rotation(
            [arm.skinned[key_frame][i] for i in bone_vertices],
            [arm.skinned[f][i] for i in bone_vertices],
            axis,
        )
        largest_angle = max(largest_angle, abs(angle))
        for i in touched:
            want = rotate(offsets[key_frame][i])
            S.check(
                S.distance(offsets[f][i], want) < 1e-4,
                "%s: frame %d, vertex %d: offset %s, the keyed offset turned by %.2f degrees "
                "is %s" % (what, f, i, offsets[f][i], math.degrees(angle), want),
            )
    S.check(
        largest_angle > math.radians(60),
        "%s: the bone turns only %.1f degrees" % (what, math.degrees(largest_angle)),
    )
    print(
        "%s: %d offsets follow the bone on %d frames (it turns up to %.1f degrees)"
        % (what, len(touched), len(after), math.degrees(largest_angle))
    )


@case
def offset_turns_with_rigid_arm():
    """Animation turn: an offset keyed on the upper arm (far from the elbow) turns with the arm;
    at every other frame it is the keyed offset rotated about +Y by the arm's rotation."""
    arm = Arm("turn")
    cam = S.Camera(ABOVE, VIEWPORT)
    key_frame, vertex = 12, arm_vertex(5, 0)
    before = arm.skinned[key_frame]
    press = cam.pixel(before[vertex])
    release = cam.pixel(S.add(before[vertex], (0.04, 0.0, 0.05)))
    brush = {"name": "move", "radius": 0.15, "falloff": "smooth"}
    after = replay([ABOVE] + stroke_events(key_frame, brush, press, release), "turn", (0, 48))
    # The upper arm proper: weight 1 on `upper` for x < 0.8 (rings 0..15) plus the cap centre.
    upper = list(range(0, 16 * 24)) + [41 * 24]
    check_offsets_rotate(arm, after, key_frame, upper, [0.0, 1.0, 0.0], 10, "upper arm (turn)")


@case
def offset_follows_forearm():
    """Animation bend90: an offset keyed on the forearm far from the elbow stays constant in the
    forearm's frame as the elbow bends, keyed at rest (frame 0) or fully bent (frame 48)."""
    arm = Arm("bend90")
    cam = S.Camera(FRONT, VIEWPORT)
    # Weight 1 on `forearm` for x > 1.2: rings 25..40 and the tip cap centre.
    forearm = list(range(25 * 24, 41 * 24)) + [41 * 24 + 1]
    for key_frame in (0, 48):
        vertex = arm_vertex(32, 6)
        before = arm.skinned[key_frame]
        press = cam.pixel(before[vertex])
        release = cam.pixel(S.add(before[vertex], (0.03, 0.05, 0.0)))
        brush = {"name": "move", "radius": 0.2, "falloff": "linear"}
        after = replay([FRONT] + stroke_events(key_frame, brush, press, release), "bend90", (0, 48))
        check_offsets_rotate(
            arm,
            after,
            key_frame,
            forearm,
            [0.0, 0.0, 1.0],
            10,
            "forearm keyed at frame %d (bend90)" % key_frame,
        )


def spec_interpolation(mode, keys, values, frame):
    """The spec's evaluation at `frame` of keys k_0 < ... < k_n with vector values p_i."""
    if frame <= keys[0]:
        return values[0]
    if frame >= keys[-1]:
        return values[-1]
    i = max(j for j in range(len(keys)) if keys[j] <= frame)
    h = keys[i + 1] - keys[i]
    s = (frame - keys[i]) / h
    if mode == "step":
        return values[i]
    if mode == "linear":
        return [a + s * (b - a) for a, b in zip(values[i], values[i + 1])]

    def tangent(j):
        if j == 0 or j == len(keys) - 1:
            return [0.0, 0.0, 0.0]
        return [(b - a) / (keys[j + 1] - keys[j - 1]) for a, b in zip(values[j - 1], values[j + 1])]

    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    m0, m1 = tangent(i), tangent(i + 1)
    return [
        h00 * a + h10 * h * ma + h01 * b + h11 * h * mb
        for a, ma, b, mb in zip(values[i], m0, values[i + 1], m1)
    ]


@case
def interpolation_modes_between_keys():
    """bend90 never moves the upper arm, so its tangent frames are the same at every frame and
    the displayed offsets interpolate exactly as the spec's formulas: with keys at frames 8, 20
    and 40 (offsets read at the key frames), every frame 0..48 of step, linear and catmull-rom
    (interior tangent (p_2 - p_0) / (k_2 - k_0), zero end tangents) matches to 1e-5."""
    arm = Arm("bend90")
    cam = S.Camera(FRONT, VIEWPORT)
    vertex = arm_vertex(8, 6)
    S.check(
        all(arm.skinned[f][vertex] == arm.skinned[0][vertex] for f in range(49)),
        "the upper arm moves in bend90",
    )
    brush = {"name": "move", "radius": 0.2, "falloff": "smooth"}
    keys = [8, 20, 40]
    deltas = [(0.0, 0.06, 0.0), (0.05, -0.02, 0.0), (-0.03, -0.05, 0.0)]
    strokes = []
    for frame, delta in zip(keys, deltas):
        press = cam.pixel(arm.skinned[frame][vertex])
        strokes += stroke_events(
            frame, brush, press, cam.pixel(S.add(arm.skinned[frame][vertex], delta))
        )
    neighbours = [arm_vertex(8, 5), arm_vertex(9, 6), arm_vertex(7, 7)]
    for mode in ("step", "linear", "catmull-rom"):
        frames = replay(
            [FRONT, {"type": "interpolation", "mode": mode}] + strokes, "bend90", (0, 48)
        )
        for v in [vertex] + neighbours:
            offsets = {f: S.sub(frames[f][v], arm.skinned[f][v]) for f in frames}
            values = [offsets[k] for k in keys]
            S.check(S.norm(values[1]) > 1e-3, "vertex %d carries no offset" % v)
            for f in range(49):
                want = spec_interpolation(mode, keys, values, f)
                S.check(
                    S.distance(offsets[f], want) < 1e-5,
                    "%s, vertex %d, frame %d: offset %s, the spec's formula gives %s"
                    % (mode, v, f, offsets[f], want),
                )
        middle = spec_interpolation(mode, keys, [offsets[k] for k in keys], 30)
        print(
            "%-11s: 4 vertices x 49 frames match the spec (vertex %d at frame 30: %s)"
            % (mode, neighbours[-1], [round(c, 5) for c in middle])
        )
    # The three modes really differ between the keys (the test would not notice otherwise).
    S.check(
        spec_interpolation("linear", keys, values, 30)
        != spec_interpolation("catmull-rom", keys, values, 30),
        "linear and catmull-rom coincide at frame 30",
    )


@case
def misses_change_nothing():
    """The recorded arm_misses session gives the same PC2 bytes as the same session with its
    missing strokes (press to release) cut out: a press that hits nothing changes nothing, and
    its drags and release are ignored even when they pass over the arm."""
    path = os.path.join(S.SOURCE_DIR, "tests", "sessions", "sessions", "arm_misses.json")
    with open(path) as f:
        document = json.load(f)
    misses = [s["press_event"] for s in document["strokes"] if s.get("miss")]
    S.check(len(misses) >= 3, "arm_misses has %d misses" % len(misses))
    events, skipping = [], False
    for index, event in enumerate(document["events"]):
        if index in misses:
            skipping = True
        if not skipping:
            events.append(event)
        if skipping and event["type"] == "release":
            skipping = False
    S.check(len(events) < len(document["events"]) - 2 * len(misses), "nothing was cut")
    recorded = S.replay_frames(ARGS.exe, ARM, path, frames_range=(0, 48), animation="bend90")[0]
    cut = S.replay_frames(
        ARGS.exe, ARM, dict(document, events=events), frames_range=(0, 48), animation="bend90"
    )[0]
    S.check(recorded == cut, "the misses of arm_misses change the output")
    nothing = S.replay_frames(
        ARGS.exe,
        ARM,
        session([e for e in events if e["type"] not in ("press", "drag", "release")]),
        frames_range=(0, 48),
        animation="bend90",
    )[0]
    S.check(recorded != nothing, "the strokes of arm_misses that hit change nothing")
    print("%d missed strokes cut out: identical PC2 (%d bytes)" % (len(misses), len(recorded)))


# ---------------------------------------------------------------- layer stacks
# (layers-and-poses.md: "The stack", "Editing is what you see")


def layer(name):
    return {"type": "layer", "name": name}


def weight(frame, value):
    return {"type": "weight", "frame": frame, "value": value}


def check_brush_result(before, after, grab, delta, radius, strength, falloff, skip=(), what=""):
    """Every vertex is where the move brush put it: X_i + w_i * delta (vertices in `skip` and
    those on the rim are left out); returns the number of touched vertices checked."""
    touched = 0
    for i, (x, y) in enumerate(zip(before, after)):
        if i in skip or abs(S.distance(x, grab) / radius - 1) < 1e-4:
            continue
        w = S.weight(S.distance(x, grab), radius, strength, falloff)
        touched += w != 0
        expect = S.add(x, S.scale(delta, w))
        S.check(
            S.distance(y, expect) < 1e-5,
            "%s: vertex %d at %s, the brush put it at %s (w = %g)" % (what, i, list(y), expect, w),
        )
    return touched


def move_stroke(arm, frame, positions, vertex, offset, brush):
    """The events of a move stroke at `frame` grabbing `vertex` of `positions` and releasing
    `offset` pixels away, and the grab point and world delta our own ray cast and plane give."""
    cam = S.Camera(OBLIQUE, VIEWPORT)
    press = cam.pixel(positions[vertex])
    release = (press[0] + offset[0], press[1] + offset[1])
    grab = arm.pick(OBLIQUE, press[0], press[1], positions)
    delta = S.sub(cam.plane_point(release[0], release[1], grab), grab)
    return stroke_events(frame, brush, press, release), grab, delta


@case
def stack_weighted_layer_shows_the_brush():
    """A stroke at a key frame on a weighted layer above a keyed one makes the displayed mesh
    exactly what the brush produced (to 1e-5); between weight keys the layer's contribution
    scales with the interpolated weight."""
    arm = Arm("bend90")
    frame = 30
    brush = {"name": "move", "radius": 0.3, "strength": 1.0, "falloff": "smooth"}
    first, _, _ = move_stroke(arm, frame, arm.skinned[frame], arm_vertex(28, 4), (12, -9), brush)
    base = [OBLIQUE] + first + [layer("fix"), weight(0, 0.0), weight(frame, 0.4)]
    before = replay(base, "bend90", (frame, frame))[frame]
    second, grab, delta = move_stroke(arm, frame, before, arm_vertex(30, 4), (-15, 20), brush)
    events = base + second
    after = replay(events, "bend90", (0, 48))
    touched = check_brush_result(
        before, after[frame], grab, delta, 0.3, 1.0, "smooth", what="weighted layer"
    )
    S.check(touched > 20, "only %d vertices touched" % touched)
    # Held weight 0.4 against the weight track 0 -> 0.4 (catmull-rom, two keys: 0.2 at frame 15).
    held = replay(base[:-2] + [weight(frame, 0.4)] + second, "bend90", (15, 15))[15]
    muted = replay(events + [{"type": "mute", "value": True}], "bend90", (15, 15))[15]
    worst, largest = 0.0, 0.0
    for v in range(len(muted)):
        half = S.scale(S.sub(held[v], muted[v]), 0.5)
        largest = max(largest, S.norm(half))
        worst = max(worst, S.distance(S.sub(after[15][v], muted[v]), half))
    S.check(largest > 0.01, "the weighted layer shows %g at frame 15" % largest)
    S.check(worst < 1e-5, "at frame 15 the layer shows not half its held-weight offset (%g)" % worst)
    print(
        "%d vertices where the brush put them at the key; at frame 15 the contribution is half "
        "(largest %.4f, off by %.1e)" % (touched, largest, worst)
    )


HOLE = 0.12  # the radius of the fully masked disc


@case
def stack_masked_layer_shows_the_brush():
    """Mask painting: a constant mask stroke of strength 1 zeroes the mask inside its radius, one
    of strength 0.5 halves it. A move stroke on the masked layer then makes every vertex with a
    mask above zero exactly what the brush produced; fully masked vertices stay where they were."""
    arm = Arm("bend90")
    frame = 24
    before = arm.skinned[frame]
    cam = S.Camera(OBLIQUE, VIEWPORT)
    centre = arm_vertex(30, 4)
    pixel = cam.pixel(before[centre])
    hole = arm.pick(OBLIQUE, pixel[0], pixel[1], before)
    mask_events = [
        OBLIQUE,
        layer("masked"),
        {"type": "frame", "frame": frame},
        {"type": "tool", "name": "mask", "radius": 0.25, "strength": 0.5, "falloff": "constant"},
        {"type": "press", "x": pixel[0], "y": pixel[1]},
        {"type": "release", "x": pixel[0], "y": pixel[1]},
        {"type": "tool", "name": "mask", "radius": HOLE, "strength": 1.0, "falloff": "constant"},
        {"type": "press", "x": pixel[0], "y": pixel[1]},
        {"type": "release", "x": pixel[0], "y": pixel[1]},
    ]
    shown = replay(mask_events, "bend90", (frame, frame))[frame]
    S.check(shown == before, "a mask stroke moved the mesh")
    brush = {"name": "move", "radius": 0.3, "strength": 1.0, "falloff": "smooth"}
    stroke, grab, delta = move_stroke(arm, frame, before, arm_vertex(29, 5), (10, -25), brush)
    after = replay(mask_events + stroke, "bend90", (frame, frame))[frame]
    masked = {i for i, x in enumerate(before) if S.distance(x, hole) < HOLE - 1e-4}
    rim = {i for i, x in enumerate(before) if abs(S.distance(x, hole) - HOLE) < 1e-4}
    S.check(len(masked) > 5, "only %d vertices fully masked" % len(masked))
    for i in masked:
        S.check(after[i] == before[i], "fully masked vertex %d moved" % i)
    touched = check_brush_result(
        before, after, grab, delta, 0.3, 1.0, "smooth", skip=masked | rim, what="masked layer"
    )
    S.check(touched > 20, "only %d vertices touched" % touched)
    # Unmasking with strength 1 restores the mask: the same stroke then moves the hole too.
    unmask = [
        {"type": "tool", "name": "unmask", "radius": 0.3, "strength": 1.0, "falloff": "constant"},
        {"type": "press", "x": pixel[0], "y": pixel[1]},
        {"type": "release", "x": pixel[0], "y": pixel[1]},
    ]
    healed = replay(mask_events + unmask + stroke, "bend90", (frame, frame))[frame]
    moved = sum(1 for i in masked if healed[i] != before[i])
    S.check(moved == len(masked), "after unmask only %d of %d vertices move" % (moved, len(masked)))
    print(
        "%d fully masked vertices stayed, %d touched vertices where the brush put them; unmask "
        "frees all %d" % (len(masked), touched, len(masked))
    )


def two_layer_events(arm, frame):
    brush = {"name": "move", "radius": 0.2, "strength": 1.0, "falloff": "smooth"}
    a, _, _ = move_stroke(arm, frame, arm.skinned[frame], arm_vertex(6, 4), (0, -25), brush)
    b, _, _ = move_stroke(arm, frame, arm.skinned[frame], arm_vertex(32, 4), (20, 0), brush)
    return [OBLIQUE, layer("upper")] + a + [layer("lower")] + b


@case
def stack_mute_and_solo():
    """Two layers on far apart parts of the arm: muting one shows the skinned mesh there and the
    other layer unchanged; soloing one hides the other; a stroke on a muted layer is ignored."""
    arm = Arm("bend90")
    frame = 20
    events = two_layer_events(arm, frame)
    both = replay(events, "bend90", (frame, frame))[frame]
    skinned = arm.skinned[frame]
    near_a = {i for i, x in enumerate(skinned) if S.distance(x, skinned[arm_vertex(6, 4)]) < 0.2}
    near_b = {i for i, x in enumerate(skinned) if S.distance(x, skinned[arm_vertex(32, 4)]) < 0.2}
    S.check(not (near_a & near_b), "the two strokes overlap")
    S.check(any(both[i] != skinned[i] for i in near_a), "layer upper shows nothing")
    S.check(any(both[i] != skinned[i] for i in near_b), "layer lower shows nothing")

    def expect(positions, shows_a, shows_b, what):
        for i, x in enumerate(positions):
            if i in near_a:
                want = both[i] if shows_a else skinned[i]
            elif i in near_b:
                want = both[i] if shows_b else skinned[i]
            else:
                want = skinned[i]
            S.check(S.distance(x, want) < 1e-6, "%s: vertex %d at %s, want %s" % (what, i, x, want))

    mute_upper = events + [layer("upper"), {"type": "mute", "value": True}]
    expect(replay(mute_upper, "bend90", (frame, frame))[frame], False, True, "upper muted")
    solo_upper = events + [layer("upper"), {"type": "solo", "value": True}]
    expect(replay(solo_upper, "bend90", (frame, frame))[frame], True, False, "upper solo")
    unsolo = solo_upper + [{"type": "solo", "value": False}]
    expect(replay(unsolo, "bend90", (frame, frame))[frame], True, True, "solo off again")
    # A stroke on the muted layer is ignored with a warning: nothing changes.
    brush = {"name": "move", "radius": 0.2, "strength": 1.0, "falloff": "smooth"}
    extra, _, _ = move_stroke(arm, frame, skinned, arm_vertex(6, 4), (0, 30), brush)
    ignored = replay(mute_upper + extra + [{"type": "mute", "value": False}], "bend90", (frame, frame))
    expect(ignored[frame], True, True, "stroke on a muted layer")
    print("mute, solo and a stroke on a muted layer: %d + %d vertices checked" % (len(near_a), len(near_b)))


@case
def stack_undo_across_layers():
    """One history for the stack: undo walks back strokes and weight keys of both layers in
    commit order, redo walks forward again, to the same positions."""
    arm = Arm("bend90")
    frame = 20
    events = two_layer_events(arm, frame) + [weight(frame, 0.5)]
    states = [replay(events, "bend90", (frame, frame))[frame]]
    for k in range(1, 4):
        states.append(replay(events + [{"type": "undo"}] * k, "bend90", (frame, frame))[frame])
    skinned = arm.skinned[frame]
    S.check(states[3] == skinned, "three undos do not give the skinned mesh")
    without_weight = replay(events[:-1], "bend90", (frame, frame))[frame]
    S.check(states[1] == without_weight, "the first undo does not remove the weight key")
    only_upper = replay(events[: events.index(layer("lower"))], "bend90", (frame, frame))[frame]
    S.check(states[2] == only_upper, "the second undo does not remove the lower layer's stroke")
    redone = replay(events + [{"type": "undo"}] * 3 + [{"type": "redo"}] * 3, "bend90", (frame, frame))
    S.check(redone[frame] == states[0], "three redos do not give the edited mesh back")
    print("undo x3 walks back weight, lower stroke, upper stroke; redo x3 restores every bit")


def main():
    global ARGS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exe", required=True)
    parser.add_argument("case", choices=sorted(CASES))
    ARGS = parser.parse_args()
    try:
        CASES[ARGS.case]()
    except S.Failure as failure:
        print("FAILED %s: %s" % (ARGS.case, failure))
        return 1
    print("passed %s" % ARGS.case)
    return 0


if __name__ == "__main__":
    sys.exit(main())
