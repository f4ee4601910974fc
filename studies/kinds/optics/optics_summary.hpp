// The result of one optics case as JSON: `beamride optics CASE.json --format json` prints it and the
// Python module's beamride.optics returns it (docs/optics.md, docs/python.md).
#pragma once

#include <nlohmann/json.hpp>

#include "studies/kinds/optics/optics_case.hpp"

namespace beamride::studies {

// The case document as given ("case"), the energy balance, the blast source, the energy along the
// focal ring and, when the case asks for it, the ray-impulse increment.
nlohmann::json optics_summary(const nlohmann::json& case_document, const OpticsOutcome& out);

}  // namespace beamride::studies
