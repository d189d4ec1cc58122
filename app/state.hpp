// Snapshots of a run (state/<label>/): particles.csv, contacts.csv and meta.toml. They
// hold enough to restart a stage and to draw every figure. Written to a temporary
// folder and renamed into place.
#pragma once
#include <string>
#include <vector>

#include "run_state.hpp"
#include "simulation.hpp"

namespace app {

using protocol::RunFrame;

void write_state(const std::string& dir, const std::string& label, const dem::Simulation& sim,
                 const RunFrame& frame);
// Loads a snapshot into sim (particles, cell, history) and frame. Throws on any mismatch.
// True when the state records the contact model that wrote it (then set in sim): a run
// from it continues its dynamics where the first stage keeps that model.
bool read_state(const std::string& dir, dem::Simulation& sim, RunFrame& frame);

}  // namespace app
