#!/usr/bin/env bash
# The README's main job: installs what is needed, builds, then replays a recorded sculpting
# session on the two-bone arm sample and writes a PC2 cache (out/arm_elbow_fix.pc2) that
# Blender's Mesh Cache modifier plays (format PC2, axes glTF: import arm.gltf, add Mesh Cache),
# and the README's pictures: before/after at the key (OUT_compare.png) and the offset heat map
# half way to it (OUT_heat.png), seen through the session's camera.
# Usage: scripts/demo.sh [SCENE SESSION OUT.pc2]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
build=${PA_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)" --target pointanim_host pointanim_plugin
scene=${1:-$root/sample_scenes/arm/arm.gltf}
session=${2:-$root/sample_scenes/arm/sessions/elbow_fix.json}
out=${3:-$root/out/arm_elbow_fix.pc2}
mkdir -p "$(dirname "$out")"
"$build/bin/pointanim" info "$scene"
"$build/bin/pointanim" replay "$scene" "$session" --pc2 "$out" --keys "${out%.pc2}.layer.json"
echo "wrote $out (and the layer ${out%.pc2}.layer.json)"
# docs/images/ holds copies of these two (docs/render.md says how they were made).
"$build/bin/pointanim" render "$scene" "$session" --frame 48 --compare --zoom 2 \
    --width 480 --height 270 --out "${out%.pc2}_compare.png"
"$build/bin/pointanim" render "$scene" "$session" --frame 30 --heat --zoom 2 \
    --width 640 --height 360 --out "${out%.pc2}_heat.png"
