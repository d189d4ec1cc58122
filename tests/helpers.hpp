// Shared set-up helpers for the physics tests: building a Simulation (or bare
// Particles) from host-side disks given in real space, snapshots indexed by global id,
// neighbour pairs as sets of global ids, and seeded polydisperse generators.
//
// Everything here works on host mirrors (no device lambdas), so it compiles the same
// against Kokkos 3.4 and 4.x and for any backend.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "simulation.hpp"

namespace dem {
namespace test {

constexpr double kPi = 3.14159265358979323846;

// One disk in real space: centre, radius, real velocity (for a cell at rest), spin.
struct Disk {
  double x = 0, y = 0, r = 0.5;
  double vx = 0, vy = 0, omega = 0;
};

inline Vec2 vec(double x, double y) { return Vec2{real(x), real(y)}; }
inline double disk_mass(double r, double rho = 1) { return rho * kPi * r * r; }

// Small deterministic generator (SplitMix64): same stream on every platform and
// standard library, so the Serial and OpenMP builds see the same scenario.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0,1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

 private:
  std::uint64_t state_;
};

// Radii uniform in [r_min, r_max] with r_max / r_min = ratio and mean diameter 1
// (r_min + r_max = 1).
inline std::vector<double> random_radii(int n, double ratio, Rng& rng) {
  const double rmin = 1.0 / (1.0 + ratio), rmax = ratio * rmin;
  std::vector<double> r(n);
  for (auto& x : r) x = rng.uniform(rmin, rmax);
  return r;
}

// n disks with uniformly random centres anywhere in the cell h (overlaps allowed).
inline std::vector<Disk> random_disks(int n, const Mat2& h, double ratio, std::uint64_t seed) {
  Rng rng(seed);
  const auto r = random_radii(n, ratio, rng);
  std::vector<Disk> d(n);
  for (int i = 0; i < n; ++i) {
    const Vec2 x = h * vec(rng.uniform(), rng.uniform());
    d[i].x = x.x; d[i].y = x.y; d[i].r = r[i];
  }
  return d;
}

// nx * ny disks on a (slightly jittered) grid filling the cell h, random radii and
// random velocities with components uniform in [-vscale, vscale].
inline std::vector<Disk> grid_disks(int nx, int ny, const Mat2& h, double ratio, double jitter,
                                    double vscale, std::uint64_t seed) {
  Rng rng(seed);
  const auto r = random_radii(nx * ny, ratio, rng);
  std::vector<Disk> d(nx * ny);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const int k = ix + nx * iy;
      const double sx = (ix + 0.5 + jitter * rng.uniform(-1, 1)) / nx;
      const double sy = (iy + 0.5 + jitter * rng.uniform(-1, 1)) / ny;
      const Vec2 x = h * vec(sx, sy);
      d[k].x = x.x; d[k].y = x.y; d[k].r = r[k];
      d[k].vx = vscale * rng.uniform(-1, 1);
      d[k].vy = vscale * rng.uniform(-1, 1);
    }
  return d;
}

// Writes the disks into p (reduced s = h^-1 x, reduced v = h^-1 v_real), masses from
// rho. gid i = disk i.
inline void set_disks(Particles& p, const Mat2& h, const std::vector<Disk>& d, double rho = 1) {
  const Mat2 hi = h.inverse();
  auto s = Kokkos::create_mirror_view(p.s);
  auto v = Kokkos::create_mirror_view(p.v);
  auto r = Kokkos::create_mirror_view(p.radius);
  auto om = Kokkos::create_mirror_view(p.omega);
  auto gid = Kokkos::create_mirror_view(p.gid);
  for (int i = 0; i < p.n; ++i) {
    const Vec2 si = hi * vec(d[i].x, d[i].y);
    const Vec2 vi = hi * vec(d[i].vx, d[i].vy);
    s(i, 0) = si.x; s(i, 1) = si.y;
    v(i, 0) = vi.x; v(i, 1) = vi.y;
    r(i) = d[i].r;
    om(i) = d[i].omega;
    gid(i) = i;
  }
  Kokkos::deep_copy(p.s, s); Kokkos::deep_copy(p.v, v); Kokkos::deep_copy(p.radius, r);
  Kokkos::deep_copy(p.omega, om); Kokkos::deep_copy(p.gid, gid);
  p.material.rho = real(rho);
}

inline Particles make_particles(const Mat2& h, const std::vector<Disk>& d, double rho = 1) {
  Particles p(int(d.size()));
  set_disks(p, h, d, rho);
  return p;
}

// A Simulation in cell h (at rest, all components strain-controlled at zero rate).
// Not initialised: set the model, then call initialize() and choose dt.
inline Simulation make_sim(const Mat2& h, const std::vector<Disk>& d, double kn = 1000,
                           double skin = 0.2) {
  Simulation sim;
  sim.p = make_particles(h, d);
  sim.cell.h = h;
  sim.contact.kn = real(kn);
  sim.contact.kt = real(kn);
  sim.nl.skin = real(skin);
  return sim;
}

