#!/usr/bin/env bash
# The benchmarks' sample: perf/state.toml run by a preset's app, into build/perf-state
# (build/perf-state-float and -mixed for those presets). Made when missing, when its
# checkpoint is of another format version than this source writes (dem-bench would
# refuse it), or when it was made from another perf/state.toml than the present one
# (its copy in the folder, scene.toml; a folder made before the scene's stages has
# none). Prints the checkpoint's path.
#
#   bash perf/state.sh [PRESET]     (default openmp; the preset's app must be built)
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-openmp}
out=build/perf-state
case "$preset" in float|mixed) out=build/perf-state-$preset;; esac  # their checkpoints store float records
want=$(sed -n 's/.*kVersion = \([0-9]*\);.*/\1/p' app/checkpoint_format.hpp)
version() { [ -f "$out/checkpoint.bin" ] && od -An -tu4 -j8 -N4 "$out/checkpoint.bin" | tr -d ' ' || echo none; }
have=$(version)
if [ "$have" != "$want" ] || [ ! -f "$out/state/iso/particles.csv" ] || ! cmp -s perf/state.toml "$out/scene.toml"; then
  echo "[state] making $out (perf/state.toml, $preset app, about a minute; checkpoint version $have, want $want)" >&2
  rm -rf "$out"  # no state of an earlier scene left beside the new ones
  "build/$preset/app/dem-biaxial" perf/state.toml -o "$out" --no-figures >"$out.log" 2>&1 \
    || { tail -n 20 "$out.log" >&2; exit 1; }
  have=$(version)
  [ "$have" = "$want" ] || { echo "[state] the $preset app wrote version $have: rebuild it (bash scripts/build $preset)" >&2; exit 1; }
  cp perf/state.toml "$out/scene.toml"
fi
echo "$out/checkpoint.bin"
