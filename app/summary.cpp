#include "summary.hpp"

#include <sstream>

#include "build_info.hpp"
#include "scene_doc.hpp"

namespace app {

namespace {

using protocol::Axis;

toml::array array_of(const std::vector<double>& v) {
  toml::array a;
  for (double x : v) a.push_back(x);
  return a;
}

void put_axis(toml::table& t, const char* key, const Axis& a) {
  if (a.mode == Axis::Mode::Fixed) t.insert(key, "fixed");
  else t.insert(key, toml::table{{a.mode == Axis::Mode::Stress ? "stress" : a.inertial ? "inertial" : "rate", a.value}});
}

}  // namespace

// Every value the run used, defaults included, in the scene's structure.
toml::table effective_scene(const Scene& sc) {
  const auto& s = sc.sample;
  const auto& d = s.sizes;
  toml::table sample{{"seed", int64_t(s.seed)}, {"sizes", sc.sizes}};
  if (sc.from_state.empty()) sample.insert("n", s.n);
  if (sc.sizes == "uniform" || sc.sizes == "uniform_area") sample.insert("r_ratio", d.r_ratio);
  if (sc.sizes == "bidisperse") { sample.insert("size_ratio", d.size_ratio); sample.insert("large_fraction", d.large_fraction); }
  if (sc.sizes == "lognormal") { sample.insert("sigma_ln", d.sigma_ln); sample.insert("max_ratio", d.max_ratio); }
  if (sc.sizes == "table") { sample.insert("table", sc.table); sample.insert("table_by", sc.table_by); }
  if (!sc.from_state.empty()) { sample.insert("placement", "state"); sample.insert("state", sc.from_state); }
  else if (s.placement == protocol::SampleSpec::Placement::Grid) { sample.insert("placement", "grid"); sample.insert("grid_spacing", s.grid_spacing); }
  else { sample.insert("placement", "random"); sample.insert("solid_fraction", s.solid_fraction); }
  toml::table numerics{{"integrator", sc.integrator}, {"dt_fraction", sc.dt_fraction}, {"skin", sc.skin},
                       {"sort_every", sc.sort_every}, {"check_stability", sc.check_stability}};
  if (sc.ranks[0]) numerics.insert("ranks", toml::array{sc.ranks[0], sc.ranks[1]});
  toml::table t{
      {"units", toml::table{{"sigma0", sc.units.sigma0}, {"mean_diameter", sc.units.mean_diameter}, {"density", sc.units.density}}},
      {"sample", sample},
      {"contact", toml::table{{"kappa", sc.kappa}, {"kn_over_kt", sc.kn_over_kt}}},
      {"numerics", numerics},
      {"output", toml::table{{"progress_seconds", sc.progress_seconds}, {"checkpoint_minutes", sc.checkpoint_minutes},
                             {"checkpoint_steps", int64_t(sc.checkpoint_steps)}}}};
  toml::array stages;
  for (const auto& st : sc.stages) {
    const auto& u = st.until;
    // Only the keys that act in this stage: the parser refuses the others.
    toml::table until;
    if (u.eps11) until.insert("eps11", *u.eps11);
    if (u.eps22) until.insert("eps22", *u.eps22);
    if (u.gamma) until.insert("gamma", *u.gamma);
    if (u.time) until.insert("time", *u.time);
    if (u.steps) until.insert("steps", int64_t(*u.steps));
    if (u.sin_phi) until.insert("sin_phi", *u.sin_phi);
    if (u.tau_over_sigma) until.insert("tau_over_sigma", *u.tau_over_sigma);
    if (u.equilibrium)
      until.insert("equilibrium", toml::table{{"stress_tolerance", u.stress_tolerance}, {"ke_ratio", u.ke_ratio},
                                              {"unbalanced", u.unbalanced}});
    if (st.measured_end()) until.insert("check_every", int64_t(u.check_every));
    const auto& o = st.out;
    toml::table out;
    if (o.rows) out.insert("rows", int64_t(o.rows));
    if (o.every_steps) out.insert("every_steps", int64_t(o.every_steps));
    if (o.every > 0) out.insert("every", o.every);
    if (!o.snapshots.empty()) out.insert("snapshots", array_of(o.snapshots));
    for (auto&& [k, v] : {std::pair{"start_state", &o.start_state}, {"end_state", &o.end_state}, {"peak_state", &o.peak_state}})
      if (!v->empty()) out.insert(k, *v);
    toml::table stage{{"name", st.name}, {"until", until}, {"output", out}, {"set_reference", st.set_reference}};
    if (st.kind == protocol::Kind::Shake) {
      stage.insert("kind", "shake");
      stage.insert("velocity", st.velocity);
    } else {
      stage.insert("kind", "cell");
      const char* bonds = st.bonds == protocol::Bonds::All ? "all" : st.bonds == protocol::Bonds::None ? "none" : "keep";
      for (auto&& [k, v] : toml::table{{"mu", st.mu}, {"zeta", st.zeta}, {"rotation", st.rotation}, {"bonds", bonds}})
        stage.insert(k, v);
      if (st.cohesion > 0) stage.insert("cohesion", st.cohesion);
      if (st.stress_controlled())
        for (auto&& [k, v] : toml::table{{"cell_mass", st.cell_mass}, {"cell_damping", st.cell_damping},
                                         {"max_strain_rate", st.max_strain_rate}})
          stage.insert(k, v);
      put_axis(stage, "xx", st.xx);
      put_axis(stage, "yy", st.yy);
      put_axis(stage, "xy", st.xy);
    }
    stages.push_back(std::move(stage));
  }
  t.insert("stage", std::move(stages));
  return t;
}

std::string effective_scene_toml(const Scene& scene) {
  std::ostringstream os;
  os << effective_scene(scene) << "\n";
  return os.str();
}

std::string summary_json(const SummaryFields& fields, const Scene& scene) {
  toml::table sum;
  for (const auto& field : fields) {
    const std::string& path = field.first;  // not a structured binding: clang 14 cannot capture one
    toml::table* t = &sum;
    size_t a = 0;
    for (size_t dot; (dot = path.find('.', a)) != std::string::npos; a = dot + 1) {
      const std::string key = path.substr(a, dot - a);
      if (!t->contains(key)) t->insert(key, toml::table{});
      t = (*t)[key].as_table();
    }
    std::visit([&](const auto& v) { t->insert_or_assign(path.substr(a), v); }, field.second);
  }
  sum.insert("scene", effective_scene(scene));
  sum.insert("version", DEM_VERSION);
  sum.insert("build", DEM_BUILD);
  std::ostringstream os;
  os << toml::json_formatter(sum) << "\n";
  return os.str();
}

}  // namespace app
