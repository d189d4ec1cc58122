#include "particles.hpp"

#include <string>
#include <type_traits>

namespace dem {

// Outside the constructor: CUDA's extended lambdas cannot live in a constructor.
void fill_identity(const View1<int>& v) {
  Kokkos::parallel_for("dem::init_gid", Kokkos::RangePolicy<ExecSpace>(0, int(v.extent(0))),
                       KOKKOS_LAMBDA(int i) { v(i) = i; });
}

Particles::Particles(int n_) : n(n_) {
  for_each_field([&](const char* name, auto& view) { view = std::decay_t<decltype(view)>(std::string(name), n_); });
  fill_identity(gid);
}

namespace {
template <class V>
void permute_view(V& view, const View1<int>& perm) {
  V out(view.label(), view.extent(0));
  const int n = int(view.extent(0));
  if constexpr (V::rank == 1) {
    Kokkos::parallel_for("dem::permute", Kokkos::RangePolicy<ExecSpace>(0, n),
                         KOKKOS_LAMBDA(int k) { out(k) = view(perm(k)); });
  } else {
    Kokkos::parallel_for("dem::permute", Kokkos::RangePolicy<ExecSpace>(0, n),
                         KOKKOS_LAMBDA(int k) {
                           out(k, 0) = view(perm(k), 0);
                           out(k, 1) = view(perm(k), 1);
                         });
  }
  view = out;
}
}  // namespace

void Particles::permute(const View1<int>& perm) {
  for_each_field([&](const char*, auto& view) { permute_view(view, perm); });
}

}  // namespace dem
