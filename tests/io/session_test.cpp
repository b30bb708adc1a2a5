// Click session v1: the worked example parses; every validation rule of the spec (and of our
// reading in docs/session-format.md) has a test that names the event index in its message.
#include <gtest/gtest.h>

#include <pointanim/io.hpp>
#include <pointanim/names.hpp>

#include <nlohmann/json.hpp>

namespace pa::io {
namespace {

using nlohmann::json;

const std::filesystem::path kExample =
    std::filesystem::path(PA_SOURCE_DIR) / "tests/data/io/arm_rigid_three_keys.json";

json camera() {
  return {{"type", "camera"},
          {"eye", {0, 0, 5}},
          {"target", {0, 0, 0}},
          {"up", {0, 1, 0}},
          {"fov_y_deg", 40}};
}
json tool() {
  return {{"type", "tool"}, {"name", "move"}, {"radius", 0.5}};
}
json pointer(const char* type, double x = 10, double y = 20) {
  return {{"type", type}, {"x", x}, {"y", y}};
}

json session_with(json events) {
  return {{"format", "pointanim-session"},
          {"version", 1},
          {"viewport", {{"width", 640}, {"height", 480}}},
          {"events", std::move(events)}};
}

// A valid stroke, preceded by what it needs.
json stroke_session() {
  return session_with({camera(), tool(), pointer("press"), pointer("drag"), pointer("release")});
}

Session parse(const std::string& text) {
  return parse_session(text, "s.json");
}

void expect_error(const std::string& text, const std::string& expected) {
  try {
    parse(text);
    ADD_FAILURE() << "parsed: " << text.substr(0, 400);
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("s.json: ", 0), 0u) << message;
    EXPECT_NE(message.find(expected), std::string::npos)
        << "expected \"" << expected << "\" in: " << message;
  }
}
void expect_error(const json& document, const std::string& expected) {
  expect_error(document.dump(), expected);
}
void expect_error(const char* text, const std::string& expected) {
  expect_error(std::string(text), expected);
}

TEST(Session, WorkedExampleParses) {
  const Session session = load_session(kExample);
  EXPECT_EQ(session.width, 800u);
  EXPECT_EQ(session.height, 600u);
  ASSERT_EQ(session.events.size(), 17u);
  const camera::Camera& cam = std::get<CameraEvent>(session.events[0]).camera;
  EXPECT_EQ(cam.projection, camera::Projection::perspective);
  // The file's numbers rounded to float, as the C ABI's callers pass them.
  EXPECT_EQ(cam.eye, glm::dvec3(Vec3(0.8f, 0.6f, 4.5f)));
  EXPECT_EQ(cam.target, glm::dvec3(Vec3(1.0f, 0.1f, 0.0f)));
  EXPECT_EQ(cam.up, glm::dvec3(0, 1, 0));
  EXPECT_DOUBLE_EQ(cam.fov_y_deg, 35.0);
  EXPECT_EQ(std::get<InterpolationEvent>(session.events[1]).mode, "catmull-rom");
  EXPECT_EQ(std::get<FrameEvent>(session.events[2]).frame, 8);
  const auto& brush = std::get<ToolEvent>(session.events[3]);
  EXPECT_EQ(brush.name, "move");
  EXPECT_DOUBLE_EQ(brush.radius, 0.3);
  EXPECT_EQ(brush.falloff, "smooth");
  const auto& press = std::get<PointerEvent>(session.events[4]);
  EXPECT_EQ(press.kind, PointerEvent::press);
  EXPECT_DOUBLE_EQ(press.x, 360.0179473066217);  // full double precision kept
  EXPECT_EQ(std::get<PointerEvent>(session.events[6]).kind, PointerEvent::release);
  EXPECT_EQ(std::get<ToolEvent>(session.events[13]).falloff, "sphere");
  EXPECT_EQ(std::get<FrameEvent>(session.events[12]).frame, 44);
}

TEST(Session, EveryEventKindParses) {
  json events = {camera(),
                 {{"type", "frame"}, {"frame", -3}},
                 {{"type", "tool"},
                  {"name", "erase"},
                  {"radius", 2},
                  {"strength", 0.25},
                  {"falloff", "constant"}},
                 {{"type", "interpolation"}, {"mode", "step"}},
                 pointer("press", 1.5, 2.5),
                 pointer("release", 3, 4),
                 {{"type", "delete_key"}, {"frame", 8.0}},  // 8.0 is the integer 8 in JSON
                 {{"type", "undo"}},
                 {{"type", "redo"}}};
  const Session session = parse(session_with(events).dump());
  ASSERT_EQ(session.events.size(), 9u);
  EXPECT_EQ(std::get<FrameEvent>(session.events[1]).frame, -3);
  const auto& t = std::get<ToolEvent>(session.events[2]);
  EXPECT_EQ(t.name, "erase");
  EXPECT_DOUBLE_EQ(t.strength, 0.25);
  EXPECT_EQ(t.falloff, "constant");
  EXPECT_EQ(std::get<InterpolationEvent>(session.events[3]).mode, "step");
  EXPECT_DOUBLE_EQ(std::get<PointerEvent>(session.events[4]).y, 2.5);
  EXPECT_EQ(std::get<DeleteKeyEvent>(session.events[6]).frame, 8);
  EXPECT_TRUE(std::holds_alternative<UndoEvent>(session.events[7]));
  EXPECT_TRUE(std::holds_alternative<RedoEvent>(session.events[8]));
}

TEST(Session, ToolDefaultsAreStrengthOneAndSmoothFalloff) {
  const Session session = parse(stroke_session().dump());
  const auto& t = std::get<ToolEvent>(session.events[1]);
  EXPECT_DOUBLE_EQ(t.strength, 1.0);
  EXPECT_EQ(t.falloff, "smooth");
}

TEST(Session, UnknownTopLevelKeysAreIgnoredAndNoEventsIsValid) {
  json document = session_with(json::array());
  document["recorded_by"] = "a future version";
  document["extra"] = {{"nested", {1, 2, 3}}};
  const Session session = parse(document.dump());
  EXPECT_TRUE(session.events.empty());
  EXPECT_EQ(session.width, 640u);
}

TEST(Session, FormatAndVersion) {
  json document = stroke_session();
  document["format"] = "blender-session";
  expect_error(document, "\"format\" is \"blender-session\"");
  document.erase("format");
  expect_error(document, "missing \"format\"");
  document = stroke_session();
  document["version"] = 2;
  expect_error(document, "only version 1");
  document["version"] = "1";
  expect_error(document, "only version 1");
  document.erase("version");
  expect_error(document, "missing \"version\"");
  document = stroke_session();
  document["version"] = 1.0;  // the number 1
  EXPECT_NO_THROW(parse(document.dump()));
}

TEST(Session, ViewportMustHavePositiveIntegers) {
  for (const json& viewport :
       {json{{"width", 0}, {"height", 480}}, json{{"width", 640}, {"height", -1}},
        json{{"width", 640.5}, {"height", 480}}, json{{"width", "640"}, {"height", 480}}}) {
    json document = stroke_session();
    document["viewport"] = viewport;
    expect_error(document, "viewport: ");
  }
  json document = stroke_session();
  document["viewport"]["height"] = 1e10;
  expect_error(document, "viewport: \"height\" 10000000000.0 is out of range");
  document.erase("viewport");
  expect_error(document, "missing \"viewport\"");
  document["viewport"] = {640, 480};
  expect_error(document, "\"viewport\" must be an object");
  document["viewport"] = {{"width", 640}};
  expect_error(document, "viewport: missing \"height\"");
}

TEST(Session, EventsMustBeAnArrayOfObjectsWithAKnownType) {
  json document = stroke_session();
  document.erase("events");
  expect_error(document, "missing \"events\"");
  document["events"] = {{"type", "camera"}};
  expect_error(document, "\"events\" must be an array");
  expect_error(session_with({camera(), 42}), "event 1: an event must be an object");
  expect_error(session_with({camera(), {{"kind", "frame"}}}), "event 1: missing \"type\"");
  expect_error(session_with({camera(), {{"type", 7}}}), "event 1: \"type\" must be a string");
  expect_error(session_with({camera(), {{"type", "zoom"}}}), "event 1 (zoom): unknown event type");
  expect_error("[1, 2]", "must be a JSON object");
}

// The layer-stack events (layers-and-poses.md "New events") parse into their structs; their bad
// forms name the event.
TEST(Session, LayerStackEventsParseAndTheirBadFormsNameTheEvent) {
  const Session s = parse(session_with({{{"type", "layer"}, {"name", "fix"}},
                                        {{"type", "weight"}, {"frame", 12}, {"value", -0.5}},
                                        {{"type", "delete_weight"}, {"frame", 12}},
                                        {{"type", "mute"}, {"value", true}},
                                        {{"type", "solo"}, {"value", false}},
                                        {{"type", "tool"}, {"name", "mask"}, {"radius", 0.2}},
                                        {{"type", "tool"}, {"name", "unmask"}, {"radius", 0.2}}})
                              .dump());
  ASSERT_EQ(s.events.size(), 7u);
  EXPECT_EQ(std::get<LayerEvent>(s.events[0]).name, "fix");
  EXPECT_EQ(std::get<WeightEvent>(s.events[1]).frame, 12);
  EXPECT_EQ(std::get<WeightEvent>(s.events[1]).value, -0.5);
  EXPECT_EQ(std::get<DeleteWeightEvent>(s.events[2]).frame, 12);
  EXPECT_TRUE(std::get<MuteEvent>(s.events[3]).value);
  EXPECT_FALSE(std::get<SoloEvent>(s.events[4]).value);
  EXPECT_EQ(std::get<ToolEvent>(s.events[5]).name, "mask");
  EXPECT_EQ(std::get<ToolEvent>(s.events[6]).name, "unmask");

  expect_error(session_with({camera(), {{"type", "layer"}, {"name", ""}}}),
               "event 1 (layer): \"name\" must not be empty");
  expect_error(session_with({camera(), {{"type", "layer"}, {"name", {1}}}}),
               "event 1 (layer): \"name\" must be a string");
  expect_error(session_with({camera(), {{"type", "weight"}, {"frame", 1}}}),
               "event 1 (weight): missing \"value\"");
  expect_error(session_with({camera(), {{"type", "weight"}, {"frame", 1}, {"value", "1"}}}),
               "event 1 (weight): \"value\" must be a number");
  expect_error(session_with({camera(), {{"type", "delete_weight"}}}),
               "event 1 (delete_weight): missing \"frame\"");
  expect_error(session_with({camera(), {{"type", "mute"}, {"value", 0}}}),
               "event 1 (mute): \"value\" must be true or false");
  expect_error(session_with({camera(), {{"type", "solo"}, {"value", nullptr}}}),
               "event 1 (solo): \"value\" must be true or false");
  expect_error(session_with({camera(), {{"type", "tool"}, {"name", "mask"}, {"radius", 0}}}),
               "event 1 (tool): \"radius\" must be > 0");
  // Pose-driven layers: a non-empty list of joint names, a finite radius > 0.
  const Session poses = parse(session_with({camera(),
                                            {{"type", "drivers"}, {"joints", {"upper", "forearm"}}},
                                            {{"type", "pose_radius"}, {"value", 0.25}}})
                                  .dump());
  EXPECT_EQ(std::get<DriversEvent>(poses.events[1]).joints,
            (std::vector<std::string>{"upper", "forearm"}));
  EXPECT_EQ(std::get<PoseRadiusEvent>(poses.events[2]).value, 0.25);
  expect_error(session_with({camera(), {{"type", "drivers"}}}),
               "event 1 (drivers): missing \"joints\"");
  expect_error(session_with({camera(), {{"type", "drivers"}, {"joints", json::array()}}}),
               "event 1 (drivers): \"joints\" must be a non-empty list");
  expect_error(session_with({camera(), {{"type", "drivers"}, {"joints", "forearm"}}}),
               "event 1 (drivers): \"joints\" must be a non-empty list");
  expect_error(session_with({camera(), {{"type", "drivers"}, {"joints", {"forearm", ""}}}}),
               "event 1 (drivers): \"joints\" entry 1 must be a non-empty joint name");
  expect_error(session_with({camera(), {{"type", "pose_radius"}, {"value", 0}}}),
               "event 1 (pose_radius): \"value\" must be a radius > 0");
  expect_error(session_with({camera(), {{"type", "pose_radius"}, {"value", -1.5}}}),
               "event 1 (pose_radius): \"value\" must be a radius > 0");
  expect_error(session_with({camera(), {{"type", "pose_radius"}, {"value", "wide"}}}),
               "event 1 (pose_radius): \"value\" must be a number");
  // Inside a stroke, a layer change is as refused as any other event.
  expect_error(session_with({camera(),
                             tool(),
                             pointer("press"),
                             {{"type", "layer"}, {"name", "b"}},
                             pointer("release")}),
               "event 3 (layer): not allowed inside the stroke");
}

TEST(Session, NonFiniteNumbersNameTheEvent) {
  // JSON has no NaN or infinity; they appear as overflowing literals or as the NaN/Infinity
  // tokens Python's json module writes. Both are errors naming the event.
  const std::string head =
      R"({"format": "pointanim-session", "version": 1, "viewport": {"width": 8, "height": 8},
    "events": [)" +
      camera().dump() + ", " + tool().dump() + ", ";
  expect_error(
      head + R"({"type": "press", "x": 1e999, "y": 2}, {"type": "release", "x": 1, "y": 2}]})",
      "event 2 (press): numbers must be finite");
  expect_error(head + R"({"type": "press", "x": NaN, "y": 2}]})",
               "event 2 (press): numbers must be finite");
  expect_error(head + R"({"type": "press", "x": 1, "y": -Infinity}]})",
               "event 2 (press): numbers must be finite");
  expect_error(head + R"(NaN]})", "event 2: numbers must be finite");
  expect_error(
      R"({"format": "pointanim-session", "version": 1, "viewport": {"width": 8, "height": 8},
    "events": [{"type": "camera", "eye": [0, 0, Infinity]}]})",
      "event 0 (camera): numbers must be finite");
  // Finite in double but not in float.
  json document = session_with({camera()});
  document["events"][0]["eye"] = {0, 0, 1e300};
  expect_error(document, "event 0 (camera): \"eye\" component 2 overflows a float");
  expect_error(head + "{\"type\": \"press\", \"x\": 1,, }]}", "event 2 (press): not valid JSON");
}

