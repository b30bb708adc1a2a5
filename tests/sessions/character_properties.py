#!/usr/bin/env python3
"""Independent oracles for the real characters, through the real `pointanim` and its PC2 output.

usage: character_properties.py --exe PATH/pointanim CASE

The goldens of sample_scenes/ (CesiumMan, Fox, RiggedSimple, SimpleSkin) are written by the code
under test; these cases check properties that hold whatever the tangent-frame method is, with
values this file computes on its own (the spec's camera, ray cast and falloffs as in
properties.py, the skin weights read by gltf_skin.py, rotations fitted to the skinned mesh):

- rigid_turn.<region>: a region every vertex of which one joint carries alone moves rigidly, so
  an offset keyed there is, at every frame, the keyed offset turned by the region's fitted
  (Kabsch) rotation between the two frames;
- second_stroke.<character>: a move stroke on a frame that already shows offsets moves every
  vertex by exactly w_i * delta from what was displayed, delta from the spec's move plane and
  w_i from the spec's falloff of the distance between the displayed vertex and the pick;
- offset_length.<character>: an offset's length never changes between frames (frames are
  orthonormal): one key shows the same length at every frame, and with two keys under step
  interpolation each frame shows the length of the key it holds.

Registered one ctest per case by CMakeLists.txt. Standard library only.
"""
import argparse
import math
import sys

import gltf_skin
import session_suite as S

ARGS = None
VIEWPORT = {"width": 960, "height": 540}
CASES = {}

CHARACTERS = {
    "cesiumman": dict(scene="sample_scenes/CesiumMan/CesiumMan.glb", animation=None),
    "fox": dict(scene="sample_scenes/Fox/Fox.glb", animation="Run"),
    "riggedsimple": dict(
        scene="sample_scenes/RiggedSimple_blender_reexport/RiggedSimple.glb", animation=None
    ),
    "simpleskin": dict(scene="sample_scenes/SimpleSkin/SimpleSkin.gltf", animation=None),
}


class PropertyViolated(S.Failure):
    """The property itself does not hold (as opposed to a set-up that went wrong)."""


def check_property(condition, message):
    if not condition:
        raise PropertyViolated(message)


def case(name):
    def register(function):
        CASES[name] = function
        return function

    return register


def session(events):
    document = S.empty_session(dict(VIEWPORT))
    document["events"] = events
    return document


def stroke_events(frame, brush, press, release):
    return [
        {"type": "frame", "frame": frame},
        dict(brush, type="tool"),
        {"type": "press", "x": press[0], "y": press[1]},
        {"type": "drag", "x": (press[0] + release[0]) / 2 + 3, "y": press[1]},
        {"type": "release", "x": release[0], "y": release[1]},
    ]


# ---------------------------------------------------------------- geometry of our own


def fitted_rotation(a_points, b_points):
    """The rotation R and the centroids (ca, cb) minimising sum |R (a - ca) - (b - cb)|^2
    (Horn's quaternion form of the Kabsch fit, the 4 x 4 eigenproblem solved by Jacobi
    rotations in double precision), and the largest residual of the fit."""
    n = len(a_points)
    ca = [sum(p[c] for p in a_points) / n for c in range(3)]
    cb = [sum(p[c] for p in b_points) / n for c in range(3)]
    m = [[0.0] * 3 for _ in range(3)]
    for a, b in zip(a_points, b_points):
        u, v = S.sub(a, ca), S.sub(b, cb)
        for i in range(3):
            for j in range(3):
                m[i][j] += u[i] * v[j]
    (sxx, sxy, sxz), (syx, syy, syz), (szx, szy, szz) = m
    k = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ]
    vectors = [[float(i == j) for j in range(4)] for i in range(4)]
    for _ in range(100):
        off = max(abs(k[i][j]) for i in range(4) for j in range(4) if i != j)
        if off < 1e-15 * max(1.0, max(abs(k[i][i]) for i in range(4))):
            break
        for p in range(4):
            for q in range(p + 1, 4):
                if abs(k[p][q]) < 1e-300:
                    continue
                theta = (k[q][q] - k[p][p]) / (2 * k[p][q])
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1))
                c = 1 / math.sqrt(t * t + 1)
                s = t * c
                for r in range(4):
                    kp, kq = k[r][p], k[r][q]
                    k[r][p], k[r][q] = c * kp - s * kq, s * kp + c * kq
                for r in range(4):
                    kp, kq = k[p][r], k[q][r]
                    k[p][r], k[q][r] = c * kp - s * kq, s * kp + c * kq
                for r in range(4):
                    vp, vq = vectors[r][p], vectors[r][q]
                    vectors[r][p], vectors[r][q] = c * vp - s * vq, s * vp + c * vq
    best = max(range(4), key=lambda i: k[i][i])
    w, x, y, z = (vectors[r][best] for r in range(4))
    rotation = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    residual = max(
        S.distance(S.add(apply(rotation, S.sub(a, ca)), cb), b) for a, b in zip(a_points, b_points)
    )
    return rotation, residual


