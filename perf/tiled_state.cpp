#include "tiled_state.hpp"

#include "checkpoint.hpp"

namespace perf {

using dem::real;

void make_tiled(const std::string& checkpoint, int k, dem::Simulation& sim) {
  dem::Simulation base;
  app::RunFrame frame;
  app::get_simulation(app::read_checkpoint(checkpoint), base, frame);
  const int n0 = base.p.n, n = n0 * k * k;
  auto H = Kokkos::HostSpace();
  auto s0 = Kokkos::create_mirror_view_and_copy(H, base.p.s);
  auto r0 = Kokkos::create_mirror_view_and_copy(H, base.p.radius);
  sim.p = dem::Particles(n);
  auto s = Kokkos::create_mirror_view(sim.p.s);
  auto r = Kokkos::create_mirror_view(sim.p.radius);
  for (int ty = 0; ty < k; ++ty)
    for (int tx = 0; tx < k; ++tx)
      for (int i = 0; i < n0; ++i) {
        const int q = (ty * k + tx) * n0 + i;
        s(q, 0) = (s0(i, 0) + tx) / k;
        s(q, 1) = (s0(i, 1) + ty) / k;
        r(q) = r0(i);
      }
  Kokkos::deep_copy(sim.p.s, s);
  Kokkos::deep_copy(sim.p.radius, r);
  sim.cell = base.cell;
  sim.cell.h = real(k) * base.cell.h;
  sim.cell.hd = sim.cell.hdd = sim.cell.hddd = dem::Mat2{};
  sim.contact.kn = 1000; sim.contact.kt = 1000; sim.contact.mu = 0.5; sim.contact.f0 = 1; sim.contact.zeta = 0.1;
  sim.model = dem::ModelFlags::all();
  sim.nl.skin = 0.1;
  sim.sort_every = 20;
  // Biaxial control: axial strain rate I = 1e-4, lateral stress sigma0 = 1.
  auto& c = sim.cell;
  c.mode[0] = c.mode[1] = c.mode[2] = dem::Control::Strain;
  c.mode[3] = dem::Control::Stress;
  c.rate = dem::Mat2{};
  c.rate.xx = real(-1e-4) * c.h.xx;
  c.sigma_ext = {1, 0, 0, 1};
  double m = 0;
  for (int i = 0; i < n; ++i) m += sim.p.material.mass(r(i));
  c.mass = real(0.01 * m);
  c.damping = 0;
  sim.initialize();
  sim.dt = real(0.1) * sim.contact_time();
  sim.make_contacts_cohesive();
}

}  // namespace perf