// layers-and-poses.md: unknown fields inside an event are errors naming the event (a misspelled
// optional field would otherwise fall back to its default silently); unknown top-level keys are
// still ignored. Every event kind refuses a field it does not have, and accepts all it has.
TEST(Session, UnknownEventFieldsNameTheEventAndTheField) {
  json strength = tool();
  strength["strenght"] = 0.5;
  expect_error(session_with({camera(), strength}),
               "event 1 (tool): unknown field \"strenght\" (its fields are name radius strength "
               "falloff mirror)");
  expect_error(session_with({json{{"type", "undo"}, {"comment", "x"}}}),
               "event 0 (undo): unknown field \"comment\" (this event has no fields besides "
               "\"type\")");
  for (const names::EventFields& entry : names::event_fields) {
    json event{{"type", std::string(names::name_of(names::event_types, entry.type))}, {"extra", 1}};
    expect_error(session_with({event}), "unknown field \"extra\"");
  }
  json full = tool();
  full["strength"] = 0.5;
  full["falloff"] = "linear";
  full["mirror"] = "x";
  EXPECT_NO_THROW(parse(session_with({camera(), full}).dump()));
}

TEST(Session, CameraFields) {
  json c = camera();
  c["fov_y_deg"] = 0;
  expect_error(session_with({c}), "event 0 (camera): \"fov_y_deg\" 0.000000 is outside (0, 180)");
  c["fov_y_deg"] = 180;
  expect_error(session_with({c}), "is outside (0, 180)");
  c["fov_y_deg"] = 179.5;
  EXPECT_NO_THROW(parse(session_with({c}).dump()));
  c = camera();
  c["eye"] = {0, 0};
  expect_error(session_with({c}), "event 0 (camera): \"eye\" must be an array of 3 numbers");
  c["eye"] = {0, "0", 0};
  expect_error(session_with({c}), "\"eye\" component 1 must be a number");
  c = camera();
  c.erase("up");
  expect_error(session_with({c}), "event 0 (camera): missing \"up\"");
  c = camera();
  c["target"] = c["eye"];
  expect_error(session_with({c}), "\"eye\" and \"target\" are the same point");
  c = camera();
  c["up"] = {0, 0, -2};
  expect_error(session_with({c}), "\"up\" is parallel to the view direction");
  c["up"] = {0, 0, 0};
  expect_error(session_with({c}), "\"up\" is the zero vector");
}

