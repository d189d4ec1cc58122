#include "outputs.hpp"

#include <limits>

#include "tables.hpp"
#include "vtk.hpp"

namespace analysis {

namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();

std::vector<double> strain_column(const LocalStrain& ls, size_t n, int which) {
  std::vector<double> v(n, kNan);
  if (ls.eps.size() != n) return v;
  for (size_t g = 0; g < n; ++g) {
    if (!ls.valid[g]) continue;
    const StrainTensor& e = ls.eps[g];
    v[g] = which == 0 ? e.e11 : which == 1 ? e.e22 : which == 2 ? e.e12 : which == 3 ? e.q() : which == 4 ? e.v() : ls.d2min[g];
  }
  return v;
}

template <class T>
std::vector<double> as_double(const std::vector<T>& v) { return std::vector<double>(v.begin(), v.end()); }

}  // namespace

std::vector<int> contacts_per_particle(const Snapshot& sn) {
  std::vector<int> z(sn.p.size(), 0);
  for (const auto& c : sn.c) { ++z[size_t(c.i)]; ++z[size_t(c.j)]; }
  return z;
}

std::string particles_csv(const StateFields& st) {
  const Snapshot& sn = *st.sn;
  const size_t n = sn.p.size();
  std::vector<double> gid(n), r(n), x(n), y(n), dux(n), duy(n), nb(n);
  for (size_t g = 0; g < n; ++g) {
    gid[g] = double(g); r[g] = sn.p[g].r; x[g] = sn.p[g].x.x(); y[g] = sn.p[g].x.y();
    dux[g] = st.du[g].x(); duy[g] = st.du[g].y();
    nb[g] = st.strain.neighbours.empty() ? 0 : st.strain.neighbours[g];
  }
  CsvTable t("per particle, state " + sn.label + ": local strain since the start of biaxial loading "
             "(eps = I - sym(F), compression positive; eps_q = sqrt((e11-e22)^2/4 + e12^2)), "
             "eps_q_inc since the previous state, d2min non-affine residual, du fluctuation; docs/analysis.md");
  t.add("gid", gid, true).add("r", r).add("x", x).add("y", y).add("dux", dux).add("duy", duy)
      .add("e11", strain_column(st.strain, n, 0)).add("e22", strain_column(st.strain, n, 1))
      .add("e12", strain_column(st.strain, n, 2)).add("eps_q", strain_column(st.strain, n, 3))
      .add("eps_v", strain_column(st.strain, n, 4)).add("d2min", strain_column(st.strain, n, 5))
      .add("eps_q_inc", strain_column(st.strain_inc, n, 3)).add("neighbours", nb, true)
      .add("contacts", as_double(st.contacts), true)
      .add("bonds", as_double(st.broken.per_particle_bonds), true)
      .add("broken", as_double(st.broken.per_particle_broken), true)
      .add("in_band", as_double(st.in_band), true);
  return t.str();
}

std::string segments_csv(const Snapshot& sn, const std::vector<Segment>& seg) {
  const size_t m = seg.size();
  std::vector<double> xa(m), ya(m), xb(m), yb(m), fel(m), ft(m), coh(m), cp(m), i(m), j(m);
  for (size_t k = 0; k < m; ++k) {
    const Contact& c = sn.c[size_t(seg[k].contact)];
    xa[k] = seg[k].a.x(); ya[k] = seg[k].a.y(); xb[k] = seg[k].b.x(); yb[k] = seg[k].b.y();
    fel[k] = c.fel; ft[k] = c.ft; coh[k] = c.cohesive; cp[k] = seg[k].copy; i[k] = c.i; j[k] = c.j;
  }
  CsvTable t("force-chain segments, state " + sn.label + ": centre of i to centre of (the image of) j; "
             "copy = 1 for the second drawing of a contact across the periodic boundary");
  t.add("i", i, true).add("j", j, true).add("xa", xa).add("ya", ya).add("xb", xb).add("yb", yb)
      .add("fel", fel).add("ft", ft).add("cohesive", coh, true).add("copy", cp, true);
  return t.str();
}

