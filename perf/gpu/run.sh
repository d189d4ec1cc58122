#!/usr/bin/env bash
# The GPU check, for one short window on an offline GPU machine that has only the CUDA
# toolkit, CMake, a C++17 host compiler and a Kokkos 4.x source tree: no apt-get, no
# network, no Debian packages. Sized for under 8 minutes. Beforehand, on a CPU machine
# at the same commit: bash perf/gpu/inputs.sh (build/gpu-inputs, carried beside the tree).
#   KOKKOS_SRC=/path/to/kokkos [CUDA_ARCH=HOPPER90] [INPUTS=build/gpu-inputs] bash perf/gpu/run.sh
# Builds the CUDA configuration of the kernels, the trajectory program, the physics tests
# (GoogleTest from the inputs' source when no package is found), dem-step-rate, and the
# app where toml++, CLI11 and fmt are found; then runs perf/gpu/check.sh: the seeded
# trajectory against the OpenMP reference (1e-8), the analytic stress and brute-force
# neighbour tests on the device, particle-steps/s and memory at 90,000, 1e6 and 4e6
# disks, and the quick scene where the app was built.
set -euo pipefail
cd "$(dirname "$0")/../.."
: "${KOKKOS_SRC:?set KOKKOS_SRC to a Kokkos 4.x source tree}"
inputs=${INPUTS:-build/gpu-inputs}
[ -f "$inputs/manifest.txt" ] || { echo "run.sh: no inputs in $inputs: bash perf/gpu/inputs.sh on a CPU machine, then carry the folder" >&2; exit 1; }
arch=${CUDA_ARCH:-HOPPER90}
# nvcc_wrapper compiles for its default_arch (sm_70, gone from CUDA 13) wherever no -arch
# is given, CMake's and Kokkos's compiler checks included: a copy with this arch instead.
sm=sm_${arch//[!0-9]/}
mkdir -p build
wrapper=$PWD/build/nvcc_wrapper_$sm
sed "s/^default_arch=.*/default_arch=\"$sm\"/" "$KOKKOS_SRC/bin/nvcc_wrapper" >"$wrapper" && chmod +x "$wrapper"
bash perf/gpu/patch_kokkos_cuda13.sh "$KOKKOS_SRC"
generator=(); command -v ninja >/dev/null && generator=(-G Ninja)
t0=$SECONDS
cmake -S . -B build/cuda "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DDEM_KOKKOS_SOURCE="$KOKKOS_SRC" \
  -DDEM_BACKEND=CUDA -DKokkos_ARCH_${arch}=ON -DCMAKE_CXX_COMPILER="$wrapper" \
  -DDEM_GTEST_SOURCE="$PWD/$inputs/googletest" >build/cuda.configure.log 2>&1 \
  || { tail -n 40 build/cuda.configure.log; exit 1; }
targets="dem_trajectory dem_trajectory_compare dem_physics_tests dem_step_rate"
[ -d build/cuda/app/CMakeFiles/dem_biaxial.dir ] && targets="$targets dem_biaxial"  # the app's packages were found
cmake --build build/cuda -j "$(nproc)" --target $targets >build/cuda.build.log 2>&1 \
  || { tail -n 40 build/cuda.build.log; exit 1; }
echo "== built $targets in $((SECONDS - t0)) s ($(grep -m1 'dem2d: CUDA build' build/cuda.configure.log || true))"
bash perf/gpu/check.sh build/cuda "$inputs"
