// The results of a run for summary.json, from its rows and stage ends: the state at the
// end of every stage, the loading curve's peak and residual and the stress-control
// error of every stage driven at a rate.
#pragma once
#include "run_state.hpp"
#include "scene.hpp"
#include "summary.hpp"

namespace app {

SummaryFields result_fields(const Scene& scene, const protocol::RunState& run);

}  // namespace app
