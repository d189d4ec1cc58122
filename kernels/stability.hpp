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

// The largest dt_fraction (dt / tc, tc = pi sqrt(m_eff / kn)) at which a head-on impact
// of two equal disks rebounds within 2 % of the linear spring-dashpot's restitution
// exp(-pi zeta / sqrt(1 - zeta^2)), wherever its start falls within a step. Measured
// through the app (docs/accuracy.md, perf/accuracy/restitution.py: 64 phases, the
// envelope of a 2 % scan) as steps per tc, with a margin (Gear 1.2, Verlet 1.1), linear
// in zeta between the table's rows and clamped beyond them. The damper's jump at the
// contact's start and end makes the error first order in dt, so the limit falls as 1 / zeta.
double restitution_dt_fraction(Integrator scheme, double zeta);

}  // namespace dem
