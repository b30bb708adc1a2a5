// Click session v1 (docs/session-format.md): JSON parsing and full validation of the document,
// every event's fields, and the stroke structure.
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include <pointanim/io.hpp>
#include <pointanim/names.hpp>
#include "json_depth.hpp"

namespace pa::io {
namespace {

using nlohmann::json;

// A session is a flat list of events (depth 3); these bounds refuse absurd inputs early.
constexpr size_t max_session_bytes = size_t{64} << 20;
constexpr size_t max_session_depth = 16;

// "key", built by appending (GCC 12 warns falsely with -Wrestrict on "\"" + std::string).
std::string quoted(std::string_view key) {
  std::string text(1, '"');
  text.append(key);
  text += '"';
  return text;
}

// Builds the document like nlohmann's DOM parser, but knows which element of the top-level
// "events" array it is in, so that a bad number or a syntax error names the event index.
class SessionDocumentBuilder : public nlohmann::json_sax<json> {
 public:
  explicit SessionDocumentBuilder(const std::string& source) : source_(source) {}
  json take() { return std::move(root_); }

  bool null() override { return add(nullptr); }
  bool boolean(bool value) override { return add(value); }
  bool number_integer(number_integer_t value) override { return add(value); }
  bool number_unsigned(number_unsigned_t value) override { return add(value); }
  bool number_float(number_float_t value, const string_t&) override { return add(value); }
  bool string(string_t& value) override { return add(value); }
  bool binary(binary_t& value) override { return add(json::binary_t(value)); }
  bool start_object(std::size_t) override { return open(json::object()); }
  bool start_array(std::size_t) override {
    // The array under the root object's "events" key.
    const bool events = frames_.size() == 1 && root_.is_object() && key_ == "events";
    return open(json::array(), events);
  }
  bool key(string_t& value) override {
    key_ = value;
    return true;
  }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::json::exception& error) override {
    std::string where;
    if (const auto index = current_event())
      where = event_label(*index) + ": ";
    // last_token ends with the character that stopped the lexer: N(aN), I(nfinity), i(nf), na(n).
    const std::string_view read(last_token);
    const bool nan_or_infinity =
        read.ends_with('N') || read.ends_with('I') || read.ends_with('i') || read.ends_with("na");
    if (error.id == 406 || nan_or_infinity)
      throw InputError(source_ + ": " + where +
                       "numbers must be finite (NaN and infinity are errors), at byte offset " +
                       std::to_string(position > 0 ? position - 1 : 0) + " after '" + last_token +
                       "'");
    std::string what = error.what();
    if (const size_t bracket = what.find("] ");
        what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
      what = what.substr(bracket + 2);
    throw InputError(source_ + ": " + where + "not valid JSON: " + what);
  }

 private:
  struct Frame {
    json* value;
    bool events;  // the top-level "events" array
    size_t elements = 0;
  };

  template <typename Value>
  json* insert(Value&& value) {
    if (frames_.empty()) {
      root_ = json(std::forward<Value>(value));
      return &root_;
    }
    Frame& top = frames_.back();
    ++top.elements;
    if (top.value->is_array()) {
      top.value->push_back(json(std::forward<Value>(value)));
      return &top.value->back();
    }
    json& slot = (*top.value)[key_];
    slot = json(std::forward<Value>(value));
    return &slot;
  }
  template <typename Value>
  bool add(Value&& value) {
    insert(std::forward<Value>(value));
    return true;
  }
  bool open(json container, bool events = false) {
    json* value = insert(std::move(container));
    frames_.push_back({value, events});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }

  // The event being read when the parser stopped: inside element k of the events array, or the
  // element about to start when the array itself is the innermost container.
  std::optional<size_t> current_event() const {
    for (size_t f = 0; f < frames_.size(); ++f) {
      if (!frames_[f].events)
        continue;
      const size_t started = frames_[f].elements;
      if (f + 1 == frames_.size())
        return started;
      return started - 1;
    }
    return std::nullopt;
  }

  std::string event_label(size_t index) const {
    std::string label = "event " + std::to_string(index);
    for (const Frame& frame : frames_) {
      if (!frame.events || index >= frame.value->size())
        continue;
      const json& event = (*frame.value)[index];
      if (event.is_object() && event.contains("type") && event["type"].is_string())
        label += " (" + event["type"].get<std::string>() + ")";
    }
    return label;
  }

  const std::string& source_;
  json root_;
  std::vector<Frame> frames_;
  std::string key_;
};

class SessionParser {
 public:
  explicit SessionParser(std::string source) : source_(std::move(source)) {}

