// A flow-solver case file (`beamride cfd CASE.json`, docs/cfd.md), validated against
// studies/cfd/cfd_case.schema.json and turned into core structs.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/cfd/body_of_revolution.hpp"
#include "core/cfd/boundary.hpp"
#include "core/cfd/solver.hpp"

namespace beamride::studies {

struct CfdState1D {
  double rho, u, p;
};

struct CfdCase {
  enum class Kind { shock_tube, sedov, blast_body } kind;
  std::string name;  // "shock_tube", "sedov", "blast_body"
  cfd::SolverOptions options;
  std::optional<double> t_end;
  std::optional<long> steps;
  long max_steps = 10'000'000;
  bool vtk = true;
  long vtk_every = 0;
  // grid (shock_tube: cells along `axis`, one cell across)
  std::array<int, 3> cells{1, 1, 1};
  std::array<std::array<double, 2>, 3> box{{{0, 1}, {0, 1}, {0, 1}}};
  cfd::Boundaries boundaries = cfd::Boundaries::all(cfd::BoundaryKind::outflow);
  // shock_tube
  int axis = 0;
  double x0 = 0.5;
  CfdState1D left{1, 0, 1}, right{0.125, 0, 0.1};
  // sedov and blast_body
  double energy_J = 0.0, rho = 1.0, p_ambient = 1.0;
  cfd::Vec3 velocity{0, 0, 0};
  cfd::Vec3 center{0, 0, 0};  // blast centre
  double source_radius_m = 0.0;
  cfd::Vec3 source_direction{0, 0, 0};
  double internal_fraction = 1.0;
  // blast_body
  std::optional<cfd::BodyOfRevolution> body;
  cfd::Vec3 body_center{0, 0, 0};
  cfd::Vec3 moment_point{0, 0, 0};
  int surface_segments = 96;
  long force_every = 1;
};

// Reads, validates (InputError naming the JSON path) and converts a case file.
CfdCase load_cfd_case(const std::string& path);
// The same from a parsed document; `source` names it in errors.
CfdCase parse_cfd_case(const nlohmann::json& doc, const std::string& source);

}  // namespace beamride::studies
