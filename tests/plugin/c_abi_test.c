/* The layer half of the C ABI, driven from C11 through pointanim.h alone: results checked
 * numerically against values computed here (frames from our own relax and normals, offsets
 * through a pose that turns rigidly between keys), bad calls checked for their status code and
 * message. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <pointanim/pointanim.h>

static int failures = 0;

#define CHECK(condition)                                                            \
  do {                                                                              \
    if (!(condition)) {                                                             \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #condition); \
      ++failures;                                                                   \
    }                                                                               \
  } while (0)

/* The call returns `status` and the message contains `fragment`. */
#define CHECK_ERROR(call, status, message_source, fragment)                                        \
  do {                                                                                             \
    const pa_status got_ = (call);                                                                 \
    const char* message_ = (message_source);                                                       \
    if (got_ != (status) || message_ == NULL || strstr(message_, (fragment)) == NULL) {            \
      fprintf(stderr, "%s:%d: %s: status %d (expected %d), message \"%s\" (expected \"%s\")\n",    \
              __FILE__, __LINE__, #call, (int)got_, (int)(status), message_ ? message_ : "(null)", \
              (fragment));                                                                         \
      ++failures;                                                                                  \
    }                                                                                              \
  } while (0)

#define CHECK_OK(call)                                                                 \
  do {                                                                                 \
    const pa_status got_ = (call);                                                     \
    if (got_ != PA_OK) {                                                               \
      fprintf(stderr, "%s:%d: %s: status %d\n", __FILE__, __LINE__, #call, (int)got_); \
      ++failures;                                                                      \
    }                                                                                  \
  } while (0)

enum { NX = 6, NY = 5, VERTICES = (NX + 1) * (NY + 1), QUADS = NX * NY };

static uint32_t polygon_sizes[QUADS];
static uint32_t polygon_indices[4 * QUADS];
static float rest[3 * VERTICES];
static float skinned[3 * VERTICES];

/* A gently waved grid; the skinned pose bends it about the y axis. */
static void make_mesh(void) {
  for (uint32_t j = 0; j <= NY; ++j) {
    for (uint32_t i = 0; i <= NX; ++i) {
      const uint32_t v = j * (NX + 1) + i;
      const float x = (float)i, y = (float)j;
      const float z = 0.25f * sinf(0.8f * x) * cosf(0.6f * y);
      rest[3 * v] = x;
      rest[3 * v + 1] = y;
      rest[3 * v + 2] = z;
      const float angle = 0.12f * x;
      const float radius = 1.0f / 0.12f + z;
      skinned[3 * v] = radius * sinf(angle);
      skinned[3 * v + 1] = y;
      skinned[3 * v + 2] = radius * cosf(angle) - 1.0f / 0.12f;
    }
  }
  for (uint32_t j = 0; j < NY; ++j) {
    for (uint32_t i = 0; i < NX; ++i) {
      const uint32_t q = j * NX + i, a = j * (NX + 1) + i;
      polygon_sizes[q] = 4;
      polygon_indices[4 * q] = a;
      polygon_indices[4 * q + 1] = a + 1;
      polygon_indices[4 * q + 2] = a + NX + 2;
      polygon_indices[4 * q + 3] = a + NX + 1;
    }
  }
}

static pa_layer* new_bound_layer(void) {
  pa_layer* layer = NULL;
  CHECK_OK(pa_layer_create(VERTICES, polygon_sizes, QUADS, polygon_indices, &layer));
  CHECK(layer != NULL);
  if (layer != NULL)
    CHECK_OK(pa_layer_bind(layer, rest));
  return layer;
}

static int near3(const float* a, const float* b, float tolerance) {
  return fabsf(a[0] - b[0]) <= tolerance && fabsf(a[1] - b[1]) <= tolerance &&
         fabsf(a[2] - b[2]) <= tolerance;
}

/* ---- a pose that turns rigidly between keys ----
 * The skinned pose at frame f is `skinned` turned by 9 * (f - 10) degrees about a fixed oblique
 * axis and moved: frame 10 is `skinned` itself, frame 20 is turned by 90 degrees. Frames are a
 * pure function of the skinned pose and follow a rigid motion, so an offset keyed on any of
 * these poses shows, on another, turned by the relative rotation: the expectations below are
 * built from that alone, never from frames the library returned. Offsets kept in world space (or
 * in the frames of one pose) fail them by about |offset| (planted: pa_layer_evaluate shimmed to
 * use the frames of the first keyed pose failed 7 checks; the former test, on one pose that
 * never changed, passed it). */
static double pose_rotation[3][3];
static double pose_translation[3];

static void set_pose(double frame) {
  const double angle = (9.0 * (frame - 10.0)) * 3.14159265358979323846 / 180.0;
  const double n = sqrt(0.3 * 0.3 + 1.0 + 0.2 * 0.2);
  const double a[3] = {0.3 / n, 1.0 / n, 0.2 / n};
  const double c = cos(angle), s = sin(angle), t = 1.0 - c;
  const double r[3][3] = {
      {c + a[0] * a[0] * t, a[0] * a[1] * t - a[2] * s, a[0] * a[2] * t + a[1] * s},
      {a[1] * a[0] * t + a[2] * s, c + a[1] * a[1] * t, a[1] * a[2] * t - a[0] * s},
      {a[2] * a[0] * t - a[1] * s, a[2] * a[1] * t + a[0] * s, c + a[2] * a[2] * t}};
  memcpy(pose_rotation, r, sizeof r);
  pose_translation[0] = 0.05 * (frame - 10.0);
  pose_translation[1] = -0.1 * (frame - 10.0);
  pose_translation[2] = 0.2 * (frame - 10.0);
}

static void turn(const double v[3], double out[3]) {
  for (int i = 0; i < 3; ++i)
    out[i] = pose_rotation[i][0] * v[0] + pose_rotation[i][1] * v[1] + pose_rotation[i][2] * v[2];
}

/* `pose` = the skinned pose at `frame` (see set_pose), rounded once to float. */
static void posed(double frame, float* pose) {
  set_pose(frame);
  for (uint32_t v = 0; v < VERTICES; ++v) {
    const double p[3] = {skinned[3 * v], skinned[3 * v + 1], skinned[3 * v + 2]};
    double q[3];
    turn(p, q);
    for (int c = 0; c < 3; ++c)
      pose[3 * v + c] = (float)(q[c] + pose_translation[c]);
  }
}

/* pose[v] + R(frame) * offset: where an offset given in the frame-10 pose's world shows at
 * `frame` (`pose` must be posed(frame)). */
static void shown(double frame, const float* pose, uint32_t v, const double offset[3],
                  float out[3]) {
  set_pose(frame);
  double turned[3];
  turn(offset, turned);
  for (int c = 0; c < 3; ++c)
    out[c] = (float)(pose[3 * v + c] + turned[c]);
}

/* ---- the frames as docs/tangent-space.md defines them, computed here in double ----
 * The 1-ring is the ends of the polygon edges; the relax is `iterations` Jacobi passes of
 * p' = p + (strength / degree) * sum(q - p); z is the normalised sum over the vertex's fan
 * triangles (c0, ci, ci+1) of cross(B - A, C - A) on the relaxed copy. */
static uint32_t ring[VERTICES][8];
static uint32_t ring_size[VERTICES];

static void add_neighbour(uint32_t v, uint32_t u) {
  for (uint32_t k = 0; k < ring_size[v]; ++k)
    if (ring[v][k] == u)
      return;
  ring[v][ring_size[v]++] = u;
}

static void build_rings(void) {
  memset(ring_size, 0, sizeof ring_size);
  for (uint32_t q = 0; q < QUADS; ++q) {
    for (uint32_t k = 0; k < 4; ++k) {
      const uint32_t a = polygon_indices[4 * q + k], b = polygon_indices[4 * q + (k + 1) % 4];
      add_neighbour(a, b);
      add_neighbour(b, a);
    }
  }
}

static void relaxed_normals(const float* pose, uint32_t iterations, double strength,
                            double normals[3 * VERTICES]) {
  static double p[3 * VERTICES], next[3 * VERTICES];
  for (uint32_t i = 0; i < 3 * VERTICES; ++i)
    p[i] = pose[i];
  for (uint32_t pass = 0; pass < iterations; ++pass) {
    for (uint32_t v = 0; v < VERTICES; ++v) {
      for (int c = 0; c < 3; ++c) {
        double sum = 0.0;
        for (uint32_t k = 0; k < ring_size[v]; ++k)
          sum += p[3 * ring[v][k] + c] - p[3 * v + c];
        next[3 * v + c] = p[3 * v + c] + strength / ring_size[v] * sum;
      }
    }
    memcpy(p, next, sizeof p);
  }
  memset(normals, 0, 3 * VERTICES * sizeof(double));
  for (uint32_t q = 0; q < QUADS; ++q) {
    const uint32_t* c = polygon_indices + 4 * q;
    for (uint32_t k = 1; k + 1 < 4; ++k) {
      const uint32_t t[3] = {c[0], c[k], c[k + 1]};
      double e1[3], e2[3];
      for (int i = 0; i < 3; ++i) {
        e1[i] = p[3 * t[1] + i] - p[3 * t[0] + i];
        e2[i] = p[3 * t[2] + i] - p[3 * t[0] + i];
      }
      const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                           e1[0] * e2[1] - e1[1] * e2[0]};
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
          normals[3 * t[j] + i] += n[i];
    }
  }
  for (uint32_t v = 0; v < VERTICES; ++v) {
    double* n = normals + 3 * v;
    const double length = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int i = 0; i < 3; ++i)
      n[i] /= length;
  }
}

