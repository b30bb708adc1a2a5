#!/usr/bin/env bash
# Dense layer evaluation of `pointanim bench` against Blender's Corrective Smooth modifier, on
# tubes of the same vertex count and the same number of smoothing iterations, measured in one
# run (docs/performance.md). Prints the per-frame costs and their ratio.
#
#   scripts/bench_vs_blender.sh [--build DIR] [--out DIR] [--threads N] [--frames F]
#                               [--passes P] [--blender-script PATH] [VERTICES:ITERATIONS ...]
#
# Defaults: build-perf, a fresh temporary folder, every CPU, 50 frames, 3 passes, and the pairs
# 100000:10 40000:15. The Blender side is ../shared/tools/feasibility/
# blender_corrective_smooth_bench.py (its scene: the same open quad tube, 3 bones); ours is the
# tube of pa_make_bench_scene (same vertices, each quad split in two triangles) with 3 bones and
# a layer offsetting every vertex (--edited 1). Our bench runs before and after Blender; the ratio
# uses the mean of the two medians. Nothing here is a test: speed is never asserted.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$repo/build-perf"
out=""
threads=0
frames=50
passes=3
blender_script="$repo/../shared/tools/feasibility/blender_corrective_smooth_bench.py"
pairs=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    --passes) passes="$2"; shift 2 ;;
    --blender-script) blender_script="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *:*) pairs+=("$1"); shift ;;
    *) echo "bench_vs_blender.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ ${#pairs[@]} -gt 0 ]] || pairs=(100000:10 40000:15)

pointanim="$build/bin/pointanim"
generator="$build/bin/pa_make_bench_scene"
for tool in "$pointanim" "$generator"; do
  [[ -x "$tool" ]] || { echo "bench_vs_blender.sh: $tool is missing (build the targets pointanim_host pa_make_bench_scene)" >&2; exit 2; }
done
command -v blender >/dev/null || { echo "bench_vs_blender.sh: blender is not installed" >&2; exit 2; }
[[ -f "$blender_script" ]] || { echo "bench_vs_blender.sh: no Blender script at $blender_script" >&2; exit 2; }
if [[ -z "$out" ]]; then
  out="$(mktemp -d "${TMPDIR:-/tmp}/pa_bench_vs_blender.XXXXXX")"
fi
mkdir -p "$out"

ours_args=(--edited 1 --passes "$passes" --json)
blender_threads=()
if [[ "$threads" != 0 ]]; then
  ours_args+=(--threads "$threads")
  blender_threads=(-t "$threads")
fi

echo "machine: $(nproc) CPUs, $(uname -r); load $(cut -d' ' -f1-3 /proc/loadavg); $(blender -b --factory-startup --python-expr 'import bpy' 2>/dev/null | head -1 || true)"
echo "results in $out"
for pair in "${pairs[@]}"; do
  vertices="${pair%%:*}"
  iterations="${pair##*:}"
  scene="$out/tube_${vertices}.glb"
  "$generator" tube --vertices "$vertices" --bones 3 --frames "$frames" "$scene" >/dev/null
  "$pointanim" bench "$scene" --relax "$iterations" "${ours_args[@]}" >"$out/ours_${pair/:/_}_a.json"
  blender "${blender_threads[@]}" -b --factory-startup --python "$blender_script" -- \
    --verts "$vertices" --iters "$iterations" --frames "$frames" --passes "$passes" 2>/dev/null |
    sed -n 's/^BENCH_JSON //p' >"$out/blender_${pair/:/_}.json"
  "$pointanim" bench "$scene" --relax "$iterations" "${ours_args[@]}" >"$out/ours_${pair/:/_}_b.json"
done

python3 - "$out" "${pairs[@]}" <<'EOF'
import json, sys, os
out, pairs = sys.argv[1], sys.argv[2:]
print(f"{'vertices':>9} {'iters':>5} | {'ours ms (before, after)':>24} {'p90':>7} | "
      f"{'Blender CS ms':>13} {'armature':>8} | {'ratio':>6}")
for pair in pairs:
    key = pair.replace(":", "_")
    a = json.load(open(os.path.join(out, f"ours_{key}_a.json")))
    b = json.load(open(os.path.join(out, f"ours_{key}_b.json")))
    text = open(os.path.join(out, f"blender_{key}.json")).read().strip()
    if not text:
        sys.exit(f"Blender printed no BENCH_JSON line for {pair}")
    blender = json.loads(text)
    ours = 0.5 * (a["evaluate_median_ms"] + b["evaluate_median_ms"])
    ratio = blender["cs_cost_ms"] / ours if ours > 0 else float("inf")
    print(f"{a['vertices']:>9} {a['relax_iterations']:>5} | {a['evaluate_median_ms']:>11.3f} "
          f"{b['evaluate_median_ms']:>11.3f} {max(a['evaluate_p90_ms'], b['evaluate_p90_ms']):>8.3f}"
          f" | {blender['cs_cost_ms']:>13.3f} {blender['armature_cost_ms']:>8.3f} | "
          f"{ratio:>5.1f}x")
    if blender["verts"] != a["vertices"]:
        print(f"  note: Blender's tube has {blender['verts']} vertices, ours {a['vertices']}")
    print(f"  ours: {a['threads']} threads, skinning {a['skin_median_ms']:.3f} ms, refit "
          f"{a['refit_median_ms']:.3f} ms, pick {a['pick_median_us']:.2f} us, bind "
          f"{a['bind_ms']:.1f} ms, peak RSS {a['peak_rss_mb']:.0f} MB; Blender: "
          f"{blender['blender_threads']} threads, {blender['phases']['armature_cs']['n']} samples")
EOF