// Host copy of the particle state, indexed by global id (survives re-sorting).
struct Snapshot {
  std::vector<Vec2> s, v, x, f;   // reduced position (wrapped), reduced velocity, real position, force
  std::vector<Vec2> unwrapped;    // s + image
  std::vector<double> radius, mass, inertia, theta, omega, torque;
  std::vector<int> index;         // local index of each gid
};

inline Snapshot snapshot(const Particles& p, const Mat2& h) {
  auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.s);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.v);
  auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.force);
  auto im = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.image);
  auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.radius);
  auto th = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.theta);
  auto om = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.omega);
  auto tq = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.torque);
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.gid);
  Snapshot out;
  const int n = p.n;
  out.s.resize(n); out.v.resize(n); out.x.resize(n); out.f.resize(n); out.unwrapped.resize(n);
  out.radius.resize(n); out.mass.resize(n); out.inertia.resize(n); out.theta.resize(n);
  out.omega.resize(n); out.torque.resize(n); out.index.resize(n);
  for (int i = 0; i < n; ++i) {
    const int g = gid(i);
    out.index[g] = i;
    out.s[g] = Vec2{s(i, 0), s(i, 1)};
    out.v[g] = Vec2{v(i, 0), v(i, 1)};
    out.x[g] = h * out.s[g];
    out.f[g] = Vec2{f(i, 0), f(i, 1)};
    out.unwrapped[g] = Vec2{s(i, 0) + im(i, 0), s(i, 1) + im(i, 1)};
    out.radius[g] = r(i); out.mass[g] = p.material.mass(r(i)); out.inertia[g] = p.material.inertia(r(i));
    out.theta[g] = th(i); out.omega[g] = om(i); out.torque[g] = tq(i);
  }
  return out;
}

// Minimum-image branch vector from a to b (real space), SPEC convention.
inline Vec2 branch(const Mat2& h, Vec2 sa, Vec2 sb) {
  Vec2 ds = sb - sa;
  ds.x -= std::floor(ds.x + 0.5);
  ds.y -= std::floor(ds.y + 0.5);
  return h * ds;
}

using GidPair = std::pair<int, int>;  // (smaller gid, larger gid)

// The neighbour list as a set of gid pairs; duplicates counts entries seen twice.
inline std::set<GidPair> list_pairs(const NeighborList& nl, const Particles& p, int* duplicates = nullptr) {
  auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.pair_j);
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.gid);
  std::set<GidPair> out;
  int dup = 0;
  for (int k = 0; k < nl.n_pairs; ++k) {
    const int a = gid(pi(k)), b = gid(pj(k));
    if (!out.insert({std::min(a, b), std::max(a, b)}).second) ++dup;
  }
  if (duplicates) *duplicates = dup;
  return out;
}

// Reference neighbour pairs by O(N^2) search over images -2..2: every pair (gid a < b)
// with |h (s_b + image - s_a)| < r_a + r_b + skin. Independent of binning.
inline std::set<GidPair> brute_force_pairs(const Snapshot& sn, const Mat2& h, double skin) {
  std::set<GidPair> out;
  const int n = int(sn.radius.size());
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double rc = sn.radius[a] + sn.radius[b] + skin;
      for (int ix = -2; ix <= 2; ++ix)
        for (int iy = -2; iy <= 2; ++iy) {
          const Vec2 l = h * (sn.s[b] + vec(ix, iy) - sn.s[a]);
          if (dot(l, l) < rc * rc) out.insert({a, b});
        }
    }
  return out;
}


// Per-pair history of the pair of gids (a, b) in the current list: the tangential
// scalar, flags, and the force on b from a (re-oriented if the list stores (b, a)).
struct PairState {
  bool found = false;
  double ft = 0;
  int cohesive = 0, touching = 0;
  Vec2 force_on_b;
};

inline PairState pair_state(const NeighborList& nl, const Particles& p, int a, int b) {
  auto pi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.pair_i);
  auto pj = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.pair_j);
  auto gid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.gid);
  auto ft = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.ft);
  auto coh = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.cohesive);
  auto touch = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.touching);
  auto fij = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), nl.fij);
  PairState st;
  for (int k = 0; k < nl.n_pairs; ++k) {
    const int gi = gid(pi(k)), gj = gid(pj(k));
    if ((gi == a && gj == b) || (gi == b && gj == a)) {
      st.found = true;
      st.ft = ft(k);
      st.cohesive = coh(k);
      st.touching = touch(k);
      const double sign = gj == b ? 1.0 : -1.0;  // fij is the force on pair_j
      st.force_on_b = Vec2{real(sign * fij(k, 0)), real(sign * fij(k, 1))};
      return st;
    }
  }
  return st;
}

