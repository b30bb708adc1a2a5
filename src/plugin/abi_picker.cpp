// The picker half of the C ABI: pa_picker_* and pa_layer_apply_stroke. Validates arguments,
// translates handles, buffers and errors; the logic lives in pa::picker (and pa::deformer).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

#include "abi_support.hpp"

namespace {

using pa::plugin::decimal;
using pa::plugin::slot_of;
using pa::plugin::guarded;
using pa::plugin::require;
using Vec3 = pa::picker::Vec3;

// Host buffers are float x,y,z triples; glm::vec3 is exactly such packed floats.
static_assert(sizeof(Vec3) == 3 * sizeof(float) && alignof(Vec3) == alignof(float));

std::span<const Vec3> positions(const float* xyz, uint32_t count) {
  return {reinterpret_cast<const Vec3*>(xyz), count};
}

// Decimal text of x, exact (pa::plugin::decimal says why not std::to_string).
std::string decimal(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

[[noreturn]] void invalid(const std::string& message) {
  throw pa_abi_error(PA_ERROR_INVALID_ARGUMENT, message);
}

void require_finite(double value, const char* what) {
  if (!std::isfinite(value))
    invalid(std::string(what) + " is not finite");
}

pa::picker::DVec3 vector3(const double* xyz, const char* what) {
  require(xyz, what);
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(xyz[k])) {
      invalid(std::string(what) + "[" + decimal(static_cast<long long>(k)) + "] is not finite");
    }
  }
  return {xyz[0], xyz[1], xyz[2]};
}

void require_mesh(const pa_picker& picker, const char* call) {
  if (!picker.picker.has_mesh()) {
    throw pa_abi_error(PA_ERROR_STATE,
                       std::string(call) + ": no mesh yet (pa_picker_set_mesh first)");
  }
}

void require_stroke(const pa_picker& picker, const char* call) {
  if (!picker.picker.in_stroke()) {
    throw pa_abi_error(PA_ERROR_STATE,
                       std::string(call) + " without a press (no stroke is active)");
  }
}

// The camera vectors of pa_picker_set_camera / pa_picker_set_ortho_camera and the viewport;
// the projection's own parameter is the caller's.
pa::camera::View view_of(const double eye[3], const double target[3], const double up[3],
                         uint32_t width, uint32_t height) {
  pa::camera::View view;
  view.camera.eye = vector3(eye, "eye");
  view.camera.target = vector3(target, "target");
  view.camera.up = vector3(up, "up");
  view.width = width;
  view.height = height;
  return view;
}

// pa_picker_ray and pa_picker_ray_origin: one part of the pixel's ray into `out`.
pa_status write_ray_part(const pa_picker* picker, double x, double y, double out[3],
                         const char* out_name, pa::camera::DVec3 pa::camera::Ray::*part) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require(out, out_name);
    require_finite(x, "x");
    require_finite(y, "y");
    const pa::camera::DVec3 v = pa::camera::view_ray(picker->picker.camera(), x, y).*part;
    out[0] = v.x;
    out[1] = v.y;
    out[2] = v.z;
  });
}

void write_point(const pa::picker::Hit& hit, pa_surface_point& out) {
  out.triangle = hit.point.triangle;
  out.u = hit.point.u;
  out.v = hit.point.v;
  out.position[0] = hit.position.x;
  out.position[1] = hit.position.y;
  out.position[2] = hit.position.z;
  out.nearest_vertex = hit.nearest_vertex;
  out.distance = hit.distance;
}

}  // namespace

extern "C" {

PA_API pa_status pa_picker_create(uint32_t vertex_count, const uint32_t* polygon_sizes,
                                  uint32_t polygon_count, const uint32_t* polygon_indices,
                                  pa_picker** out_picker) {
  return guarded(nullptr, [&] {
    require(out_picker, "out_picker");
    *out_picker = nullptr;
    *out_picker = new pa_picker(
        pa::plugin::topology_from_abi(vertex_count, polygon_sizes, polygon_count, polygon_indices));
  });
}

PA_API void pa_picker_destroy(pa_picker* picker) {
  delete picker;
}

PA_API const char* pa_picker_last_error(const pa_picker* picker) {
  return picker == nullptr ? pa::plugin::thread_error_c_str() : picker->error.get();
}

PA_API pa_status pa_picker_set_mesh(pa_picker* picker, const float* displayed_xyz,
                                    const float* skinned_xyz) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require(displayed_xyz, "displayed_xyz");
    require(skinned_xyz, "skinned_xyz");
    const uint32_t n = picker->picker.topology().vertex_count;
    picker->picker.set_mesh(positions(displayed_xyz, n), positions(skinned_xyz, n));
  });
}

