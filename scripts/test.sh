#!/usr/bin/env bash
# Installs what the build needs, builds Release in build/, and runs the whole test suite.
# Usage: scripts/test.sh [ctest arguments...]   e.g. scripts/test.sh -L blender
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh" ${PA_WITH_BLENDER:+--blender}
build=${PA_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPA_WERROR=ON >/dev/null
cmake --build "$build" -j"$(nproc)"
cd "$build"
ctest --output-on-failure -j"$(nproc)" "$@"
