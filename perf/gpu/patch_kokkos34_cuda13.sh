#!/usr/bin/env bash
# Kokkos 3.4.01 (Debian's trilinos source) with CUDA 13: three shims, each guarded so the
# tree still builds with older CUDA (../shared/notes/kokkos-3.4-cuda-13.md):
#  1. bin/nvcc_wrapper's default sm_35 (gone from CUDA 13) becomes sm_80, for CMake's
#     compiler check; the build itself takes the architecture from Kokkos_ARCH_*;
#  2. Kokkos_Cuda_Half.hpp: CUDA 13's __half no longer converts as 3.4 expects; its
#     __half implementation is left out (half_t falls back to float; dem2d has no half);
#  3. Kokkos_CudaSpace.cpp: cudaMemPrefetchAsync takes a cudaMemLocation and flags.
# Idempotent. Usage: patch_kokkos34_cuda13.sh KOKKOS_SOURCE_DIR
set -euo pipefail
src=${1:?usage: patch_kokkos34_cuda13.sh KOKKOS_SOURCE_DIR}
python3 - "$src" <<'PY'
import sys
src = sys.argv[1]
def patch(rel, old, new):
    p = f"{src}/{rel}"
    s = open(p).read()
    if "DEM_CUDA13_SHIM" in s:
        return
    if old not in s:
        sys.exit(f"patch_kokkos34_cuda13: expected text not found in {p}")
    open(p, "w").write(s.replace(old, new, 1))
patch("bin/nvcc_wrapper", 'default_arch="sm_35"', 'default_arch="sm_80"  # DEM_CUDA13_SHIM: sm_35 is gone from CUDA 13')
patch("core/src/Cuda/Kokkos_Cuda_Half.hpp",
      "    !(defined(KOKKOS_ARCH_KEPLER) || defined(KOKKOS_ARCH_MAXWELL50) ||  \\\n      defined(KOKKOS_ARCH_MAXWELL52))",
      "    !(defined(KOKKOS_ARCH_KEPLER) || defined(KOKKOS_ARCH_MAXWELL50) ||  \\\n      defined(KOKKOS_ARCH_MAXWELL52)) && \\\n"
      "    !(defined(__CUDACC_VER_MAJOR__) && __CUDACC_VER_MAJOR__ >= 13)  // DEM_CUDA13_SHIM")
patch("core/src/Cuda/Kokkos_CudaSpace.cpp",
      "    CUDA_SAFE_CALL(cudaMemPrefetchAsync(ptr, bytes, space.cuda_device(),\n                                        space.cuda_stream()));",
      "#if CUDART_VERSION >= 13000  // DEM_CUDA13_SHIM\n"
      "    cudaMemLocation loc{};\n    loc.type = cudaMemLocationTypeDevice;\n    loc.id = space.cuda_device();\n"
      "    CUDA_SAFE_CALL(cudaMemPrefetchAsync(ptr, bytes, loc, 0, space.cuda_stream()));\n#else\n"
      "    CUDA_SAFE_CALL(cudaMemPrefetchAsync(ptr, bytes, space.cuda_device(),\n                                        space.cuda_stream()));\n#endif")
PY
