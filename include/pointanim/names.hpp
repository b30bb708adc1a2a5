// The one table of names per enum of the C ABI (tool, falloff, interpolation): the spelling of
// click sessions, layer files and messages, and the value pointanim.h gives it. Every parser,
// writer and message reads these tables; the plugin's C++ enums have the same values
// (static_asserts beside the casts in src/plugin), and the Blender add-on's binding
// (hosts/blender/pointanim/abi.py) is checked against them by tests/plugin/names_agree.py.
#pragma once

#include <array>
#include <cstddef>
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

inline constexpr std::array<Named<pa_tool>, 4> tools{{
    {PA_TOOL_MOVE, "move"},
    {PA_TOOL_SMOOTH, "smooth"},
    {PA_TOOL_INFLATE, "inflate"},
    {PA_TOOL_ERASE, "erase"},
}};

inline constexpr std::array<Named<pa_falloff>, 4> falloffs{{
    {PA_FALLOFF_SMOOTH, "smooth"},
    {PA_FALLOFF_LINEAR, "linear"},
    {PA_FALLOFF_CONSTANT, "constant"},
    {PA_FALLOFF_SPHERE, "sphere"},
}};

inline constexpr std::array<Named<pa_interpolation>, 3> interpolations{{
    {PA_INTERPOLATION_STEP, "step"},
    {PA_INTERPOLATION_LINEAR, "linear"},
    {PA_INTERPOLATION_CATMULL_ROM, "catmull-rom"},
}};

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
static_assert(dense(tools) && dense(falloffs) && dense(interpolations));

}  // namespace pa::names