PA_API pa_status pa_picker_set_camera(pa_picker* picker, const double eye[3],
                                      const double target[3], const double up[3], double fov_y_deg,
                                      uint32_t width, uint32_t height) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require_finite(fov_y_deg, "fov_y_deg");
    pa::camera::View view = view_of(eye, target, up, width, height);
    view.camera.fov_y_deg = fov_y_deg;
    picker->picker.set_camera(view);  // the one camera rule (pa::camera::validate_view)
  });
}

PA_API pa_status pa_picker_set_ortho_camera(pa_picker* picker, const double eye[3],
                                            const double target[3], const double up[3],
                                            double view_height, uint32_t width, uint32_t height) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require_finite(view_height, "view_height");
    pa::camera::View view = view_of(eye, target, up, width, height);
    view.camera.projection = pa::camera::Projection::orthographic;
    view.camera.ortho_height = view_height;
    picker->picker.set_camera(view);
  });
}

PA_API pa_status pa_picker_ray(const pa_picker* picker, double x, double y,
                               double out_direction[3]) {
  return write_ray_part(picker, x, y, out_direction, "out_direction", &pa::camera::Ray::direction);
}

PA_API pa_status pa_picker_ray_origin(const pa_picker* picker, double x, double y,
                                      double out_origin[3]) {
  return write_ray_part(picker, x, y, out_origin, "out_origin", &pa::camera::Ray::origin);
}

PA_API pa_status pa_picker_pick(const pa_picker* picker, double x, double y, int* out_hit,
                                pa_surface_point* out_point) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require(out_hit, "out_hit");
    require(out_point, "out_point");
    *out_hit = 0;
    require_finite(x, "x");
    require_finite(y, "y");
    require_mesh(*picker, "pa_picker_pick");
    const auto hit = picker->picker.pick_pixel(x, y);
    if (!hit)
      return;
    write_point(*hit, *out_point);
    *out_hit = 1;
  });
}

PA_API pa_status pa_picker_set_brush(pa_picker* picker, pa_tool tool, double radius,
                                     double strength, pa_falloff falloff) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    const int tool_value = static_cast<int>(tool);
    if (tool_value < PA_TOOL_MOVE || tool_value > PA_TOOL_UNMASK) {
      invalid("tool " + decimal(static_cast<long long>(tool_value)) +
              " is not one of PA_TOOL_MOVE (0), _SMOOTH (1), _INFLATE (2), _ERASE (3), _MASK (4), "
              "_UNMASK (5)");
    }
    const int falloff_value = static_cast<int>(falloff);
    if (falloff_value < PA_FALLOFF_SMOOTH || falloff_value > PA_FALLOFF_SPHERE) {
      invalid("falloff " + decimal(static_cast<long long>(falloff_value)) +
              " is not one of PA_FALLOFF_SMOOTH (0), _LINEAR (1), _CONSTANT (2), _SPHERE (3)");
    }
    require_finite(radius, "radius");
    if (!(radius > 0.0))
      invalid("radius " + decimal(radius) + " is not > 0");
    require_finite(strength, "strength");
    // The casts below: pa::picker's enums mirror pa_tool and pa_falloff value for value
    // (static_asserts in src/armature_picker/brush.cpp, every value of each).
    static_assert(static_cast<int>(pa::picker::Tool::unmask) == PA_TOOL_UNMASK);
    static_assert(static_cast<int>(pa::picker::Falloff::sphere) == PA_FALLOFF_SPHERE);
    picker->picker.set_brush(pa::picker::Brush{static_cast<pa::picker::Tool>(tool_value), radius,
                                               strength,
                                               static_cast<pa::picker::Falloff>(falloff_value)});
  });
}