// Adds dt * v (reduced) to every reduced position, on the host.
inline void drift_positions(Particles& p, double dt) {
  auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.s);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.v);
  for (int i = 0; i < p.n; ++i)
    for (int d = 0; d < 2; ++d) s(i, d) += dt * v(i, d);
  Kokkos::deep_copy(p.s, s);
}

// Total momentum sum m h v and sum |m h v| (fixed cell).
inline std::pair<Vec2, double> momentum(const Particles& p, const Mat2& h) {
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.v);
  auto r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.radius);
  double px = 0, py = 0, abs_sum = 0;
  for (int i = 0; i < p.n; ++i) {
    const Vec2 vr = h * Vec2{v(i, 0), v(i, 1)};
    const double m = p.material.mass(r(i));
    px += m * vr.x; py += m * vr.y;
    abs_sum += m * std::sqrt(double(vr.x) * vr.x + double(vr.y) * vr.y);
  }
  return {vec(px, py), abs_sum};
}

inline double total_disk_area(const std::vector<Disk>& d) {
  double a = 0;
  for (const auto& x : d) a += kPi * x.r * x.r;
  return a;
}

// A dense, bonded, frictional packing with history in every array, both diagonal cell
// components stress-controlled (the cell moves), after 600 steps with `scheme`.
inline Simulation bonded_packing(Integrator scheme = Integrator::Gear) {
  const Mat2 h{12, 0, 0, 12};
  Simulation sim = make_sim(h, grid_disks(12, 12, h, 1.5, 0.2, 0.3, 7));
  sim.model = dem::ModelFlags::all();
  sim.scheme = scheme;
  sim.contact.mu = real(0.5); sim.contact.f0 = real(1); sim.contact.zeta = real(0.1);
  sim.cell.mode[0] = sim.cell.mode[3] = Control::Stress;
  sim.cell.sigma_ext = {1, 0, 0, 1};
  sim.cell.mass = 10; sim.cell.damping = 50;
  sim.sort_every = 2;
  sim.initialize();
  sim.dt = real(0.05) * sim.contact_time();
  sim.run(300);
  sim.make_contacts_cohesive();
  sim.run(300);
  return sim;
}

// The trajectory scenario (dem-trajectory, the MPI trajectory test): nx x nx disks on a
// grid of spacing 1 in an nx x nx cell, radii 0.502 (1 + 0.01 u), random velocities
// (components up to 0.02), friction mu 0.5, cohesion F0 1, damping zeta 0.1, kn = kt =
// 1000; yy stress-controlled at 1 with m_h the particles' mass, xx compressed at
// hdot_xx = -1e-3 h_xx; re-sorted every 2nd rebuild, skin 0.02. Not initialised.
inline Simulation biaxial_packing(int nx) {
  const double L = nx;
  std::vector<Disk> d = grid_disks(nx, nx, {real(L), 0, 0, real(L)}, 1.0, 0.0, 0.02, 4242);
  Rng rng(777);
  for (Disk& x : d) x.r = 0.502 * (1 + 0.01 * rng.uniform(-1, 1));
  Simulation sim = make_sim({real(L), 0, 0, real(L)}, d);
  sim.contact.kn = 1000;
  sim.contact.kt = 1000;
  sim.contact.mu = 0.5;
  sim.contact.f0 = 1;
  sim.contact.zeta = 0.1;
  sim.model = dem::ModelFlags::all();
  sim.scheme = Integrator::Gear;
  sim.sort_every = 2;
  sim.nl.skin = 0.02;  // small: the list is rebuilt (and re-sorted) during the run
  double total_mass = 0;
  for (const Disk& x : d) total_mass += disk_mass(x.r);
  sim.cell.mode[3] = Control::Stress;
  sim.cell.sigma_ext.yy = 1;
  sim.cell.mass = real(total_mass);
  sim.cell.rate.xx = real(-1e-3 * L);
  return sim;
}

// Host copy of a View1 or View2 as a flat vector (for exact comparisons).
template <class V>
std::vector<real> host(const V& v) {
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
  std::vector<real> out;
  for (size_t i = 0; i < v.extent(0); ++i) {
    if constexpr (V::rank == 2) out.insert(out.end(), {h(i, 0), h(i, 1)});
    else out.push_back(h(i));
  }
  return out;
}

// Every registered per-particle field (Particles::for_each_field) by name, as host values.
inline std::map<std::string, std::vector<double>> fields(const Particles& p) {
  std::map<std::string, std::vector<double>> out;
  p.for_each_field([&](const char* name, const auto& v) {
    auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    auto& o = out[name];
    for (size_t i = 0; i < v.extent(0); ++i) {
      if constexpr (std::decay_t<decltype(v)>::rank == 2) o.insert(o.end(), {double(h(i, 0)), double(h(i, 1))});
      else o.push_back(double(h(i)));
    }
  });
  return out;
}

}  // namespace test
}  // namespace dem
