// dem-trajectory: runs a fixed, seeded scenario with every model feature on and writes
// the final state as %.17g text, so that two builds (Serial vs OpenMP) or two thread
// counts of one build can be compared by dem-trajectory-compare.
//
// Scenario: 400 disks on a 20 x 20 grid of spacing 1 in a 20 x 20 cell, radii
// 0.502 (1 + 0.01 u), u uniform in [-1, 1] (overlaps between -0.008 and 0.012: a dense,
// slightly polydisperse packing near sigma ~ 1-5 kn / 1000), random velocities
// (components up to 0.02), friction
// (mu 0.5), cohesion (F0 1, every initial contact bonded), rotation, damping (zeta 0.1);
// cell: yy stress-controlled at sigma_ext = 1 with m_h = total particle mass, xx
// strain-controlled in compression at hdot_xx = -1e-3 h_xx, xy and yx fixed; particles
// re-sorted every 2nd rebuild (skin 0.02, so that rebuilds happen); 2000 Gear steps of
// contact_time / 50.
//
// Usage: dem-trajectory OUTPUT_FILE [STEPS]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "helpers.hpp"

using namespace dem;
using namespace dem::test;

namespace {

int run(const char* path, long steps) {
  Simulation sim = biaxial_packing(20);
  sim.initialize();
  const int bonded = sim.make_contacts_cohesive();
  sim.initialize();  // accelerations and cell acceleration with the bonds
  sim.dt = sim.contact_time() / 50;
  sim.run(steps);

  FILE* f = std::fopen(path, "w");
  if (!f) {
    std::perror(path);
    return 1;
  }
  const Mat2 h = sim.cell.h;
  const Mat2 st = sim.last.stress();
  std::fprintf(f, "# dem-trajectory: %d disks, %ld steps, dt %.17g, initially bonded %d\n", sim.p.n, steps,
               double(sim.dt), bonded);
  std::fprintf(f, "# stress: compression positive. p rows: gid x y vx vy fx fy theta omega torque "
                  "(real space, x unwrapped)\n");
  std::fprintf(f, "h %.17g %.17g %.17g %.17g\n", double(h.xx), double(h.xy), double(h.yx), double(h.yy));
  std::fprintf(f, "hd %.17g %.17g %.17g %.17g\n", double(sim.cell.hd.xx), double(sim.cell.hd.xy),
               double(sim.cell.hd.yx), double(sim.cell.hd.yy));
  std::fprintf(f, "stress %.17g %.17g %.17g %.17g\n", double(st.xx), double(st.xy), double(st.yx), double(st.yy));
  std::fprintf(f, "counts %d %d %ld %ld\n", sim.last.contacts, sim.last.cohesive, sim.bonds_broken, long(sim.nl.builds));
  const Snapshot sn = snapshot(sim.p, h);
  for (int g = 0; g < sim.p.n; ++g) {
    const Vec2 x = h * sn.unwrapped[g];
    const Vec2 v = h * sn.v[g];
    std::fprintf(f, "p %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", g, double(x.x), double(x.y),
                 double(v.x), double(v.y), double(sn.f[g].x), double(sn.f[g].y), sn.theta[g], sn.omega[g],
                 sn.torque[g]);
  }
  std::fclose(f);
  std::printf("dem-trajectory: wrote %s (%d disks, %ld steps, %d contacts, %d cohesive, %ld broken)\n", path,
              sim.p.n, steps, sim.last.contacts, sim.last.cohesive, sim.bonds_broken);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_FILE [STEPS]\n", argv[0]);
    return 2;
  }
  const long steps = argc > 2 ? std::atol(argv[2]) : 2000;
  Kokkos::initialize(argc, argv);
  int rc = 0;
  {
    rc = run(argv[1], steps);
  }
  Kokkos::finalize();
  return rc;
}
