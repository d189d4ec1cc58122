#!/usr/bin/env bash
# Inputs of the offline GPU check (perf/gpu/run.sh), made on a CPU machine that has the
# project's packages (scripts/setup), at the commit the GPU machine will build:
#   bash perf/gpu/inputs.sh [DIR]        (default build/gpu-inputs; 1-2 min after the build)
# DIR then holds what the GPU machine cannot make without those packages or a second
# Kokkos: checkpoint.bin (the benchmark state, perf/state.sh), trajectory_openmp.txt
# (dem-trajectory, OpenMP on 2 threads, $STEPS steps: the reference for the device's
# trajectory), quick_openmp.json (the quick scene's summary on OpenMP), googletest/ (the
# GoogleTest source, /usr/src/googletest, for a machine without the package) and
# manifest.txt (commit, CPU, steps). Carry DIR to the GPU machine (about 4 MB).
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=${1:-build/gpu-inputs}
steps=${STEPS:-1000}
[ -x build/openmp/tests/dem-trajectory ] && [ -x build/openmp/app/dem-biaxial ] || bash scripts/build openmp
rm -rf "$dir" && mkdir -p "$dir"
cp "$(bash perf/state.sh openmp)" "$dir/checkpoint.bin"
OMP_NUM_THREADS=2 OMP_PROC_BIND=false build/openmp/tests/dem-trajectory "$dir/trajectory_openmp.txt" "$steps" >/dev/null
build/openmp/app/dem-biaxial scenes/quick.toml -o "$dir/quick" --no-figures >"$dir/quick.log" 2>&1 \
  || { tail -n 20 "$dir/quick.log" >&2; exit 1; }
cp "$dir/quick/summary.json" "$dir/quick_openmp.json" && rm -rf "$dir/quick" "$dir/quick.log"
cp -r /usr/src/googletest "$dir/googletest"
{ echo "commit $(git rev-parse HEAD)"; echo "dirty $(git status --porcelain --untracked-files=no | wc -l)"
  echo "steps $steps"; echo "cpu $(lscpu | sed -n 's/^Model name: *//p')"; } >"$dir/manifest.txt"
echo "$dir"
