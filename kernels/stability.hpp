// Linear stability of the integrators on one damped contact mode,
// x'' = -omega^2 x - 2 zeta omega x', with the force evaluated where each scheme
// evaluates it (Gear: at the predicted state; velocity Verlet: at the half-step
// velocity). Host-side numerics, used to check a time step before a run.
#pragma once
#include "integrator.hpp"

namespace dem {

// Growth factor per step of the scheme's one-step map at h = omega dt (power iteration).
double linear_growth(Integrator scheme, double h, double zeta);
// The largest omega dt with growth factor <= 1 (undamped: Verlet 2, Gear sqrt 2).
double stable_omega_dt(Integrator scheme, double zeta);

}  // namespace dem
