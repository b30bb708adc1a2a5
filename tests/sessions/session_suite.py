"""Shared helpers of the session regression suite (Python 3 standard library only).

Used by tests/sessions/run_session.py (the ctests), tests/sessions/properties.py (property
tests), tools/make_sessions.py (writes the sessions) and tools/record_goldens.py (writes the
goldens). Everything here follows spec click-session-v1 (camera model, rays, falloffs) and the
reference host's output formats (docs/cli.md).
"""
import json
import math
import os
import struct
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(os.path.dirname(HERE))
MANIFEST = os.path.join(HERE, "manifest.json")
GOLDEN_DIR = os.path.join(HERE, "golden")
# Absolute tolerance of a golden comparison, per coordinate, in scene units
# (docs/regression-suite.md).
TOLERANCE = 1e-5


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


# ---------------------------------------------------------------- vectors


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def scale(a, s):
    return [x * s for x in a]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = norm(a)
    return [x / n for x in a]


def distance(a, b):
    return norm(sub(a, b))


# ---------------------------------------------------------------- the spec's camera


class Camera:
    """The perspective camera of a `camera` event on a viewport (spec: Camera and rays)."""

    def __init__(self, event, viewport):
        self.eye = list(event["eye"])
        self.f = normalize(sub(event["target"], self.eye))
        self.r = normalize(cross(self.f, event["up"]))
        self.u = cross(self.r, self.f)
        self.t = math.tan(math.radians(event["fov_y_deg"]) / 2)
        self.width, self.height = viewport["width"], viewport["height"]
        self.aspect = self.width / self.height

    def ray(self, x, y):
        """Unit direction of the ray through pixel (x, y), top-left origin, y down."""
        sx = (2 * x / self.width - 1) * self.t * self.aspect
        sy = (1 - 2 * y / self.height) * self.t
        return normalize(add(self.f, add(scale(self.r, sx), scale(self.u, sy))))

    def pixel(self, world):
        """Inverse of `ray`: the pixel whose ray passes through `world` (in front of the eye)."""
        d = sub(world, self.eye)
        depth = dot(d, self.f)
        check(depth > 0, "point %s is behind the camera" % (world,))
        sx, sy = dot(d, self.r) / depth, dot(d, self.u) / depth
        return (
            (sx / (self.t * self.aspect) + 1) * self.width / 2,
            (1 - sy / self.t) * self.height / 2,
        )

    def plane_point(self, x, y, through):
        """Where the ray of pixel (x, y) meets the plane through `through` perpendicular to f
        (the move tool's Q)."""
        direction = self.ray(x, y)
        s = dot(sub(through, self.eye), self.f) / dot(direction, self.f)
        return add(self.eye, scale(direction, s))


def look_at(eye, target, up=(0.0, 1.0, 0.0), fov_y_deg=40.0):
    return {
        "type": "camera",
        "eye": [float(v) for v in eye],
        "target": [float(v) for v in target],
        "up": [float(v) for v in up],
        "fov_y_deg": float(fov_y_deg),
    }


def intersect(origin, direction, positions, triangles):
    """Nearest hit of a ray with triangles (Moller-Trumbore in double precision):
    (distance along the ray, triangle index) or None."""
    best = None
    for index, (a, b, c) in enumerate(triangles):
        pa, pb, pc = positions[a], positions[b], positions[c]
        e1, e2 = sub(pb, pa), sub(pc, pa)
        p = cross(direction, e2)
        det = dot(e1, p)
        if abs(det) < 1e-14:
            continue
        inv = 1.0 / det
        s = sub(origin, pa)
        u = dot(s, p) * inv
        if u < -1e-9 or u > 1 + 1e-9:
            continue
        q = cross(s, e1)
        v = dot(direction, q) * inv
        if v < -1e-9 or u + v > 1 + 1e-9:
            continue
        hit = dot(e2, q) * inv
        if hit > 1e-9 and (best is None or hit < best[0]):
            best = (hit, index)
    return best


FALLOFFS = {
    "smooth": lambda t: 1 - 3 * t * t + 2 * t * t * t,
    "linear": lambda t: 1 - t,
    "constant": lambda t: 1.0,
    "sphere": lambda t: math.sqrt(1 - t * t),
}


