#!/usr/bin/env bash
# Kokkos 4.x source trees before CUDA 13 support need two API shims in
# core/src/Cuda/Kokkos_Cuda_Instance.hpp: cudaGraphAddDependencies gained an edge-data
# argument, and cudaMemPrefetchAsync takes a cudaMemLocation and flags. Idempotent.
set -euo pipefail
f=${1:?usage: patch_kokkos_cuda13.sh KOKKOS_SOURCE_DIR}/core/src/Cuda/Kokkos_Cuda_Instance.hpp
grep -q "DEM_CUDA13_SHIM" "$f" && exit 0
python3 - "$f" <<'PY'
import sys
p = sys.argv[1]
s = open(p).read()
a = "return cudaGraphAddDependencies(graph, from, to, numDependencies);"
b = "return cudaMemPrefetchAsync(devPtr, count, dstDevice, m_stream);"
if a not in s or b not in s:
    sys.exit("patch_kokkos_cuda13: expected calls not found in " + p)
s = s.replace(a, """// DEM_CUDA13_SHIM
#if CUDART_VERSION >= 13000
    return cudaGraphAddDependencies(graph, from, to, nullptr, numDependencies);
#else
    return cudaGraphAddDependencies(graph, from, to, numDependencies);
#endif""")
s = s.replace(b, """#if CUDART_VERSION >= 13000
    cudaMemLocation loc{};
    loc.type = cudaMemLocationTypeDevice;
    loc.id = dstDevice;
    return cudaMemPrefetchAsync(devPtr, count, loc, 0, m_stream);
#else
    return cudaMemPrefetchAsync(devPtr, count, dstDevice, m_stream);
#endif""")
open(p, "w").write(s)
PY
echo "patched $f"
