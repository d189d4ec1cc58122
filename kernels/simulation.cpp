#include "simulation.hpp"

#include <cmath>

namespace dem {

using Range = Kokkos::RangePolicy<ExecSpace>;

void Simulation::rebuild_if_needed(real d2max) {
  if (d2max < 0 ? needs_rebuild(nl, p, cell) : skin_exhausted(nl, cell, d2max))
    build_neighbors(nl, p, cell, sort_every > 0 && nl.builds % sort_every == 0);
}

void Simulation::initialize() {
  nl.builds = 0;
  rebuild_if_needed(-1);
  last = compute_forces(model, contact, p, nl, cell, 0);
  bonds_broken += last.broken;
  // The kernels of a model without friction (cohesion) leave the springs (bond flags) as
  // they were: cleared here, a later stage with friction (cohesion) starts from none
  // rather than from values frozen since an earlier stage.
  if (!model.friction) Kokkos::deep_copy(nl.ft, creal(0));
  if (!model.cohesion) Kokkos::deep_copy(nl.cohesive, 0);
  const Mat2 hi = cell.h.inverse();
  auto a = p.a; auto f = p.force; auto r = p.radius; auto al = p.alpha; auto tq = p.torque;
  const DiskMaterial mat = p.material;
  const bool rot = rotates();
  Kokkos::parallel_for("dem::initial_acceleration", Range(0, p.n), KOKKOS_LAMBDA(int i) {
    const Vec2 acc = (real(1) / mat.mass(r(i))) * (hi * Vec2{f(i, 0), f(i, 1)});
    a(i, 0) = acc.x; a(i, 1) = acc.y;
    al(i) = rot ? tq(i) / mat.inertia(r(i)) : real(0);
  });
  cell.apply_rates();
  cell.hdd = cell.acceleration(last.stress());
}

void Simulation::run(long n) {
  real d2max = -1;
  for (long k = 0; k < n; ++k) d2max = advance(d2max, k + 1 < n);
}

real Simulation::advance(real predicted_d2max, bool predict_next) {
  advance_cell(scheme, cell, dt);
  const real d2max = predicted_d2max >= 0 ? predicted_d2max : advance_particles(scheme, p, dt, rotates(), nl.h_ref);
  rebuild_if_needed(d2max);
  // complete_particles, and with predict_next the next step's advance_particles, fused
  // into the force gather.
  real d2max_next = -1;
  last = predict_next ? compute_forces_correct_and_predict(model, contact, p, nl, cell, dt, scheme, rotates(), d2max_next)
                      : compute_forces_and_correct(model, contact, p, nl, cell, dt, scheme, rotates());
  bonds_broken += last.broken;
  complete_cell(scheme, cell, last.stress(), dt);
  ++steps;
  time += dt;
  return d2max_next;
}

int Simulation::make_contacts_cohesive() {
  auto coh = nl.cohesive; auto touching = nl.touching;
  int n = 0;
  Kokkos::parallel_reduce("dem::make_cohesive", Range(0, nl.n_pairs), KOKKOS_LAMBDA(int k, int& c) {
    coh(k) = touching(k);
    c += touching(k);
  }, n);
  return n;
}

real Simulation::contact_time() const {
  real rmin = 0;
  auto r = p.radius;
  Kokkos::parallel_reduce("dem::min_radius", Range(0, p.n), KOKKOS_LAMBDA(int i, real& acc) {
    acc = dem::min(acc, r(i));
  }, Kokkos::Min<real>(rmin));
  return real(M_PI) * std::sqrt(p.material.mass(rmin) / 2 / contact.kn);
}

}  // namespace dem
