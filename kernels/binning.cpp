#include "binning.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "scan.hpp"

namespace dem {

void bin_particles(Particles& p, const Cell& cell, real cutoff, Bins& bins) {
  const Vec2 w = cell.widths();
  if (!dem::isfinite(w.x) || !dem::isfinite(w.y))
    throw std::runtime_error("non-finite cell: the integration has blown up");
  if (!(cutoff < real(0.5) * dem::min(w.x, w.y)))
    throw std::runtime_error("cell too small for the neighbour cutoff: cutoff " +
                             std::to_string(cutoff) + " must be below half the smallest cell width " +
                             std::to_string(dem::min(w.x, w.y)));
  // Far more bins than particles only happens for an exploded cell; cap the count.
  const int n = p.n_local();  // ghosts too: they are second members of pairs
  const double cap = 4.0 * n + 16;
  auto fit = [&](double width, double limit) {
    const double k = std::min(std::floor(width / cutoff), limit);
    return k >= 3 ? int(k) : 1;  // fewer than three bins: one bin, minimum image resolves copies
  };
  const int nx = fit(w.x, cap), ny = fit(w.y, std::floor(cap / nx));
  bins.nx = nx; bins.ny = ny;
  if (int(bins.of.extent(0)) != n) {
    bins.of = View1<int>("bin_of", n);
    bins.members = View1<int>("bin_members", n);
  }
  if (int(bins.offsets.extent(0)) != nx * ny + 1) bins.offsets = View1<int>("bin_offsets", nx * ny + 1);
  View1<int> counts("bin_counts", nx * ny);

  auto s = p.s; auto image = p.image; auto of = bins.of;
  int bad = 0;
  Kokkos::parallel_reduce("dem::bin_assign", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i, int& nbad) {
    if (!dem::isfinite(s(i, 0)) || !dem::isfinite(s(i, 1))) {  // keep indices valid; reported below
      s(i, 0) = s(i, 1) = 0;
      nbad += 1;
    }
    for (int d = 0; d < 2; ++d) {
      const real f = dem::floor(s(i, d));
      s(i, d) -= f;
      if (s(i, d) >= real(1)) s(i, d) = 0;  // round-off at the upper edge
      image(i, d) += int(f);
    }
    const int bx = dem::min(int(s(i, 0) * nx), nx - 1);
    const int by = dem::min(int(s(i, 1) * ny), ny - 1);
    of(i) = bx + nx * by;
    Kokkos::atomic_fetch_add(&counts(of(i)), 1);
  }, bad);
  if (bad) throw std::runtime_error(std::to_string(bad) + " particles with non-finite positions: the integration has blown up");
  exclusive_scan("dem::bin_scan", counts, bins.offsets);
  Kokkos::deep_copy(counts, 0);
  auto offsets = bins.offsets; auto members = bins.members;
  Kokkos::parallel_for("dem::bin_fill", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(int i) {
    const int b = of(i);
    members(offsets(b) + Kokkos::atomic_fetch_add(&counts(b), 1)) = i;
  });
  sort_rows("dem::bin_sort", offsets, members);
}

}  // namespace dem