json ortho_camera() {
  return {{"type", "ortho_camera"},
          {"eye", {0, 0, 5}},
          {"target", {0, 0, 0}},
          {"up", {0, 1, 0}},
          {"height", 2.5}};
}

TEST(Session, OrthoCameraParses) {
  const Session session =
      parse(session_with({ortho_camera(), tool(), pointer("press"), pointer("release")}).dump());
  const camera::Camera& cam = std::get<CameraEvent>(session.events[0]).camera;
  EXPECT_EQ(cam.projection, camera::Projection::orthographic);
  EXPECT_EQ(cam.eye, glm::dvec3(0, 0, 5));
  EXPECT_EQ(cam.target, glm::dvec3(0, 0, 0));
  EXPECT_EQ(cam.up, glm::dvec3(0, 1, 0));
  EXPECT_DOUBLE_EQ(cam.ortho_height, 2.5);
}

// The bad forms of ortho_camera name the file, the event and the field.
TEST(Session, OrthoCameraFields) {
  json c = ortho_camera();
  c.erase("height");
  expect_error(session_with({c}), "event 0 (ortho_camera): missing \"height\"");
  c["height"] = 0;
  expect_error(session_with({c}), "event 0 (ortho_camera): \"height\" must be a finite number > 0");
  c["height"] = -2;
  expect_error(session_with({c}), "\"height\" must be a finite number > 0");
  c["height"] = "tall";
  expect_error(session_with({c}), "event 0 (ortho_camera): \"height\" must be a number");
  c = ortho_camera();
  c["target"] = c["eye"];
  expect_error(session_with({c}),
               "event 0 (ortho_camera): \"eye\" and \"target\" are the same point");
  c = ortho_camera();
  c["up"] = {0, 0, 3};
  expect_error(session_with({c}),
               "event 0 (ortho_camera): \"up\" is parallel to the view direction");
  c = ortho_camera();
  c["eye"] = {0, 0};
  expect_error(session_with({c}), "event 0 (ortho_camera): \"eye\" must be an array of 3 numbers");
  // A fov_y_deg is the perspective camera's field: an unknown field here.
  c = ortho_camera();
  c["fov_y_deg"] = 50;
  expect_error(session_with({c}), "event 0 (ortho_camera): unknown field \"fov_y_deg\"");
  // An ortho camera counts as the camera a press needs; inside a stroke it is refused.
  EXPECT_NO_THROW(
      parse(session_with({ortho_camera(), tool(), pointer("press"), pointer("release")}).dump()));
  expect_error(session_with({camera(), tool(), pointer("press"), ortho_camera()}),
               "event 3 (ortho_camera): not allowed inside the stroke started at event 2");
}

