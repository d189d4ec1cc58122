#!/usr/bin/env bash
# The checks of the GPU run on a build made by perf/gpu/run.sh (or any build of the same
# targets), against the inputs of perf/gpu/inputs.sh:
#   bash perf/gpu/check.sh BUILD_DIR INPUTS_DIR [K...]     (K: tilings, default 6 20 40)
# 1. the seeded trajectory (dem-trajectory, every model feature, 400 disks) against the
#    OpenMP reference: relative difference <= 1e-8 per column. Both are double; they differ
#    only in the order of additions and, on the GPU, in fused multiply-adds (nvcc's
#    default), each a relative 1e-16 per operation, which the dense frictional packing
#    amplifies: two double runs of different summation order differ by 4e-11 at 1000
#    steps (tests/CMakeLists.txt), so 1e-8 leaves 250x; a real defect (a pair missed, a
#    lost history term, a race) is O(1).
# 2. the analytic stress tests and the brute-force neighbour-list tests, on the build's
#    backend (dem_physics_tests, where GoogleTest was found or its source given).
# 3. particle-steps/s of the whole biaxial step and the memory used, at each tiling K of
#    the 2,500-disk state (6, 20, 40: 90,000, 1e6, 4e6 disks).
# 4. where the build has the app: the quick scene, beside the OpenMP run's summary.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:?usage: check.sh BUILD_DIR INPUTS_DIR [K...]}
inputs=${2:?usage: check.sh BUILD_DIR INPUTS_DIR [K...]}
shift 2
sizes=${*:-6 20 40}
for f in checkpoint.bin trajectory_openmp.txt manifest.txt; do
  [ -f "$inputs/$f" ] || { echo "check.sh: $inputs/$f missing: make the inputs with bash perf/gpu/inputs.sh" >&2; exit 1; }
done
made_at=$(sed -n 's/^commit //p' "$inputs/manifest.txt")
here=$(git rev-parse HEAD 2>/dev/null || echo "$made_at")
[ "$made_at" = "$here" ] || { echo "check.sh: the inputs were made at $made_at, this checkout is $here: make them again here" >&2; exit 1; }
steps=$(sed -n 's/^steps //p' "$inputs/manifest.txt")
out=$build/gpu-check && mkdir -p "$out"

echo "== 1. seeded trajectory, $steps steps, against OpenMP ($(sed -n 's/^cpu //p' "$inputs/manifest.txt"))"
timeout 120 "$build/tests/dem-trajectory" "$out/trajectory.txt" "$steps"
"$build/tests/dem-trajectory-compare" "$inputs/trajectory_openmp.txt" "$out/trajectory.txt" 1e-8

echo "== 2. analytic stress and brute-force neighbour lists on this backend"
if [ -x "$build/tests/dem_physics_tests" ]; then
  timeout 300 "$build/tests/dem_physics_tests" --gtest_filter='Stress.*:*NeighborList*' --gtest_brief=1
else
  echo "no dem_physics_tests in $build (no GoogleTest and no DEM_GTEST_SOURCE): the device tests cannot run" >&2; exit 1
fi

echo "== 3. whole biaxial step"
timeout 240 "$build/perf/dem-step-rate" "$inputs/checkpoint.bin" $sizes

if [ -x "$build/app/dem-biaxial" ] && [ -f "$inputs/quick_openmp.json" ]; then
  echo "== 4. the quick scene, against the OpenMP run"
  timeout 240 "$build/app/dem-biaxial" scenes/quick.toml -o "$out/quick" --no-figures >"$out/quick.log" 2>&1 \
    || { tail -n 20 "$out/quick.log"; echo "quick scene failed" >&2; exit 1; }
  # iso, peak and final e, z, q/s0, eps11 of both runs (no python on the GPU machine: awk on
  # the indented summary, one key per line, whatever the indent width).
  pick() { awk 'match($0, /^ +/) { ind = RLENGTH; if (!l1) l1 = ind }
                ind == l1 { split($0, a, "\""); sec = /[{] *$/ ? a[2] : "" }
                ind == 2 * l1 && sec ~ /^(iso|peak|final)$/ { split($0, a, "\""); v = $NF; gsub(/[",]/, "", v)
                                                             if (a[2] ~ /^(e|z|q_over_s0|eps11)$/) print sec "." a[2], v }' "$1"; }
  paste <(pick "$inputs/quick_openmp.json") <(pick "$out/quick/summary.json" | cut -d' ' -f2) \
    | awk 'BEGIN {printf "%-20s %-22s %s\n", "quantity", "openmp", "this build"} {printf "%-20s %-22s %s\n", $1, $2, $3}'
fi
