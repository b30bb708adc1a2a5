/* The layer half of the C ABI, driven from C11 through pointanim.h alone: results checked
 * numerically, bad calls checked for their status code and message. */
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

/* skinned + M * d for vertex v, with M from a 9-floats-per-vertex frame array. */
static void world(const float* frames, uint32_t v, const float d[3], float out[3]) {
  const float* m = frames + 9 * v;
  for (int c = 0; c < 3; ++c) {
    out[c] = skinned[3 * v + c] + m[c] * d[0] + m[3 + c] * d[1] + m[6 + c] * d[2];
  }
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

static void edit_evaluate_undo(pa_layer* layer) {
  float displayed[3 * VERTICES];
  float frames[9 * VERTICES];
  uint32_t count = 99;
  CHECK_OK(pa_layer_fallback_count(layer, &count));
  CHECK(count == 0); /* a clean grid needs no fallback */

  /* No keys: the skinned pose comes back exactly, also in place. */
  CHECK_OK(pa_layer_evaluate(layer, 3.5, skinned, displayed));
  CHECK(memcmp(displayed, skinned, sizeof skinned) == 0);
  memcpy(displayed, skinned, sizeof skinned);
  CHECK_OK(pa_layer_evaluate(layer, 3.5, displayed, displayed));
  CHECK(memcmp(displayed, skinned, sizeof skinned) == 0);

  CHECK_OK(pa_layer_frames(layer, skinned, frames));
  for (uint32_t v = 0; v < VERTICES; ++v) {
    const float* m = frames + 9 * v;
    const float xx = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
    const float xz = m[0] * m[6] + m[1] * m[7] + m[2] * m[8];
    CHECK(fabsf(xx - 1.0f) < 1e-5f && fabsf(xz) < 1e-5f);
  }

  /* Frame 10: vertices 16 and 17 pushed 0.5 along their normal (tangent offset (0,0,0.5)). */
  const uint32_t edited[2] = {16, 17};
  const float d10[3] = {0.0f, 0.0f, 0.5f};
  float target[6];
  world(frames, 16, d10, target);
  world(frames, 17, d10, target + 3);
  CHECK_OK(pa_layer_set_displayed(layer, 10, skinned, 2, edited, target));
  CHECK_OK(pa_layer_evaluate(layer, 10.0, skinned, displayed));
  CHECK(near3(displayed + 3 * 16, target, 1e-5f));
  CHECK(near3(displayed + 3 * 17, target + 3, 1e-5f));
  CHECK(memcmp(displayed, skinned, 3 * 16 * sizeof(float)) == 0); /* untouched vertices */
  uint32_t keys = 0;
  int32_t key_frame = 0;
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 1);
  CHECK_OK(pa_layer_key_info(layer, 0, &key_frame, &count));
  CHECK(key_frame == 10 && count == 2);

  /* Frame 20: vertex 16 also moves 0.3 along its x axis. The new key first holds the value
   * interpolated at 20 (the held (0,0,0.5) of both vertices), so d20 = (0.3, 0, 0.5) for 16. */
  const float d20[3] = {0.3f, 0.0f, 0.5f};
  float target20[3];
  world(frames, 16, d20, target20);
  CHECK_OK(pa_layer_set_displayed(layer, 20, skinned, 1, edited, target20));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 2);
  CHECK_OK(pa_layer_key_info(layer, 1, &key_frame, &count));
  CHECK(key_frame == 20 && count == 2);

  /* Linear at 15 (s = 0.5): 16 gets (0.15, 0, 0.5), 17 keeps (0, 0, 0.5). */
  pa_interpolation mode = PA_INTERPOLATION_STEP;
  CHECK_OK(pa_layer_get_interpolation(layer, &mode));
  CHECK(mode == PA_INTERPOLATION_CATMULL_ROM);
  CHECK_OK(pa_layer_set_interpolation(layer, PA_INTERPOLATION_LINEAR));
  CHECK_OK(pa_layer_get_interpolation(layer, &mode));
  CHECK(mode == PA_INTERPOLATION_LINEAR);
  const float d15[3] = {0.15f, 0.0f, 0.5f};
  float expected[3];
  CHECK_OK(pa_layer_evaluate(layer, 15.0, skinned, displayed));
  world(frames, 16, d15, expected);
  CHECK(near3(displayed + 3 * 16, expected, 1e-5f));
  world(frames, 17, d10, expected);
  CHECK(near3(displayed + 3 * 17, expected, 1e-5f));
  /* Catmull-Rom with two keys: h01(0.25) = 0.15625 of the way at frame 12.5. */
  CHECK_OK(pa_layer_set_interpolation(layer, PA_INTERPOLATION_CATMULL_ROM));
  CHECK_OK(pa_layer_evaluate(layer, 12.5, skinned, displayed));
  const float d125[3] = {0.3f * 0.15625f, 0.0f, 0.5f};
  world(frames, 16, d125, expected);
  CHECK(near3(displayed + 3 * 16, expected, 1e-5f));

  /* Delete the key at 10, undo, redo. */
  float before_delete[3 * VERTICES];
  CHECK_OK(pa_layer_evaluate(layer, 12.5, skinned, before_delete));
  CHECK_OK(pa_layer_delete_key(layer, 10));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 1);
  CHECK_ERROR(pa_layer_delete_key(layer, 10), PA_ERROR_NOT_FOUND, pa_layer_last_error(layer),
              "no key at frame 10");
  CHECK_OK(pa_layer_evaluate(layer, 12.5, skinned, displayed));
  world(frames, 16, d20, expected); /* only the key at 20 left: held everywhere */
  CHECK(near3(displayed + 3 * 16, expected, 1e-5f));
  CHECK_OK(pa_layer_undo(layer));
  CHECK_OK(pa_layer_key_count(layer, &keys));
  CHECK(keys == 2);
  CHECK_OK(pa_layer_evaluate(layer, 12.5, skinned, displayed));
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
  CHECK_OK(pa_layer_evaluate(layer, 12.5, skinned, displayed));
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

int main(void) {
  make_mesh();
  library_calls();
  create_errors();
  not_bound_errors();
  pa_layer* layer = new_bound_layer();
  if (layer == NULL)
    return 1;
  layer_errors(layer);
  edit_evaluate_undo(layer);
  save_and_load(layer);
  pa_layer_destroy(layer);
  if (failures != 0) {
    fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  printf("c_abi_test: all checks passed\n");
  return 0;
}
