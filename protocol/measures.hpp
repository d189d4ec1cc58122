// Quantities that timeseries.csv and summary.json report, as functions of a state or of
// the loading curve, apart from the run loop so that tests check them on constructed
// input.
#pragma once
#include <vector>

#include "particles.hpp"
#include "run_state.hpp"
#include "stage.hpp"

namespace protocol {

// Sums in a fixed order: the cell's mass is set from the total mass, so the dynamics
// must not depend on how the threads split the sum.
double total_mass(const dem::Particles& p);
// Sum of pi r^2: overlaps counted in both disks (SPEC.md: e = (A - A_s) / A_s).
double solid_area(const dem::Particles& p);
inline double void_ratio(double cell_area, double solid) { return cell_area / solid - 1; }

// The loading curve of a stage driven at a rate: x its own driven strain (from the stage
// start) times the direction it runs, so x grows; y the stress that resists the loading
// (q for xx, -q for yy, s12 for xy) times the same direction, so y is positive while
// the sample resists. load_sign(st) * y is the stress as the rows report it.
struct CurvePoint {
  double eps11, q;  // x and y
};
double load_sign(const Stage& st);
// The point of row r in a stage that started at the run-frame strains `start` (x, y, gamma).
CurvePoint load_point(const Stage& st, const Row& r, const double* start);
struct CurveMeasures {
  double peak_q = 0, peak_eps11 = 0;  // the first largest q
  double residual_q = 0;              // mean q over the last quarter of the strain range
  double onset_eps11 = 0;             // start of the residual state (see measures.cpp)
};
// The loading curve in the order it was recorded (x increasing); empty: all zero.
CurveMeasures curve_measures(const std::vector<CurvePoint>& curve);

}  // namespace protocol