static double distance3(const float* a, const double* b) {
  const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* Every frame orthonormal and right-handed: |x| = 1, x.z = 0, y = z x x (which makes det +1). */
static int frame_is_right_handed(const float* m) {
  const double x[3] = {m[0], m[1], m[2]}, z[3] = {m[6], m[7], m[8]};
  const double y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2],
                       z[0] * x[1] - z[1] * x[0]};
  const double xx = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
  const double zz = z[0] * z[0] + z[1] * z[1] + z[2] * z[2];
  const double xz = x[0] * z[0] + x[1] * z[1] + x[2] * z[2];
  return fabs(xx - 1.0) < 4e-6 && fabs(zz - 1.0) < 4e-6 && fabs(xz) < 4e-6 &&
         distance3(m + 3, y) < 4e-6;
}

static void library_calls(void) {
  CHECK(pa_abi_version() == PA_ABI_VERSION);
  CHECK(pa_version_string() != NULL && strchr(pa_version_string(), '.') != NULL);
  pa_free(NULL);
  pa_layer_destroy(NULL);
}

static void create_errors(void) {
  pa_layer* layer = (pa_layer*)&failures; /* must be reset to NULL on failure */
  CHECK_ERROR(pa_layer_create(VERTICES, polygon_sizes, QUADS, polygon_indices, NULL),
              PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "out_layer");
  CHECK_ERROR(pa_layer_create(VERTICES, NULL, QUADS, polygon_indices, &layer),
              PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "polygon_sizes");
  CHECK(layer == NULL);
  uint32_t sizes[2] = {4, 2};
  uint32_t indices[6] = {0, 1, 8, 7, 1, 2};
  CHECK_ERROR(pa_layer_create(VERTICES, sizes, 2, indices, &layer), PA_ERROR_INVALID_ARGUMENT,
              pa_last_error(), "polygon 1");
  uint32_t bad_index[4] = {0, 1, VERTICES, 7};
  CHECK_ERROR(pa_layer_create(VERTICES, sizes, 1, bad_index, &layer), PA_ERROR_INVALID_ARGUMENT,
              pa_last_error(), "polygon 0");
  CHECK(layer == NULL);
}

