// Session events to ABI calls.
#include "replay.hpp"

#include <optional>
#include <type_traits>
#include <vector>

#include <pointanim/names.hpp>

#include "host_error.hpp"

namespace pa::host {

namespace {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// The replay's state between events.
class Replayer {
 public:
  Replayer(const io::Session& session, const std::string& name, AnimatedScene& scene,
           const PluginApi& api, LayerHandle& layer, PickerHandle& picker, const WarningSink& warn)
      : session_(session),
        name_(name),
        scene_(scene),
        api_(api),
        layer_(layer),
        picker_(picker),
        warn_(warn),
        displayed_(scene.vertex_count()) {}

  ReplayCounts run() {
    // io::load_session checks this too; the picker must never see an empty viewport.
    if (session_.width == 0 || session_.height == 0) {
      throw HostError(exit_bad_input, name_ + ": viewport: width and height must be positive");
    }
    for (size_t i = 0; i < session_.events.size(); ++i) {
      index_ = i;
      context_ =
          name_ + ": event " + std::to_string(i) + " (" + event_type_name(session_.events[i]) + ")";
      std::visit([this](const auto& event) { handle(event); }, session_.events[i]);
      ++counts_.events;
    }
    if (stroke_ != Stroke::none) {
      throw HostError(exit_bad_input, name_ +
                                          ": the session ends inside a stroke (pressed at event " +
                                          std::to_string(stroke_press_index_) + ")");
    }
    return counts_;
  }

 private:
  enum class Stroke { none, active, ignored };

  [[noreturn]] void refuse(const std::string& why) const {
    throw HostError(exit_bad_input, context_ + ": " + why);
  }
  void warning(const std::string& what) {
    ++counts_.warnings;
    warn_(context_ + ": " + what);
  }

  void handle(const io::CameraEvent& e) {
    picker_.set_camera(camera::View{e.camera, session_.width, session_.height}, context_);
    has_camera_ = true;
  }

  void handle(const io::FrameEvent& e) { frame_ = e.frame; }

  void handle(const io::ToolEvent& e) {
    const auto tool = names::parse(names::tools, e.name);
    if (!tool)
      refuse("unknown tool '" + e.name + "' (" + names::choices(names::tools) + ")");
    const auto falloff = names::parse(names::falloffs, e.falloff);
    if (!falloff)
      refuse("unknown falloff '" + e.falloff + "' (" + names::choices(names::falloffs) + ")");
    picker_.check(api_.pa_picker_set_brush(picker_.get(), *tool, e.radius, e.strength, *falloff),
                  context_);
    // A tool event sets the mirror for the strokes after it (absent: none).
    pa_mirror mirror = PA_MIRROR_NONE;
    if (!e.mirror.empty()) {
      const auto axis = names::parse(names::mirrors, e.mirror);
      if (!axis)
        refuse("unknown mirror '" + e.mirror + "' (" + names::choices(names::mirrors) + ")");
      mirror = *axis;
    }
    layer_.check(api_.pa_layer_set_mirror(layer_.get(), mirror), context_);
    has_tool_ = true;
  }

  void handle(const io::InterpolationEvent& e) {
    const auto mode = names::parse(names::interpolations, e.mode);
    if (!mode)
      refuse("unknown interpolation mode '" + e.mode + "' (" +
             names::choices(names::interpolations) + ")");
    layer_.check(api_.pa_layer_set_interpolation(layer_.get(), *mode), context_);
  }

  void handle(const io::PointerEvent& e) {
    switch (e.kind) {
      case io::PointerEvent::press:
        press(e.x, e.y);
        break;
      case io::PointerEvent::drag:
        drag(e.x, e.y);
        break;
      case io::PointerEvent::release:
        release(e.x, e.y);
        break;
    }
  }