  Session parse(std::string_view text) {
    if (text.size() > max_session_bytes)
      fail(std::to_string(text.size()) + " bytes: larger than the " +
           std::to_string(max_session_bytes >> 20) + " MiB a session may have");
    if (detail::json_nesting_depth(text, max_session_depth) > max_session_depth)
      fail("JSON nested deeper than " + std::to_string(max_session_depth) +
           " levels (a session has 3)");
    SessionDocumentBuilder builder(source_);
    json::sax_parse(text.begin(), text.end(), &builder);
    const json document = builder.take();
    if (!document.is_object())
      fail("a session must be a JSON object");

    const json& format = member(document, "format", "");
    if (!format.is_string() || format.get<std::string>() != "pointanim-session")
      fail("\"format\" is " + format.dump() + ", not \"pointanim-session\"");
    const json& version = member(document, "version", "");
    if (!version.is_number() || version.get<double>() != 1.0)
      fail("\"version\" is " + version.dump() + ": only version 1 is supported");

    Session session;
    const json& viewport = member(document, "viewport", "");
    if (!viewport.is_object())
      fail("\"viewport\" must be an object {\"width\": W, \"height\": H}");
    session.width = positive_integer(viewport, "width", "viewport");
    session.height = positive_integer(viewport, "height", "viewport");

    const json& events = member(document, "events", "");
    if (!events.is_array())
      fail("\"events\" must be an array");
    session.events.reserve(events.size());
    for (size_t i = 0; i < events.size(); ++i)
      session.events.push_back(parse_event(events[i], i));
    if (stroke_start_)
      throw InputError(source_ + ": event " + std::to_string(*stroke_start_) +
                       " (press): the session ends inside this stroke (no release)");
    return session;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(source_ + ": " + what); }
  // Inside an event: "FILE: event 12 (press): ...".
  [[noreturn]] void fail_event(const std::string& what) const { fail(event_ + what); }

  const json& member(const json& object, const char* key, const std::string& context) const {
    const auto found = object.find(key);
    if (found == object.end()) {
      if (context.empty())
        fail("missing " + quoted(key));
      fail_event("missing " + quoted(key));
    }
    return *found;
  }

  double finite_number(const json& value, const std::string& name) const {
    if (!value.is_number())
      fail_event(name + " must be a number, not " + value.dump());
    const double number = value.get<double>();
    if (!std::isfinite(number))
      fail_event(name + " is not finite");
    return number;
  }

  double number(const json& event, const char* key) const {
    return finite_number(member(event, key, "event"), quoted(key));
  }

  // JSON does not tell 8 from 8.0; both are the integer 8, 8.5 is not.
  int64_t integer(const json& value, const std::string& name, int64_t low, int64_t high) const {
    if (!value.is_number())
      fail_event(name + " must be an integer, not " + value.dump());
    if (value.is_number_unsigned()) {
      const uint64_t u = value.get<uint64_t>();
      if (u > static_cast<uint64_t>(high) || static_cast<int64_t>(u) < low)
        fail_event(name + " " + value.dump() + " is out of range");
      return static_cast<int64_t>(u);
    }
    if (value.is_number_integer()) {
      const int64_t i = value.get<int64_t>();
      if (i < low || i > high)
        fail_event(name + " " + value.dump() + " is out of range");
      return i;
    }
    const double d = value.get<double>();
    if (!std::isfinite(d))
      fail_event(name + " is not finite");
    if (std::floor(d) != d)
      fail_event(name + " must be an integer, not " + value.dump());
    if (d < static_cast<double>(low) || d > static_cast<double>(high))
      fail_event(name + " " + value.dump() + " is out of range");
    return static_cast<int64_t>(d);
  }