def apply(matrix, vector):
    return [sum(matrix[i][j] * vector[j] for j in range(3)) for i in range(3)]


def rotation_angle(matrix):
    cosine = (matrix[0][0] + matrix[1][1] + matrix[2][2] - 1) / 2
    return math.degrees(math.acos(max(-1.0, min(1.0, cosine))))


class Character:
    """A character's skinned positions at every frame of its range, its triangles and size."""

    def __init__(self, name):
        self.name = name
        self.scene = CHARACTERS[name]["scene"]
        self.animation = CHARACTERS[name]["animation"]
        self.skinned = S.replay_frames(
            ARGS.exe, self.scene, S.empty_session(), animation=self.animation
        )[1]
        self.frames = sorted(self.skinned)
        self.triangles = S.triangles_of(ARGS.exe, self.scene, self.animation)
        rest = self.skinned[self.frames[0]]
        low = [min(p[c] for p in rest) for c in range(3)]
        high = [max(p[c] for p in rest) for c in range(3)]
        self.size = S.distance(low, high)
        self.incident = [[] for _ in rest]
        for index, triangle in enumerate(self.triangles):
            for v in set(triangle):
                self.incident[v].append(index)

    def replay(self, events):
        return S.replay_frames(
            ARGS.exe, self.scene, session(events), frames_range=(self.frames[0], self.frames[-1]),
            animation=self.animation,
        )[1]

    def normal(self, positions, vertex):
        total = [0.0, 0.0, 0.0]
        for index in self.incident[vertex]:
            a, b, c = (positions[i] for i in self.triangles[index])
            total = S.add(total, S.cross(S.sub(b, a), S.sub(c, a)))
        return S.normalize(total)

    def facing_camera(self, positions, vertex, distance):
        """A camera on the vertex's normal looking at it, checked with our own ray cast to see
        the vertex first (nothing of the mesh in front of it)."""
        point = positions[vertex]
        n = self.normal(positions, vertex)
        axes = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
        up = min(axes, key=lambda a: abs(S.dot(a, n)))
        event = S.look_at(S.add(point, S.scale(n, distance)), point, up, fov_y_deg=30.0)
        cam = S.Camera(event, VIEWPORT)
        hit = S.intersect(cam.eye, cam.ray(*cam.pixel(point)), positions, self.triangles)
        S.check(hit is not None, "%s: vertex %d is not hit from its normal" % (self.name, vertex))
        S.check(
            abs(hit[0] - distance) < 1e-4 * self.size,
            "%s: vertex %d is hidden from its normal (hit at %g, want %g)"
            % (self.name, vertex, hit[0], distance),
        )
        return event, cam

    def pick(self, cam, pixel, positions):
        direction = cam.ray(*pixel)
        hit = S.intersect(cam.eye, direction, positions, self.triangles)
        S.check(hit is not None, "%s: pixel %s misses" % (self.name, pixel))
        return S.add(cam.eye, S.scale(direction, hit[0]))


def offsets(displayed, skinned):
    return [S.sub(d, s) for d, s in zip(displayed, skinned)]


# ---------------------------------------------------------------- rigid regions

# Rigid regions: the triangles all three corners of which one joint carries alone (normalised
# weight >= 0.999, gltf_skin.Skin.carried_by), so they move exactly rigidly whatever the rest of
# the skin does. CesiumMan's left forearm (about 100 degrees over its walk); the Fox's left hind
# foot in Run (about 98 degrees). The Fox's front legs have such triangles too, but they lie where
# the leg bends: the surface two rings around them turns 20-50 degrees away from them, so no frame
# method that looks at a neighbourhood could follow them; the foot's two-ring turns within 2.
RIGID_REGIONS = {
    "cesiumman_forearm": ("cesiumman", "Skeleton_arm_joint_L__2_"),
    "fox_leg": ("fox", "b_LeftFoot02_018"),
}

