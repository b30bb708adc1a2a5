// The one table of names per enum of the C ABI (tool, falloff, mirror, interpolation): the
// spelling of click sessions, layer files and messages, and the value pointanim.h gives it; and
// the one list of click-session event types (click-session-v1 and its layer-stack extension).
// Every parser, writer and message reads these tables; the plugin's C++ enums have the same values
// (static_asserts beside the casts in src/plugin), and the Blender add-on's binding
// (hosts/blender/pointanim/abi.py) is checked against them by tests/plugin/names_agree.py.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <pointanim/pointanim.h>

namespace pa::names {

template <class Enum>
struct Named {
  Enum value;
  std::string_view name;
};

inline constexpr std::array<Named<pa_tool>, 6> tools{{
    {PA_TOOL_MOVE, "move"},
    {PA_TOOL_SMOOTH, "smooth"},
    {PA_TOOL_INFLATE, "inflate"},
    {PA_TOOL_ERASE, "erase"},
    {PA_TOOL_MASK, "mask"},
    {PA_TOOL_UNMASK, "unmask"},
}};

inline constexpr std::array<Named<pa_falloff>, 4> falloffs{{
    {PA_FALLOFF_SMOOTH, "smooth"},
    {PA_FALLOFF_LINEAR, "linear"},
    {PA_FALLOFF_CONSTANT, "constant"},
    {PA_FALLOFF_SPHERE, "sphere"},
}};

// A `tool` event's optional "mirror" (absent: PA_MIRROR_NONE).
inline constexpr std::array<Named<pa_mirror>, 3> mirrors{{
    {PA_MIRROR_X, "x"},
    {PA_MIRROR_Y, "y"},
    {PA_MIRROR_Z, "z"},
}};

inline constexpr std::array<Named<pa_interpolation>, 3> interpolations{{
    {PA_INTERPOLATION_STEP, "step"},
    {PA_INTERPOLATION_LINEAR, "linear"},
    {PA_INTERPOLATION_CATMULL_ROM, "catmull-rom"},
}};

// The type of every click-session event, in the order of the spec's tables (the parser, the
// replay's messages and the list of choices in "unknown event type" read it).
enum class EventType : uint8_t {
  camera,
  ortho_camera,
  frame,
  tool,
  interpolation,
  press,
  drag,
  release,
  delete_key,
  undo,
  redo,
  layer,
  weight,
  delete_weight,
  mute,
  solo,
  drivers,
  pose_radius,
};
inline constexpr std::array<Named<EventType>, 18> event_types{{
    {EventType::camera, "camera"},
    {EventType::ortho_camera, "ortho_camera"},
    {EventType::frame, "frame"},
    {EventType::tool, "tool"},
    {EventType::interpolation, "interpolation"},
    {EventType::press, "press"},
    {EventType::drag, "drag"},
    {EventType::release, "release"},
    {EventType::delete_key, "delete_key"},
    {EventType::undo, "undo"},
    {EventType::redo, "redo"},
    {EventType::layer, "layer"},
    {EventType::weight, "weight"},
    {EventType::delete_weight, "delete_weight"},
    {EventType::mute, "mute"},
    {EventType::solo, "solo"},
    {EventType::drivers, "drivers"},
    {EventType::pose_radius, "pose_radius"},
}};

// The fields each event may have besides "type", space-separated, in event_types order
// (layers-and-poses.md: unknown fields are errors). The Blender add-on's session parser keeps
// the same table (session.py EVENT_FIELDS; tests/plugin/names_agree.py compares them).
struct EventFields {
  EventType type;
  std::string_view fields;
};
inline constexpr std::array<EventFields, 18> event_fields{{
    {EventType::camera, "eye target up fov_y_deg"},
    {EventType::ortho_camera, "eye target up height"},
    {EventType::frame, "frame"},
    {EventType::tool, "name radius strength falloff mirror"},
    {EventType::interpolation, "mode"},
    {EventType::press, "x y"},
    {EventType::drag, "x y"},
    {EventType::release, "x y"},
    {EventType::delete_key, "frame"},
    {EventType::undo, ""},
    {EventType::redo, ""},
    {EventType::layer, "name"},
    {EventType::weight, "frame value"},
    {EventType::delete_weight, "frame"},
    {EventType::mute, "value"},
    {EventType::solo, "value"},
    {EventType::drivers, "joints"},
    {EventType::pose_radius, "value"},
}};

// Whether `field` is one of the space-separated words of `fields`.
constexpr bool has_field(std::string_view fields, std::string_view field) {
  while (!fields.empty()) {
    const size_t space = fields.find(' ');
    if (fields.substr(0, space) == field)
      return true;
    if (space == std::string_view::npos)
      break;
    fields.remove_prefix(space + 1);
  }
  return false;
}

// The value spelled `name` (case-sensitive), or nullopt.
template <class Enum, size_t N>
constexpr std::optional<Enum> parse(const std::array<Named<Enum>, N>& table,
                                    std::string_view name) {
  for (const Named<Enum>& entry : table)
    if (entry.name == name)
      return entry.value;
  return std::nullopt;
}

// The spelling of `value`; "" for a value outside the table.
template <class Enum, size_t N>
constexpr std::string_view name_of(const std::array<Named<Enum>, N>& table, Enum value) {
  for (const Named<Enum>& entry : table)
    if (entry.value == value)
      return entry.name;
  return {};
}

// Every name in table order, for messages: "move, smooth, inflate, erase".
template <class Enum, size_t N>
std::string choices(const std::array<Named<Enum>, N>& table) {
  std::string text;
  for (const Named<Enum>& entry : table) {
    if (!text.empty())
      text += ", ";
    text += entry.name;
  }
  return text;
}

// The values of every table are 0 .. N-1 in table order: the C++ enums mirror them one to one.
template <class Enum, size_t N>
constexpr bool dense(const std::array<Named<Enum>, N>& table) {
  for (size_t i = 0; i < N; ++i)
    if (static_cast<size_t>(table[i].value) != i)
      return false;
  return true;
}
static_assert(dense(tools) && dense(falloffs) && dense(interpolations) && dense(event_types));

constexpr bool fields_follow_event_types() {
  for (size_t i = 0; i < event_fields.size(); ++i)
    if (event_fields[i].type != event_types[i].value)
      return false;
  return event_fields.size() == event_types.size();
}
static_assert(fields_follow_event_types());

}  // namespace pa::names