  void press(double x, double y) {
    if (stroke_ != Stroke::none) {
      refuse("press inside a stroke (pressed at event " + std::to_string(stroke_press_index_) +
             ")");
    }
    if (!has_camera_)
      refuse("press before any camera event");
    if (!has_tool_)
      refuse("press before any tool event");
    // The pick sees what the animator sees: the skinned mesh with the layer applied, at F.
    // Erase returns toward the stack without the current layer (for one layer: the skinned mesh),
    // so that it scales the current layer's offset.
    const std::span<const Vec3> skinned = scene_.skinned_cached(frame_);
    scene_.evaluate_layer(layer_, frame_, skinned, displayed_, context_);
    base_.resize(displayed_.size());
    layer_.check(api_.pa_layer_evaluate_without_current(layer_.get(), frame_, floats(skinned),
                                                        floats(std::span<Vec3>(base_))),
                 context_);
    picker_.check(
        api_.pa_picker_set_mesh(picker_.get(), const_floats(displayed_), const_floats(base_)),
        context_);
    int hit = 0;
    pa_surface_point point{};
    picker_.check(api_.pa_picker_press(picker_.get(), x, y, &hit, &point), context_);
    stroke_press_index_ = index_;
    stroke_frame_ = frame_;
    if (hit != 0) {
      stroke_ = Stroke::active;
    } else {
      stroke_ = Stroke::ignored;
      ++counts_.ignored_strokes;
      warning("ray hits nothing; stroke ignored");
    }
  }

  void drag(double x, double y) {
    if (stroke_ == Stroke::none)
      refuse("drag without a press");
    if (stroke_ == Stroke::ignored)
      return;
    picker_.check(api_.pa_picker_drag(picker_.get(), x, y), context_);
  }

  void release(double x, double y) {
    if (stroke_ == Stroke::none)
      refuse("release without a press");
    const Stroke stroke = stroke_;
    stroke_ = Stroke::none;
    if (stroke == Stroke::ignored)
      return;
    picker_.check(api_.pa_picker_release(picker_.get(), x, y), context_);
    // The stroke edits the key of the frame it was pressed at, with that frame's skinned pose
    // (and, for a pose layer, the key of that frame's pose of its drivers).
    const std::span<const Vec3> skinned = scene_.skinned_cached(stroke_frame_);
    scene_.pose_layer(layer_, stroke_frame_, context_);
    const pa_status status =
        api_.pa_layer_apply_stroke(layer_.get(), picker_.get(), stroke_frame_, floats(skinned));
    if (inactive(status, "stroke")) {
      ++counts_.ignored_strokes;
      return;
    }
    layer_.check(status, context_);
    ++counts_.strokes;
  }

  // A step on a muted (or not solo) layer is ignored with a warning, like a stroke that misses.
  bool inactive(pa_status status, const char* what) {
    if (status != PA_ERROR_INACTIVE_LAYER)
      return false;
    warning(std::string(what) + " on layer '" + current_name() + "', which is not active " +
            "(muted, or not solo while another layer is); ignored");
    return true;
  }

  std::string current_name() const {
    uint32_t index = 0;
    const char* name = nullptr;
    layer_.check(api_.pa_layer_stack_current(layer_.get(), &index), context_);
    layer_.check(api_.pa_layer_stack_name(layer_.get(), index, &name), context_);
    return name;
  }

  uint32_t current_index() const {
    uint32_t index = 0;
    layer_.check(api_.pa_layer_stack_current(layer_.get(), &index), context_);
    return index;
  }

  void handle(const io::DeleteKeyEvent& e) {
    const pa_status status = api_.pa_layer_delete_key(layer_.get(), e.frame);
    if (status == PA_ERROR_NOT_FOUND)
      refuse("no key at frame " + std::to_string(e.frame) + " on layer '" + current_name() + "'");
    if (inactive(status, "key deletion"))
      return;
    layer_.check(status, context_);
  }

  void handle(const io::LayerEvent& e) {
    uint32_t index = 0;
    const pa_status found = api_.pa_layer_stack_find(layer_.get(), e.name.c_str(), &index);
    if (found == PA_ERROR_NOT_FOUND) {
      layer_.check(api_.pa_layer_stack_add(layer_.get(), e.name.c_str(), &index), context_);
      return;
    }
    layer_.check(found, context_);
    layer_.check(api_.pa_layer_stack_select(layer_.get(), index), context_);
  }

  void handle(const io::WeightEvent& e) {
    const pa_status status = api_.pa_layer_set_weight_key(layer_.get(), e.frame, e.value);
    if (inactive(status, "weight key"))
      return;
    layer_.check(status, context_);
  }

  void handle(const io::DeleteWeightEvent& e) {
    const pa_status status = api_.pa_layer_delete_weight_key(layer_.get(), e.frame);
    if (status == PA_ERROR_NOT_FOUND)
      refuse("no weight key at frame " + std::to_string(e.frame) + " on layer '" + current_name() +
             "'");
    if (inactive(status, "weight key deletion"))
      return;
    layer_.check(status, context_);
  }