std::string broken_csv(const StateFields& st) {
  const Snapshot& sn = *st.sn;
  const size_t m = st.broken.where.size();
  std::vector<double> i(m), j(m), x(m), y(m), in(m, 0);
  for (size_t k = 0; k < m; ++k) {
    const Vec2 r = sn.h * st.broken.where[k];
    i[k] = st.broken.i[k]; j[k] = st.broken.j[k]; x[k] = r.x(); y[k] = r.y();
    if (k < st.broken_in_band.size()) in[k] = st.broken_in_band[k];
  }
  CsvTable t(std::string("broken cohesive bonds, state ") + sn.label + " (" +
             (st.broken.from_bonds ? "bonds of the iso state no longer cohesive" : "touching non-cohesive contacts") +
             "): real midpoint in the cell");
  t.add("i", i, true).add("j", j, true).add("x", x).add("y", y).add("in_band", in, true);
  return t.str();
}

std::string particles_vtp(const StateFields& st) {
  const Snapshot& sn = *st.sn;
  const size_t n = sn.p.size();
  std::vector<Vec2> x(n), v(n);
  std::vector<double> gid(n), r(n), th(n), om(n);
  for (size_t g = 0; g < n; ++g) {
    x[g] = sn.p[g].x; v[g] = sn.p[g].v; gid[g] = double(g); r[g] = sn.p[g].r;
    th[g] = sn.p[g].theta; om[g] = sn.p[g].omega;
  }
  std::vector<VtkArray> a{
      VtkArray::scalar("gid", gid, true), VtkArray::scalar("radius", r), VtkArray::vector("velocity", v),
      VtkArray::vector("fluctuation", st.du), VtkArray::scalar("eps_q", strain_column(st.strain, n, 3)),
      VtkArray::scalar("eps_v", strain_column(st.strain, n, 4)), VtkArray::scalar("e11", strain_column(st.strain, n, 0)),
      VtkArray::scalar("e22", strain_column(st.strain, n, 1)), VtkArray::scalar("e12", strain_column(st.strain, n, 2)),
      VtkArray::scalar("d2min", strain_column(st.strain, n, 5)),
      VtkArray::scalar("eps_q_inc", strain_column(st.strain_inc, n, 3)),
      VtkArray::scalar("contacts", as_double(st.contacts), true),
      VtkArray::scalar("broken_bonds", as_double(st.broken.per_particle_broken), true),
      VtkArray::scalar("in_band", as_double(st.in_band), true), VtkArray::scalar("theta", th),
      VtkArray::scalar("omega", om)};
  return vtp_points(x, a);
}

std::string contacts_vtp(const Snapshot& sn, const std::vector<Segment>& seg) {
  const size_t m = seg.size();
  std::vector<double> fel(m), fn(m), ft(m), coh(m), cp(m), i(m), j(m);
  for (size_t k = 0; k < m; ++k) {
    const Contact& c = sn.c[size_t(seg[k].contact)];
    fel[k] = c.fel; fn[k] = c.fn; ft[k] = c.ft; coh[k] = c.cohesive; cp[k] = seg[k].copy; i[k] = c.i; j[k] = c.j;
  }
  return vtp_segments(seg, {VtkArray::scalar("f_el", fel), VtkArray::scalar("f_n", fn), VtkArray::scalar("f_t", ft),
                            VtkArray::scalar("cohesive", coh, true), VtkArray::scalar("copy", cp, true),
                            VtkArray::scalar("gid_i", i, true), VtkArray::scalar("gid_j", j, true)});
}

std::string cell_vtp(const Snapshot& sn) {
  return vtp_polygon({Vec2(0, 0), sn.h.col(0), Vec2(sn.h.col(0) + sn.h.col(1)), sn.h.col(1)});
}

}  // namespace analysis