TEST(Session, ToolFields) {
  auto with_tool = [](json t) { return session_with({camera(), std::move(t)}); };
  json t = tool();
  t["radius"] = 0;
  expect_error(with_tool(t), "event 1 (tool): \"radius\" must be > 0");
  t["radius"] = -1;
  expect_error(with_tool(t), "\"radius\" must be > 0");
  t.erase("radius");
  expect_error(with_tool(t), "event 1 (tool): missing \"radius\"");
  t = tool();
  t["name"] = "sculpt";
  expect_error(
      with_tool(t),
      "event 1 (tool): \"name\" is \"sculpt\"; expected one of move, smooth, inflate, erase");
  t["name"] = 3;
  expect_error(with_tool(t), "\"name\" must be a string");
  t = tool();
  t["falloff"] = "gaussian";
  expect_error(with_tool(t),
               "\"falloff\" is \"gaussian\"; expected one of smooth, linear, constant, sphere");
  t = tool();
  t["strength"] = "strong";
  expect_error(with_tool(t), "\"strength\" must be a number");
  t = tool();
  t["mirror"] = "w";
  expect_error(with_tool(t), "event 1 (tool): \"mirror\" is \"w\"; expected one of x, y, z");
  t["mirror"] = true;
  expect_error(with_tool(t), "event 1 (tool): \"mirror\" must be a string");
  EXPECT_EQ(std::get<ToolEvent>(parse(with_tool(tool()).dump()).events[1]).mirror, "");
  for (const char* axis : {"x", "y", "z"}) {
    t = tool();
    t["mirror"] = axis;
    EXPECT_EQ(std::get<ToolEvent>(parse(with_tool(t).dump()).events[1]).mirror, axis);
  }
  for (const char* name : {"move", "smooth", "inflate", "erase"})
    for (const char* falloff : {"smooth", "linear", "constant", "sphere"}) {
      t = tool();
      t["name"] = name;
      t["falloff"] = falloff;
      EXPECT_NO_THROW(parse(with_tool(t).dump())) << name << " " << falloff;
    }
}

