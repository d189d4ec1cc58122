#include "scene.hpp"

#include "scene_doc.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace app {

namespace {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& msg) const {
    std::ostringstream os;
    os << file_;
    if (n && n->source().begin.line) os << ":" << n->source().begin.line;
    os << ": " << key << ": " << msg;
    throw SceneError(os.str());
  }

  // Returns the section table (empty if absent); rejects keys not in `known`.
  const toml::table* section(const toml::table& root, const std::string& name, std::set<std::string> known) {
    const toml::node* n = root.get(name);
    if (!n) return nullptr;
    const toml::table* t = n->as_table();
    if (!t) fail(n, "[" + name + "]", "must be a table");
    for (auto&& [k, v] : *t)
      if (!known.count(std::string(k.str())))
        fail(&v, "[" + name + "] " + std::string(k.str()), "unknown key");
    return t;
  }

  void number(const toml::table* t, const std::string& sec, const char* key, double& out, double lo, double hi,
              bool lo_open = false) {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return;
    const std::string name = "[" + sec + "] " + key;
    if (auto v = n->value_exact<double>()) out = *v;
    else if (auto i = n->value_exact<int64_t>()) out = double(*i);
    else fail(n, name, std::string("expected a number, got ") + type_name(*n));
    if (!std::isfinite(out) || out < lo || out > hi || (lo_open && out == lo)) {
      std::ostringstream os;
      os << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], got " << out;
      fail(n, name, os.str());
    }
  }

  void integer(const toml::table* t, const std::string& sec, const char* key, long& out, long lo, long hi) {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return;
    const std::string name = "[" + sec + "] " + key;
    auto i = n->value_exact<int64_t>();
    if (!i) fail(n, name, std::string("expected an integer, got ") + type_name(*n));
    if (*i < lo || *i > hi)
      fail(n, name, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(*i));
    out = long(*i);
  }

  void boolean(const toml::table* t, const std::string& sec, const char* key, bool& out) {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return;
    auto b = n->value_exact<bool>();
    if (!b) fail(n, "[" + sec + "] " + key, std::string("expected true or false, got ") + type_name(*n));
    out = *b;
  }

  void string(const toml::table* t, const std::string& sec, const char* key, std::string& out,
              const std::set<std::string>& choices = {}) {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return;
    auto s = n->value_exact<std::string>();
    if (!s) fail(n, "[" + sec + "] " + key, std::string("expected a string, got ") + type_name(*n));
    if (!choices.empty() && !choices.count(*s)) {
      std::string list;
      for (auto& c : choices) list += (list.empty() ? "" : ", ") + c;
      fail(n, "[" + sec + "] " + key, "must be one of " + list + ", got \"" + *s + "\"");
    }
    out = *s;
  }

  void numbers(const toml::table* t, const std::string& sec, const char* key, std::vector<double>& out, double lo,
               double hi) {
    const toml::node* n = t ? t->get(key) : nullptr;
    if (!n) return;
    const std::string name = "[" + sec + "] " + key;
    const toml::array* a = n->as_array();
    if (!a) fail(n, name, std::string("expected an array of numbers, got ") + type_name(*n));
    out.clear();
    for (auto&& e : *a) {
      double x;
      if (auto v = e.value_exact<double>()) x = *v;
      else if (auto i = e.value_exact<int64_t>()) x = double(*i);
      else fail(&e, name, std::string("expected numbers, got ") + type_name(e));
      if (!(x >= lo && x <= hi)) fail(&e, name, "entries must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      out.push_back(x);
    }
  }

 private:
  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }
  std::string file_;
};

}  // namespace

Scene load_scene(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path);
}