static void layer_errors(pa_layer* layer) {
  float out[3 * VERTICES];
  uint32_t count = 0;
  CHECK_ERROR(pa_layer_evaluate(NULL, 0.0, skinned, out), PA_ERROR_INVALID_ARGUMENT,
              pa_last_error(), "layer is null");
  CHECK_ERROR(pa_layer_evaluate(layer, 0.0, NULL, out), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "skinned_xyz is null");
  CHECK_ERROR(pa_layer_evaluate(layer, 0.0, skinned, NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "displayed_xyz is null");
  CHECK_ERROR(pa_layer_evaluate(layer, NAN, skinned, out), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "frame");
  CHECK_ERROR(pa_layer_key_count(layer, NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "out_count");
  CHECK_ERROR(pa_layer_vertex_count(NULL, &count), PA_ERROR_INVALID_ARGUMENT, pa_last_error(),
              "layer");
  CHECK_ERROR(pa_layer_set_interpolation(layer, (pa_interpolation)7), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "interpolation 7");
  CHECK_ERROR(pa_layer_set_mirror(layer, (pa_mirror)9), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "mirror 9");
  CHECK_ERROR(pa_layer_set_mirror(NULL, PA_MIRROR_X), PA_ERROR_INVALID_ARGUMENT, pa_last_error(),
              "layer");
  CHECK_OK(pa_layer_set_mirror(layer, PA_MIRROR_X));
  CHECK_OK(pa_layer_set_mirror(layer, PA_MIRROR_NONE));
  CHECK_ERROR(pa_layer_set_relax(layer, 3, 1.5f), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "strength");
  CHECK_ERROR(pa_layer_set_relax(layer, 3, NAN), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "strength");
  uint32_t iterations = 0;
  float strength = -1.0f;
  CHECK_OK(pa_layer_get_relax(layer, &iterations, &strength));
  CHECK(iterations == 10 && strength == 0.5f); /* defaults unchanged by the refused calls */

  const uint32_t far_vertex = VERTICES + 3;
  const float position[3] = {0.0f, 0.0f, 0.0f};
  CHECK_ERROR(pa_layer_set_displayed(layer, 4, skinned, 1, &far_vertex, position),
              PA_ERROR_INVALID_ARGUMENT, pa_layer_last_error(layer), "vertex 45");
  CHECK_ERROR(pa_layer_set_displayed(layer, 4, skinned, 1, NULL, position),
              PA_ERROR_INVALID_ARGUMENT, pa_layer_last_error(layer), "vertices is null");
  const float nan_position[3] = {0.0f, NAN, 0.0f};
  const uint32_t vertex = 3;
  CHECK_ERROR(pa_layer_set_displayed(layer, 4, skinned, 1, &vertex, nan_position),
              PA_ERROR_INVALID_ARGUMENT, pa_layer_last_error(layer), "not a finite position");
  CHECK_ERROR(pa_layer_delete_key(layer, 123), PA_ERROR_NOT_FOUND, pa_layer_last_error(layer),
              "no key at frame 123");
  CHECK_ERROR(pa_layer_undo(layer), PA_ERROR_NOT_FOUND, pa_layer_last_error(layer),
              "nothing to undo");
  CHECK_ERROR(pa_layer_redo(layer), PA_ERROR_NOT_FOUND, pa_layer_last_error(layer),
              "nothing to redo");
  int32_t frame = 0;
  CHECK_ERROR(pa_layer_key_info(layer, 0, &frame, &count), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "key index 0");
  CHECK_OK(pa_layer_key_count(layer, &count));
  CHECK(count == 0);
}

static void not_bound_errors(void) {
  pa_layer* layer = NULL;
  CHECK_OK(pa_layer_create(VERTICES, polygon_sizes, QUADS, polygon_indices, &layer));
  float out[3 * VERTICES];
  float frames[9 * VERTICES];
  uint32_t count = 0;
  CHECK(strcmp(pa_layer_last_error(layer), "") == 0);
  CHECK_ERROR(pa_layer_evaluate(layer, 1.0, skinned, out), PA_ERROR_NOT_BOUND,
              pa_layer_last_error(layer), "bind first");
  CHECK_ERROR(pa_layer_frames(layer, skinned, frames), PA_ERROR_NOT_BOUND,
              pa_layer_last_error(layer), "bind first");
  CHECK_ERROR(pa_layer_fallback_count(layer, &count), PA_ERROR_NOT_BOUND,
              pa_layer_last_error(layer), "bind first");
  CHECK_OK(pa_layer_vertex_count(layer, &count));
  CHECK(count == VERTICES);
  float bad_rest[3 * VERTICES];
  memcpy(bad_rest, rest, sizeof rest);
  bad_rest[3 * 5 + 1] = INFINITY;
  CHECK_ERROR(pa_layer_bind(layer, bad_rest), PA_ERROR_INVALID_ARGUMENT, pa_layer_last_error(layer),
              "vertex 5");
  pa_layer_destroy(layer);
}

/* pa_layer_frames against values computed here. Tolerances: the library relaxes and builds
 * frames in float on coordinates up to about 10 here (rounding steps near 1e-6), we in double;
 * 1e-5 is 25 times the largest difference measured (4e-7), while each check below fails by
 * far more when its property is broken: our relaxed normals differ from the unrelaxed ones by
 * 0.27-0.32 on this mesh. Planted (pa_layer_frames shimmed with LD_PRELOAD): y returned as
 * x x z (left-handed) failed 5 checks, z taken from the unrelaxed mesh failed 2; the former
 * checks (|x| = 1, x.z = 0) passed both. */
static void frames_match_independent_values(void) {
  static float frames[9 * VERTICES], turned_frames[9 * VERTICES], pose[3 * VERTICES];
  static double normals[3 * VERTICES], unrelaxed[3 * VERTICES];
  build_rings();

  /* A flat grid facing +Z gives the world axes: z = +Z and, the longest flattened world axis
   * being X, x = +X (exactly, with the relax off: nothing moves in the plane). */
  static float flat[3 * VERTICES];
  for (uint32_t v = 0; v < VERTICES; ++v) {
    flat[3 * v] = rest[3 * v];
    flat[3 * v + 1] = rest[3 * v + 1];
    flat[3 * v + 2] = 0.0f;
  }
  pa_layer* plane = NULL;
  CHECK_OK(pa_layer_create(VERTICES, polygon_sizes, QUADS, polygon_indices, &plane));
  if (plane == NULL)
    return;
  CHECK_OK(pa_layer_bind(plane, flat));
  CHECK_OK(pa_layer_set_relax(plane, 0, 0.5f));
  CHECK_OK(pa_layer_frames(plane, flat, frames));
  const float axes[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  int world_axes = 0;
  for (uint32_t v = 0; v < VERTICES; ++v) {
    int same = 1;
    for (int i = 0; i < 9; ++i)
      same = same && fabsf(frames[9 * v + i] - axes[i]) <= 1e-6f;
    world_axes += same;
  }
  CHECK(world_axes == VERTICES);
  /* With the default relax the grid shrinks within its plane: z stays +Z (a cross of two
   * vectors in the plane has no x or y part; its length rounds to 1 within an ulp) and x stays
   * in the plane, near +X (the shrinking corners tilt it by up to 13 degrees here). */
  CHECK_OK(pa_layer_set_relax(plane, 10, 0.5f));
  CHECK_OK(pa_layer_frames(plane, flat, frames));
  int in_plane = 0;
  for (uint32_t v = 0; v < VERTICES; ++v) {
    const float* m = frames + 9 * v;
    in_plane += m[6] == 0.0f && m[7] == 0.0f && fabsf(m[8] - 1.0f) <= 1e-6f && m[2] == 0.0f &&
                m[0] > 0.95f && frame_is_right_handed(m);
  }
  CHECK(in_plane == VERTICES);
  pa_layer_destroy(plane);

  /* The waved grid turned and moved rigidly from its rest: z is the area-weighted normal of
   * the relaxed copy, for the default settings, other settings and no relax; every frame
   * right-handed. (A rigid pose is where the fold guard keeps every frame as the surface gives
   * it; on the bent pose below it turns some frames toward the skeleton-like patch rotation,
   * docs/tangent-space.md, so there z is only near the relaxed normal.) */
  pa_layer* layer = new_bound_layer();
  if (layer == NULL)
    return;
  static float rigid_rest[3 * VERTICES];
  set_pose(20.0);
  for (uint32_t v = 0; v < VERTICES; ++v) {
    const double p[3] = {rest[3 * v], rest[3 * v + 1], rest[3 * v + 2]};
    double q[3];
    turn(p, q);
    for (int c = 0; c < 3; ++c)
      rigid_rest[3 * v + c] = (float)(q[c] + pose_translation[c]);
  }
  relaxed_normals(rigid_rest, 0, 0.0, unrelaxed);
  const struct {
    uint32_t iterations;
    float strength;
  } settings[] = {{10, 0.5f}, {3, 1.0f}, {0, 0.5f}};
  for (size_t k = 0; k < sizeof settings / sizeof settings[0]; ++k) {
    CHECK_OK(pa_layer_set_relax(layer, settings[k].iterations, settings[k].strength));
    CHECK_OK(pa_layer_frames(layer, rigid_rest, frames));
    /* docs/tangent-space.md: a piece of fewer than 64 vertices is not relaxed. */
    const uint32_t effective = VERTICES < 64 ? 0u : settings[k].iterations;
    relaxed_normals(rigid_rest, effective, settings[k].strength, normals);
    double worst = 0.0, relax_effect = 0.0;
    int right_handed = 0;
    for (uint32_t v = 0; v < VERTICES; ++v) {
      const double error = distance3(frames + 9 * v + 6, normals + 3 * v);
      worst = error > worst || error != error ? error : worst;
      const double d[3] = {normals[3 * v] - unrelaxed[3 * v],
                           normals[3 * v + 1] - unrelaxed[3 * v + 1],
                           normals[3 * v + 2] - unrelaxed[3 * v + 2]};
      const double effect = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      relax_effect = effect > relax_effect ? effect : relax_effect;
      right_handed += frame_is_right_handed(frames + 9 * v);
    }
    if (!(worst <= 1e-5))
      fprintf(stderr, "relax %u x %g: z differs from our relaxed normal by %g\n",
              settings[k].iterations, (double)settings[k].strength, worst);
    CHECK(worst <= 1e-5);
    CHECK(right_handed == VERTICES);
    /* The relax matters on this mesh (else the check above would not see it). */
    CHECK(effective == 0 || relax_effect > 0.05);
  }

  /* The bent pose: right-handed frames, z within 20 degrees of the relaxed normal (measured:
   * 8.5 degrees at most, where the guard turns a frame toward its patch rotation). */
  CHECK_OK(pa_layer_set_relax(layer, 10, 0.5f));
  CHECK_OK(pa_layer_frames(layer, skinned, frames));
  relaxed_normals(skinned, 0, 0.0, normals);
  int near_normal = 0, bent_right_handed = 0;
  for (uint32_t v = 0; v < VERTICES; ++v) {
    near_normal += distance3(frames + 9 * v + 6, normals + 3 * v) <=
                   2.0 * sin(10.0 * 3.14159265358979323846 / 180.0);
    bent_right_handed += frame_is_right_handed(frames + 9 * v);
  }
  CHECK(near_normal == VERTICES);
  CHECK(bent_right_handed == VERTICES);

  /* Frames follow a rigid motion of the pose: M(R p + t) = R M(p). */
  posed(20.0, pose);
  CHECK_OK(pa_layer_frames(layer, pose, turned_frames));
  int follow = 0;
  for (uint32_t v = 0; v < VERTICES; ++v) {
    int axes_follow = 1;
    for (int a = 0; a < 3; ++a) {
      const double axis[3] = {frames[9 * v + 3 * a], frames[9 * v + 3 * a + 1],
                              frames[9 * v + 3 * a + 2]};
      double want[3];
      turn(axis, want);
      axes_follow = axes_follow && distance3(turned_frames + 9 * v + 3 * a, want) <= 1e-5;
    }
    follow += axes_follow;
  }
  CHECK(follow == VERTICES);
  pa_layer_destroy(layer);
}

static void edit_evaluate_undo(pa_layer* layer) {
  static float displayed[3 * VERTICES], pose[3 * VERTICES];
  uint32_t count = 99;
  CHECK_OK(pa_layer_fallback_count(layer, &count));
  CHECK(count == 0); /* a clean grid needs no fallback */

  /* No keys: the skinned pose comes back exactly, also in place. */
  CHECK_OK(pa_layer_evaluate(layer, 3.5, skinned, displayed));
  CHECK(memcmp(displayed, skinned, sizeof skinned) == 0);
  memcpy(displayed, skinned, sizeof skinned);
  CHECK_OK(pa_layer_evaluate(layer, 3.5, displayed, displayed));
  CHECK(memcmp(displayed, skinned, sizeof skinned) == 0);

  /* World offsets in the frame-10 pose (`skinned`): a16, a17 keyed at frame 10; at frame 20
   * vertex 16 gets b16 (given on the pose of frame 20, turned by 90 degrees), 17 keeps a17. */
  const double a16[3] = {0.1, -0.2, 0.5}, a17[3] = {-0.15, 0.05, 0.45};
  const double b16[3] = {0.4, -0.1, 0.3};
  const uint32_t edited[2] = {16, 17};
  float target[6], expected[3];

  /* Frame 10: two vertices moved; exact there, nothing else moves. */
  posed(10.0, pose);
  CHECK(memcmp(pose, skinned, sizeof skinned) == 0);
  shown(10.0, pose, 16, a16, target);
  shown(10.0, pose, 17, a17, target + 3);
  CHECK_OK(pa_layer_set_displayed(layer, 10, pose, 2, edited, target));
  CHECK_OK(pa_layer_evaluate(layer, 10.0, pose, displayed));
  CHECK(near3(displayed + 3 * 16, target, 1e-5f));
  CHECK(near3(displayed + 3 * 17, target + 3, 1e-5f));
  CHECK(memcmp(displayed, pose, 3 * 16 * sizeof(float)) == 0); /* untouched vertices */
  uint32_t keys = 0;
  int32_t key_frame = 0;
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 1);
  CHECK_OK(pa_layer_key_info(layer, 0, &key_frame, &count));
  CHECK(key_frame == 10 && count == 2);

  /* One key: every frame holds it, turned with the pose (frame 40: 270 degrees). */
  posed(40.0, pose);
  CHECK_OK(pa_layer_evaluate(layer, 40.0, pose, displayed));
  shown(40.0, pose, 16, a16, expected);
  CHECK(near3(displayed + 3 * 16, expected, 1e-5f));

  /* Frame 20: vertex 16 moves to b16 on the turned pose. The new key first holds the value
   * interpolated at 20 (the held keys of both vertices), so 17 shows a17, turned. */
  posed(20.0, pose);
  shown(20.0, pose, 16, b16, target);
  CHECK_OK(pa_layer_set_displayed(layer, 20, pose, 1, edited, target));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 2);
  CHECK_OK(pa_layer_key_info(layer, 1, &key_frame, &count));
  CHECK(key_frame == 20 && count == 2);
  CHECK_OK(pa_layer_evaluate(layer, 20.0, pose, displayed));
  CHECK(near3(displayed + 3 * 16, target, 1e-5f));
  shown(20.0, pose, 17, a17, expected);
  CHECK(near3(displayed + 3 * 17, expected, 1e-5f));

  /* Linear at 15 (s = 0.5, the pose turned by 45 degrees): 16 shows (a16 + b16) / 2, 17 a17. */
  pa_interpolation mode = PA_INTERPOLATION_STEP;
  CHECK_OK(pa_layer_get_interpolation(layer, &mode));
  CHECK(mode == PA_INTERPOLATION_CATMULL_ROM);
  CHECK_OK(pa_layer_set_interpolation(layer, PA_INTERPOLATION_LINEAR));
  CHECK_OK(pa_layer_get_interpolation(layer, &mode));
  CHECK(mode == PA_INTERPOLATION_LINEAR);
  const double half16[3] = {(a16[0] + b16[0]) / 2, (a16[1] + b16[1]) / 2, (a16[2] + b16[2]) / 2};
  posed(15.0, pose);
  CHECK_OK(pa_layer_evaluate(layer, 15.0, pose, displayed));
  shown(15.0, pose, 16, half16, expected);
  CHECK(near3(displayed + 3 * 16, expected, 1e-5f));
  shown(15.0, pose, 17, a17, expected);
  CHECK(near3(displayed + 3 * 17, expected, 1e-5f));
  /* Catmull-Rom with two keys: h01(0.25) = 0.15625 of the way at frame 12.5. */
  CHECK_OK(pa_layer_set_interpolation(layer, PA_INTERPOLATION_CATMULL_ROM));
  posed(12.5, pose);
  CHECK_OK(pa_layer_evaluate(layer, 12.5, pose, displayed));
  double d125[3];
  for (int c = 0; c < 3; ++c)
    d125[c] = a16[c] + 0.15625 * (b16[c] - a16[c]);
  shown(12.5, pose, 16, d125, expected);
  CHECK(near3(displayed + 3 * 16, expected, 1e-5f));

  /* Delete the key at 10, undo, redo. */
  float before_delete[3 * VERTICES];
  CHECK_OK(pa_layer_evaluate(layer, 12.5, pose, before_delete));
  CHECK_OK(pa_layer_delete_key(layer, 10));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 1);
  CHECK_ERROR(pa_layer_delete_key(layer, 10), PA_ERROR_NOT_FOUND, pa_layer_last_error(layer),
              "no key at frame 10");
  CHECK_OK(pa_layer_evaluate(layer, 12.5, pose, displayed));
  shown(12.5, pose, 16, b16, expected); /* only the key at 20 left: held everywhere */
  CHECK(near3(displayed + 3 * 16, expected, 1e-5f));
  CHECK_OK(pa_layer_undo(layer));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 2);
  CHECK_OK(pa_layer_evaluate(layer, 12.5, pose, displayed));
  CHECK(memcmp(displayed, before_delete, sizeof displayed) == 0);
  CHECK_OK(pa_layer_redo(layer));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 1);
  CHECK_OK(pa_layer_undo(layer)); /* the deletion */
  CHECK_OK(pa_layer_undo(layer)); /* the edit at 20 */
  CHECK_OK(pa_layer_undo(layer)); /* the edit at 10 */
  CHECK_ERROR(pa_layer_undo(layer), PA_ERROR_NOT_FOUND, pa_layer_last_error(layer),
              "nothing to undo");
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 0);
  CHECK_OK(pa_layer_redo(layer));
  CHECK_OK(pa_layer_redo(layer));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 2);
  CHECK_OK(pa_layer_evaluate(layer, 12.5, pose, displayed));
  CHECK(memcmp(displayed, before_delete, sizeof displayed) == 0);
  CHECK_OK(pa_layer_set_relax(layer, 6, 0.25f));
}

