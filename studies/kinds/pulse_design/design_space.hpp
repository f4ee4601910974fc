// The design space of a pulse_design study (pulse_design.schema.json; docs/pulse_design.md): the
// reference pulse case, the design variables that override it, and the objective and constraints
// made of the pulse's results. Pure JSON in and out, so that a design point is a single_pulse case
// (`beamride pulse` reruns it) and its cache inputs are the case itself.
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

#include "optimizers/optimizer.hpp"

namespace beamride::studies {

struct DesignVariable {
  std::string name;
  double lower = 0, upper = 0;
};

struct DesignConstraint {
  std::string quantity;
  bool absolute = false;
  bool lower_bound = true;  // q >= bound (else q <= bound)
  double bound = 0;         // resolved against the reference
  double scale = 1;         // |bound|, or |q(reference)| or 1 when the bound is 0
};

// Objective and constraints of one evaluated point.
struct DesignValues {
  double objective = 0;             // f = ±q/s (minimised)
  double quantity = 0;              // q itself
  std::vector<double> constraints;  // g_j <= 0 feasible
  double violation = 0;             // max(0, g_j)
};

class DesignSpace {
 public:
  // Checks what the schema cannot: bounds in order, known quantities, each constraint with exactly
  // one bound, no variable twice. Throws InputError (source) with the JSON path.
  DesignSpace(const nlohmann::json& params, const std::string& source);

  const std::vector<DesignVariable>& variables() const { return variables_; }
  std::size_t dimension() const { return variables_.size(); }
  opt::Vector lower() const;
  opt::Vector upper() const;

  // The pulse case of design x: the reference case with the variables applied and the geometry
  // written out in full (every length of the vehicle file's section, with the case's overrides).
  nlohmann::json case_at(const opt::Vector& x) const;
  // The variables' values of the reference case (not clamped to the bounds); the pulse energy's
  // default (the file's E scaled to the mass) is resolved by the caller: reference_energy_J.
  opt::Vector reference_point(double reference_energy_J) const;

  // Resolves the objective's scale and the constraints' bounds from the reference's results.
  void set_reference(const std::map<std::string, double>& reference_values);
  DesignValues values(const std::map<std::string, double>& results) const;
  const std::vector<DesignConstraint>& constraints() const { return constraints_; }
  const std::string& objective_quantity() const { return objective_quantity_; }
  bool maximize() const { return maximize_; }

  // The numeric results of a pulse that objectives and constraints may name.
  static const std::vector<std::string>& quantities();

 private:
  nlohmann::json reference_case_;
  nlohmann::json file_geometry_;  // the vehicle file's geometry section, complete
  std::vector<DesignVariable> variables_;
  std::string objective_quantity_;
  bool maximize_ = false, objective_absolute_ = false;
  double objective_scale_ = 0;  // 0: |q(reference)|
  nlohmann::json constraint_specs_;
  std::vector<DesignConstraint> constraints_;
};

// Extra checks of a design's geometry that the lightcraft's own validation leaves out: the focal
// ring (station 0, where the blast is) must lie between the shroud's aft and fore faces, or the
// shroud misses the blast. Empty when fine, else the reason.
std::string design_geometry_problem(const nlohmann::json& geometry);

}  // namespace beamride::studies