  uint32_t positive_integer(const json& object, const char* key, const char* owner) {
    const auto found = object.find(key);
    if (found == object.end())
      fail(std::string(owner) + ": missing \"" + key + "\"");
    event_ = std::string(owner) + ": ";
    return static_cast<uint32_t>(
        integer(*found, quoted(key), 1, std::numeric_limits<int32_t>::max()));
  }

  int32_t frame(const json& event, const char* key) const {
    return static_cast<int32_t>(integer(member(event, key, "event"), quoted(key),
                                        std::numeric_limits<int32_t>::min(),
                                        std::numeric_limits<int32_t>::max()));
  }

  Vec3 vector3(const json& event, const char* key) const {
    const json& value = member(event, key, "event");
    const std::string name = quoted(key);
    if (!value.is_array() || value.size() != 3)
      fail_event(name + " must be an array of 3 numbers");
    glm::dvec3 v;
    for (int c = 0; c < 3; ++c)
      v[c] = finite_number(value[static_cast<size_t>(c)], name + " component " + std::to_string(c));
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(static_cast<float>(v[c])))
        fail_event(name + " component " + std::to_string(c) + " overflows a float");
    return Vec3(v);
  }

  // A name of `table` (pointanim/names.hpp); `fallback` when the key is absent and one is given.
  template <class Enum, size_t N>
  std::string text(const json& event, const char* key,
                   const std::array<names::Named<Enum>, N>& table,
                   const char* fallback = nullptr) const {
    const auto found = event.find(key);
    if (found == event.end() && fallback)
      return fallback;
    const json& value = member(event, key, "event");
    const std::string name = quoted(key);
    if (!value.is_string())
      fail_event(name + " must be a string, not " + value.dump());
    const std::string s = value.get<std::string>();
    if (!names::parse(table, s))
      fail_event(name + " is \"" + s + "\"; expected one of " + names::choices(table));
    return s;
  }

  // `camera` (perspective, fov_y_deg) or `ortho_camera` (orthographic, height), checked by the
  // one camera rule (pa::camera::camera_problem).
  CameraEvent camera(const json& event, camera::Projection projection) const {
    CameraEvent c;
    c.camera.projection = projection;
    c.camera.eye = glm::dvec3(vector3(event, "eye"));
    c.camera.target = glm::dvec3(vector3(event, "target"));
    c.camera.up = glm::dvec3(vector3(event, "up"));
    if (projection == camera::Projection::orthographic)
      c.camera.ortho_height = number(event, "height");
    else
      c.camera.fov_y_deg = number(event, "fov_y_deg");
    if (const auto problem = camera::camera_problem(c.camera))
      fail_event(*problem);
    return c;
  }

  ToolEvent tool(const json& event) const {
    ToolEvent t;
    t.name = text(event, "name", names::tools);
    t.radius = number(event, "radius");
    if (!(t.radius > 0.0))
      fail_event("\"radius\" must be > 0, not " + std::to_string(t.radius));
    t.strength = event.contains("strength") ? number(event, "strength") : 1.0;
    t.falloff = text(event, "falloff", names::falloffs, "smooth");
    if (event.contains("mirror"))
      t.mirror = text(event, "mirror", names::mirrors);
    return t;
  }

  PointerEvent pointer(const json& event, PointerEvent::Kind kind) const {
    return PointerEvent{kind, number(event, "x"), number(event, "y")};
  }

