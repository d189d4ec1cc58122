// The analysis results as JSON (merged into summary.json) and as CSV tables of
// RUN/analysis/ (band profile, orientation scan, candidate directions).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bonds.hpp"
#include "cracks.hpp"
#include "fabric.hpp"

namespace analysis {

// JSON values with objects in insertion order (nlohmann-json, Debian nlohmann-json3-dev):
// merging into summary.json keeps the order of its keys. NaN and infinities are written as null.
using Json = nlohmann::ordered_json;

// JSON text, two-space indented, with a final newline.
std::string dump_json(const Json& j);

// Reads the JSON object at path (an empty object where there is no file), sets each key of
// additions (replaced in place where present, appended otherwise; the other keys and values
// are left as they are) and writes it back through a temporary file (write_atomic).
// Throws std::runtime_error where the file does not parse or is not an object.
void merge_into_json_file(const std::string& path, const Json& additions);

Json bands_json(const BandResult& r, double mean_d, const CrackStats& cracks, bool cracks_from_bonds);
Json fabric_json(const Fabric& f);
Json sizes_json(const SizeStats& s);

// Profiles of every family: w, phi, count, mean, smooth, in_band, and the bonds and
// broken bonds per bin (where = reduced midpoints).
std::string profile_csv(const BandResult& r, const std::vector<Vec2>& broken_where, const std::vector<Vec2>& bond_where);
std::string scan_csv(const BandResult& r);
std::string candidates_csv(const BandResult& r);

}  // namespace analysis