TEST(Session, InterpolationAndFrameFields) {
  expect_error(
      session_with({{{"type", "interpolation"}, {"mode", "bezier"}}}),
      "event 0 (interpolation): \"mode\" is \"bezier\"; expected one of step, linear, catmull-rom");
  expect_error(session_with({{{"type", "interpolation"}}}),
               "event 0 (interpolation): missing \"mode\"");
  expect_error(session_with({{{"type", "frame"}, {"frame", 2.5}}}),
               "event 0 (frame): \"frame\" must be an integer");
  expect_error(session_with({{{"type", "frame"}, {"frame", "2"}}}), "\"frame\" must be an integer");
  expect_error(session_with({{{"type", "frame"}, {"frame", 3000000000LL}}}),
               "\"frame\" 3000000000 is out of range");
  expect_error(session_with({{{"type", "frame"}}}), "event 0 (frame): missing \"frame\"");
  expect_error(session_with({{{"type", "delete_key"}, {"frame", true}}}),
               "event 0 (delete_key): \"frame\" must be an integer");
}

TEST(Session, PointerFields) {
  json s = stroke_session();
  s["events"][2]["x"] = "10";
  expect_error(s, "event 2 (press): \"x\" must be a number");
  s = stroke_session();
  s["events"][3].erase("y");
  expect_error(s, "event 3 (drag): missing \"y\"");
}