  Event parse_event(const json& event, size_t index) {
    event_ = "event " + std::to_string(index) + ": ";
    if (!event.is_object())
      fail_event("an event must be an object, not " + event.dump());
    const auto type_member = event.find("type");
    if (type_member == event.end())
      fail_event("missing \"type\"");
    if (!type_member->is_string())
      fail_event("\"type\" must be a string, not " + type_member->dump());
    const std::string type = type_member->get<std::string>();
    event_ = "event " + std::to_string(index) + " (" + type + "): ";

    if (const auto known = names::parse(names::event_types, type)) {
      const std::string_view allowed = names::event_fields[static_cast<size_t>(*known)].fields;
      for (const auto& [field, value] : event.items()) {
        if (field != "type" && !names::has_field(allowed, field))
          fail_event("unknown field " + io::quoted(field) + " (" +
                     (allowed.empty() ? std::string("this event has no fields besides \"type\"")
                                      : "its fields are " + std::string(allowed)) +
                     ")");
      }
    }

    const bool pointer_event = type == "press" || type == "drag" || type == "release";
    if (stroke_start_ && !pointer_event && is_known(type))
      fail_event("not allowed inside the stroke started at event " +
                 std::to_string(*stroke_start_) + " (release it first)");

    if (type == "camera" || type == "ortho_camera") {
      seen_camera_ = true;
      return camera(event, type == "camera" ? camera::Projection::perspective
                                            : camera::Projection::orthographic);
    }
    if (type == "frame")
      return FrameEvent{frame(event, "frame")};
    if (type == "tool") {
      seen_tool_ = true;
      return tool(event);
    }
    if (type == "interpolation")
      return InterpolationEvent{text(event, "mode", names::interpolations)};
    if (type == "press") {
      if (!seen_camera_)
        fail_event("a press before any camera event");
      if (!seen_tool_)
        fail_event("a press before any tool event");
      if (stroke_start_)
        fail_event("a press inside the stroke started at event " + std::to_string(*stroke_start_));
      PointerEvent p = pointer(event, PointerEvent::press);
      stroke_start_ = index;
      return p;
    }
    if (type == "drag" || type == "release") {
      if (!stroke_start_)
        fail_event("a " + type + " without a press");
      PointerEvent p = pointer(event, type == "drag" ? PointerEvent::drag : PointerEvent::release);
      if (type == "release")
        stroke_start_.reset();
      return p;
    }
    if (type == "delete_key")
      return DeleteKeyEvent{frame(event, "frame")};
    if (type == "undo")
      return UndoEvent{};
    if (type == "redo")
      return RedoEvent{};
    if (type == "layer") {
      const json& name = member(event, "name", "event");
      if (!name.is_string())
        fail_event("\"name\" must be a string, not " + name.dump());
      if (name.get<std::string>().empty())
        fail_event("\"name\" must not be empty");
      return LayerEvent{name.get<std::string>()};
    }
    if (type == "weight")
      return WeightEvent{frame(event, "frame"), number(event, "value")};
    if (type == "delete_weight")
      return DeleteWeightEvent{frame(event, "frame")};
    if (type == "mute")
      return MuteEvent{boolean(event, "value")};
    if (type == "solo")
      return SoloEvent{boolean(event, "value")};
    if (type == "drivers") {
      const json& joints = member(event, "joints", "event");
      if (!joints.is_array() || joints.empty())
        fail_event("\"joints\" must be a non-empty list of joint names, not " + joints.dump());
      DriversEvent drivers;
      for (size_t j = 0; j < joints.size(); ++j) {
        if (!joints[j].is_string() || joints[j].get<std::string>().empty())
          fail_event("\"joints\" entry " + std::to_string(j) +
                     " must be a non-empty joint name, not " + joints[j].dump());
        drivers.joints.push_back(joints[j].get<std::string>());
      }
      return drivers;
    }
    if (type == "pose_radius") {
      const double radius = number(event, "value");
      if (!(radius > 0.0))
        fail_event("\"value\" must be a radius > 0 (radians), not " + std::to_string(radius));
      return PoseRadiusEvent{radius};
    }
    fail_event("unknown event type (expected one of " + names::choices(names::event_types) + ")");
  }

  bool boolean(const json& event, const char* key) const {
    const json& value = member(event, key, "event");
    if (!value.is_boolean())
      fail_event(quoted(key) + " must be true or false, not " + value.dump());
    return value.get<bool>();
  }

  static bool is_known(const std::string& type) {
    return names::parse(names::event_types, type).has_value();
  }

  std::string source_;
  std::string event_;  // "event 12 (press): ", the prefix of event messages
  bool seen_camera_ = false;
  bool seen_tool_ = false;
  std::optional<size_t> stroke_start_;
};

}  // namespace

Session parse_session(std::string_view text, const std::string& source_name) {
  return SessionParser(source_name).parse(text);
}

Session load_session(const std::filesystem::path& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (!error && size > max_session_bytes)
    throw InputError(path.string() + ": " + std::to_string(size) + " bytes: larger than the " +
                     std::to_string(max_session_bytes >> 20) + " MiB a session may have");
  return parse_session(read_file(path), path.string());
}

}  // namespace pa::io