  void handle(const io::MuteEvent& e) {
    layer_.check(api_.pa_layer_stack_set_mute(layer_.get(), current_index(), e.value ? 1 : 0),
                 context_);
  }

  void handle(const io::SoloEvent& e) {
    layer_.check(api_.pa_layer_stack_set_solo(layer_.get(), current_index(), e.value ? 1 : 0),
                 context_);
  }

  // The names must be joints of the scene's skin: the pose is read from them at every frame.
  void handle(const io::DriversEvent& e) {
    for (const std::string& joint : e.joints) {
      if (!io::find_skin_joint(scene_.scene(), joint)) {
        refuse("'" + joint + "' is not a joint of " + scene_.source() +
               "'s skin (joints: " + LayerHandle::joint_names(scene_.scene()) + ")");
      }
    }
    std::vector<const char*> names;
    for (const std::string& joint : e.joints)
      names.push_back(joint.c_str());
    layer_.check(api_.pa_layer_stack_set_drivers(layer_.get(), current_index(), names.data(),
                                                 static_cast<uint32_t>(names.size())),
                 context_);
  }

  void handle(const io::PoseRadiusEvent& e) {
    layer_.check(api_.pa_layer_stack_set_pose_radius(layer_.get(), current_index(), e.value),
                 context_);
  }

  void handle(const io::UndoEvent&) {
    const pa_status status = api_.pa_layer_undo(layer_.get());
    if (status == PA_ERROR_NOT_FOUND) {
      warning("nothing to undo; ignored");
      return;
    }
    layer_.check(status, context_);
  }

  void handle(const io::RedoEvent&) {
    const pa_status status = api_.pa_layer_redo(layer_.get());
    if (status == PA_ERROR_NOT_FOUND) {
      warning("nothing to redo; ignored");
      return;
    }
    layer_.check(status, context_);
  }

  const io::Session& session_;
  const std::string& name_;
  AnimatedScene& scene_;
  const PluginApi& api_;
  LayerHandle& layer_;
  PickerHandle& picker_;
  const WarningSink& warn_;

  std::vector<Vec3> displayed_;
  std::vector<Vec3> base_;  // the stack without the current layer: erase's target
  ReplayCounts counts_;
  size_t index_ = 0;
  std::string context_;
  int32_t frame_ = 0;
  bool has_camera_ = false;
  bool has_tool_ = false;
  Stroke stroke_ = Stroke::none;
  size_t stroke_press_index_ = 0;
  int32_t stroke_frame_ = 0;
};

}  // namespace

const char* event_type_name(const io::Event& event) {
  return std::visit(Overloaded{
                        [](const io::CameraEvent& e) {
                          return e.camera.projection == camera::Projection::orthographic
                                     ? "ortho_camera"
                                     : "camera";
                        },
                        [](const io::FrameEvent&) { return "frame"; },
                        [](const io::ToolEvent&) { return "tool"; },
                        [](const io::InterpolationEvent&) { return "interpolation"; },
                        [](const io::PointerEvent& e) {
                          switch (e.kind) {
                            case io::PointerEvent::press:
                              return "press";
                            case io::PointerEvent::drag:
                              return "drag";
                            case io::PointerEvent::release:
                              return "release";
                          }
                          return "pointer";
                        },
                        [](const io::DeleteKeyEvent&) { return "delete_key"; },
                        [](const io::UndoEvent&) { return "undo"; },
                        [](const io::RedoEvent&) { return "redo"; },
                        [](const io::LayerEvent&) { return "layer"; },
                        [](const io::WeightEvent&) { return "weight"; },
                        [](const io::DeleteWeightEvent&) { return "delete_weight"; },
                        [](const io::MuteEvent&) { return "mute"; },
                        [](const io::SoloEvent&) { return "solo"; },
                        [](const io::DriversEvent&) { return "drivers"; },
                        [](const io::PoseRadiusEvent&) { return "pose_radius"; },
                    },
                    event);
}

ReplayCounts replay_session(const io::Session& session, const std::string& session_name,
                            AnimatedScene& scene, const PluginApi& api, LayerHandle& layer,
                            PickerHandle& picker, const WarningSink& warn) {
  return Replayer(session, session_name, scene, api, layer, picker, warn).run();
}

}  // namespace pa::host