# An offset keyed on a rigid region, at another frame, differs from the keyed offset turned by
# the region's fitted rotation by at most RIGID_TOLERANCE of its length (plus float rounding).
# Why 5 % (2.9 degrees): a frame is built from a neighbourhood (today's relax reaches ten rings),
# and on these small regions that neighbourhood is not all rigid: measured with our own fits, the
# surface within two rings of each region triangle turns up to 1.7 degrees (CesiumMan) and 1.9
# degrees (the Fox's foot) away from the region, and today's frames on CesiumMan's forearm follow
# the region to 2.2 % (1.3 degrees). What the check is for fails by far more: an offset left in
# world space (or in the rest pose's frame) is off by 2 sin(angle / 2) of its length, 1.5 for
# these regions, and one turned the other way round by 2 sin(angle).
RIGID_TOLERANCE = 0.05
# The regions must turn this much over the clip, so that those failures cannot hide.
RIGID_MIN_TURN_DEGREES = 45.0


def rigid_turn(region, key_frame=0):
    character_name, joint = RIGID_REGIONS[region]
    ch = Character(character_name)
    skin = gltf_skin.Skin(S.scene_path(ch.scene))
    S.check(len(skin.rest) == len(ch.skinned[key_frame]), "the glTF reader and the host disagree")
    carried = set(skin.carried_by(joint))
    triangles = [t for t in ch.triangles if all(v in carried for v in t)]
    region_vertices = sorted({v for t in triangles for v in t})
    S.check(
        len(triangles) >= 3, "%s: only %d triangles on %s alone" % (region, len(triangles), joint)
    )
    key = ch.skinned[key_frame]
    # One move stroke per region triangle, pressed on its first corner as seen along that
    # corner's normal, a small drag in the view plane; all at the key frame.
    events, strokes = [], 0
    for triangle in triangles:
        corner = triangle[0]
        extent = max(S.distance(key[a], key[b]) for a in triangle for b in triangle)
        try:
            event, cam = ch.facing_camera(key, corner, 0.3 * ch.size)
        except S.Failure:
            continue  # hidden from its normal by another part of the character
        press = cam.pixel(key[corner])
        release = cam.pixel(S.add(key[corner], S.scale(S.add(cam.u, cam.r), 0.12 * extent)))
        brush = {"name": "move", "radius": 1.2 * extent, "strength": 1.0, "falloff": "smooth"}
        events += [event] + stroke_events(key_frame, brush, press, release)
        strokes += 1
    S.check(strokes >= 2, "%s: only %d region triangles can be seen" % (region, strokes))
    after = ch.replay(events)
    keyed = offsets(after[key_frame], key)
    noise = 1e-6 * ch.size  # float32 rounding of positions a few times the size's ulp
    touched = [v for v in region_vertices if S.norm(keyed[v]) > 1000 * noise]
    S.check(
        len(touched) >= 3, "%s: only %d region vertices carry an offset" % (region, len(touched))
    )
    largest_turn, worst, worst_at = 0.0, 0.0, None
    for f in ch.frames:
        rotation, residual = fitted_rotation(
            [key[v] for v in region_vertices], [ch.skinned[f][v] for v in region_vertices]
        )
        S.check(
            residual < noise,
            "%s: the region does not move rigidly between frames %d and %d (residual %g)"
            % (region, key_frame, f, residual),
        )
        largest_turn = max(largest_turn, rotation_angle(rotation))
        shown = offsets(after[f], ch.skinned[f])
        for v in touched:
            want = apply(rotation, keyed[v])
            error = S.distance(shown[v], want) / S.norm(keyed[v])
            if not error <= worst:
                worst, worst_at = error, (f, v, shown[v], want)
    S.check(
        largest_turn >= RIGID_MIN_TURN_DEGREES,
        "%s: the region turns only %.1f degrees" % (region, largest_turn),
    )
    print(
        "%s: %d offsets on %d rigid triangles (%s alone) keyed at frame %d; the region turns up to "
        "%.1f degrees over %d frames; largest deviation from the fitted rotation %.2f %% of the "
        "offset" % (region, len(touched), len(triangles), joint, key_frame, largest_turn,
                    len(ch.frames), 100 * worst)
    )
    f, v, got, want = worst_at
    check_property(
        worst <= RIGID_TOLERANCE,
        "%s: frame %d, vertex %d: offset %s, the keyed offset turned with the region is %s "
        "(%.1f %% of its length off, tolerance %g %%)"
        % (region, f, v, [round(c, 6) for c in got], [round(c, 6) for c in want], 100 * worst,
           100 * RIGID_TOLERANCE),
    )


for _region in RIGID_REGIONS:
    case("rigid_turn." + _region)(lambda region=_region: rigid_turn(region))


