#!/usr/bin/env bash
# GPU check, sized for under 8 minutes on one GPU: builds the CUDA configuration against
# a Kokkos 4.x source tree, compares a short seeded trajectory with the OpenMP build,
# then prints particle-steps per second of the whole biaxial step at about 1e5, 1e6 and
# 4e6 disks (the 2,500-disk dense state tiled 6x6, 20x20, 40x40).
#   KOKKOS_SRC=/path/to/kokkos [CUDA_ARCH=HOPPER90] bash perf/gpu/run.sh
# Then runs the app's quick scene on both backends (the two runs agree statistically, not
# bit for bit: summation orders differ). Not yet run on a GPU (none was lent when it was
# written): treat its first run as its test.
set -euo pipefail
cd "$(dirname "$0")/../.."
: "${KOKKOS_SRC:?set KOKKOS_SRC to a Kokkos 4.x source tree}"
arch=${CUDA_ARCH:-HOPPER90}
# nvcc_wrapper compiles for its default_arch (sm_70, gone from CUDA 13) wherever no -arch
# is given, CMake's and Kokkos's compiler checks included: a copy with this arch instead.
sm=sm_${arch//[!0-9]/}
mkdir -p build
wrapper=$PWD/build/nvcc_wrapper_$sm
sed "s/^default_arch=.*/default_arch=\"$sm\"/" "$KOKKOS_SRC/bin/nvcc_wrapper" >"$wrapper" && chmod +x "$wrapper"
bash perf/gpu/patch_kokkos_cuda13.sh "$KOKKOS_SRC"
bash scripts/build openmp                       # reference build and the benchmark state
cmake -S . -B build/cuda -G Ninja -DCMAKE_BUILD_TYPE=Release -DDEM_KOKKOS_SOURCE="$KOKKOS_SRC" \
  -DDEM_BACKEND=CUDA -DKokkos_ARCH_${arch}=ON -DCMAKE_CXX_COMPILER="$wrapper" \
  >build/cuda.configure.log 2>&1 || { tail -n 40 build/cuda.configure.log; exit 1; }
cmake --build build/cuda -j "$(nproc)" --target dem_trajectory dem_bench dem_biaxial >build/cuda.build.log 2>&1 \
  || { tail -n 40 build/cuda.build.log; exit 1; }

echo "== CUDA against OpenMP: seeded 400-disk trajectory, 2000 steps"
cmake -DEXE_A=build/openmp/tests/dem-trajectory -DENV_A=OMP_NUM_THREADS=2 \
      -DEXE_B=build/cuda/tests/dem-trajectory -DENV_B=CUDA_LAUNCH_BLOCKING=0 \
      -DCOMPARE=build/openmp/tests/dem-trajectory-compare -DTOL=1e-8 -DOUT=build/cuda/trajectory \
      -P tests/compare_trajectories.cmake

state=$(bash perf/state.sh openmp)  # written by the OpenMP app, read by the CUDA benchmark
echo "== whole biaxial step on the GPU"
# Each size: a fresh tiled state, 1,000 timed steps (fixed: BM_BiaxialStep's window).
DEM_BENCH_LARGE=1 DEM_BENCH_STATE=$state build/cuda/perf/dem-bench --benchmark_filter='^BM_BiaxialStep/(6|20|40)/'

echo "== the app on the GPU: the quick scene (2,500 disks), against the OpenMP run"
for b in openmp cuda; do
  timeout 240 build/$b/app/dem-biaxial scenes/quick.toml -o build/$b/quick-gpu-check --no-figures >build/$b/quick-gpu-check.log 2>&1 \
    || { tail -n 20 build/$b/quick-gpu-check.log; echo "quick scene failed on $b"; exit 1; }
  python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); print(sys.argv[2], "iso e", s["iso"]["e"], "peak q/s0", s["peak"]["q_over_s0"], "final e", s["final"]["e"], "wall s", s["wall_seconds"])' \
    build/$b/quick-gpu-check/summary.json "$b"
done