TEST(Session, StrokeStructure) {
  expect_error(session_with({tool(), pointer("press"), pointer("release")}),
               "event 1 (press): a press before any camera event");
  expect_error(session_with({camera(), pointer("press"), pointer("release")}),
               "event 1 (press): a press before any tool event");
  expect_error(
      session_with({camera(), tool(), pointer("press"), pointer("press"), pointer("release")}),
      "event 3 (press): a press inside the stroke started at event 2");
  expect_error(session_with({camera(), tool(), pointer("drag")}),
               "event 2 (drag): a drag without a press");
  expect_error(session_with({camera(), tool(), pointer("release")}),
               "event 2 (release): a release without a press");
  expect_error(
      session_with({camera(), tool(), pointer("press"), pointer("release"), pointer("release")}),
      "event 4 (release): a release without a press");
  expect_error(session_with({camera(), tool(), pointer("press"), pointer("drag")}),
               "event 2 (press): the session ends inside this stroke");
  // Our reading: the camera, tool, frame... cannot change in the middle of a stroke.
  expect_error(session_with({camera(),
                             tool(),
                             pointer("press"),
                             {{"type", "frame"}, {"frame", 3}},
                             pointer("release")}),
               "event 3 (frame): not allowed inside the stroke started at event 2");
  // Two strokes in a row are fine.
  EXPECT_NO_THROW(parse(session_with({camera(), tool(), pointer("press"), pointer("release"),
                                      pointer("press"), pointer("drag"), pointer("release")})
                            .dump()));
}

TEST(Session, SyntaxErrorsDeepNestingAndHugeInputsAreRefused) {
  expect_error("{\"format\": ", "not valid JSON");
  expect_error("", "not valid JSON");
  expect_error(stroke_session().dump() + " trailing", "not valid JSON");
  expect_error(std::string(100000, '[') + std::string(100000, ']'), "nested deeper than 16 levels");
  expect_error(std::string((64u << 20) + 1, ' '), "larger than the 64 MiB");
}

TEST(Session, LoadSessionNamesTheFile) {
  try {
    load_session("/nonexistent/session.json");
    FAIL() << "loaded";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/session.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace pa::io
