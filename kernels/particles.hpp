// Structure-of-arrays particle state. Positions live in reduced coordinates s (r = h s);
// velocities and Gear derivatives are stored as reduced-space time derivatives.
#pragma once
#include "types.hpp"

namespace dem {

// One material for all disks (SPEC): m = rho pi r^2, J = m r^2 / 2. Masses and inertias
// are computed from the radius where they are needed, not stored: two arrays fewer for
// every particle pass to stream.
struct DiskMaterial {
  real rho = 1;  // SPEC: unit density
  KOKKOS_INLINE_FUNCTION real mass(real r) const { return rho * real(3.14159265358979323846) * r * r; }
  KOKKOS_INLINE_FUNCTION real inertia(real r) const { return real(0.5) * mass(r) * r * r; }
};

struct Particles {
  int n = 0;                     // particles this process owns: indices [0, n)
  // Ghosts (MPI): copies of other ranks' particles within the neighbour cutoff of this
  // rank's region, at [n, n + n_ghost) of every array; only s, v, omega, radius and gid
  // are meaningful there (what the pair pass reads).
  int n_ghost = 0;
  View2<real> s, v, a, b;        // reduced position and its 1st..3rd time derivatives
  View2<real> s_ref;             // reduced position at the last neighbour rebuild
  View2<int> image;              // periodic image count: unwrapped s = s + image
  View1<real> theta, omega, alpha, alpha3;  // rotation and its derivatives
  View1<real> radius;
  DiskMaterial material;
  View2<real> force;             // real-space force
  View1<real> torque;
  View1<int> gid;                // global id, stable across re-sorting

  Particles() = default;
  explicit Particles(int n_);

  // Every per-particle array once, in a fixed order, as f(name, view): allocation,
  // re-sorting and checkpoints go through this list, so a per-particle field is added
  // here and nowhere else (derived outputs such as state files choose their columns).
  template <class F> void for_each_field(F&& f) { fields(*this, f); }
  template <class F> void for_each_field(F&& f) const { fields(*this, f); }

  // Reorders every per-particle array: new index k takes old index perm(k).
  void permute(const View1<int>& perm);
  int n_local() const { return n + n_ghost; }

 private:
  template <class P, class F> static void fields(P& p, F& f) {
    f("s", p.s); f("v", p.v); f("a", p.a); f("b", p.b); f("s_ref", p.s_ref); f("image", p.image);
    f("theta", p.theta); f("omega", p.omega); f("alpha", p.alpha); f("alpha3", p.alpha3);
    f("radius", p.radius); f("force", p.force); f("torque", p.torque); f("gid", p.gid);
  }
};

// Values per particle of a registered field: 2 for View2, 1 for View1.
template <class V> constexpr int field_components() { return V::rank == 2 ? 2 : 1; }

// v(i) = i.
void fill_identity(const View1<int>& v);

}  // namespace dem
