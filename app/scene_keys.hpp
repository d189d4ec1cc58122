// The keys of a scene, by table: the one list that the parser's key check and the test
// of docs/scene.md's key tables use (a key added here must be parsed and documented).
#pragma once
#include <map>
#include <set>
#include <string>

namespace app {

// Table name -> its keys. "stage": every stage's keys; "shake" and "model", "cell": the
// keys of one kind of stage; "until", "equilibrium", "stage_output" the sub-tables.
inline const std::map<std::string, std::set<std::string>>& scene_keys() {
  static const std::map<std::string, std::set<std::string>> keys{
      {"units", {"sigma0", "mean_diameter", "density"}},
      {"sample", {"n", "seed", "sizes", "placement", "r_ratio", "size_ratio", "large_fraction", "sigma_ln", "max_ratio",
                  "table", "table_by", "grid_spacing", "solid_fraction", "state"}},
      {"contact", {"kappa", "kn_over_kt"}},
      {"numerics", {"integrator", "dt_fraction", "skin", "sort_every", "check_stability", "ranks"}},
      {"output", {"progress_seconds", "checkpoint_minutes", "checkpoint_steps"}},
      {"stage", {"name", "kind", "set_reference", "until", "output"}},
      {"shake", {"velocity"}},
      {"model", {"mu", "zeta", "cohesion", "rotation", "bonds"}},
      {"cell", {"xx", "yy", "xy", "cell_mass", "cell_damping", "max_strain_rate"}},
      {"until", {"eps11", "eps22", "gamma", "time", "steps", "equilibrium", "sin_phi", "tau_over_sigma", "check_every"}},
      {"equilibrium", {"stress_tolerance", "ke_ratio", "unbalanced"}},
      {"stage_output", {"rows", "every_steps", "every", "snapshots", "start_state", "end_state", "peak_state"}},
  };
  return keys;
}

// The keys of several tables together.
inline std::set<std::string> keys_of(std::initializer_list<const char*> tables) {
  std::set<std::string> all;
  for (const char* t : tables) all.merge(std::set<std::string>(scene_keys().at(t)));
  return all;
}

}  // namespace app
