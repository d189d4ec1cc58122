// Exclusive prefix sum of counts(0..n-1) into offsets(0..n); returns the total.
#pragma once
#include "types.hpp"

namespace dem {

inline int exclusive_scan(const char* name, const View1<int>& counts, const View1<int>& offsets) {
  const int n = int(counts.extent(0));
  int total = 0;
  Kokkos::parallel_scan(name, Kokkos::RangePolicy<ExecSpace>(0, n),
                        KOKKOS_LAMBDA(int i, int& acc, bool final) {
                          if (final) offsets(i) = acc;
                          acc += counts(i);
                        },
                        total);
  Kokkos::deep_copy(Kokkos::subview(offsets, n), total);
  return total;
}

// Sorts the short index lists list[offsets(r)..offsets(r+1)) of each row r so that
// atomically filled lists come out in a deterministic order.
inline void sort_rows(const char* name, const View1<int>& offsets, const View1<int>& list) {
  const int rows = int(offsets.extent(0)) - 1;
  Kokkos::parallel_for(name, Kokkos::RangePolicy<ExecSpace>(0, rows), KOKKOS_LAMBDA(int r) {
    for (int a = offsets(r) + 1; a < offsets(r + 1); ++a) {
      const int key = list(a);
      int b = a - 1;
      while (b >= offsets(r) && list(b) > key) { list(b + 1) = list(b); --b; }
      list(b + 1) = key;
    }
  });
}

}  // namespace dem
