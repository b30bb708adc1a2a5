#!/usr/bin/env bash
# Installs the Khronos glTF validator (the npm package gltf-validator, a JavaScript library) into
# DIR/node_modules with the Debian packages nodejs and npm (scripts/install-deps.sh), for the
# export tests (tests/host/gltf_validator_e2e.py). Safe to run again: an installed copy of the
# pinned version is kept.
# Usage: scripts/install-gltf-validator.sh DIR
# Exit status: 0 installed, 3 the npm registry cannot be reached, 4 node or npm is missing.
set -euo pipefail
version=2.0.0-dev.3.10
dir=${1:?usage: install-gltf-validator.sh DIR}
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "install-gltf-validator: node and npm are needed (apt-get install nodejs npm:" \
    "scripts/install-deps.sh)" >&2
  exit 4
fi
package="$dir/node_modules/gltf-validator/package.json"
if [[ -f "$package" ]] && grep -q "\"version\": \"$version\"" "$package"; then
  exit 0
fi
mkdir -p "$dir"
log="$dir/npm-install.log"
if ! npm install --prefix "$dir" --no-audit --no-fund --no-save "gltf-validator@$version" \
  >"$log" 2>&1; then
  if grep -qiE 'ENOTFOUND|ECONNREFUSED|ETIMEDOUT|EAI_AGAIN|network|ECONNRESET' "$log"; then
    echo "install-gltf-validator: the npm registry cannot be reached (see $log)" >&2
    exit 3
  fi
  echo "install-gltf-validator: npm install failed (see $log)" >&2
  cat "$log" >&2
  exit 1
fi
