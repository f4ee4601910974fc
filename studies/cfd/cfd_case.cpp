#include "studies/cfd/cfd_case.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/cfd/cut_cell.hpp"
#include "core/cfd/exact_flows.hpp"
#include "optimizers/nearest_names.hpp"
#include "studies/cfd/wall_cases.hpp"

#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/validator.hpp"

namespace beamride::studies {

namespace {
cfd::Vec3 vec3(const nlohmann::json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

void parse_vortex_refinement(const nlohmann::json& doc, CfdCase& c, std::vector<InputIssue>& issues);

// The wall verification cases' fields (the schema has checked types and ranges): the steady march,
// the wall model, and each case's geometry and flow, with the cross-field checks.
void parse_wall_case(const nlohmann::json& doc, CfdCase& c, std::vector<InputIssue>& issues) {
  const double gamma = c.options.gamma;
  cfd::SteadyOptions& st = c.steady;
  st.method = cfd::SteadyMethod::lu_sgs;
  st.cfl = 20.0;
  st.tolerance = 1e-6;
  st.max_iterations = 20000;
  st.history_every = 100;
  if (doc.contains("steady")) {
    const nlohmann::json& j = doc["steady"];
    if (j.value("method", std::string("lu-sgs")) == "explicit") {
      st.method = cfd::SteadyMethod::explicit_rk;
      st.cfl = 0.5;
    }
    st.cfl = j.value("cfl", st.cfl);
    st.tolerance = j.value("tolerance", st.tolerance);
    st.max_iterations = j.value("max_iterations", st.max_iterations);
    if (st.method == cfd::SteadyMethod::explicit_rk && st.cfl > 1.0)
      issues.push_back({"/steady/cfl", "at most 1 with the explicit march", describe(j["cfl"])});
  }
  c.body_fitted = doc.value("body_fitted", false);
  if (!c.body_fitted) {
    c.walls = doc.value("walls", std::string("staircase"));
    if (!find_wall_model(c.walls)) {
      std::vector<std::string> names;
      for (const WallModel& m : wall_models()) names.push_back(m.name);
      std::string expected = "a wall model:";
      for (const std::string& n : names) expected += " " + n;
      expected += opt::did_you_mean(c.walls, names);
      issues.push_back({"/walls", expected, "'" + c.walls + "'"});
    }
  } else {
    c.walls = "body-fitted";
    if (doc.contains("walls"))
      issues.push_back({"/walls", "no wall model with body_fitted: true (the walls are the block's sides)",
                        describe(doc["walls"])});
  }
  // the small cut cells' redistribution (the schema has checked the name)
  if (doc.contains("redistribution")) {
    if (c.walls != "cut_cell")
      issues.push_back({"/redistribution",
                        "no redistribution unless walls is cut_cell (it acts on cut cells)",
                        describe(doc["redistribution"])});
    else
      c.options.redistribution = cfd::parse_redistribution(doc["redistribution"].get<std::string>());
  }
  if (c.kind == CfdCase::Kind::supersonic_vortex) {
    c.resolution = doc.at("cells_across").get<int>();
    c.r_inner = doc.value("r_inner", 1.0);
    c.r_outer = doc.value("r_outer", 1.384);
    c.mach_inner = doc.value("mach_inner", 2.25);
    c.rho = doc.value("rho_inner", 1.0);
    c.p_ambient = doc.value("p_inner", 1.0 / gamma);
    if (!(c.r_outer > c.r_inner)) {
      // name the field the user wrote: r_outer if given, else r_inner against the default r_outer
      if (doc.contains("r_outer"))
        issues.push_back(
            {"/r_outer", "a radius above r_inner = " + std::to_string(c.r_inner), describe(doc["r_outer"])});
      else
        issues.push_back({"/r_inner", "a radius below the default r_outer = " + std::to_string(c.r_outer),
                          describe(doc["r_inner"])});
    } else {
      const cfd::IsentropicVortex v{gamma, c.r_inner, c.mach_inner, c.rho, c.p_ambient};
      // the inflow (a fixed state) and the outflow (extrapolated) need a supersonic flow across the gap
      if (!(v.mach(c.r_outer) > 1.0))
        issues.push_back({"/mach_inner", "a vortex still supersonic at r_outer (Mach there > 1)",
                          describe(doc.value("mach_inner", nlohmann::json(2.25)))});
    }
    if (doc.contains("refinement")) {
      if (c.body_fitted)
        issues.push_back(
            {"/body_fitted", "false with refinement (the forest's walls are cut cells)", "true"});
      parse_vortex_refinement(doc, c, issues);
    } else if (doc.contains("t_end")) {
      issues.push_back({"/t_end", "only with refinement (the block marches to a steady state: `steady`)",
                        describe(doc["t_end"])});
    }
    return;
  }
  c.resolution =
      doc.at(c.kind == CfdCase::Kind::bow_shock ? "cells_per_radius" : "cells_per_length").get<int>();
  c.mach = doc.value("mach", 3.0);
  c.rho = doc.value("rho", 1.0);
  c.p_ambient = doc.value("p", 1.0 / gamma);
  if (c.kind == CfdCase::Kind::bow_shock) {
    c.bow_body = doc.value("body", std::string("cylinder")) == "sphere" ? CfdCase::BowBody::sphere
                                                                        : CfdCase::BowBody::cylinder;
    c.radius_m = doc.value("radius_m", 1.0);
    if (c.body_fitted && c.bow_body == CfdCase::BowBody::sphere)
      issues.push_back({"/body_fitted", "false for the sphere (body-fitted: the cylinder only)", "true"});
    c.shock_threshold = doc.value("shock_threshold", 0.5);
    return;
  }
  c.wedge_angle_deg = doc.value("angle_deg", 30.0);
  const double theta_max = cfd::max_deflection(c.mach, gamma) * 180.0 / std::numbers::pi;
  if (!(c.wedge_angle_deg < theta_max))
    issues.push_back({"/angle_deg",
                      "an angle below the detachment angle " + std::to_string(theta_max) + " deg at Mach " +
                          std::to_string(c.mach) + " (an attached shock)",
                      describe(doc.value("angle_deg", nlohmann::json(30.0)))});
}

void apply_staircase(cfd::Solver& s, const cfd::SolidShape& solid) {
  s.set_body(solid, cfd::WallModel::staircase);
}

void apply_cut_cell(cfd::Solver& s, const cfd::SolidShape& solid) {
  s.set_body(solid, cfd::WallModel::cut_cell);
}

}  // namespace

const std::vector<WallModel>& wall_models() {
  // One entry per model (docs/cfd.md, "Cut-cell walls"); the schema takes any string and the tests
  // that need a model ask this table (through the case validation) whether it is there.
  static const std::vector<WallModel> models{
      {"staircase", &apply_staircase},
      {"cut_cell", &apply_cut_cell},
  };
  return models;
}

const WallModel* find_wall_model(const std::string& name) {
  for (const WallModel& m : wall_models())
    if (name == m.name) return &m;
  return nullptr;
}

void refinement_levels(const nlohmann::json& r, cfd::AmrOptions& a, std::vector<InputIssue>& issues) {
  auto found = [&](const char* key) {
    return r.contains(key) ? describe(r[key]) : std::string("the default");
  };
  a.max_level = r.at("max_level").get<int>();
  a.min_level = r.value("min_level", 0);
  a.patch = r.value("patch", 8);
  a.threshold = r.value("threshold", 0.1);
  a.coarsen_fraction = r.value("coarsen_fraction", 0.25);
  a.regrid_every = r.value("regrid_every", 4);
  if (a.max_level < 0 || a.max_level > 12)
    issues.push_back({"/refinement/max_level", "a level in [0, 12]", found("max_level")});
  if (a.min_level < 0 || a.min_level > a.max_level)
    issues.push_back({"/refinement/min_level",
                      "a level in [0, max_level = " + std::to_string(a.max_level) + "]", found("min_level")});
  if (a.patch < 4 || a.patch > 64 || a.patch % 2 != 0)
    issues.push_back({"/refinement/patch", "an even number of cells in [4, 64]", found("patch")});
  if (!(a.threshold > 0.0))
    issues.push_back({"/refinement/threshold", "a positive number", found("threshold")});
  if (!(a.coarsen_fraction > 0.0 && a.coarsen_fraction < 1.0))
    issues.push_back({"/refinement/coarsen_fraction", "a number in (0, 1)", found("coarsen_fraction")});
  if (a.regrid_every < 1)
    issues.push_back({"/refinement/regrid_every", "at least 1 step", found("regrid_every")});
}

void refinement_far_field(const nlohmann::json& r, const char* distance_key, double unit_m,
                          cfd::AmrOptions& a, std::vector<InputIssue>& issues) {
  if (!r.contains("far_field")) return;
  const nlohmann::json& f = r["far_field"];
  const std::string at = std::string("/refinement/far_field/") + distance_key;
  const double distance = f.at(distance_key).get<double>();
  if (!(distance > 0.0) || !std::isfinite(distance))
    issues.push_back({at, "a positive distance", describe(f[distance_key])});
  a.far_distance = distance * unit_m;
  a.far_levels = f.value("levels", a.max_level - a.min_level);
  if (a.far_levels < 1 || a.far_levels > a.max_level - a.min_level)
    issues.push_back({"/refinement/far_field/levels",
                      "a count of levels in [1, max_level - min_level = " +
                          std::to_string(a.max_level - a.min_level) + "]",
                      f.contains("levels") ? describe(f["levels"]) : std::string("the default")});
}

void check_far_field(const cfd::AmrOptions& a, const char* distance_key, double unit_m,
                     std::vector<InputIssue>& issues) {
  const double least = cfd::far_cap_min_distance(a);
  if (a.far_distance > 0.0 && a.far_distance < least)
    issues.push_back(
        {std::string("/refinement/far_field/") + distance_key,
         "at least " + std::to_string(least / unit_m) +
             " (the diagonal of a patch at min_level + 2: the cap's grading against 2:1 balance)",
         std::to_string(a.far_distance / unit_m)});
}

namespace {

// A `refinement` object's `region` (a sphere: center, radius_m; or a box: lo, hi) appended to a.regions.
void parse_region(const nlohmann::json& g, cfd::AmrOptions& a, std::vector<InputIssue>& issues) {
  cfd::RefineRegion region;
  if (g.contains("radius_m") && g.contains("center") && !g.contains("lo") && !g.contains("hi")) {
    region.center = vec3(g["center"]);
    region.radius = g["radius_m"].get<double>();
    if (!(region.radius > 0.0))
      issues.push_back({"/refinement/region/radius_m", "a positive radius", describe(g["radius_m"])});
  } else if (g.contains("lo") && g.contains("hi") && !g.contains("center") && !g.contains("radius_m")) {
    region.shape = cfd::RefineRegion::Shape::box;
    region.lo = vec3(g["lo"]);
    region.hi = vec3(g["hi"]);
    for (int d = 0; d < a.dim; ++d)
      if (!(region.hi[d] > region.lo[d]))
        issues.push_back({"/refinement/region/hi", "above lo in every direction", describe(g["hi"])});
  } else {
    issues.push_back({"/refinement/region", "a sphere (center, radius_m) or a box (lo, hi)", describe(g)});
  }
  a.regions.push_back(region);
}

// The supersonic vortex's `refinement` (docs/cfd.md, "Adaptive refinement", the supersonic vortex on
// the forest): levels, patch and a region; the forest is then the body's band about both arcs (the
// design rule keeps every cut cell's reach at max_level), the region and what 2:1 balance adds, fixed
// for the run (no gradient tag, no regrid). Cut-cell walls only, marched in time with one global step
// (the explicit march) to t_end.
void parse_vortex_refinement(const nlohmann::json& doc, CfdCase& c, std::vector<InputIssue>& issues) {
  const nlohmann::json& r = doc["refinement"];
  cfd::AmrOptions a;
  a.dim = 2;
  refinement_levels(r, a, issues);
  for (const char* key : {"threshold", "coarsen_fraction", "regrid_every", "axisymmetric", "far_field"})
    if (r.contains(key))
      issues.push_back(
          {std::string("/refinement/") + key,
           "not with the supersonic vortex (its forest is fixed: the body's band about the arcs and "
           "the region)",
           describe(r[key])});
  if (r.contains("region")) parse_region(r["region"], a, issues);
  c.refinement_fill = r.value("fill", 0.25);
  if (!(c.refinement_fill > 0.0 && c.refinement_fill <= 1.0))
    issues.push_back(
        {"/refinement/fill", "a fraction in (0, 1]", describe(r.value("fill", nlohmann::json()))});
  a.threshold = std::numeric_limits<double>::max();  // no gradient tag
  a.regrid_every = 0;
  if (c.walls != "cut_cell")
    issues.push_back({"/walls", "cut_cell with refinement (the forest's walls are cut cells)",
                      doc.contains("walls") ? describe(doc["walls"]) : "the default (staircase)"});
  if (doc.contains("steady") && doc["steady"].value("method", std::string("explicit")) != "explicit")
    issues.push_back({"/steady/method",
                      "explicit with refinement (the forest marches in time with one global step)",
                      describe(doc["steady"]["method"])});
  cfd::SteadyOptions& st = c.steady;
  st.method = cfd::SteadyMethod::explicit_rk;
  const nlohmann::json steady = doc.value("steady", nlohmann::json::object());
  st.cfl = steady.value("cfl", 0.5);
  // (an explicit method named with it has been checked with the block's march)
  if (!(st.cfl <= 1.0) && steady.value("method", std::string()) != "explicit")
    issues.push_back({"/steady/cfl", "at most 1 with the explicit march", describe(steady["cfl"])});
  // the steps: t_end decides unless a limit is given (the block's default of 20,000 iterations would
  // end a 256-cell march short of it)
  if (!steady.contains("max_iterations")) st.max_iterations = 10'000'000;
  c.options.cfl = st.cfl;
  c.t_end = doc.value("t_end", 2.5);
  if (issues.empty()) {  // the root trees lay_out_wall_case will need
    const double h = (c.r_outer - c.r_inner) / c.resolution;
    const long n = long(std::ceil(c.r_outer / h - 1e-9)) + 3, per_tree = long(a.patch) << a.max_level;
    const long trees = (n + per_tree - 1) / per_tree;
    if (trees * trees > 4096)
      issues.push_back({"/refinement/max_level",
                        "at most 4096 root trees (a higher max_level or a larger patch)",
                        describe(r["max_level"]) + " (" + std::to_string(trees * trees) + " trees)"});
  }
  c.refinement = a;
}

// The sedov case's `refinement` object: the forest whose finest level has the case's cells.
void parse_refinement(const nlohmann::json& doc, CfdCase& c, std::vector<InputIssue>& issues) {
  const nlohmann::json& r = doc["refinement"];
  auto found = [&](const char* key) {
    return r.contains(key) ? describe(r[key]) : std::string("the default");
  };
  cfd::AmrOptions a;
  a.dim = c.cells[2] == 1 ? 2 : 3;
  a.box = c.box;
  const std::size_t before = issues.size();
  refinement_levels(r, a, issues);
  refinement_far_field(r, "distance_m", 1.0, a, issues);
  c.refinement_fill = r.value("fill", 0.25);
  a.axisymmetric = r.value("axisymmetric", false);
  if (a.axisymmetric) {
    // (x, r): a 2-D forest over [0, R] in y with the axis at y-lower, the blast centre on it
    if (a.dim != 2)
      issues.push_back({"/refinement/axisymmetric", "a 2-D forest in (x, r) (cells [nx, nr, 1])",
                        "cells[2] = " + std::to_string(c.cells[2])});
    if (c.box[1][0] != 0.0)
      issues.push_back({"/box/1", "[0, R]: the axis r = 0 at y-lower with axisymmetric refinement",
                        describe(doc["box"][1])});
    const cfd::BoundaryKind lo = c.boundaries.side[1][0].kind;
    if (doc.contains("boundaries") && doc["boundaries"].contains("y_lo") && lo != cfd::BoundaryKind::axis)
      issues.push_back(
          {"/boundaries/y_lo", "axis (the default) with axisymmetric refinement", cfd::to_string(lo)});
    c.boundaries.side[1][0].kind = cfd::BoundaryKind::axis;
    if (!doc.contains("center"))
      c.center[1] = 0.0;
    else if (c.center[1] != 0.0)
      issues.push_back(
          {"/center", "a point on the axis (y = 0) with axisymmetric refinement", describe(doc["center"])});
  }
  if (!(c.refinement_fill > 0.0 && c.refinement_fill <= 1.0))
    issues.push_back({"/refinement/fill", "a fraction in (0, 1]", found("fill")});
  if (r.contains("region")) parse_region(r["region"], a, issues);
  if (issues.size() > before) return;
  // the finest level's cells: trees x patch x 2^max_level per direction
  const long per_tree = long(a.patch) << a.max_level;
  for (int d = 0; d < 3; ++d) {
    if (d == 2 && a.dim == 2) break;
    if (c.cells[d] < 2 || c.cells[d] % per_tree != 0) {
      issues.push_back({"/cells/" + std::to_string(d),
                        "a multiple of patch x 2^max_level = " + std::to_string(per_tree) +
                            " (the finest level's cells; cells[2] = 1 for 2-D)",
                        describe(doc["cells"][d])});
      continue;
    }
    a.trees[d] = int(c.cells[d] / per_tree);
  }
  long trees = 1;
  for (int d = 0; d < a.dim; ++d) trees *= a.trees[d];
  if (issues.empty()) check_far_field(a, "distance_m", 1.0, issues);
  if (trees > 4096)
    issues.push_back({"/refinement/max_level",
                      "at most 4096 root trees (a higher max_level or a larger patch)",
                      found("max_level") + " (" + std::to_string(trees) + " trees)"});
  for (int d = 0; d < 3; ++d)
    for (int s = 0; s < 2; ++s) {
      const cfd::BoundaryKind k = c.boundaries.side[d][s].kind;
      if (k == cfd::BoundaryKind::axis && a.axisymmetric && d == 1 && s == 0) continue;
      if (k == cfd::BoundaryKind::periodic || k == cfd::BoundaryKind::axis ||
          k == cfd::BoundaryKind::polar_axis || k == cfd::BoundaryKind::no_slip_wall)
        issues.push_back(
            {"/boundaries",
             "outflow, inflow, slip-wall, symmetry, far-field or pressure-outlet with refinement",
             cfd::to_string(k)});
    }
  if (issues.size() > before) return;
  // shock_fix and threads as the case says (the patches flag shocks as the block; OpenMP over patches)
  c.refinement = a;
}

}  // namespace

CfdCase load_cfd_case(const std::string& path) {
  return parse_cfd_case(load_json_file(path), path);
}

CfdCase parse_cfd_case(const nlohmann::json& doc, const std::string& source) {
  validate_or_throw(embedded_schema("cfd_case.schema.json"), doc, source);
  std::vector<InputIssue> issues;
  CfdCase c;
  c.name = doc.at("case").get<std::string>();
  c.kind = c.name == "shock_tube"          ? CfdCase::Kind::shock_tube
           : c.name == "sedov"             ? CfdCase::Kind::sedov
           : c.name == "blast_body"        ? CfdCase::Kind::blast_body
           : c.name == "supersonic_vortex" ? CfdCase::Kind::supersonic_vortex
           : c.name == "bow_shock"         ? CfdCase::Kind::bow_shock
                                           : CfdCase::Kind::wedge;
  cfd::SolverOptions& o = c.options;
  o.gamma = doc.value("gamma", 1.4);
  o.flux = cfd::parse_flux(doc.value("flux", std::string("ausmdv")));
  o.reconstruction =
      cfd::parse_reconstruction(doc.value("reconstruction", std::string("muscl-characteristic")));
  o.time = cfd::parse_time_scheme(doc.value("time", std::string("ssp-rk2")));
  o.cfl = doc.value("cfl", 0.5);
  o.shock_fix = doc.value("shock_fix", true);
  o.threads = doc.value("threads", 0);
  if (c.is_steady()) {
    c.vtk = doc.value("vtk", true);
    parse_wall_case(doc, c, issues);
    if (!issues.empty()) throw InputError(source, issues);
    lay_out_wall_case(c);
    return c;
  }
  if (doc.contains("t_end")) c.t_end = doc["t_end"].get<double>();
  if (doc.contains("steps")) c.steps = doc["steps"].get<long>();
  if (c.t_end.has_value() == c.steps.has_value())
    issues.push_back({"", "exactly one of t_end or steps", c.t_end ? "both" : "neither"});
  c.max_steps = doc.value("max_steps", 10'000'000L);
  c.vtk = doc.value("vtk", true);
  c.vtk_every = doc.value("vtk_every", 0L);

  if (c.kind == CfdCase::Kind::shock_tube) {
    const std::string axis = doc.value("axis", std::string("x"));
    c.axis = axis == "x" ? 0 : axis == "y" ? 1 : 2;
    const double length = doc.value("length_m", 1.0);
    c.cells[c.axis] = doc.at("cells").get<int>();
    c.box[c.axis] = {0.0, length};
    c.x0 = doc.value("x0", 0.5 * length);
    if (!(c.x0 > 0.0 && c.x0 < length))
      issues.push_back(
          {"/x0", "a position inside the tube (0, " + std::to_string(length) + ")", std::to_string(c.x0)});
    auto state = [](const nlohmann::json& j) {
      return CfdState1D{j.at("rho").get<double>(), j.at("u").get<double>(), j.at("p").get<double>()};
    };
    c.left = state(doc.at("left"));
    c.right = state(doc.at("right"));
    if (doc.value("boundary", std::string("outflow")) == "slip-wall")
      c.boundaries.side[c.axis][0].kind = c.boundaries.side[c.axis][1].kind = cfd::BoundaryKind::slip_wall;
  } else {
    for (int d = 0; d < 3; ++d) {
      c.cells[d] = doc.at("cells")[d].get<int>();
      c.box[d] = {doc.at("box")[d][0].get<double>(), doc.at("box")[d][1].get<double>()};
      if (!(c.box[d][1] > c.box[d][0]))
        issues.push_back(
            {"/box/" + std::to_string(d), "an interval [lo, hi] with hi > lo", describe(doc["box"][d])});
    }
    // Positions are checked against the box below: without a valid box those checks mean nothing.
    if (!issues.empty()) throw InputError(source, issues);
    c.energy_J = doc.at("energy").get<double>();
    c.rho = doc.at("rho").get<double>();
    c.p_ambient = doc.at("p_ambient").get<double>();
    if (doc.contains("boundaries")) {
      const char* names[3][2] = {{"x_lo", "x_hi"}, {"y_lo", "y_hi"}, {"z_lo", "z_hi"}};
      for (int d = 0; d < 3; ++d) {
        for (int s = 0; s < 2; ++s)
          if (doc["boundaries"].contains(names[d][s]))
            c.boundaries.side[d][s].kind =
                cfd::parse_boundary_kind(doc["boundaries"][names[d][s]].get<std::string>());
        if ((c.boundaries.side[d][0].kind == cfd::BoundaryKind::periodic) !=
            (c.boundaries.side[d][1].kind == cfd::BoundaryKind::periodic))
          issues.push_back({std::string("/boundaries/") + names[d][1],
                            "periodic on both sides of a direction", "periodic on one side only"});
      }
    }
    double hmax = 0.0;
    for (int d = 0; d < 3; ++d) hmax = std::max(hmax, (c.box[d][1] - c.box[d][0]) / c.cells[d]);
    auto inside = [&](const cfd::Vec3& x) {
      for (int d = 0; d < 3; ++d)
        if (!(x[d] >= c.box[d][0] && x[d] <= c.box[d][1])) return false;
      return true;
    };
    if (c.kind == CfdCase::Kind::sedov) {
      for (int d = 0; d < 3; ++d) c.center[d] = 0.5 * (c.box[d][0] + c.box[d][1]);
      if (doc.contains("center")) c.center = vec3(doc["center"]);
      if (!inside(c.center))
        issues.push_back({"/center", "a point inside the box",
                          doc.contains("center") ? describe(doc["center"]) : "the box's centre (default)"});
      double hmin = 1e300;
      for (int d = 0; d < 3; ++d)
        if (c.cells[d] > 1) hmin = std::min(hmin, (c.box[d][1] - c.box[d][0]) / c.cells[d]);
      c.source_radius_m = doc.value("source_radius_cells", 3.5) * hmin;
      c.internal_fraction = 1.0;
      if (doc.contains("refinement")) parse_refinement(doc, c, issues);
    } else {
      c.center = vec3(doc.at("blast_center"));
      if (!inside(c.center))
        issues.push_back({"/blast_center", "a point inside the box", describe(doc["blast_center"])});
      if (doc.contains("velocity")) c.velocity = vec3(doc["velocity"]);
      c.source_radius_m = doc.value("source_radius_m", 3.0 * hmax);
      if (doc.contains("source_direction")) {
        c.source_direction = vec3(doc["source_direction"]);
        if (!(cfd::norm(c.source_direction) > 0.0))
          issues.push_back({"/source_direction", "a non-zero direction", describe(doc["source_direction"])});
      }
      c.internal_fraction = doc.value("internal_fraction", 5.0 / 7.0);
      const nlohmann::json& b = doc.at("body");
      const std::string shape = b.at("shape").get<std::string>();
      try {
        if (shape == "sphere") {
          c.body_center = vec3(b.at("center"));
          c.body.emplace(cfd::BodyOfRevolution::sphere(c.body_center, b.at("radius_m").get<double>(), 128));
        } else if (shape == "cylinder") {
          c.body_center = vec3(b.at("center"));
          c.body.emplace(cfd::BodyOfRevolution::cylinder(c.body_center, vec3(b.at("axis")),
                                                         b.at("radius_m").get<double>(),
                                                         b.at("length_m").get<double>()));
        } else {
          std::vector<cfd::ProfilePoint> pts;
          for (const auto& p : b.at("points")) pts.push_back({p[0].get<double>(), p[1].get<double>()});
          c.body_center = vec3(b.at("origin"));
          c.body.emplace(std::move(pts), c.body_center, vec3(b.at("axis")));
        }
      } catch (const std::invalid_argument& e) {
        issues.push_back({"/body", "a valid body of revolution", e.what()});
      }
      c.moment_point = doc.contains("moment_point") ? vec3(doc["moment_point"]) : c.body_center;
      c.surface_segments = doc.value("surface_segments", 96);
      c.force_every = doc.value("force_every", 1L);
      if (c.body && c.body->distance(c.center) < c.source_radius_m)
        issues.push_back({"/blast_center", "a blast centre at least source_radius_m outside the body",
                          describe(doc["blast_center"])});
    }
  }
  if (!issues.empty()) throw InputError(source, issues);
  return c;
}

}  // namespace beamride::studies
