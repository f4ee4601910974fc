// A flow-solver case file (`beamride cfd CASE.json`, docs/cfd.md), validated against
// studies/cfd/cfd_case.schema.json and turned into core structs.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/cfd/amr/amr_solver.hpp"
#include "core/cfd/body_of_revolution.hpp"
#include "core/cfd/boundary.hpp"
#include "core/cfd/solver.hpp"
#include "core/cfd/steady.hpp"
#include "studies/files/input_error.hpp"

namespace beamride::studies {

struct CfdState1D {
  double rho, u, p;
};

struct CfdCase {
  enum class Kind { shock_tube, sedov, blast_body, supersonic_vortex, bow_shock, wedge } kind;
  std::string name;  // "shock_tube", "sedov", "blast_body", "supersonic_vortex", "bow_shock", "wedge"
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
  // sedov: adaptive refinement (docs/cfd.md, "Adaptive refinement"); `cells` are then the finest
  // level's cells over the box. refinement_fill: the box's fraction at max_level the memory estimate
  // assumes.
  std::optional<cfd::AmrOptions> refinement;
  double refinement_fill = 0.25;
  double source_radius_m = 0.0;
  cfd::Vec3 source_direction{0, 0, 0};
  double internal_fraction = 1.0;
  // blast_body
  std::optional<cfd::BodyOfRevolution> body;
  cfd::Vec3 body_center{0, 0, 0};
  cfd::Vec3 moment_point{0, 0, 0};
  int surface_segments = 96;
  long force_every = 1;
  // The wall verification cases (supersonic_vortex, bow_shock, wedge; docs/cfd.md, "Wall verification
  // cases"): marched to a steady state; `walls` names the immersed walls' model (wall_models()).
  bool is_steady() const {
    return kind == Kind::supersonic_vortex || kind == Kind::bow_shock || kind == Kind::wedge;
  }
  // The field that sets the block's size: "/cells", or the wall case's resolution field.
  std::string cells_field() const {
    return refinement                        ? "/refinement"
           : kind == Kind::supersonic_vortex ? "/cells_across"
           : kind == Kind::bow_shock         ? "/cells_per_radius"
           : kind == Kind::wedge             ? "/cells_per_length"
                                             : "/cells";
  }
  cfd::SteadyOptions steady;
  std::string walls = "staircase";
  int resolution = 0;  // cells across the vortex's gap, per body radius, per ramp length
  double mach = 3.0;   // free stream (bow_shock, wedge)
  // supersonic_vortex (rho and p of the inner arc)
  double r_inner = 1.0, r_outer = 1.384, mach_inner = 2.25;
  // bow_shock: a 2-D cylinder or an axisymmetric sphere of radius_m centred at the origin; the shock is
  // where the pressure first exceeds p_inf + shock_threshold (p_2 - p_inf), p_2 behind a normal shock
  enum class BowBody { cylinder, sphere } bow_body = BowBody::cylinder;
  double radius_m = 1.0;
  double shock_threshold = 0.5;
  // wedge: a ramp of wedge_angle_deg from x = 0 to x = 1 m
  double wedge_angle_deg = 30.0;
  // supersonic_vortex and wedge: the walls as the sides of a curvilinear block instead of immersed solids
  bool body_fitted = false;
};

// The immersed walls' models a case's `walls` may name. Adding one (the cut cells of core/cfd) is
// one entry of this table in studies/cfd/cfd_case.cpp: its name and how it puts the solid into the
// solver.
struct WallModel {
  const char* name;
  void (*apply)(cfd::Solver& solver, const cfd::SolidShape& solid);
};
const std::vector<WallModel>& wall_models();
const WallModel* find_wall_model(const std::string& name);

// Reads, validates (InputError naming the JSON path) and converts a case file.
// A `refinement` object's levels and tags (max_level, min_level, patch, threshold, coarsen_fraction,
// regrid_every, with their defaults) into a; each bad value an issue at /refinement/<field>. The cfd
// case's and the pulse case's refinement both read them here.
void refinement_levels(const nlohmann::json& refinement, cfd::AmrOptions& a, std::vector<InputIssue>& issues);
// The `refinement` object's `far_field` (the far-field level cap, docs/cfd.md, "Adaptive refinement"):
// {distance_key: D, "levels": K} into a.far_distance = D * unit_m (m) and a.far_levels (default: every
// level down to min_level); each bad value an issue at /refinement/far_field/<field>. The cfd case's key is
// distance_m (unit 1), the pulse's distance_radii (its reference radius).
void refinement_far_field(const nlohmann::json& refinement, const char* distance_key, double unit_m,
                          cfd::AmrOptions& a, std::vector<InputIssue>& issues);
// The far-field cap against the forest it caps (a's box, trees and levels set): far_distance below
// cfd::far_cap_min_distance an issue at /refinement/far_field/<distance_key>.
void check_far_field(const cfd::AmrOptions& a, const char* distance_key, double unit_m,
                     std::vector<InputIssue>& issues);

CfdCase load_cfd_case(const std::string& path);
// The same from a parsed document; `source` names it in errors.
CfdCase parse_cfd_case(const nlohmann::json& doc, const std::string& source);

}  // namespace beamride::studies
