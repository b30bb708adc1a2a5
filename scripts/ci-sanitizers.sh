#!/usr/bin/env bash
# The sanitizer half of CI (docs/reliability.md), called by .ci/run after scripts/test.sh:
#   1. AddressSanitizer + UndefinedBehaviorSanitizer build (gcc, -O1) of the whole test suite,
#      run with ctest (every test but the Blender ones: Blender's Python cannot load an
#      ASan-instrumented library without preloading the runtime);
#   2. ThreadSanitizer build (gcc, -O1) of the tests that evaluate in parallel, run with ctest;
#   3. the libFuzzer targets of tests/fuzz (clang, ASan+UBSan), each run for a bounded time on a
#      copy of its seed corpus; any crash, leak, timeout or sanitizer report fails.
# Usage: scripts/ci-sanitizers.sh [asan] [tsan] [fuzz]   (default: all three)
# Environment: PA_FUZZ_SECONDS (per target, default 60), PA_FUZZ_SEED (default 1: a fixed seed
# so that a CI failure can be replayed; 0 lets libFuzzer pick one), PA_SANITIZER_BUILD_ROOT (default: the
# repository; trees build-asan, build-tsan, build-fuzz under it), PA_JOBS (default: nproc).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_root=${PA_SANITIZER_BUILD_ROOT:-$root}
jobs=${PA_JOBS:-$(nproc)}
fuzz_seconds=${PA_FUZZ_SECONDS:-60}
fuzz_seed=${PA_FUZZ_SEED:-1}
stages=("$@")
if ((${#stages[@]} == 0)); then stages=(asan tsan fuzz); fi

"$root/scripts/install-deps.sh"

log() { echo "ci-sanitizers: $*" >&2; }
# Configure options shared by the sanitizer trees: -O1 keeps the instrumented build and run fast
# enough for CI; benchmarks are not built.
common=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g"
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DPA_BUILD_BENCHMARKS=OFF -DPA_WERROR=ON)

# halt_on_error and exitcode make every report a failure; detect_leaks also checks for leaks.
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1

run_asan() {
  local build=$build_root/build-asan
  local flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
  log "ASan+UBSan: configure $build"
  # -Werror stays in the Release build: at -O1 with ASan, gcc 12 reports false
  # maybe-uninitialized warnings inside libstdc++ (stl_construct.h), so they are not errors here.
  cmake -S "$root" -B "$build" "${common[@]}" -DPA_WERROR=OFF -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
  log "ASan+UBSan: build"
  cmake --build "$build" -j"$jobs"
  log "ASan+UBSan: run the test suite"
  (cd "$build" && ctest --output-on-failure -j"$jobs" -LE 'blender|open')
  # The open label (checks of an open issue that still fail: issue 13's real-character jumps)
  # runs for sanitizer reports only: a memory or undefined-behaviour error fails the stage, a
  # jump over its limit does not (scripts/test.sh reports those).
  log "ASan+UBSan: the open label, for sanitizer reports"
  local frames_log="$build/open-sanitizers.log"
  (cd "$build" && ctest --output-on-failure -j"$jobs" -L open >"$frames_log" 2>&1) || true
  if grep -qE "AddressSanitizer|LeakSanitizer|runtime error:" "$frames_log"; then
    cat "$frames_log"
    return 1
  fi
  echo "ci-sanitizers: open label: no sanitizer report ($(grep -c '\*\*\*Failed' "$frames_log" || true) checks over their limits, issue 13)" >&2
}

run_tsan() {
  local build=$build_root/build-tsan
  local flags="-fsanitize=thread -fno-omit-frame-pointer"
  log "TSan: configure $build"
  cmake -S "$root" -B "$build" "${common[@]}" -DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++ \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" \
    -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread" >/dev/null
  # Only the tests that evaluate one layer from several threads at once.
  log "TSan: build the concurrency tests"
  cmake --build "$build" -j"$jobs" --target pa_concurrency_test pa_deformer_layer_test
  log "TSan: run them"
  (cd "$build" && ctest --output-on-failure -j"$jobs" -R '^(Concurrency|.*Concurren|.*Parallel|.*Thread)')
}

run_fuzz() {
  local build=$build_root/build-fuzz
  log "fuzz: configure $build (clang)"
  cmake -S "$root" -B "$build" "${common[@]}" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DPA_FUZZ=ON -DPA_BUILD_TESTS=OFF >/dev/null
  local targets=(session layer gltf mesh)
  log "fuzz: build"
  cmake --build "$build" -j"$jobs" --target "${targets[@]/#/pa_fuzz_}"
  local failed=0
  for target in "${targets[@]}"; do
    # A scratch corpus: new inputs found in CI are not written into the repository. Besides the
    # committed seeds (tests/fuzz/corpus/, hand-made shapes from tests/fuzz/make_seeds.py) it
    # holds the real inputs of the repository the ctest replay also reads
    # (tests/fuzz/CMakeLists.txt): the sample scenes, and the recorded sessions.
    local work real=() max_len=65536
    work=$(mktemp -d)
    cp "$root/tests/fuzz/corpus/$target/"* "$work/"
    case $target in
      gltf) real=("$root"/sample_scenes/*/*.gltf "$root"/sample_scenes/*/*.glb
                  "$root"/tests/data/spec_example/*.gltf)
            max_len=1048576 ;;  # the real scenes whole (CesiumMan.glb is 650 KiB)
      session) real=("$root"/sample_scenes/*/sessions/*.json "$root"/tests/sessions/sessions/*.json
                     "$root"/tests/data/spec_example/*_keys.json) ;;
    esac
    for seed in "${real[@]}"; do
      local relative=${seed#"$root"/}
      cp "$seed" "$work/real_${relative//\//_}"
    done
    log "fuzz: pa_fuzz_$target for ${fuzz_seconds}s ($(ls "$work" | wc -l) seeds)"
    if ! (cd "$work" && "$build/fuzz/pa_fuzz_$target" -max_total_time="$fuzz_seconds" -seed="$fuzz_seed" \
            -timeout=10 -rss_limit_mb=2048 -max_len="$max_len" -print_final_stats=1 \
            -artifact_prefix="$build/fuzz/$target-" "$work" >"$build/fuzz/$target.log" 2>&1); then
      log "fuzz: pa_fuzz_$target FAILED (artifacts $build/fuzz/$target-*); its log:"
      tail -n 60 "$build/fuzz/$target.log" >&2
      failed=1
    else
      grep -E '^stat::number_of_executed_units|^Done' "$build/fuzz/$target.log" >&2 || true
    fi
    rm -rf "$work"
  done
  return $failed
}

for stage in "${stages[@]}"; do
  case $stage in
    asan) run_asan ;;
    tsan) run_tsan ;;
    fuzz) run_fuzz ;;
    *) echo "ci-sanitizers: unknown stage '$stage' (asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
done
log "all sanitizer stages passed: ${stages[*]}"