static int same_evaluation(pa_layer* a, pa_layer* b) {
  static float x[3 * VERTICES], y[3 * VERTICES];
  const double frames[] = {-2.0, 10.0, 12.5, 17.25, 40.0};
  for (size_t i = 0; i < sizeof frames / sizeof frames[0]; ++i) {
    if (pa_layer_evaluate(a, frames[i], skinned, x) != PA_OK)
      return 0;
    if (pa_layer_evaluate(b, frames[i], skinned, y) != PA_OK)
      return 0;
    if (memcmp(x, y, sizeof x) != 0)
      return 0;
  }
  return 1;
}

static void save_and_load(pa_layer* layer) {
  char* data = NULL;
  size_t size = 0;
  CHECK_OK(pa_layer_save_memory(layer, &data, &size));
  CHECK(data != NULL && size > 0);
  if (data == NULL)
    return;
  CHECK(data[0] == '{');
  char* text = malloc(size + 1);
  memcpy(text, data, size);
  text[size] = '\0';
  CHECK(strstr(text, "\"format\": \"pointanim-layer\"") != NULL);

  /* From memory: same keys, settings and evaluation, bit for bit. */
  pa_layer* copy = new_bound_layer();
  CHECK_OK(pa_layer_load_memory(copy, data, size));
  uint32_t keys = 0, iterations = 0;
  float strength = 0.0f;
  pa_interpolation mode = PA_INTERPOLATION_STEP;
  CHECK_OK(pa_layer_key_count(copy, &keys));
  CHECK(keys == 2);
  CHECK_OK(pa_layer_get_relax(copy, &iterations, &strength));
  CHECK(iterations == 6 && strength == 0.25f);
  CHECK_OK(pa_layer_get_interpolation(copy, &mode));
  CHECK(mode == PA_INTERPOLATION_CATMULL_ROM);
  CHECK(same_evaluation(layer, copy));

  /* Garbage, a damaged copy, an empty buffer: refused, layer unchanged. */
  const char garbage[] = "this is not a layer file";
  CHECK_ERROR(pa_layer_load_memory(copy, garbage, sizeof garbage - 1), PA_ERROR_PARSE,
              pa_layer_last_error(copy), "layer in memory: not valid JSON");
  /* The saved layer is not NUL-terminated: terminate the copy so that strstr stays inside it. */
  char* damaged = malloc(size + 1);
  memcpy(damaged, data, size);
  damaged[size] = '\0';
  char* digit = strstr(damaged, "\"offsets\":[[");
  CHECK(digit != NULL);
  if (digit != NULL) {
    digit += strcspn(digit, "123456789");
    *digit = *digit == '9' ? '1' : (char)(*digit + 1);
    CHECK_ERROR(pa_layer_load_memory(copy, damaged, size), PA_ERROR_PARSE,
                pa_layer_last_error(copy), "checksum");
  }
  free(damaged);
  CHECK_ERROR(pa_layer_load_memory(copy, NULL, 0), PA_ERROR_PARSE, pa_layer_last_error(copy),
              "not valid JSON");
  CHECK_ERROR(pa_layer_load_memory(copy, NULL, 5), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(copy), "data is null");
  CHECK_OK(pa_layer_key_count(copy, &keys));
  CHECK(keys == 2);
  CHECK(same_evaluation(layer, copy));

  /* Another mesh: refused as a topology mismatch naming both vertex counts. */
  pa_layer* small = NULL;
  const uint32_t one_quad[4] = {0, 1, 2, 3};
  const uint32_t four = 4;
  CHECK_OK(pa_layer_create(4, &four, 1, one_quad, &small));
  CHECK_ERROR(pa_layer_load_memory(small, data, size), PA_ERROR_TOPOLOGY_MISMATCH,
              pa_layer_last_error(small), "42 vertices");
  CHECK(strstr(pa_layer_last_error(small), "4 vertices") != NULL);
  pa_layer_destroy(small);

  /* Through a file. */
  const char* path = PA_TEST_OUTPUT_DIR "/c_abi_test_layer.json";
  CHECK_OK(pa_layer_save_file(layer, path));
  pa_layer* from_file = new_bound_layer();
  CHECK_OK(pa_layer_load_file(from_file, path));
  CHECK(same_evaluation(layer, from_file));
  FILE* file = fopen(path, "rb");
  CHECK(file != NULL);
  if (file != NULL) {
    char* contents = malloc(size + 16);
    const size_t read = fread(contents, 1, size + 16, file);
    fclose(file);
    CHECK(read == size && memcmp(contents, data, size) == 0); /* the file is save_memory's text */
    free(contents);
  }
  remove(path);
  CHECK_ERROR(pa_layer_load_file(from_file, PA_TEST_OUTPUT_DIR "/no_such_layer.json"), PA_ERROR_IO,
              pa_layer_last_error(from_file), "no_such_layer.json");
  CHECK_ERROR(pa_layer_save_file(layer, PA_TEST_OUTPUT_DIR "/no_such_dir/layer.json"), PA_ERROR_IO,
              pa_layer_last_error(layer), "no_such_dir");
  CHECK_ERROR(pa_layer_save_file(layer, NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "path is null");
  CHECK(same_evaluation(layer, from_file));

  pa_layer_destroy(from_file);
  pa_layer_destroy(copy);
  free(text);
  pa_free(data);
}

/* pa_layer_set_skin_hint: a valid hint rebinds and frames stay right-handed unit frames; bad
 * hints are refused naming what is wrong; influences 0 clears it. */
static void skin_hint(void) {
  pa_layer* layer = new_bound_layer();
  if (layer == NULL)
    return;
  static uint32_t joints[2 * VERTICES];
  static float weights[2 * VERTICES];
  for (uint32_t v = 0; v < VERTICES; ++v) {
    const float t = rest[3 * v] < 0.5f ? 0.0f : 1.0f;
    joints[2 * v] = 0;
    joints[2 * v + 1] = 1;
    weights[2 * v] = 1.0f - t;
    weights[2 * v + 1] = t;
  }
  CHECK_OK(pa_layer_set_skin_hint(layer, 2, joints, weights));
  static float frames[9 * VERTICES];
  CHECK_OK(pa_layer_frames(layer, rest, frames));
  for (uint32_t v = 0; v < VERTICES; ++v)
    CHECK(frame_is_right_handed(frames + 9 * v));
  CHECK_ERROR(pa_layer_set_skin_hint(layer, 2, NULL, weights), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "joints is null");
  CHECK_ERROR(pa_layer_set_skin_hint(layer, 2, joints, NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "weights is null");
  CHECK_ERROR(pa_layer_set_skin_hint(layer, 65, joints, weights), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "at most 64");
  weights[7] = 1.5f;
  CHECK_ERROR(pa_layer_set_skin_hint(layer, 2, joints, weights), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "skin weight 1 of vertex 3 is not in [0, 1]");
  CHECK_OK(pa_layer_set_skin_hint(layer, 0, NULL, NULL));
  pa_layer_destroy(layer);
}

/* ---- the stack: layers, weight keys, masks, mute and solo through the ABI ---- */
static void stack_calls(void) {
  pa_layer* layer = new_bound_layer();
  if (layer == NULL)
    return;
  uint32_t count = 0, index = 99, current = 99;
  CHECK_OK(pa_layer_stack_count(layer, &count));
  CHECK(count == 1);
  const char* name = NULL;
  CHECK_OK(pa_layer_stack_name(layer, 0, &name));
  CHECK(name != NULL && strcmp(name, "Layer 1") == 0);
  CHECK_ERROR(pa_layer_stack_add(layer, "", NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "must not be empty");
  CHECK_ERROR(pa_layer_stack_add(layer, "Layer 1", NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "already has a layer named");
  CHECK_ERROR(pa_layer_stack_add(layer, NULL, NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "name is null");
  CHECK_OK(pa_layer_stack_add(layer, "fix", &index));
  CHECK(index == 1);
  CHECK_OK(pa_layer_stack_current(layer, &current));
  CHECK(current == 1);
  CHECK_ERROR(pa_layer_stack_find(layer, "nothing", &index), PA_ERROR_NOT_FOUND,
              pa_layer_last_error(layer), "no layer named \"nothing\"");
  CHECK_ERROR(pa_layer_stack_select(layer, 2), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "out of range");
  CHECK_ERROR(pa_layer_stack_set_mute(layer, 1, 2), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "mute 2 is not 0 or 1");

  /* A stroke at frame 10 on "fix" at weight 0.5 shows exactly the displayed positions given. */
  CHECK_OK(pa_layer_set_weight_key(layer, 10, 0.5));
  CHECK_ERROR(pa_layer_set_weight_key(layer, 11, NAN), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "not finite");
  const uint32_t vertices[2] = {9, 10};
  float wanted[6];
  for (int c = 0; c < 6; ++c)
    wanted[c] = skinned[3 * vertices[c / 3] + c % 3] + (c % 3 == 2 ? 0.3f : 0.1f);
  CHECK_OK(pa_layer_set_displayed(layer, 10, skinned, 2, vertices, wanted));
  static float out[3 * VERTICES], alone[3 * VERTICES];
  CHECK_OK(pa_layer_evaluate(layer, 10.0, skinned, out));
  CHECK(near3(out + 27, wanted, 1e-5f) && near3(out + 30, wanted + 3, 1e-5f));
  double w = 0.0;
  CHECK_OK(pa_layer_weight_at(layer, 3.0, &w));
  CHECK(w == 0.5); /* one weight key: held everywhere */
  uint32_t keys = 0, weight_keys = 0, masked = 0;
  CHECK_OK(pa_layer_stack_info(layer, 1, &keys, &weight_keys, &masked));
  CHECK(keys == 1 && weight_keys == 1 && masked == 0);
  int32_t frame = 0;
  CHECK_OK(pa_layer_weight_key_info(layer, 0, &frame, &w));
  CHECK(frame == 10 && w == 0.5);

  /* The same displayed result from the layer below alone (at weight 1): the offsets above it
   * are twice as large, and without the current layer the mesh is the skinned one. */
  CHECK_OK(pa_layer_evaluate_without_current(layer, 10.0, skinned, alone));
  CHECK(memcmp(alone, skinned, sizeof alone) == 0);

  /* Muted: the evaluation is the skinned mesh and an edit is refused as inactive. */
  int mute = 0, solo = 0, active = 0;
  CHECK_OK(pa_layer_stack_set_mute(layer, 1, 1));
  CHECK_OK(pa_layer_stack_flags(layer, 1, &mute, &solo, &active));
  CHECK(mute == 1 && solo == 0 && active == 0);
  CHECK_OK(pa_layer_evaluate(layer, 10.0, skinned, out));
  CHECK(memcmp(out, skinned, sizeof out) == 0);
  CHECK_ERROR(pa_layer_set_displayed(layer, 10, skinned, 2, vertices, wanted),
              PA_ERROR_INACTIVE_LAYER, pa_layer_last_error(layer), "muted");
  CHECK_OK(pa_layer_stack_set_mute(layer, 1, 0));

  /* A mask of 0 on vertex 9: the layer no longer shows there, and it is one undo step. */
  static float mask[VERTICES];
  for (uint32_t v = 0; v < VERTICES; ++v)
    mask[v] = 1.0f;
  mask[9] = 0.0f;
  CHECK_OK(pa_layer_set_mask(layer, mask));
  CHECK_OK(pa_layer_stack_info(layer, 1, NULL, NULL, &masked));
  CHECK(masked == 1);
  CHECK_OK(pa_layer_evaluate(layer, 10.0, skinned, out));
  CHECK(memcmp(out + 27, skinned + 27, 3 * sizeof(float)) == 0);
  CHECK(near3(out + 30, wanted + 3, 1e-5f));
  mask[0] = 2.0f;
  CHECK_ERROR(pa_layer_set_mask(layer, mask), PA_ERROR_INVALID_ARGUMENT, pa_layer_last_error(layer),
              "not in [0, 1]");
  CHECK_OK(pa_layer_undo(layer)); /* the mask */
  CHECK_OK(pa_layer_get_mask(layer, mask));
  CHECK(mask[9] == 1.0f);
  CHECK_OK(pa_layer_undo(layer)); /* the stroke */
  CHECK_OK(pa_layer_undo(layer)); /* the weight key */
  CHECK_OK(pa_layer_weight_key_count(layer, &weight_keys));
  CHECK(weight_keys == 0);
  CHECK_ERROR(pa_layer_delete_weight_key(layer, 10), PA_ERROR_NOT_FOUND, pa_layer_last_error(layer),
              "no weight key at frame 10");

  /* Rename, reorder, remove; the stack file keeps them. */
  CHECK_OK(pa_layer_stack_rename(layer, 1, "elbow"));
  CHECK_OK(pa_layer_stack_move(layer, 1, 0));
  CHECK_OK(pa_layer_stack_name(layer, 0, &name));
  CHECK(strcmp(name, "elbow") == 0);
  CHECK_OK(pa_layer_stack_current(layer, &current));
  CHECK(current == 0);
  char* data = NULL;
  size_t size = 0;
  CHECK_OK(pa_layer_save_memory(layer, &data, &size));
  pa_layer* loaded = new_bound_layer();
  CHECK_OK(pa_layer_load_memory(loaded, data, size));
  pa_free(data);
  CHECK_OK(pa_layer_stack_count(loaded, &count));
  CHECK(count == 2);
  CHECK_OK(pa_layer_stack_find(loaded, "Layer 1", &index));
  CHECK(index == 1);
  CHECK_OK(pa_layer_stack_remove(layer, 0));
  CHECK_ERROR(pa_layer_stack_remove(layer, 0), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "last layer");
  pa_layer_destroy(loaded);
  pa_layer_destroy(layer);
}

/* pa_skin_linear against sums done here: a vertex halfway between a translation and a quarter
 * turn, a vertex whose weights do not add up to 1 (normalised by their sum), an unweighted one
 * (the base map), then the refusals. */
static void skin_linear(void) {
  const float rest_points[9] = {1, 0, 0, 0, 2, 0, 3, 1, 0};
  const uint32_t joints[6] = {0, 1, 1, 0, 0, 1};
  const float weights[6] = {0.5f, 0.5f, 0.2f, 0.6f, 0.0f, 0.00005f};
  /* joint 0: translation by (0, 0, 1); joint 1: a quarter turn about z; base: scale by 2. */
  const float matrices[24] = {1, 0,  0, 0, 0, 1, 0, 0, 0, 0, 1, 1,
                              0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0};
  const float base[12] = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0};
  float out[9];
  CHECK_OK(pa_skin_linear(3, rest_points, 2, joints, weights, 2, matrices, base, out));
  /* v0: 0.5 (1, 0, 1) + 0.5 (0, 1, 0); v1: (0.2 (-2, 0, 0) + 0.6 (0, 2, 1)) / 0.8; v2: 2 p. */
  const float expected[9] = {0.5f, 0.5f, 0.5f, -0.5f, 1.5f, 0.75f, 6, 2, 0};
  CHECK(near3(out, expected, 1e-6f) && near3(out + 3, expected + 3, 1e-6f) &&
        near3(out + 6, expected + 6, 1e-6f));
  const uint32_t bad_joints[6] = {0, 1, 2, 0, 0, 1};
  CHECK_ERROR(pa_skin_linear(3, rest_points, 2, bad_joints, weights, 2, matrices, base, out),
              PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "vertex 1 influence 0 names joint 2");
  const float negative[6] = {0.5f, 0.5f, -0.2f, 0.6f, 0.0f, 0.0f};
  CHECK_ERROR(pa_skin_linear(3, rest_points, 2, joints, negative, 2, matrices, base, out),
              PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "negative or non-finite weight");
  CHECK_ERROR(pa_skin_linear(3, rest_points, 2, joints, weights, 2, matrices, NULL, out),
              PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "base_matrix is null");
  float infinite[24];
  memcpy(infinite, matrices, sizeof infinite);
  infinite[13] = INFINITY;
  CHECK_ERROR(pa_skin_linear(3, rest_points, 2, joints, weights, 2, infinite, base, out),
              PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "matrix 1 is not finite");
  float not_finite[9];
  memcpy(not_finite, rest_points, sizeof not_finite);
  not_finite[7] = NAN;
  CHECK_ERROR(pa_skin_linear(3, not_finite, 2, joints, weights, 2, matrices, base, out),
              PA_ERROR_INVALID_ARGUMENT, pa_last_error(),
              "rest position of vertex 2 is not finite");
  /* Checked in the parallel loop: of several bad vertices the first is named, and an influence
   * before any rest position. */
  enum { many = 20000 };
  static float many_rest[3 * many];
  static uint32_t many_joints[2 * many];
  static float many_weights[2 * many];
  static float many_out[3 * many];
  for (uint32_t v = 0; v < many; ++v) {
    many_rest[3 * v] = (float)v;
    many_joints[2 * v] = 0;
    many_joints[2 * v + 1] = 1;
    many_weights[2 * v] = many_weights[2 * v + 1] = 0.5f;
  }
  many_rest[3 * 17003 + 1] = INFINITY;
  many_weights[2 * 19001] = -1.0f;
  many_joints[2 * 15002 + 1] = 7;
  CHECK_ERROR(
      pa_skin_linear(many, many_rest, 2, many_joints, many_weights, 2, matrices, base, many_out),
      PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "vertex 15002 influence 1 names joint 7");
  many_joints[2 * 15002 + 1] = 1;
  CHECK_ERROR(
      pa_skin_linear(many, many_rest, 2, many_joints, many_weights, 2, matrices, base, many_out),
      PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "vertex 19001 influence 0 has a negative");
  many_weights[2 * 19001] = 0.5f;
  CHECK_ERROR(
      pa_skin_linear(many, many_rest, 2, many_joints, many_weights, 2, matrices, base, many_out),
      PA_ERROR_INVALID_ARGUMENT, pa_last_error(), "rest position of vertex 17003");
  many_rest[3 * 17003 + 1] = 0.0f;
  CHECK_OK(
      pa_skin_linear(many, many_rest, 2, many_joints, many_weights, 2, matrices, base, many_out));
}

/* pa_transform_points against sums done here, in place, an axis permutation exact, then the
 * refusals. */
static void transform_points(void) {
  const float points[6] = {1, 2, 3, -0.1f, 0.25f, 7};
  /* x' = 2 y + 1, y' = -x, z' = z + 0.5 x - 3 */
  const float matrix[12] = {0, 2, 0, 1, -1, 0, 0, 0, 0.5f, 0, 1, -3};
  float out[6];
  CHECK_OK(pa_transform_points(2, points, matrix, out));
  const float expected[6] = {5, -1, 0.5f, 1.5f, 0.1f, 3.95f};
  CHECK(near3(out, expected, 1e-6f) && near3(out + 3, expected + 3, 1e-6f));
  float in_place[6];
  memcpy(in_place, points, sizeof in_place);
  CHECK_OK(pa_transform_points(2, in_place, matrix, in_place));
  CHECK(memcmp(in_place, out, sizeof out) == 0);
  /* glTF (y up) to Blender (z up): x, -z, y exactly. */
  const float to_blender[12] = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0};
  const float odd[3] = {0.1f, 1e-30f, 3.3333333f};
  float turned[3];
  CHECK_OK(pa_transform_points(1, odd, to_blender, turned));
  CHECK(turned[0] == odd[0] && turned[1] == -odd[2] && turned[2] == odd[1]);
  CHECK_ERROR(pa_transform_points(2, points, NULL, out), PA_ERROR_INVALID_ARGUMENT, pa_last_error(),
              "matrix is null");
  CHECK_ERROR(pa_transform_points(2, NULL, matrix, out), PA_ERROR_INVALID_ARGUMENT, pa_last_error(),
              "in_xyz is null");
  CHECK_OK(pa_transform_points(0, NULL, matrix, NULL));
  float infinite[12];
  memcpy(infinite, matrix, sizeof infinite);
  infinite[5] = NAN;
  CHECK_ERROR(pa_transform_points(2, points, infinite, out), PA_ERROR_INVALID_ARGUMENT,
              pa_last_error(), "matrix is not finite");
}

/* pa_export_gltf's refusals (the successful export is played back against bake by
 * tests/host/export_e2e.py): null pointers, a bad fps or tolerance, a missing scene, a scene whose
 * mesh is not the layer's; none of them writes the output. */
static int exists(const char* path) {
  FILE* file = fopen(path, "rb");
  if (file != NULL)
    fclose(file);
  return file != NULL;
}

static void export_errors(pa_layer* layer) {
  const char* out = PA_TEST_OUTPUT_DIR "/export_refused.glb";
  const char* arm = PA_SOURCE_DIR "/sample_scenes/arm/arm.gltf";
  remove(out);
  pa_export_options options = {24.0, -1.0, 0, NULL, 0, NULL};
  pa_export_report report;
  CHECK_ERROR(pa_export_gltf(NULL, arm, out, &options, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_last_error(), "layer is null");
  CHECK_ERROR(pa_export_gltf(layer, NULL, out, &options, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "scene_path");
  CHECK_ERROR(pa_export_gltf(layer, arm, NULL, &options, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "out_glb_path");
  CHECK_ERROR(pa_export_gltf(layer, arm, out, NULL, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "options");
  CHECK_ERROR(pa_export_gltf(layer, arm, out, &options, NULL), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "out_report");
  const double bad_fps[3] = {0.0, -24.0, NAN};
  for (int i = 0; i < 3; ++i) {
    pa_export_options bad = options;
    bad.fps = bad_fps[i];
    CHECK_ERROR(pa_export_gltf(layer, arm, out, &bad, &report), PA_ERROR_INVALID_ARGUMENT,
                pa_layer_last_error(layer), "fps");
  }
  const double bad_tolerance[3] = {0.0, NAN, INFINITY};
  for (int i = 0; i < 3; ++i) {
    pa_export_options bad = options;
    bad.tolerance = bad_tolerance[i];
    CHECK_ERROR(pa_export_gltf(layer, arm, out, &bad, &report), PA_ERROR_INVALID_ARGUMENT,
                pa_layer_last_error(layer), "tolerance");
  }
  pa_export_options no_list = options;
  no_list.animation_count = 1;
  CHECK_ERROR(pa_export_gltf(layer, arm, out, &no_list, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "animations");
  CHECK_ERROR(
      pa_export_gltf(layer, PA_TEST_OUTPUT_DIR "/no_such_scene.glb", out, &options, &report),
      PA_ERROR_IO, pa_layer_last_error(layer), "no_such_scene.glb");
  /* The grid layer is not the arm's mesh. */
  CHECK_ERROR(pa_export_gltf(layer, arm, out, &options, &report), PA_ERROR_TOPOLOGY_MISMATCH,
              pa_layer_last_error(layer), "another mesh");
  /* A vertex map onto the arm's 986 vertices: null, the wrong size, a vertex past the grid
   * layer's, a grid vertex without a copy. */
  enum { ARM_VERTICES = 986 };
  static uint32_t layer_vertex_of[ARM_VERTICES];
  for (uint32_t v = 0; v < ARM_VERTICES; ++v)
    layer_vertex_of[v] = v % VERTICES;
  pa_export_options mapped = options;
  mapped.vertex_map_count = ARM_VERTICES;
  CHECK_ERROR(pa_export_gltf(layer, arm, out, &mapped, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "layer_vertex_of");
  mapped.layer_vertex_of = layer_vertex_of;
  mapped.vertex_map_count = ARM_VERTICES - 1;
  CHECK_ERROR(pa_export_gltf(layer, arm, out, &mapped, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "vertex map: 985 entries, the scene has 986 vertices");
  mapped.vertex_map_count = ARM_VERTICES;
  layer_vertex_of[7] = VERTICES;
  CHECK_ERROR(pa_export_gltf(layer, arm, out, &mapped, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "scene vertex 7 shows layer vertex");
  for (uint32_t v = 0; v < ARM_VERTICES; ++v)
    layer_vertex_of[v] = v % VERTICES == 3 ? 4 : v % VERTICES;
  CHECK_ERROR(pa_export_gltf(layer, arm, out, &mapped, &report), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "layer vertex 3 has no vertex in the scene");
  CHECK(!exists(out));
}

/* ---- pose-driven layers: drivers, radius, the pose, the poses of keys ---- */
static void pose_calls(void) {
  pa_layer* layer = new_bound_layer();
  if (layer == NULL)
    return;
  uint32_t count = 99;
  CHECK_OK(pa_layer_pose_size(layer, &count));
  CHECK(count == 0);
  CHECK_OK(pa_layer_stack_add(layer, "elbow fix", NULL));
  const char* drivers[2] = {"upper", "lower"};
  CHECK_ERROR(pa_layer_stack_set_drivers(layer, 1, drivers, 0), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "at least one joint");
  const char* twice[2] = {"upper", "upper"};
  CHECK_ERROR(pa_layer_stack_set_drivers(layer, 1, twice, 2), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "given twice");
  CHECK_ERROR(pa_layer_stack_set_pose_radius(layer, 1, 0.7), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "time-driven");
  CHECK_OK(pa_layer_stack_set_drivers(layer, 1, drivers, 2));
  CHECK_OK(pa_layer_stack_driver_count(layer, 1, &count));
  CHECK(count == 2);
  CHECK_OK(pa_layer_stack_driver_count(layer, 0, &count));
  CHECK(count == 0);
  const char* name = NULL;
  CHECK_OK(pa_layer_stack_driver_name(layer, 1, 1, &name));
  CHECK(name != NULL && strcmp(name, "lower") == 0);
  CHECK_ERROR(pa_layer_stack_driver_name(layer, 1, 2, &name), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "out of range");
  double radius = 0.0;
  CHECK_OK(pa_layer_stack_pose_radius(layer, 1, &radius));
  CHECK(radius == 0.5);
  CHECK_ERROR(pa_layer_stack_set_pose_radius(layer, 1, -1.0), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "> 0");
  CHECK_ERROR(pa_layer_stack_set_pose_radius(layer, 1, NAN), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "> 0");
  CHECK_OK(pa_layer_stack_set_pose_radius(layer, 1, 0.6));
  CHECK_OK(pa_layer_stack_pose_radius(layer, 1, &radius));
  CHECK(radius == 0.6);
  CHECK_OK(pa_layer_pose_size(layer, &count));
  CHECK(count == 2);

  /* Without a pose of two rotations the stack is not evaluated. */
  static float out[3 * VERTICES];
  CHECK_ERROR(pa_layer_evaluate(layer, 0.0, skinned, out), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "the pose holds 0 rotations");
  const float half = 0.70710678f;
  const float bent[8] = {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, half, half}; /* x, y, z, w */
  CHECK_ERROR(pa_layer_set_pose(layer, bent, 1), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "the pose holds 1 rotations");
  const float long_one[8] = {0.0f, 0.0f, 0.0f, 1.1f, 0.0f, 0.0f, half, half};
  CHECK_ERROR(pa_layer_set_pose(layer, long_one, 2), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "not a unit quaternion");
  const float not_finite[8] = {0.0f, 0.0f, 0.0f, NAN, 0.0f, 0.0f, half, half};
  CHECK_ERROR(pa_layer_set_pose(layer, not_finite, 2), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "not finite");
  CHECK_OK(pa_layer_set_pose(layer, bent, 2));

  /* A stroke at this pose shows what it was given, at any frame; the key holds the pose. */
  const uint32_t vertices[2] = {9, 10};
  float wanted[6];
  for (int c = 0; c < 6; ++c)
    wanted[c] = skinned[3 * vertices[c / 3] + c % 3] + (c % 3 == 1 ? 0.2f : 0.05f);
  CHECK_OK(pa_layer_set_displayed(layer, 4, skinned, 2, vertices, wanted));
  CHECK_OK(pa_layer_evaluate(layer, 123.0, skinned, out));
  CHECK(near3(out + 27, wanted, 1e-5f) && near3(out + 30, wanted + 3, 1e-5f));
  CHECK_OK(pa_layer_key_count(layer, &count));
  CHECK(count == 1);
  float key_pose[8] = {0};
  CHECK_OK(pa_layer_key_pose(layer, 0, key_pose));
  CHECK(memcmp(key_pose, bent, sizeof bent) == 0);
  CHECK_ERROR(pa_layer_key_pose(layer, 1, key_pose), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "out of range");
  CHECK_ERROR(pa_layer_stack_set_drivers(layer, 1, drivers, 1), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "the layer has 1 keys");

  /* At rest the layer shows nothing; a stroke there cannot make a key. */
  const float at_rest[8] = {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f};
  CHECK_OK(pa_layer_set_pose(layer, at_rest, 2));
  CHECK_OK(pa_layer_evaluate(layer, 4.0, skinned, out));
  CHECK(near3(out + 27, skinned + 27, 1e-6f) && near3(out + 30, skinned + 30, 1e-6f));
  CHECK_ERROR(pa_layer_set_displayed(layer, 5, skinned, 2, vertices, wanted),
              PA_ERROR_INVALID_ARGUMENT, pa_layer_last_error(layer), "rest pose");
  CHECK_OK(pa_layer_stack_select(layer, 0));
  CHECK_ERROR(pa_layer_key_pose(layer, 0, key_pose), PA_ERROR_INVALID_ARGUMENT,
              pa_layer_last_error(layer), "time-driven");

  /* The stack file keeps drivers, radius and key poses. */
  char* data = NULL;
  size_t size = 0;
  CHECK_OK(pa_layer_save_memory(layer, &data, &size));
  pa_layer* loaded = new_bound_layer();
  CHECK_OK(pa_layer_load_memory(loaded, data, size));
  pa_free(data);
  CHECK_OK(pa_layer_stack_pose_radius(loaded, 1, &radius));
  CHECK(radius == 0.6);
  CHECK_OK(pa_layer_stack_driver_name(loaded, 1, 0, &name));
  CHECK(name != NULL && strcmp(name, "upper") == 0);
  CHECK_OK(pa_layer_set_pose(loaded, bent, 2));
  static float again[3 * VERTICES];
  CHECK_OK(pa_layer_set_pose(layer, bent, 2));
  CHECK_OK(pa_layer_evaluate(layer, 0.0, skinned, out));
  CHECK_OK(pa_layer_evaluate(loaded, 0.0, skinned, again));
  CHECK(memcmp(out, again, sizeof out) == 0);
  pa_layer_destroy(loaded);
  pa_layer_destroy(layer);
}

int main(void) {
  make_mesh();
  library_calls();
  create_errors();
  not_bound_errors();
  pa_layer* layer = new_bound_layer();
  if (layer == NULL)
    return 1;
  layer_errors(layer);
  skin_hint();
  skin_linear();
  transform_points();
  frames_match_independent_values();
  edit_evaluate_undo(layer);
  save_and_load(layer);
  stack_calls();
  export_errors(layer);
  pose_calls();
  pa_layer_destroy(layer);
  if (failures != 0) {
    fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  printf("c_abi_test: all checks passed\n");
  return 0;
}
