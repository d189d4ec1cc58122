// summary.json of a run: values by dotted path ("iso.e") plus the scene as parsed. No
// toml++ in this header (see scene.hpp).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "scene.hpp"

namespace app {

using SummaryValue = std::variant<int64_t, double, std::string>;
using SummaryFields = std::vector<std::pair<std::string, SummaryValue>>;

// The effective scene (every value the run uses, defaults included, only the keys that
// act) as TOML text: a scene that parses to the same stages.
std::string effective_scene_toml(const Scene& scene);

// JSON text (keys sorted at every level) of the fields, with the scene under "scene".
std::string summary_json(const SummaryFields& fields, const Scene& scene);

}  // namespace app