# ---------------------------------------------------------------- strokes on shown offsets


def candidate_vertices(ch, first, second, count=40):
    """Vertices that move most between two frames: strokes there meet frames that differ."""
    return sorted(
        range(len(ch.skinned[first])),
        key=lambda v: -S.distance(ch.skinned[first][v], ch.skinned[second][v]),
    )[:count]


def brush_radius(ch, positions, vertex, fraction):
    """`fraction` of the size, but at least 2.5 mean edges around the vertex (SimpleSkin's ten
    vertices are far apart for their size)."""
    ring = {u for index in ch.incident[vertex] for u in ch.triangles[index] if u != vertex}
    edge = sum(S.distance(positions[u], positions[vertex]) for u in ring) / len(ring)
    return max(fraction * ch.size, 2.5 * edge)


def two_strokes(ch, interpolation):
    """A first move stroke at the first third of the range, then a second one at two thirds on
    the same vertex, which then shows the first stroke's offset; on the first of the most
    moving vertices that a camera on its normal sees both times. Returns the replays of the
    first stroke alone and of both, and what the second stroke was."""
    first = ch.frames[len(ch.frames) // 3]
    second = ch.frames[2 * len(ch.frames) // 3]
    for vertex in candidate_vertices(ch, first, second):
        try:
            return two_strokes_on(ch, interpolation, first, second, vertex)
        except S.Failure:
            continue  # hidden from its normal at one of the two frames
    raise S.Failure(
        "%s: no moving vertex is visible at frames %d and %d" % (ch.name, first, second)
    )


def two_strokes_on(ch, interpolation, first, second, vertex):
    head = [{"type": "interpolation", "mode": interpolation}]
    event, cam = ch.facing_camera(ch.skinned[first], vertex, 0.5 * ch.size)
    grab = ch.skinned[first][vertex]
    press = cam.pixel(grab)
    radius = brush_radius(ch, ch.skinned[first], vertex, 0.08)
    release = cam.pixel(S.add(grab, S.scale(S.add(cam.u, S.scale(cam.r, 0.5)), 0.4 * radius)))
    brush = {"name": "move", "radius": radius, "strength": 1.0, "falloff": "smooth"}
    head += [event] + stroke_events(first, brush, press, release)
    once = ch.replay(head)
    shown = once[second]
    event2, cam2 = ch.facing_camera(shown, vertex, 0.5 * ch.size)
    press2 = cam2.pixel(shown[vertex])
    radius2 = 0.75 * radius
    release2 = cam2.pixel(S.add(shown[vertex], S.scale(S.sub(cam2.r, cam2.u), 0.3 * radius2)))
    brush2 = {"name": "move", "radius": radius2, "strength": 0.8, "falloff": "linear"}
    twice = ch.replay(head + [event2] + stroke_events(second, brush2, press2, release2))
    return dict(first=first, second=second, vertex=vertex, once=once, twice=twice, camera=cam2,
                press=press2, release=release2, brush=brush2)


# Positions are float32 and every key is a round trip through the frame (M^T (X - S) stored,
# S + M d shown): a few ulps of the largest coordinate, well below 1e-6 of the size here.
def rounding(ch):
    return 1e-6 * ch.size


def second_stroke(name):
    ch = Character(name)
    run = two_strokes(ch, "catmull-rom")
    f, vertex, cam, brush = run["second"], run["vertex"], run["camera"], run["brush"]
    before, after = run["once"][f], run["twice"][f]
    skinned = ch.skinned[f]
    carried = S.distance(before[vertex], skinned[vertex])
    S.check(
        carried > 0.005 * ch.size,
        "%s: the grabbed vertex shows an offset of only %g at frame %d" % (name, carried, f),
    )
    grab = ch.pick(cam, run["press"], before)
    S.check(
        S.distance(grab, before[vertex]) < 1e-4 * ch.size,
        "%s: the press does not hit the displayed vertex %d" % (name, vertex),
    )
    delta = S.sub(cam.plane_point(run["release"][0], run["release"][1], grab), grab)
    radius, tolerance, touched, checked, worst = brush["radius"], rounding(ch), 0, 0, 0.0
    for i, (x, y) in enumerate(zip(before, after)):
        t = S.distance(x, grab) / radius
        if abs(t - 1) < 1e-4:
            continue  # float rounding decides which side of the rim these fall on
        w = S.weight(S.distance(x, grab), radius, brush["strength"], brush["falloff"])
        touched += w != 0
        want = S.add(x, S.scale(delta, w))
        worst = max(worst, S.distance(y, want))
        S.check(
            S.distance(y, want) <= tolerance,
            "%s: frame %d, vertex %d at %s, want the displayed %s + %.4f x delta = %s "
            "(tolerance %g)" % (name, f, i, list(y), list(x), w, want, tolerance),
        )
        checked += 1
    moved = S.sub(after[vertex], before[vertex])
    print(
        "%s: second stroke at frame %d on vertex %d (showing an offset of %.4g): it moved by "
        "%s, w x delta with |delta| = %.4g; %d vertices touched, %d checked (largest error %.2g, "
        "tolerance %.2g)" % (name, f, vertex, carried, [round(c, 6) for c in moved],
                             S.norm(delta), touched, checked, worst, tolerance)
    )
    S.check(touched >= 3, "%s: only %d vertices inside the brush" % (name, touched))


def offset_length(name):
    ch = Character(name)
    run = two_strokes(ch, "step")
    first, second = run["first"], run["second"]
    tolerance = rounding(ch)
    largest_turn = 0.0
    # One key (the first stroke alone): the same length at every frame, in whatever direction.
    once = {f: offsets(run["once"][f], ch.skinned[f]) for f in ch.frames}
    keyed = once[first]
    carrying = [v for v, o in enumerate(keyed) if S.norm(o) > 1000 * tolerance]
    S.check(len(carrying) >= 3, "%s: only %d vertices carry an offset" % (name, len(carrying)))
    for f in ch.frames:
        for v in carrying:
            got, want = S.norm(once[f][v]), S.norm(keyed[v])
            S.check(
                abs(got - want) <= tolerance,
                "%s (one key at %d): vertex %d's offset is %.7g long at frame %d, %.7g at the key"
                % (name, first, v, got, f, want),
            )
            cosine = S.dot(once[f][v], keyed[v]) / (got * want)
            largest_turn = max(largest_turn, math.degrees(math.acos(max(-1.0, min(1.0, cosine)))))
    # Two keys under step interpolation: before the second key every frame holds the first
    # key's offsets, from it on the second's.
    twice = {f: offsets(run["twice"][f], ch.skinned[f]) for f in ch.frames}
    two_keys = 0
    for v in range(len(keyed)):
        held = [S.norm(twice[first][v]), S.norm(twice[second][v])]
        if max(held) <= 1000 * tolerance:
            continue
        two_keys += 1
        for f in ch.frames:
            want = held[0] if f < second else held[1]
            got = S.norm(twice[f][v])
            S.check(
                abs(got - want) <= tolerance,
                "%s (step keys at %d and %d): vertex %d's offset is %.7g long at frame %d, "
                "want %.7g" % (name, first, second, v, got, f, want),
            )
    S.check(
        largest_turn > 5.0,
        "%s: the offsets turn only %.2f degrees over the clip: the check proves nothing"
        % (name, largest_turn),
    )
    print(
        "%s: %d offsets of one key keep their length on %d frames while turning up to %.1f "
        "degrees; %d offsets of two step keys keep their key's length (tolerance %.2g)"
        % (name, len(carrying), len(ch.frames), largest_turn, two_keys, tolerance)
    )


for _name in CHARACTERS:
    case("second_stroke." + _name)(lambda name=_name: second_stroke(name))
    case("offset_length." + _name)(lambda name=_name: offset_length(name))


def main():
    global ARGS
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exe", required=True)
    parser.add_argument("case", choices=sorted(CASES))
    parser.add_argument(
        "--known-failure",
        metavar="WHY",
        help="the property is known not to hold today (WHY names the issue): its violation "
        "passes, loudly, and its holding fails, so that the mark is removed when it is fixed; "
        "any other failure (set-up, preconditions) still fails",
    )
    ARGS = parser.parse_args()
    try:
        CASES[ARGS.case]()
    except PropertyViolated as failure:
        if ARGS.known_failure:
            print("KNOWN FAILURE %s (%s): %s" % (ARGS.case, ARGS.known_failure, failure))
            return 0
        print("FAILED %s: %s" % (ARGS.case, failure))
        return 1
    except S.Failure as failure:
        print("FAILED %s: %s" % (ARGS.case, failure))
        return 1
    if ARGS.known_failure:
        print(
            "FAILED %s: marked as a known failure (%s) but the property now holds: remove "
            "--known-failure from its ctest in tests/sessions/CMakeLists.txt"
            % (ARGS.case, ARGS.known_failure)
        )
        return 1
    print("passed %s" % ARGS.case)
    return 0


if __name__ == "__main__":
    sys.exit(main())
