// The analysis results as JSON (merged into summary.json) and as CSV tables of
// RUN/analysis/ (band profile, orientation scan, candidate directions).
#pragma once

#include <string>
#include <vector>

#include "bonds.hpp"
#include "cracks.hpp"
#include "fabric.hpp"
#include "json.hpp"

namespace analysis {

Json bands_json(const BandResult& r, double mean_d, const CrackStats& cracks, bool cracks_from_bonds);
Json fabric_json(const Fabric& f);
Json sizes_json(const SizeStats& s);

// Profiles of every family: w, phi, count, mean, smooth, in_band, and the bonds and
// broken bonds per bin (where = reduced midpoints).
std::string profile_csv(const BandResult& r, const std::vector<Vec2>& broken_where, const std::vector<Vec2>& bond_where);
std::string scan_csv(const BandResult& r);
std::string candidates_csv(const BandResult& r);

}  // namespace analysis
