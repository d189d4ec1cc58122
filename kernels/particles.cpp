#include "particles.hpp"

namespace dem {

// Outside the constructor: CUDA's extended lambdas cannot live in a constructor.
void fill_identity(const View1<int>& v) {
  Kokkos::parallel_for("dem::init_gid", Kokkos::RangePolicy<ExecSpace>(0, int(v.extent(0))),
                       KOKKOS_LAMBDA(int i) { v(i) = i; });
}

Particles::Particles(int n_)
    : n(n_),
      s("s", n_), v("v", n_), a("a", n_), b("b", n_), s_ref("s_ref", n_), image("image", n_),
      theta("theta", n_), omega("omega", n_), alpha("alpha", n_), alpha3("alpha3", n_),
      radius("radius", n_),
      force("force", n_), torque("torque", n_), gid("gid", n_) {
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
  permute_view(s, perm); permute_view(v, perm); permute_view(a, perm); permute_view(b, perm);
  permute_view(s_ref, perm); permute_view(image, perm);
  permute_view(theta, perm); permute_view(omega, perm); permute_view(alpha, perm);
  permute_view(alpha3, perm);
  permute_view(radius, perm);
  permute_view(force, perm); permute_view(torque, perm); permute_view(gid, perm);
}

}  // namespace dem
