#include "cracks.hpp"

#include <limits>

namespace analysis {

namespace {
double ratio(double a, double b) { return b > 0 ? a / b : std::numeric_limits<double>::quiet_NaN(); }
}  // namespace

double CrackStats::broken_fraction_inside() const { return ratio(broken_inside, broken); }
double CrackStats::enrichment() const { return ratio(broken_fraction_inside(), area_fraction); }
double CrackStats::broken_share_inside() const { return ratio(broken_inside, bonds_inside); }
double CrackStats::broken_share_outside() const { return ratio(broken - broken_inside, bonds - bonds_inside); }

CrackStats crack_stats(const BandResult& bands, const BrokenBonds& broken, const std::vector<Vec2>& bond_where) {
  CrackStats st;
  st.area_fraction = bands.area_fraction();
  st.broken = int(broken.where.size());
  for (const auto& s : broken.where) st.broken_inside += bands.inside(s);
  st.bonds = int(bond_where.size());
  for (const auto& s : bond_where) st.bonds_inside += bands.inside(s);
  return st;
}

std::vector<Vec2> bond_midpoints(const std::vector<Bond>& bonds, const Snapshot& sn) {
  std::vector<Vec2> out;
  out.reserve(bonds.size());
  for (const auto& b : bonds)
    out.push_back(wrap01(0.5 * (sn.p[size_t(b.i)].su() + sn.p[size_t(b.j)].su() + b.k.cast<double>())));
  return out;
}

std::vector<Vec2> contact_midpoints(const Snapshot& sn) {
  std::vector<Vec2> out;
  out.reserve(sn.c.size());
  const Mat2 hi = sn.h.inverse();
  for (const auto& c : sn.c) out.push_back(wrap01(Vec2(hi * (c.xi + 0.5 * c.l))));
  return out;
}

}  // namespace analysis
