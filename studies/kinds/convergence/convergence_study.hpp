// The parameters of a convergence study (convergence.schema.json) and the checks the kind and the
// `convergence` command share (docs/convergence.md).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "db/quantities.hpp"

namespace beamride::studies {

struct ConvergenceParams {
  std::string base_kind;
  nlohmann::json base_case = nlohmann::json::object();   // "case"
  nlohmann::json resolutions = nlohmann::json::array();  // preset names or cells per radius
  std::vector<double> lattice_shifts = {0.0};
  std::vector<std::string> quantities;
  static ConvergenceParams from_json(const nlohmann::json& params);
};

// The numeric metrics a kind declares, its {a|b} patterns spelled out (for "did you mean").
std::vector<std::string> declared_number_names(const db::Quantities& q);
// The resolutions as cells per radius; throws InputError (source) at /resolutions/k when they do not
// increase strictly.
std::vector<int> convergence_cells(const ConvergenceParams& p, const std::string& source);
// Throws InputError (source) at /quantities/k for a name the base kind does not declare as a number,
// with the nearest declared names.
void check_convergence_quantities(const ConvergenceParams& p, const std::string& source);

}  // namespace beamride::studies
