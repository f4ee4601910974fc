// A `datamap` study (docs/datamap.md, "The cfd builder"): the nodes of a CFD impulse data-map as runs
// of the study runner. Its parameters are a single_pulse case without the placement (offsets, tilt,
// mode, symmetry plane) plus the map's `axes`, the `symmetry` used to spare nodes and the map's
// `outside`. Each distinct placement the symmetry leaves (core/impulse/node_symmetry.hpp) is one run,
// whose params are exactly a single_pulse case at that placement in 3-D: the same params in a
// single_pulse study give the same pulse. The axes are not in a node's params, so a map extended
// by more nodes keeps the nodes it has (same run keys: resume computes only the new ones).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "core/impulse/node_symmetry.hpp"

namespace beamride::studies {

// The study parameters that are the map's, not a node's.
inline const char* const kMapOnlyParams[] = {"axes", "symmetry", "outside"};
// single_pulse parameters a datamap study does not take: each node sets them.
inline const char* const kNodeParams[] = {"offset_y_m", "offset_z_m", "tilt_deg", "mode", "symmetry_plane"};
inline constexpr int kDefaultHistoryEvery = 20;

// The map's own parameters of datamap.schema.json and the two single_pulse fields that decide the
// mirrors, each default the schema's; the rest of a run's parameters are its nodes' pulse case.
struct MapParams {
  std::vector<double> y_m, z_m, tilt_deg;  // the axes, as written
  std::string symmetry = "exact", outside = "beam_lost";
  bool spin_coupling = false, viscous = false;
  static MapParams from_json(const nlohmann::json& params);
};

struct MapStudy {
  impulse::Axes axes;            // tilt in rad
  std::vector<double> tilt_deg;  // as written in the study
  impulse::NodeSymmetry symmetry = impulse::NodeSymmetry::exact;
  impulse::Outside outside = impulse::Outside::beam_lost;
  bool mirrors = true;  // false with spin_coupling: the mirrors reverse the spin
  impulse::NodePlan plan;
  std::vector<nlohmann::json> node_params;  // one per plan.computed
};

// From a datamap run's parameters (valid against the kind's schema); InputError (source) for axes
// that are not strictly increasing.
MapStudy map_study_from_params(const nlohmann::json& params, const std::string& source);
// The number of nodes map_study_from_params computes (its node_params' size), without building them.
std::size_t map_study_node_count(const nlohmann::json& params, const std::string& source);

// The map's parameters for one variant of a study definition ("" when it has none): the top-level
// kind parameters, then the variant's fields (the study expansion's rule, studies/files/study.hpp).
nlohmann::json map_params_of_variant(const nlohmann::json& definition, const std::string& variant);

// The kind's schema: single_pulse.schema.json without kNodeParams, with datamap.schema.json's.
const nlohmann::json& datamap_schema();

}  // namespace beamride::studies
