#include "bonds.hpp"

#include <cmath>
#include <limits>
#include <unordered_set>

namespace analysis {

namespace {
long long key(int i, int j, int n) { return i < j ? (long long)i * n + j : (long long)j * n + i; }
}  // namespace

std::vector<Bond> bonds_of(const Snapshot& iso) {
  const Config ref = reference_config(iso);
  std::vector<Bond> out;
  for (const auto& c : iso.c) {
    if (!c.cohesive) continue;
    const int i = std::min(c.i, c.j), j = std::max(c.i, c.j);
    out.push_back({i, j, pair_shift(ref, i, j)});
  }
  return out;
}

std::vector<double> BrokenBonds::broken_share() const {
  std::vector<double> f(per_particle_bonds.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t g = 0; g < f.size(); ++g)
    if (per_particle_bonds[g] > 0) f[g] = double(per_particle_broken[g]) / per_particle_bonds[g];
  return f;
}

BrokenBonds broken_bonds(const std::vector<Bond>& bonds, const Snapshot& sn) {
  const int n = sn.n();
  std::unordered_set<long long> coh;
  coh.reserve(sn.c.size() * 2);
  for (const auto& c : sn.c)
    if (c.cohesive) coh.insert(key(c.i, c.j, n));
  BrokenBonds out;
  out.bonds = int(bonds.size());
  out.per_particle_bonds.assign(size_t(n), 0);
  out.per_particle_broken.assign(size_t(n), 0);
  for (const auto& b : bonds) {
    ++out.per_particle_bonds[size_t(b.i)];
    ++out.per_particle_bonds[size_t(b.j)];
    if (coh.count(key(b.i, b.j, n))) continue;
    ++out.per_particle_broken[size_t(b.i)];
    ++out.per_particle_broken[size_t(b.j)];
    const Vec2 si = sn.p[size_t(b.i)].su(), sj = sn.p[size_t(b.j)].su() + b.k.cast<double>();
    out.where.push_back(wrap01(0.5 * (si + sj)));
    out.i.push_back(b.i);
    out.j.push_back(b.j);
  }
  return out;
}

BrokenBonds broken_from_contacts(const Snapshot& sn) {
  const int n = sn.n();
  BrokenBonds out;
  out.from_bonds = false;
  out.per_particle_bonds.assign(size_t(n), 0);
  out.per_particle_broken.assign(size_t(n), 0);
  const Mat2 hi = sn.h.inverse();
  for (const auto& c : sn.c) {
    ++out.per_particle_bonds[size_t(c.i)];
    ++out.per_particle_bonds[size_t(c.j)];
    if (c.cohesive) continue;
    ++out.per_particle_broken[size_t(c.i)];
    ++out.per_particle_broken[size_t(c.j)];
    out.where.push_back(wrap01(Vec2(hi * (c.xi + 0.5 * c.l))));
    out.i.push_back(c.i);
    out.j.push_back(c.j);
  }
  return out;
}

}  // namespace analysis
