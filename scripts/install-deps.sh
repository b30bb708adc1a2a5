#!/usr/bin/env bash
# Installs every Debian 12 package the build and the tests need (apt names only; the one thing
# fetched from elsewhere is the Khronos glTF validator, from the npm registry into the build
# folder by the export tests: scripts/install-gltf-validator.sh). Safe to run again: apt skips
# what is there.
# Usage: scripts/install-deps.sh [--blender]   (--blender adds Blender, numpy and a virtual X
# display for the add-on tests)
set -euo pipefail

packages=(
  build-essential cmake pkg-config python3
  libembree-dev libopenmesh-dev libglm-dev libtbb-dev nlohmann-json3-dev
  libtinygltf-dev libcli11-dev libstb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev
)
# Node.js and npm for the glTF validator: Debian's packages, unless a node that brings its own
# npm is installed already (NodeSource's nodejs conflicts with Debian's npm package).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi
if [[ "${1:-}" == "--blender" ]]; then
  packages+=(blender python3-numpy xvfb xauth)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}" >&2
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