def weight(distance_to_grab, radius, strength=1.0, falloff="smooth"):
    """The spec's brush weight w_i (0 outside the radius)."""
    t = distance_to_grab / radius
    return 0.0 if t >= 1 else strength * FALLOFFS[falloff](t)


# ---------------------------------------------------------------- the host and its outputs


def run(exe, *argv, expect=0):
    argv = [str(a) for a in argv]
    completed = subprocess.run([exe] + argv, capture_output=True, text=True, timeout=300)
    if expect is not None and completed.returncode != expect:
        raise Failure(
            "pointanim %s -> exit %d\nstdout: %s\nstderr: %s"
            % (
                " ".join(argv),
                completed.returncode,
                completed.stdout.strip(),
                completed.stderr.strip(),
            )
        )
    return completed


def check_finite(values, points, what):
    """Fails on the first NaN or infinite coordinate of a flat x, y, z array of `points` per
    frame. Every reader of positions here calls it: a comparison written as `error > worst` or
    `error < tolerance` is false for NaN either way, so a NaN would otherwise pass or fail by
    accident of how the check is phrased."""
    for index, value in enumerate(values):
        if not math.isfinite(value):
            sample, rest = divmod(index, 3 * points) if points else (0, index)
            raise Failure(
                "%s: non-finite coordinate %r (sample %d, vertex %d, axis %s)"
                % (what, value, sample, rest // 3, "xyz"[rest % 3])
            )


def parse_pc2(data, what="PC2"):
    """Returns (start_frame, frames) with frames[s][p] = (x, y, z) as floats; any non-finite
    coordinate fails."""
    check(len(data) >= 32 and data[:12] == b"POINTCACHE2\0", "not a PC2 file")
    version, points, start, rate, samples = struct.unpack("<iiffi", data[12:32])
    check(version == 1 and rate == 1.0, "PC2 version %d rate %g" % (version, rate))
    check(len(data) == 32 + 12 * points * samples, "PC2 size does not match its header")
    values = struct.unpack("<%df" % (3 * points * samples), data[32:])
    check_finite(values, points, what)
    frames = []
    for s in range(samples):
        base = 3 * s * points
        frames.append([values[base + 3 * p : base + 3 * p + 3] for p in range(points)])
    return int(start), frames


def scene_path(scene):
    return scene if os.path.isabs(scene) else os.path.join(SOURCE_DIR, scene)


def animation_args(animation):
    return [] if animation is None else ["--animation", animation]


def replay_frames(
    exe, scene, session_document_or_path, frames_range=None, animation=None, extra=(), workdir=None
):
    """Replays a session (a path, or a document written to a temporary file) and returns
    (pc2 bytes, {frame: positions})."""
    own = workdir is None
    workdir = workdir or tempfile.mkdtemp(prefix="pa_sessions_")
    try:
        if isinstance(session_document_or_path, dict):
            path = os.path.join(workdir, "session.json")
            with open(path, "w") as f:
                json.dump(session_document_or_path, f)
        else:
            path = session_document_or_path
        out = os.path.join(workdir, "out.pc2")
        argv = ["replay", scene_path(scene), path, "--pc2", out, "--quiet"]
        if frames_range is not None:
            argv += ["--frames", "%d:%d" % frames_range]
        run(exe, *(argv + animation_args(animation) + list(extra)))
        with open(out, "rb") as f:
            data = f.read()
        start, frames = parse_pc2(data)
        return data, {start + i: positions for i, positions in enumerate(frames)}
    finally:
        if own:
            for name in os.listdir(workdir):
                os.remove(os.path.join(workdir, name))
            os.rmdir(workdir)


def empty_session(viewport=None):
    return {
        "format": "pointanim-session",
        "version": 1,
        "viewport": viewport or {"width": 960, "height": 540},
        "events": [],
    }


def triangles_of(exe, scene, animation=None):
    """The scene's triangles (fan-triangulated polygons, 0-based), read from an OBJ of frame 0."""
    workdir = tempfile.mkdtemp(prefix="pa_sessions_obj_")
    try:
        path = os.path.join(workdir, "empty.json")
        with open(path, "w") as f:
            json.dump(empty_session(), f)
        run(
            exe,
            "replay",
            scene_path(scene),
            path,
            "--obj-dir",
            os.path.join(workdir, "obj"),
            "--frames",
            "0:0",
            "--quiet",
            *animation_args(animation)
        )
        triangles = []
        with open(os.path.join(workdir, "obj", "frame_0000.obj")) as f:
            for line in f:
                if line.startswith("f "):
                    corners = [int(c.split("/")[0]) - 1 for c in line.split()[1:]]
                    for k in range(1, len(corners) - 1):
                        triangles.append((corners[0], corners[k], corners[k + 1]))
        return triangles
    finally:
        import shutil

        shutil.rmtree(workdir, ignore_errors=True)


# ---------------------------------------------------------------- manifest and goldens


def load_manifest():
    with open(MANIFEST) as f:
        return json.load(f)


def manifest_entry(name):
    for entry in load_manifest()["sessions"]:
        if entry["name"] == name:
            return entry
    raise Failure("session %r is not in %s" % (name, MANIFEST))


def golden_paths(name):
    return (os.path.join(GOLDEN_DIR, name + ".json"), os.path.join(GOLDEN_DIR, name + ".f32"))


def read_golden(name):
    """Returns (metadata, {frame: positions}) of a committed golden."""
    meta_path, data_path = golden_paths(name)
    check(
        os.path.exists(meta_path) and os.path.exists(data_path),
        "no golden for %s (record it: tools/record_goldens.py --update %s)" % (name, name),
    )
    with open(meta_path) as f:
        meta = json.load(f)
    with open(data_path, "rb") as f:
        data = f.read()
    points, frames = meta["vertices"], meta["frames"]
    check(
        len(data) == 12 * points * len(frames),
        "%s: %d bytes, metadata says %d frames x %d vertices"
        % (data_path, len(data), len(frames), points),
    )
    values = struct.unpack("<%df" % (3 * points * len(frames)), data)
    check_finite(values, points, data_path)
    result = {}
    for i, frame in enumerate(frames):
        base = 3 * i * points
        result[frame] = [values[base + 3 * p : base + 3 * p + 3] for p in range(points)]
    return meta, result


def replay_entry(exe, entry, extra=()):
    """Replays a manifest entry over its frame range; (pc2 bytes, {frame: positions})."""
    return replay_frames(
        exe,
        entry["scene"],
        os.path.join(SOURCE_DIR, entry["session"]),
        frames_range=tuple(entry["frames_range"]),
        animation=entry.get("animation"),
        extra=extra,
    )


def compare(golden, current, frames):
    """Per frame (max, mean) of |current - golden| over vertices, and the largest coordinate
    error with where it is: (error, frame, vertex, golden position, current position).
    A non-finite coordinate on either side fails here, whoever built the positions: NaN
    compares false with everything, so `error > worst` alone would skip it and a replay that
    writes NaN everywhere would pass (planted: the host writing NaN for one vertex of every
    frame passed every sessions.golden.* test before this check)."""
    stats, worst = {}, (0.0, None, None, None, None)
    for frame in frames:
        check(frame in current, "frame %d was not replayed" % frame)
        a, b = golden[frame], current[frame]
        check(len(a) == len(b), "frame %d: %d vertices, golden has %d" % (frame, len(b), len(a)))
        for side, positions in (("golden", a), ("replayed", b)):
            for vertex, p in enumerate(positions):
                check(
                    all(math.isfinite(x) for x in p),
                    "frame %d, vertex %d: %s position %s is not finite"
                    % (frame, vertex, side, list(p)),
                )
        moves = [distance(p, q) for p, q in zip(a, b)]
        for vertex, (p, q) in enumerate(zip(a, b)):
            error = max(abs(x - y) for x, y in zip(p, q))
            if not error <= worst[0]:  # also takes a NaN, should one get past the check above
                worst = (error, frame, vertex, p, q)
        stats[frame] = (max(moves), sum(moves) / len(moves))
    return stats, worst