Scene parse_scene(const std::string& text, const std::string& path) {
  Scene sc;
  sc.file = path;
  sc.text = text;
  auto doc = std::make_shared<SceneDoc>();
  try {
    doc->table = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ": syntax error: " << e.description();
    throw SceneError(os.str());
  }
  Reader rd(path);
  sc.doc = doc;
  const toml::table& root = doc->table;
  const std::set<std::string> sections{"sample", "contact", "numerics", "shake", "compress", "biaxial", "start", "output"};
  for (auto&& [k, v] : root)
    if (!sections.count(std::string(k.str()))) rd.fail(&v, std::string(k.str()), "unknown section or key");

  const double inf = HUGE_VAL;
  long n = sc.n, seed = sc.seed, sort_every = sc.sort_every;
  auto* s = rd.section(root, "sample", {"n", "r_ratio", "seed", "grid_spacing", "mean_diameter", "density"});
  rd.integer(s, "sample", "n", n, 2, 100000000);
  rd.number(s, "sample", "r_ratio", sc.r_ratio, 1, 100);
  rd.integer(s, "sample", "seed", seed, 0, 1L << 62);
  rd.number(s, "sample", "grid_spacing", sc.grid_spacing, 1, 100);
  rd.number(s, "sample", "mean_diameter", sc.mean_diameter, 1e-6, 1e6);
  rd.number(s, "sample", "density", sc.density, 1e-6, 1e6);

  auto* c = rd.section(root, "contact", {"kappa", "kn_over_kt", "zeta"});
  rd.number(c, "contact", "kappa", sc.kappa, 0, inf, true);
  rd.number(c, "contact", "kn_over_kt", sc.kn_over_kt, 0, inf, true);
  rd.number(c, "contact", "zeta", sc.zeta, 0, 0.99);

  auto* nm = rd.section(root, "numerics", {"integrator", "dt_fraction", "skin", "sort_every", "check_stability"});
  rd.string(nm, "numerics", "integrator", sc.integrator, {"gear", "verlet"});
  rd.number(nm, "numerics", "dt_fraction", sc.dt_fraction, 0, 1, true);
  rd.number(nm, "numerics", "skin", sc.skin, 0, 10, true);
  rd.integer(nm, "numerics", "sort_every", sort_every, 0, 1000000);
  rd.boolean(nm, "numerics", "check_stability", sc.check_stability);

  auto* sh = rd.section(root, "shake", {"enabled", "velocity", "time"});
  rd.boolean(sh, "shake", "enabled", sc.shake);
  rd.number(sh, "shake", "velocity", sc.shake_velocity, 0, inf);
  rd.number(sh, "shake", "time", sc.shake_time, 0, inf);

  auto* cp = rd.section(root, "compress", {"enabled", "sigma0", "cell_mass", "cell_damping", "stress_tolerance",
                                          "ke_ratio", "unbalanced", "max_time", "max_strain_rate"});
  rd.boolean(cp, "compress", "enabled", sc.compress);
  rd.number(cp, "compress", "sigma0", sc.sigma0, 0, inf, true);
  rd.number(cp, "compress", "cell_mass", sc.cell_mass, 0, inf, true);
  rd.number(cp, "compress", "cell_damping", sc.cell_damping, 0, 100);
  rd.number(cp, "compress", "stress_tolerance", sc.stress_tolerance, 0, 1, true);
  rd.number(cp, "compress", "ke_ratio", sc.ke_ratio, 0, 1, true);
  rd.number(cp, "compress", "unbalanced", sc.unbalanced, 0, 1, true);
  rd.number(cp, "compress", "max_time", sc.max_time, 0, inf, true);
  rd.number(cp, "compress", "max_strain_rate", sc.max_strain_rate, 0, 1, true);

  auto* bx = rd.section(root, "biaxial", {"enabled", "inertial_number", "final_strain", "mu", "cohesion",
                                         "reequilibrate", "snapshots", "output_strain", "cell_mass", "cell_damping"});
  rd.boolean(bx, "biaxial", "enabled", sc.biaxial);
  rd.number(bx, "biaxial", "inertial_number", sc.inertial_number, 0, 1, true);
  rd.number(bx, "biaxial", "final_strain", sc.final_strain, 0, 0.5, true);
  rd.number(bx, "biaxial", "mu", sc.mu, 0, 100);
  rd.number(bx, "biaxial", "cohesion", sc.cohesion, 0, 1e6);
  rd.boolean(bx, "biaxial", "reequilibrate", sc.reequilibrate);
  rd.number(bx, "biaxial", "cell_mass", sc.biaxial_cell_mass, 0, inf, true);
  rd.number(bx, "biaxial", "cell_damping", sc.biaxial_cell_damping, 0, 100);
  rd.numbers(bx, "biaxial", "snapshots", sc.snapshots, 0, 0.5);
  rd.number(bx, "biaxial", "output_strain", sc.output_strain, 0, 0.5, true);

  auto* st = rd.section(root, "start", {"from_state"});
  rd.string(st, "start", "from_state", sc.from_state);

  auto* out = rd.section(root, "output", {"progress_seconds", "checkpoint_minutes", "checkpoint_steps"});
  rd.number(out, "output", "progress_seconds", sc.progress_seconds, 0, inf, true);
  rd.number(out, "output", "checkpoint_minutes", sc.checkpoint_minutes, 0, inf);
  rd.integer(out, "output", "checkpoint_steps", sc.checkpoint_steps, 0, 1L << 62);

  sc.n = int(n); sc.seed = seed; sc.sort_every = int(sort_every);
  if (!sc.from_state.empty()) {
    // Relative to the scene file's folder.
    if (sc.from_state[0] != '/') {
      const auto slash = path.find_last_of('/');
      if (slash != std::string::npos) sc.from_state = path.substr(0, slash + 1) + sc.from_state;
    }
  }
  return sc;
}

int Scene::line_of(const std::string& dotted_key) const {
  const toml::node* node = doc ? doc->table.at_path(dotted_key).node() : nullptr;
  return node ? int(node->source().begin.line) : 0;
}

}  // namespace app
