// Replays a click session event by event through the plugin's ABI (click-session-v1 and the
// layer-stack events): camera, frame, tool, interpolation, strokes, key deletion, undo and redo,
// layer, weight, delete_weight, mute, solo, drivers and pose_radius (poses read from the scene).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <pointanim/io.hpp>

#include "animated_scene.hpp"
#include "plugin_handles.hpp"

namespace pa::host {

struct ReplayCounts {
  uint32_t events = 0;
  uint32_t strokes = 0;          // committed
  uint32_t ignored_strokes = 0;  // their press missed the mesh, or their layer was inactive
  uint32_t warnings = 0;
};

// Receives one warning line (without a prefix), e.g. "S: event 7 (press): ray hits nothing...".
using WarningSink = std::function<void(const std::string&)>;

// The spec's name of an event's type ("camera", "press", "delete_key", ...).
const char* event_type_name(const io::Event& event);

// Executes `session` on `layer` and `picker`, both created on `scene`'s mesh and the layer bound.
// `session_name` is the file name used in messages. Throws HostError naming the event index
// (0-based, as in the JSON array) for an event the plugin refuses or that breaks the rules.
ReplayCounts replay_session(const io::Session& session, const std::string& session_name,
                            AnimatedScene& scene, const PluginApi& api, LayerHandle& layer,
                            PickerHandle& picker, const WarningSink& warn);

}  // namespace pa::host
