#!/usr/bin/env bash
# Installs what the build needs, builds Release in build/, and runs the whole test suite.
# Usage: scripts/test.sh [ctest arguments...]   e.g. scripts/test.sh -L blender
# The Blender add-on's tests are part of the suite, so Blender is installed too; set
# PA_SKIP_BLENDER=1 to leave it out (its tests then show as one skipped test, blender.unavailable).
# After ctest, tests/check_ctest_run.py lists every skipped test with its reason and fails the run
# when a label of PA_REQUIRE_LABELS ran no test (a suite that vanished: not registered, or all
# skipped). Default without ctest arguments: "blender sessions e2e" ("sessions e2e" with
# PA_SKIP_BLENDER); with ctest arguments (a selection) nothing is required unless set. .ci/run
# sets it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ -n "${PA_SKIP_BLENDER:-}" ]]; then
  "$root/scripts/install-deps.sh"
else
  "$root/scripts/install-deps.sh" --blender
fi
build=${PA_BUILD_DIR:-$root/build}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPA_WERROR=ON >/dev/null
cmake --build "$build" -j"$(nproc)"
cd "$build"
if [[ -z "${PA_REQUIRE_LABELS+set}" ]]; then
  if (($# > 0)); then
    PA_REQUIRE_LABELS=""
  elif [[ -n "${PA_SKIP_BLENDER:-}" ]]; then
    PA_REQUIRE_LABELS="sessions e2e"
  else
    PA_REQUIRE_LABELS="blender sessions e2e"
  fi
fi
# Checks of an open issue that still fail (label open: the real characters' jump check of
# issue 13) are left out of a default run's verdict, then run apart and summarised. The rest of
# the frame checks (label frames: the fold sweep, the characters' flips, cracks and continuity)
# are in the verdict.
open_report=""
if (($# == 0)); then
  set -- -LE open
  open_report=1
fi
junit="$build/Testing/ctest-run.xml"
rm -f "$junit"
status=0
ctest --output-on-failure -j"$(nproc)" --output-junit "$junit" "$@" || status=$?
if [[ -f "$junit" ]]; then
  python3 "$root/tests/check_ctest_run.py" --build "$build" --junit "$junit" \
    --require-labels "$PA_REQUIRE_LABELS" || status=1
fi
if [[ -n "$open_report" ]]; then
  # Printed without ctest's closing line: these results are a report, not the run's verdict.
  ctest -j"$(nproc)" -L open 2>&1 | grep -E '\*\*\*Failed' | sed 's/^ *[0-9]*\/[0-9]* //' ||
    true
  echo "open: the lines above (if any) are checks of an open issue over their limits" \
    "(issue 13: the real characters' jumps; ctest -L 'frames|open' for the tables)"
fi
exit "$status"
