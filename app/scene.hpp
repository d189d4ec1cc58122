// A biaxial scene: every parameter of the protocol, read from TOML and validated.
// Quantities are in the units the scene sets: length <d> ([sample] mean_diameter),
// density rho ([sample] density), stress sigma0 ([compress] sigma0); times in
// t* = <d> sqrt(rho / sigma0), speeds in <d> / t*. All three default to 1 (SPEC.md).
#pragma once
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace app {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The parsed file, opaque here (scene_doc.hpp has it) so that the files including this
// header need no toml++: a CUDA build compiles those with nvcc, which cannot read toml++.
struct SceneDoc;

struct Scene {
  std::string file;
  std::string text;  // the file as read (kept in checkpoints)
  std::shared_ptr<const SceneDoc> doc;  // echoed into summary.json
  // Line of a key ("numerics.dt_fraction") in the file, 0 if it is not there.
  int line_of(const std::string& dotted_key) const;

  // [sample]
  int n = 2500;
  double r_ratio = 5.0 / 3.0;   // r_max / r_min, radii uniform in [r_min, r_max], <d> = 1
  long seed = 1;
  double grid_spacing = 1.1;    // grid pitch in units of the largest diameter
  double mean_diameter = 1;     // <d>, the unit of length
  double density = 1;           // rho, 2D density (mass per unit area)

  // [contact]
  double kappa = 1000;          // kn / (sigma0 <d>)
  double kn_over_kt = 1;
  double zeta = 0.1;            // viscous normal damping ratio (compression and loading)

  // [numerics]
  std::string integrator = "gear";
  double dt_fraction = 0.1;     // dt = fraction * pi sqrt(m_eff,min / kn)
  double skin = 0.1;            // Verlet skin in <d>
  int sort_every = 20;          // re-sort particles every k-th neighbour rebuild (0: never)
  bool check_stability = true;  // refuse a dt beyond the single-contact stability limit

  // [shake]
  bool shake = true;
  double shake_velocity = 1.0;  // rms speed of the random velocity field
  double shake_time = 20;

  // [compress]
  bool compress = true;
  double sigma0 = 1;            // confining stress (the unit)
  double cell_mass = 1;         // m_h in units of the total particle mass
  double cell_damping = 0.1;      // ratio to critical for the cell mode (see docs/scene.md)
  double max_strain_rate = 1e-2;    // cap on |hdot/h| while compressing a loose sample
  double stress_tolerance = 1e-3;   // |Sigma_kk / sigma0 - 1| below this
  double ke_ratio = 1e-5;           // kinetic / elastic energy below this
  double unbalanced = 1e-3;         // mean resultant / mean contact force below this
  double max_time = 5000;

  // [biaxial]
  bool biaxial = true;
  double inertial_number = 1e-4;
  double final_strain = 0.08;
  double mu = 0.5;
  double cohesion = 1;          // F0 in <d> sigma0
  bool reequilibrate = true;    // settle at sigma0 with cohesion on before straining
  double biaxial_cell_mass = 0.002;  // m_h during loading, in units of the total particle mass
  double biaxial_cell_damping = 0;  // cell damping during loading (its lag adds to the stress error)
  std::vector<double> snapshots{0.01, 0.02, 0.03, 0.04, 0.06, 0.08};
  double output_strain = 5e-4;  // one timeseries row per this much axial strain

  // [start]
  std::string from_state;       // a state/ snapshot folder: skip preparation

  // The time unit t* = <d> sqrt(rho / sigma0) and the strain rate of an inertial number
  // I = epsdot t* (SPEC.md). Exact powers of two in <d>, rho, sigma0 scale every
  // dimensional quantity exactly, so a run's dimensionless output is bit-identical.
  double time_unit() const { return mean_diameter * std::sqrt(density / sigma0); }
  double strain_rate(double inertial) const { return inertial / time_unit(); }

  // [output]
  double progress_seconds = 10; // log period when stderr is not a terminal
  double checkpoint_minutes = 10;  // wall-clock period of checkpoints (0: none by time)
  long checkpoint_steps = 0;       // step period of checkpoints (0: none by steps)
};

// Reads and validates a scene; throws SceneError naming file, line and key.
Scene load_scene(const std::string& path);
// The same for scene text; `path` names it in messages and anchors relative paths.
Scene parse_scene(const std::string& text, const std::string& path);

}  // namespace app