PA_API pa_status pa_picker_press(pa_picker* picker, double x, double y, int* out_hit,
                                 pa_surface_point* out_point) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require(out_hit, "out_hit");
    require(out_point, "out_point");
    *out_hit = 0;
    require_finite(x, "x");
    require_finite(y, "y");
    require_mesh(*picker, "pa_picker_press");
    if (picker->picker.in_stroke()) {
      throw pa_abi_error(PA_ERROR_STATE, "pa_picker_press inside a stroke (release it first)");
    }
    picker->result = {};
    picker->result_is_final = false;
    const auto hit = picker->picker.press(x, y);
    if (!hit)
      return;
    write_point(*hit, *out_point);
    *out_hit = 1;
  });
}

PA_API pa_status pa_picker_drag(pa_picker* picker, double x, double y) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require_finite(x, "x");
    require_finite(y, "y");
    require_stroke(*picker, "pa_picker_drag");
    picker->result = picker->picker.drag(x, y);
    picker->result_is_final = false;
  });
}

PA_API pa_status pa_picker_release(pa_picker* picker, double x, double y) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require_finite(x, "x");
    require_finite(y, "y");
    require_stroke(*picker, "pa_picker_release");
    picker->result = picker->picker.release(x, y);
    picker->result_is_final = true;
  });
}

PA_API pa_status pa_picker_result_count(const pa_picker* picker, uint32_t* out_count) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    require(out_count, "out_count");
    *out_count = static_cast<uint32_t>(picker->result.vertices.size());
  });
}

PA_API pa_status pa_picker_result_get(const pa_picker* picker, uint32_t* out_vertices,
                                      float* out_displayed_xyz) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    const pa::picker::StrokeResult& result = picker->result;
    if (result.vertices.empty())
      return;
    require(out_vertices, "out_vertices");
    require(out_displayed_xyz, "out_displayed_xyz");
    for (size_t i = 0; i < result.vertices.size(); ++i) {
      out_vertices[i] = result.vertices[i];
      out_displayed_xyz[3 * i + 0] = result.displayed[i].x;
      out_displayed_xyz[3 * i + 1] = result.displayed[i].y;
      out_displayed_xyz[3 * i + 2] = result.displayed[i].z;
    }
  });
}

PA_API pa_status pa_picker_result_weights(const pa_picker* picker, float* out_weights) {
  return guarded(slot_of(picker), [&] {
    require(picker, "picker");
    const pa::picker::StrokeResult& result = picker->result;
    if (result.vertices.empty())
      return;
    require(out_weights, "out_weights");
    for (size_t i = 0; i < result.weights.size(); ++i)
      out_weights[i] = result.weights[i];
  });
}

PA_API pa_status pa_layer_apply_stroke(pa_layer* layer, const pa_picker* picker, int32_t frame,
                                       const float* skinned_xyz) {
  return guarded(slot_of(layer), [&] {
    require(layer, "layer");
    require(picker, "picker");
    require(skinned_xyz, "skinned_xyz");
    if (picker->picker.fingerprint() != layer->layer.fingerprint()) {
      throw pa_abi_error(PA_ERROR_TOPOLOGY_MISMATCH,
                         "pa_layer_apply_stroke: the picker was created on another mesh than "
                         "the layer");
    }
    if (!picker->result_is_final) {
      throw pa_abi_error(PA_ERROR_STATE,
                         "pa_layer_apply_stroke: the picker has no released stroke "
                         "(pa_picker_release first)");
    }
    const pa::picker::StrokeResult& result = picker->result;
    if (result.tool == pa::picker::Tool::mask || result.tool == pa::picker::Tool::unmask) {
      layer->layer.paint_mask(result.vertices, result.weights,
                              result.tool == pa::picker::Tool::unmask);
      return;
    }
    pa::deformer::WorldEdit edit;
    edit.frame = frame;
    edit.vertices = result.vertices;
    edit.displayed = result.displayed;
    layer->layer.apply_edit(edit, positions(skinned_xyz, layer->layer.vertex_count()), layer->pose);
  });
}

}  // extern "C"
